//! Random streams and virtual-cohort draws: per-subject generators, a Gaussian copula, and the
//! redraw rule for values outside a validity range.
//!
//! **Generator** ([`GENERATOR`], versioned): ChaCha8 (D. J. Bernstein, "ChaCha, a variant of
//! Salsa20", 2008, 8 rounds) from `rand_chacha` 0.10. Subject `i` of a study with seed `s`
//! draws from `ChaCha8Rng::seed_from_u64(s)` with `set_stream(i)`: the key comes from the seed
//! (rand_core's PCG32-based `seed_from_u64`), the 64-bit ChaCha nonce is the subject index, and
//! nothing is hashed. Subject `i` therefore sees the same numbers whatever N, the number of
//! threads or the shard; streams of one seed never overlap (each has 2^68 bytes).
//!
//! **Uniforms**: `u = (x >> 11 + 1/2) 2^-53` from one 64-bit output `x`, in the open interval
//! (0, 1). **Normals**: `z = Phi^-1(u)` by inversion with AS 241 ([`super::distribution`]);
//! inversion keeps one uniform per normal, so the stream position of each draw is fixed.
//!
//! **Correlated draws** (Gaussian copula; R. B. Nelsen, *An Introduction to Copulas*, 2nd ed.,
//! 2006, section 3.3.1): independent normals `e`, `z = L e` with `L` the Cholesky factor of the
//! correlation matrix `R = L L^T`, then each variable's value is its distribution's inverse at
//! `Phi(z_k)` ([`super::distribution::Continuous::from_normal`]). A matrix that is not
//! symmetric, has a diagonal other than 1, an entry outside [-1, 1], or is not positive definite
//! is refused naming the first offending row (Cholesky-Banachiewicz, Golub & Van Loan,
//! *Matrix Computations*, 4th ed., Algorithm 4.2.1).
//!
//! **Order of the stream** for one subject: first one uniform per discrete group variable (in
//! variable order), then attempts of one normal per continuous variable (in variable order).
//! An attempt with any value outside its variable's validity range is redrawn whole (the
//! copula's joint law is kept) from the continuing stream, up to [`MAX_REDRAWS`] redraws; then
//! [`SamplingError::OutOfRange`] names the variable that failed last.

use super::distribution::{normal_quantile, Continuous, Discrete, DistributionError};
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

/// The generator's name and version, to record in every output: a change of generator,
/// of the seed derivation or of the order of draws is a new version.
pub const GENERATOR: &str = "chacha8-rand_chacha-0.10-stream-per-subject-v1";
/// Redraws allowed after the first attempt before a subject is refused.
pub const MAX_REDRAWS: u32 = 100;

/// One subject's (or one bootstrap resample's) random stream (module docs).
#[derive(Debug, Clone)]
pub struct Stream {
    rng: ChaCha8Rng,
}

impl Stream {
    /// The stream of index `index` under `seed`: `ChaCha8Rng::seed_from_u64(seed)` +
    /// `set_stream(index)`.
    pub fn new(seed: u64, index: u64) -> Stream {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(index);
        Stream { rng }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.rng.next_u64()
    }

    /// A uniform in the open interval (0, 1), on the grid `(k + 1/2) 2^-53`.
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) * (1.0 / 9_007_199_254_740_992.0)
    }

    /// A standard normal deviate, `Phi^-1(uniform())`.
    pub fn normal(&mut self) -> f64 {
        normal_quantile(self.uniform())
    }

    /// A uniform integer in `0..n` (`n >= 1`), without bias: Lemire's multiply-and-reject
    /// ("Fast random integer generation in an interval", ACM TOMACS 29(1), 2019, Algorithm 5).
    /// `n = 0` gives 0.
    pub fn below(&mut self, n: u64) -> u64 {
        if n == 0 {
            return 0;
        }
        let threshold = n.wrapping_neg() % n; // 2^64 mod n
        loop {
            let m = u128::from(self.next_u64()) * u128::from(n);
            if (m as u64) >= threshold {
                return (m >> 64) as u64;
            }
        }
    }
}

