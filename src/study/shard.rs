//! Deterministic split of a study's tasks over shards, and where a shard's number comes from.
//!
//! A study of `n` tasks (subjects of a cohort, rows of a Saltelli design) is cut into `count`
//! shards; shard `index` (0-based) runs one **contiguous** range of task indices:
//!
//! ```text
//! start(i) = floor(i * n / count),   range(i) = start(i) .. start(i + 1)
//! ```
//!
//! so the shards tile `0..n` in order, without overlap or gap, their sizes differ by at most one,
//! and concatenating the shards' outputs in shard order gives the one-machine order. The split
//! depends only on `(n, index, count)`: never on threads, time or host. Contiguous ranges were
//! chosen over striding because a merged output is then the plain concatenation of the shards.
//!
//! A shard is named either as text `I/N` (`0 <= I < N`) or by a Slurm job array
//! ([`Shard::from_slurm`]):
//!
//! ```text
//! I = (SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN) / SLURM_ARRAY_TASK_STEP
//! N = SLURM_ARRAY_TASK_COUNT
//! ```
//!
//! (Slurm's `sbatch` manual page, "OUTPUT ENVIRONMENT VARIABLES"). The array must be one
//! arithmetic progression `MIN, MIN + STEP, ..., MAX` with `COUNT` members
//! (`MAX - MIN = STEP (COUNT - 1)`): a list such as `--array=0,3,4` is refused, because its task
//! ids do not map one to one onto `0..COUNT`. The library never reads the environment: the
//! caller passes the variables as a map.

use std::collections::BTreeMap;
use std::ops::Range;

/// Slurm's array variables, read by [`Shard::from_slurm`].
pub const SLURM_TASK_ID: &str = "SLURM_ARRAY_TASK_ID";
/// The array's smallest task id.
pub const SLURM_TASK_MIN: &str = "SLURM_ARRAY_TASK_MIN";
/// The array's largest task id.
pub const SLURM_TASK_MAX: &str = "SLURM_ARRAY_TASK_MAX";
/// The step between task ids (1 unless `--array=A-B:S`).
pub const SLURM_TASK_STEP: &str = "SLURM_ARRAY_TASK_STEP";
/// The number of tasks in the array.
pub const SLURM_TASK_COUNT: &str = "SLURM_ARRAY_TASK_COUNT";

/// The most shards a study is split into (`merge` keeps one slot per shard): far more than any
/// cluster runs at once, small enough that a merge's bookkeeping stays small.
pub const MAX_SHARDS: u64 = 1 << 20;

/// Why a shard could not be named.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    /// The text is not `I/N` with two non-negative integers.
    #[error("shard `{text}` is not of the form I/N (two non-negative integers, e.g. 0/4)")]
    Syntax { text: String },
    /// `N` is zero.
    #[error("shard count is 0: a study needs at least one shard")]
    ZeroCount,
    /// `N` is above [`MAX_SHARDS`].
    #[error("shard count {count} is above the {MAX_SHARDS} shards a study can be split into")]
    TooManyShards { count: u64 },
    /// `I` is not below `N`.
    #[error("shard index {index} is out of range: shards of {count} are numbered 0 to {}", count - 1)]
    IndexOutOfRange { index: u64, count: u64 },
    /// `SLURM_ARRAY_TASK_ID` is not set: this is not a task of a Slurm job array.
    #[error(
        "not inside a Slurm job array: {SLURM_TASK_ID} is not set (submit with sbatch --array)"
    )]
    NotArrayJob,
    /// An array variable other than the task id is missing.
    #[error("Slurm job array variable {name} is not set")]
    MissingVariable { name: &'static str },
    /// A variable is not a non-negative integer.
    #[error("Slurm variable {name}=`{value}` is not a non-negative integer")]
    BadVariable { name: &'static str, value: String },
    /// The task ids are not one arithmetic progression, or this task's id is not on it.
    #[error(
        "the Slurm job array is not contiguous: task id {id} with MIN={min}, MAX={max}, \
         STEP={step}, COUNT={count} is not on MIN, MIN+STEP, ..., MAX with COUNT members \
         (submit as --array=A-B or --array=A-B:S)"
    )]
    NonContiguous {
        id: u64,
        min: u64,
        max: u64,
        step: u64,
        count: u64,
    },
}