/// Why a cohort cannot be set up or a subject drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SamplingError {
    /// The correlation matrix's size is not the number of continuous variables.
    #[error("the correlation matrix has {rows} rows of lengths {lengths:?}: it must be {expected} x {expected}, one row per continuous variable")]
    CorrelationShape {
        rows: usize,
        lengths: Vec<usize>,
        expected: usize,
    },
    /// Row `row` breaks symmetry, the unit diagonal or [-1, 1], or makes it not positive
    /// definite.
    #[error("correlation matrix row {row} ({variable}): {reason}")]
    Correlation {
        row: usize,
        variable: String,
        reason: String,
    },
    /// A validity range is empty or not finite.
    #[error("variable {variable}: {source}")]
    Distribution {
        variable: String,
        source: DistributionError,
    },
    /// Every attempt left a value outside its validity range.
    #[error("subject {subject}: {variable} drawn outside its valid range [{low}, {high}] on all {attempts} attempts (last value {value})")]
    OutOfRange {
        subject: u64,
        variable: String,
        low: f64,
        high: f64,
        value: f64,
        attempts: u32,
    },
}

/// A continuous variable of a cohort.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuousVariable {
    /// Its name (a parameter, `height`, `mass`, a per-muscle factor).
    pub name: String,
    /// Its distribution.
    pub distribution: Continuous,
    /// The parameter's valid range `(low, high)` inclusive, if any: a draw outside is redrawn.
    pub valid: Option<(f64, f64)>,
}

/// A discrete group variable of a cohort (age group, sex).
#[derive(Debug, Clone, PartialEq)]
pub struct GroupVariable {
    /// Its name.
    pub name: String,
    /// Its categories' proportions.
    pub distribution: Discrete,
}

/// One subject: its index, the category of each group variable and the value of each
/// continuous variable, in the cohort's order.
#[derive(Debug, Clone, PartialEq)]
pub struct Subject {
    /// Its index in the study (the stream it was drawn from).
    pub index: u64,
    /// Category per group variable.
    pub groups: Vec<usize>,
    /// Value per continuous variable.
    pub values: Vec<f64>,
}

/// A checked cohort: variables, the Cholesky factor of their correlation, and the seed.
#[derive(Debug, Clone)]
pub struct Cohort {
    seed: u64,
    groups: Vec<GroupVariable>,
    variables: Vec<ContinuousVariable>,
    /// Lower-triangular Cholesky factor, row-major `n x n`; `None` when uncorrelated.
    cholesky: Option<Vec<f64>>,
}

impl Cohort {
    /// Checks the validity ranges and the correlation matrix (`None`: independent variables).
    pub fn new(
        seed: u64,
        groups: Vec<GroupVariable>,
        variables: Vec<ContinuousVariable>,
        correlation: Option<&[Vec<f64>]>,
    ) -> Result<Cohort, SamplingError> {
        for v in &variables {
            if let Some((low, high)) = v.valid {
                if !(low.is_finite() && high.is_finite() && low <= high) {
                    return Err(SamplingError::Distribution {
                        variable: v.name.clone(),
                        source: DistributionError::EmptyRange { low, high },
                    });
                }
            }
        }
        let names: Vec<&str> = variables.iter().map(|v| v.name.as_str()).collect();
        let cholesky = correlation.map(|r| cholesky(r, &names)).transpose()?;
        Ok(Cohort {
            seed,
            groups,
            variables,
            cholesky,
        })
    }

    /// The continuous variables, in order.
    pub fn variables(&self) -> &[ContinuousVariable] {
        &self.variables
    }

    /// The group variables, in order.
    pub fn groups(&self) -> &[GroupVariable] {
        &self.groups
    }