/// Shard `index` of `count` (0-based). Built only through [`Shard::new`], [`Shard::parse`] or
/// [`Shard::from_slurm`], so `index < count` always holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    index: u64,
    count: u64,
}

impl Shard {
    /// The whole study as one shard (`0/1`).
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`; an error unless `0 <= index < count <= MAX_SHARDS`.
    pub fn new(index: u64, count: u64) -> Result<Shard, ShardError> {
        if count == 0 {
            return Err(ShardError::ZeroCount);
        }
        if count > MAX_SHARDS {
            return Err(ShardError::TooManyShards { count });
        }
        if index >= count {
            return Err(ShardError::IndexOutOfRange { index, count });
        }
        Ok(Shard { index, count })
    }

    /// Parses `I/N` (surrounding white space allowed, no sign, decimal digits only).
    pub fn parse(text: &str) -> Result<Shard, ShardError> {
        let syntax = || ShardError::Syntax {
            text: text.to_string(),
        };
        let (i, n) = text.trim().split_once('/').ok_or_else(syntax)?;
        let index = parse_count(i.trim()).ok_or_else(syntax)?;
        let count = parse_count(n.trim()).ok_or_else(syntax)?;
        Shard::new(index, count)
    }

    /// The shard of this task of a Slurm job array, from the array's variables (see the module
    /// docs). `vars` holds the environment as the caller read it; only the five
    /// `SLURM_ARRAY_TASK_*` names are looked at.
    pub fn from_slurm(vars: &BTreeMap<String, String>) -> Result<Shard, ShardError> {
        if !vars.contains_key(SLURM_TASK_ID) {
            return Err(ShardError::NotArrayJob);
        }
        let get = |name: &'static str| -> Result<u64, ShardError> {
            let value = vars.get(name).ok_or(ShardError::MissingVariable { name })?;
            parse_count(value.trim()).ok_or_else(|| ShardError::BadVariable {
                name,
                value: value.clone(),
            })
        };
        let id = get(SLURM_TASK_ID)?;
        let min = get(SLURM_TASK_MIN)?;
        let max = get(SLURM_TASK_MAX)?;
        let step = get(SLURM_TASK_STEP)?;
        let count = get(SLURM_TASK_COUNT)?;
        let non_contiguous = ShardError::NonContiguous {
            id,
            min,
            max,
            step,
            count,
        };
        if count == 0 {
            return Err(ShardError::ZeroCount);
        }
        // MAX - MIN = STEP (COUNT - 1), in u128 so that no product overflows.
        let span = u128::from(step) * u128::from(count - 1);
        let on_progression = step > 0
            && min <= id
            && id <= max
            && u128::from(max - min) == span
            && (id - min) % step == 0;
        if !on_progression {
            return Err(non_contiguous);
        }
        Shard::new((id - min) / step, count)
    }

    /// This shard's index `I` (0-based).
    pub fn index(&self) -> u64 {
        self.index
    }

    /// The number of shards `N`.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// The task indices this shard runs out of `n_tasks`: `floor(I n / N) .. floor((I+1) n / N)`
    /// (module docs). Empty when there are more shards than tasks and this one gets none.
    pub fn range(&self, n_tasks: u64) -> Range<u64> {
        let start = |i: u64| (u128::from(i) * u128::from(n_tasks) / u128::from(self.count)) as u64;
        start(self.index)..start(self.index + 1)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// A non-negative decimal integer: ASCII digits only (no sign, no `_`), fitting in `u64`.
fn parse_count(text: &str) -> Option<u64> {
    if text.is_empty() || !text.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    text.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `merge` keeps a slot per shard up to 2^20; `--shard I/N` accepted any N, so a study run
    /// as 0/2000000 wrote a shard no merge could place.
    #[test]
    fn a_count_above_the_maximum_is_refused() {
        assert_eq!(
            Shard::parse("0/1048577"),
            Err(ShardError::TooManyShards { count: 1_048_577 })
        );
        assert_eq!(
            Shard::parse("1048575/1048576").map(|s| s.count()),
            Ok(MAX_SHARDS)
        );
        let e = Shard::parse("3/18446744073709551615")
            .unwrap_err()
            .to_string();
        assert!(e.contains("above the 1048576 shards"), "{e}");
        let vars = slurm(&[
            (SLURM_TASK_ID, "0"),
            (SLURM_TASK_MIN, "0"),
            (SLURM_TASK_MAX, "2000000"),
            (SLURM_TASK_STEP, "1"),
            (SLURM_TASK_COUNT, "2000001"),
        ]);
        assert_eq!(
            Shard::from_slurm(&vars),
            Err(ShardError::TooManyShards { count: 2_000_001 })
        );
    }

    fn slurm(pairs: &[(&str, &str)]) -> BTreeMap<String, String> {
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    }

    #[test]
    fn shards_tile_the_tasks_in_order_with_sizes_differing_by_at_most_one() {
        for n in [0u64, 1, 2, 7, 40, 1000, 1001] {
            for count in [1u64, 2, 3, 4, 7, 64] {
                let mut next = 0;
                let mut sizes = Vec::new();
                for index in 0..count {
                    let r = Shard::new(index, count).unwrap().range(n);
                    assert_eq!(r.start, next, "n={n} count={count} index={index}");
                    next = r.end;
                    sizes.push(r.end - r.start);
                }
                assert_eq!(next, n);
                let (lo, hi) = (sizes.iter().min().unwrap(), sizes.iter().max().unwrap());
                assert!(hi - lo <= 1, "n={n} count={count}: {sizes:?}");
            }
        }
        assert_eq!(Shard::new(1, 4).unwrap().range(40), 10..20);
        assert_eq!(Shard::new(2, 3).unwrap().range(10), 6..10);
        assert_eq!(Shard::WHOLE.range(5), 0..5);
    }

    #[test]
    fn a_split_of_huge_counts_does_not_overflow() {
        // The last of the most shards, of the most tasks: (2^20 - 1) (2^64 - 1) overflows u64.
        let s = Shard::new(MAX_SHARDS - 1, MAX_SHARDS).unwrap();
        assert_eq!(s.range(u64::MAX), 18_446_726_481_523_507_199..u64::MAX);
    }

    #[test]
    fn parse_accepts_i_of_n_and_refuses_everything_else() {
        assert_eq!(Shard::parse("0/4").unwrap(), Shard::new(0, 4).unwrap());
        assert_eq!(Shard::parse(" 3 / 4 ").unwrap(), Shard::new(3, 4).unwrap());
        assert_eq!(Shard::parse("3/4").unwrap().to_string(), "3/4");
        for bad in [
            "",
            "4",
            "/4",
            "1/",
            "-1/4",
            "+1/4",
            "1/4/5",
            "a/4",
            "1.0/4",
            "1_0/40",
            "0x1/4",
            "99999999999999999999/4",
        ] {
            assert_eq!(
                Shard::parse(bad),
                Err(ShardError::Syntax {
                    text: bad.to_string()
                }),
                "{bad:?}"
            );
        }
        assert_eq!(Shard::parse("0/0"), Err(ShardError::ZeroCount));
        assert_eq!(
            Shard::parse("4/4"),
            Err(ShardError::IndexOutOfRange { index: 4, count: 4 })
        );
        assert_eq!(
            Shard::parse("4/4").unwrap_err().to_string(),
            "shard index 4 is out of range: shards of 4 are numbered 0 to 3"
        );
    }

    #[test]
    fn slurm_array_tasks_map_onto_shards() {
        // sbatch --array=0-3
        let base = [
            (SLURM_TASK_MIN, "0"),
            (SLURM_TASK_MAX, "3"),
            (SLURM_TASK_STEP, "1"),
            (SLURM_TASK_COUNT, "4"),
        ];
        for id in 0..4u64 {
            let mut v = slurm(&base);
            v.insert(SLURM_TASK_ID.into(), id.to_string());
            assert_eq!(Shard::from_slurm(&v).unwrap(), Shard::new(id, 4).unwrap());
        }
        // sbatch --array=5-17:4 -> ids 5, 9, 13, 17
        for (k, id) in [5u64, 9, 13, 17].into_iter().enumerate() {
            let v = slurm(&[
                (SLURM_TASK_ID, &id.to_string()),
                (SLURM_TASK_MIN, "5"),
                (SLURM_TASK_MAX, "17"),
                (SLURM_TASK_STEP, "4"),
                (SLURM_TASK_COUNT, "4"),
            ]);
            assert_eq!(
                Shard::from_slurm(&v).unwrap(),
                Shard::new(k as u64, 4).unwrap()
            );
        }
        // Other variables are ignored.
        let mut v = slurm(&base);
        v.insert(SLURM_TASK_ID.into(), "2".into());
        v.insert("SLURM_ARRAY_JOB_ID".into(), "not a number".into());
        assert_eq!(Shard::from_slurm(&v).unwrap(), Shard::new(2, 4).unwrap());
    }

    #[test]
    fn slurm_outside_an_array_job_or_on_a_broken_array_is_an_error() {
        assert_eq!(
            Shard::from_slurm(&BTreeMap::new()),
            Err(ShardError::NotArrayJob)
        );
        assert_eq!(
            Shard::from_slurm(&slurm(&[("SLURM_JOB_ID", "12")])),
            Err(ShardError::NotArrayJob)
        );
        assert_eq!(
            Shard::from_slurm(&slurm(&[(SLURM_TASK_ID, "1"), (SLURM_TASK_MIN, "0")])),
            Err(ShardError::MissingVariable {
                name: SLURM_TASK_MAX
            })
        );
        let full = |id: &str, min: &str, max: &str, step: &str, count: &str| {
            Shard::from_slurm(&slurm(&[
                (SLURM_TASK_ID, id),
                (SLURM_TASK_MIN, min),
                (SLURM_TASK_MAX, max),
                (SLURM_TASK_STEP, step),
                (SLURM_TASK_COUNT, count),
            ]))
        };
        assert_eq!(
            full("x", "0", "3", "1", "4"),
            Err(ShardError::BadVariable {
                name: SLURM_TASK_ID,
                value: "x".into()
            })
        );
        assert_eq!(
            full("1", "0", "3", "-1", "4"),
            Err(ShardError::BadVariable {
                name: SLURM_TASK_STEP,
                value: "-1".into()
            })
        );
        // --array=0,3,4: three tasks over a span of 4 with step 1.
        let nc = full("3", "0", "4", "1", "3");
        assert!(
            matches!(nc, Err(ShardError::NonContiguous { id: 3, .. })),
            "{nc:?}"
        );
        // An id off the progression, below MIN, above MAX; a zero step; zero tasks.
        for (id, min, max, step, count) in [
            ("3", "0", "6", "2", "4"),
            ("0", "1", "4", "1", "4"),
            ("5", "1", "4", "1", "4"),
            ("1", "1", "1", "0", "1"),
        ] {
            assert!(
                matches!(
                    full(id, min, max, step, count),
                    Err(ShardError::NonContiguous { .. })
                ),
                "{id} {min} {max} {step} {count}"
            );
        }
        assert_eq!(full("0", "0", "0", "1", "0"), Err(ShardError::ZeroCount));
        // A single-task array is one shard.
        assert_eq!(full("7", "7", "7", "1", "1"), Ok(Shard::WHOLE));
    }
}