    /// Subject `index`, from its own stream (module docs): the same whatever else is drawn.
    pub fn subject(&self, index: u64) -> Result<Subject, SamplingError> {
        let mut stream = Stream::new(self.seed, index);
        let groups = self
            .groups
            .iter()
            .map(|g| g.distribution.category(stream.uniform()))
            .collect();
        let n = self.variables.len();
        let mut e = vec![0.0; n];
        let mut values = vec![0.0; n];
        let mut failed = None;
        for _attempt in 0..=MAX_REDRAWS {
            for x in e.iter_mut() {
                *x = stream.normal();
            }
            failed = None;
            for (k, (v, value)) in self.variables.iter().zip(values.iter_mut()).enumerate() {
                let z = match &self.cholesky {
                    None => e[k],
                    Some(l) => (0..=k).map(|j| l[k * n + j] * e[j]).sum(),
                };
                *value = v.distribution.from_normal(z);
                if let Some((low, high)) = v.valid {
                    if !(*value >= low && *value <= high) {
                        failed = Some((k, *value));
                    }
                }
            }
            if failed.is_none() {
                return Ok(Subject {
                    index,
                    groups,
                    values,
                });
            }
        }
        let (k, value) = failed.unwrap_or((0, f64::NAN));
        let (low, high) = self.variables[k].valid.unwrap_or((f64::NAN, f64::NAN));
        Err(SamplingError::OutOfRange {
            subject: index,
            variable: self.variables[k].name.clone(),
            low,
            high,
            value,
            attempts: MAX_REDRAWS + 1,
        })
    }

    /// Subjects `range` in order (a shard's part, or the whole cohort).
    pub fn subjects(&self, range: std::ops::Range<u64>) -> Result<Vec<Subject>, SamplingError> {
        range.map(|i| self.subject(i)).collect()
    }
}

/// The lower Cholesky factor of correlation matrix `r` (row-major result), or the first row
/// that is not a valid row of a positive-definite correlation matrix.
fn cholesky(r: &[Vec<f64>], names: &[&str]) -> Result<Vec<f64>, SamplingError> {
    let n = names.len();
    if r.len() != n || r.iter().any(|row| row.len() != n) {
        return Err(SamplingError::CorrelationShape {
            rows: r.len(),
            lengths: r.iter().map(Vec::len).collect(),
            expected: n,
        });
    }
    let bad = |row: usize, reason: String| SamplingError::Correlation {
        row,
        variable: names[row].to_string(),
        reason,
    };
    for (i, row) in r.iter().enumerate() {
        if row[i] != 1.0 {
            return Err(bad(i, format!("diagonal entry {} is not 1", row[i])));
        }
        for (j, &v) in row.iter().enumerate() {
            if !(v.abs() <= 1.0) {
                return Err(bad(i, format!("entry {j} = {v} is outside [-1, 1]")));
            }
            if v != r[j][i] {
                return Err(bad(
                    i,
                    format!(
                        "entry {j} = {v} differs from row {j}'s entry {i} = {}",
                        r[j][i]
                    ),
                ));
            }
        }
    }
    let mut l = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..=i {
            let s: f64 = (0..j).map(|k| l[i * n + k] * l[j * n + k]).sum();
            if i == j {
                let d = r[i][i] - s;
                // Relative to the unit diagonal: a pivot this small is singular in f64.
                if !(d > 1e-12) {
                    return Err(bad(
                        i,
                        format!(
                            "the matrix is not positive definite (Cholesky pivot {d:e} at this row: \
                             this row is a combination of the rows above it, or conflicts with them)"
                        ),
                    ));
                }
                l[i * n + i] = d.sqrt();
            } else {
                l[i * n + j] = (r[i][j] - s) / l[j * n + j];
            }
        }
    }
    Ok(l)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::distribution::{Bounds, Shape};

    fn var(
        name: &str,
        shape: Shape,
        bounds: Bounds,
        valid: Option<(f64, f64)>,
    ) -> ContinuousVariable {
        ContinuousVariable {
            name: name.into(),
            distribution: Continuous::new(shape, bounds).unwrap(),
            valid,
        }
    }

    fn mean_sd(x: &[f64]) -> (f64, f64) {
        let n = x.len() as f64;
        let m = x.iter().sum::<f64>() / n;
        let v = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
        (m, v.sqrt())
    }

    fn normal_pdf(x: f64) -> f64 {
        (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt()
    }

    const N: u64 = 100_000;

    /// Means within 4.5 standard errors, SDs within 4.5 standard errors of the SD (normal
    /// approximation se(s) = s / sqrt(2N), widened by the kurtosis for the log-normal).
    #[test]
    fn moments_of_1e5_draws_are_within_statistical_bounds() {
        use crate::study::distribution::normal_cdf;
        let none = Bounds::default();
        let (mu, sigma) = (0.2, 0.3);
        let ln_mean = (mu + sigma * sigma / 2.0f64).exp();
        let ln_sd = ((sigma * sigma).exp_m1() * (2.0 * mu + sigma * sigma).exp()).sqrt();
        // Standard normal truncated to [-1, 2]: mean (phi(a) - phi(b)) / Z.
        let z = normal_cdf(2.0) - normal_cdf(-1.0);
        let tn_mean = (normal_pdf(-1.0) - normal_pdf(2.0)) / z;
        let tn_var = 1.0 + (-normal_pdf(-1.0) - 2.0 * normal_pdf(2.0)) / z - tn_mean * tn_mean;
        let cases = [
            (
                var("n", Shape::Normal { mean: 3.0, sd: 2.0 }, none, None),
                3.0,
                2.0,
                4.5,
            ),
            (
                var("ln", Shape::LogNormal { mu, sigma }, none, None),
                ln_mean,
                ln_sd,
                9.0,
            ),
            (
                var(
                    "u",
                    Shape::Uniform {
                        low: -1.0,
                        high: 5.0,
                    },
                    none,
                    None,
                ),
                2.0,
                6.0 / 12f64.sqrt(),
                4.5,
            ),
            (
                var(
                    "tn",
                    Shape::Normal { mean: 0.0, sd: 1.0 },
                    Bounds {
                        low: Some(-1.0),
                        high: Some(2.0),
                    },
                    None,
                ),
                tn_mean,
                tn_var.sqrt(),
                4.5,
            ),
        ];
        for (v, mean, sd, widen) in cases {
            let name = v.name.clone();
            let cohort = Cohort::new(11, vec![], vec![v], None).unwrap();
            let x: Vec<f64> = cohort
                .subjects(0..N)
                .unwrap()
                .into_iter()
                .map(|s| s.values[0])
                .collect();
            let (m, s) = mean_sd(&x);
            let n = N as f64;
            assert!(
                (m - mean).abs() < 4.5 * sd / n.sqrt(),
                "{name}: mean {m} vs {mean}"
            );
            assert!(
                (s - sd).abs() < widen * sd / (2.0 * n).sqrt(),
                "{name}: sd {s} vs {sd}"
            );
        }
    }

    #[test]
    fn truncation_and_validity_ranges_are_respected() {
        let v = var(
            "tau",
            Shape::LogNormal {
                mu: (0.05f64).ln(),
                sigma: 0.5,
            },
            Bounds {
                low: Some(0.03),
                high: Some(0.09),
            },
            None,
        );
        let w = var(
            "k",
            Shape::Normal { mean: 1.0, sd: 1.0 },
            Bounds::default(),
            Some((0.0, 2.5)),
        );
        let cohort = Cohort::new(3, vec![], vec![v, w], None).unwrap();
        let subjects = cohort.subjects(0..20_000).unwrap();
        assert!(subjects
            .iter()
            .all(|s| (0.03..=0.09).contains(&s.values[0])));
        assert!(subjects.iter().all(|s| (0.0..=2.5).contains(&s.values[1])));
        // Redrawing keeps the subject's stream: subject 5 alone equals subject 5 of the batch.
        assert_eq!(cohort.subject(5).unwrap(), subjects[5]);
    }

    #[test]
    fn a_range_no_draw_can_meet_is_refused_after_100_redraws_naming_the_variable() {
        let v = var(
            "fmax",
            Shape::Normal { mean: 0.0, sd: 1.0 },
            Bounds::default(),
            Some((50.0, 60.0)),
        );
        let cohort = Cohort::new(1, vec![], vec![v], None).unwrap();
        match cohort.subject(9) {
            Err(SamplingError::OutOfRange {
                subject: 9,
                variable,
                attempts: 101,
                low,
                high,
                ..
            }) => {
                assert_eq!((variable.as_str(), low, high), ("fmax", 50.0, 60.0));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn the_copula_reproduces_the_correlation() {
        let none = Bounds::default();
        let std = Shape::Normal { mean: 0.0, sd: 1.0 };
        let r = vec![
            vec![1.0, 0.6, -0.3],
            vec![0.6, 1.0, 0.2],
            vec![-0.3, 0.2, 1.0],
        ];
        let cohort = Cohort::new(
            99,
            vec![],
            vec![
                var("a", std, none, None),
                var("b", std, none, None),
                var("c", std, none, None),
            ],
            Some(&r),
        )
        .unwrap();
        let s = cohort.subjects(0..N).unwrap();
        let col = |k: usize| s.iter().map(|s| s.values[k]).collect::<Vec<_>>();
        let (a, b, c) = (col(0), col(1), col(2));
        let corr = |x: &[f64], y: &[f64]| {
            let (mx, sx) = mean_sd(x);
            let (my, sy) = mean_sd(y);
            x.iter()
                .zip(y)
                .map(|(x, y)| (x - mx) * (y - my))
                .sum::<f64>()
                / ((x.len() as f64 - 1.0) * sx * sy)
        };
        // se(r) ~ (1 - rho^2) / sqrt(N) <= 0.0032.
        for (x, y, rho) in [(&a, &b, 0.6), (&a, &c, -0.3), (&b, &c, 0.2)] {
            let got = corr(x, y);
            assert!((got - rho).abs() < 0.015, "{got} vs {rho}");
        }
    }

    #[test]
    fn bad_correlation_matrices_name_the_offending_row() {
        let none = Bounds::default();
        let std = Shape::Normal { mean: 0.0, sd: 1.0 };
        let vars = || {
            vec![
                var("a", std, none, None),
                var("b", std, none, None),
                var("c", std, none, None),
            ]
        };
        let row_of = |r: Vec<Vec<f64>>| match Cohort::new(0, vec![], vars(), Some(&r)) {
            Err(SamplingError::Correlation { row, variable, .. }) => (row, variable),
            other => panic!("{other:?}"),
        };
        // a ~ b and a ~ -c, b ~ c: rho_bc must be -0.81 + ... here 0.9 is impossible.
        assert_eq!(
            row_of(vec![
                vec![1.0, 0.9, -0.9],
                vec![0.9, 1.0, 0.9],
                vec![-0.9, 0.9, 1.0]
            ]),
            (2, "c".to_string())
        );
        // Singular: b = a.
        assert_eq!(
            row_of(vec![
                vec![1.0, 1.0, 0.0],
                vec![1.0, 1.0, 0.0],
                vec![0.0, 0.0, 1.0]
            ]),
            (1, "b".to_string())
        );
        assert_eq!(
            row_of(vec![
                vec![1.0, 0.1, 0.0],
                vec![0.2, 1.0, 0.0],
                vec![0.0, 0.0, 1.0]
            ]),
            (0, "a".to_string())
        );
        assert_eq!(
            row_of(vec![
                vec![1.0, 0.0, 0.0],
                vec![0.0, 2.0, 0.0],
                vec![0.0, 0.0, 1.0]
            ]),
            (1, "b".to_string())
        );
        assert_eq!(
            row_of(vec![
                vec![1.0, 0.0, 0.0],
                vec![0.0, 1.0, 0.0],
                vec![0.0, 0.0, f64::NAN]
            ]),
            (2, "c".to_string())
        );
        assert!(matches!(
            Cohort::new(0, vec![], vars(), Some(&[vec![1.0, 0.0], vec![0.0, 1.0]])),
            Err(SamplingError::CorrelationShape { expected: 3, .. })
        ));
        let bad_range = ContinuousVariable {
            valid: Some((2.0, 1.0)),
            ..var("x", std, none, None)
        };
        assert!(matches!(
            Cohort::new(0, vec![], vec![bad_range], None),
            Err(SamplingError::Distribution { .. })
        ));
    }

    #[test]
    fn subject_7_is_the_same_alone_in_a_batch_or_in_a_shard() {
        use crate::study::shard::Shard;
        let groups = vec![GroupVariable {
            name: "sex".into(),
            distribution: Discrete::new(&[0.5, 0.5]).unwrap(),
        }];
        let vars = vec![
            var(
                "height",
                Shape::Normal { mean: 1.7, sd: 0.1 },
                Bounds::default(),
                Some((1.2, 2.2)),
            ),
            var(
                "strength",
                Shape::LogNormal {
                    mu: 0.0,
                    sigma: 0.2,
                },
                Bounds::default(),
                None,
            ),
        ];
        let r = vec![vec![1.0, 0.4], vec![0.4, 1.0]];
        let cohort = Cohort::new(2026, groups, vars, Some(&r)).unwrap();
        let alone = cohort.subject(7).unwrap();
        let batch = cohort.subjects(0..1000).unwrap();
        assert_eq!(batch[7], alone);
        let shard = Shard::new(0, 3).unwrap().range(1000);
        assert!(shard.contains(&7));
        let part = cohort.subjects(shard.clone()).unwrap();
        assert_eq!(part[(7 - shard.start) as usize], alone);
        // Threads: drawing in another order changes nothing.
        let reversed: Vec<_> = (0..1000)
            .rev()
            .map(|i| cohort.subject(i).unwrap())
            .collect();
        assert_eq!(reversed[1000 - 1 - 7], alone);
        // A different seed gives a different subject 7; the stream is the pinned generator.
        let other = Cohort::new(
            2027,
            cohort.groups.clone(),
            cohort.variables.clone(),
            Some(&r),
        )
        .unwrap();
        assert_ne!(other.subject(7).unwrap(), alone);
        let mut s = Stream::new(2026, 7);
        let first = s.next_u64();
        let mut rng = ChaCha8Rng::seed_from_u64(2026);
        rng.set_stream(7);
        assert_eq!(first, rng.next_u64());
    }

    #[test]
    fn group_proportions_are_reproduced() {
        let groups = vec![
            GroupVariable {
                name: "age".into(),
                distribution: Discrete::new(&[0.3, 0.7]).unwrap(),
            },
            GroupVariable {
                name: "site".into(),
                distribution: Discrete::new(&[0.1, 0.2, 0.3, 0.4]).unwrap(),
            },
        ];
        let cohort = Cohort::new(5, groups, vec![], None).unwrap();
        let s = cohort.subjects(0..N).unwrap();
        for (g, p) in [(0usize, vec![0.3, 0.7]), (1, vec![0.1, 0.2, 0.3, 0.4])] {
            for (k, p) in p.iter().enumerate() {
                let f = s.iter().filter(|s| s.groups[g] == k).count() as f64 / N as f64;
                let se = (p * (1.0 - p) / N as f64).sqrt();
                assert!(
                    (f - p).abs() < 4.5 * se,
                    "group {g} category {k}: {f} vs {p}"
                );
            }
        }
    }

    #[test]
    fn below_is_uniform_and_in_range() {
        let mut s = Stream::new(1, 0);
        let mut counts = [0u32; 7];
        for _ in 0..70_000 {
            counts[s.below(7) as usize] += 1;
        }
        // Each count ~ Binomial(70000, 1/7): sd ~ 92.6.
        for c in counts {
            assert!((f64::from(c) - 10_000.0).abs() < 4.5 * 92.6, "{counts:?}");
        }
        assert_eq!(s.below(1), 0);
        assert_eq!(s.below(0), 0);
        let u = s.uniform();
        assert!(u > 0.0 && u < 1.0);
    }
}
