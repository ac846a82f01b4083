//! Shard folders and their merge.
//!
//! A run with `--shard I/N` writes a **shard folder**: `shard.json` (the study's [`Meta`] plus
//! `shard` = I and `count` = N) and `rows.csv`, the rows of its contiguous task range
//! ([`crate::study::shard`]) with the table header. Nothing in either depends on the time, the
//! host or the command line (timings go to stderr), so the same shard run twice gives the same
//! bytes. `merge` checks that the folders are the shards 0..N-1 of one study (same study-file
//! sha256, seed, task count, generator and musclesim version; none missing, none twice),
//! concatenates their rows in shard order and writes the complete outputs exactly as a run
//! without `--shard` writes them. A failed shard can be rerun alone and merged.

use std::path::{Path, PathBuf};

use crate::report::output;
use crate::study::shard::MAX_SHARDS;

/// One column of a table: its key and unit.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Column {
    pub key: String,
    pub unit: String,
}

impl Column {
    /// `key [unit]`, as table headers print it.
    pub fn header(&self) -> String {
        format!("{} [{}]", self.key, self.unit)
    }
}

/// What every output of a study run records about the study (no time, host or command line).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Meta {
    /// `cohort` or `sensitivity`.
    pub kind: String,
    pub musclesim: String,
    pub study_sha256: String,
    pub generator: String,
    pub seed: u64,
    /// Subjects of a cohort, or rows of a Saltelli design.
    pub tasks: u64,
    pub groups: Vec<String>,
    pub parameters: Vec<Column>,
    pub outcomes: Vec<Column>,
    /// The muscle and protocol files as the study names them.
    pub model: String,
    pub protocols: String,
    /// Sensitivity: the Sobol settings the merge needs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sobol: Option<super::sensitivity::SobolSettings>,
    /// Sensitivity: the study's claim about the attribution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub claim: Option<crate::spec::study::Claim>,
    /// Sensitivity: the (baseline, other) age groups of the attribution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attribution: Option<(String, String)>,
}

/// `shard.json`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShardInfo {
    #[serde(flatten)]
    pub meta: Meta,
    pub shard: u64,
    pub count: u64,
}

/// Why a merge was refused (exit 1) or could not read its inputs (exit 2).
#[derive(Debug)]
pub enum MergeError {
    Refused(String),
    Io(String),
}

impl std::fmt::Display for MergeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MergeError::Refused(m) | MergeError::Io(m) => f.write_str(m),
        }
    }
}

/// The bytes of a shard folder's two files.
pub fn shard_files(info: &ShardInfo, header: &str, rows: &[String]) -> Vec<(String, Vec<u8>)> {
    let json = serde_json::to_string_pretty(info).unwrap_or_default() + "\n";
    vec![
        ("shard.json".into(), json.into_bytes()),
        ("rows.csv".into(), table(header, rows).into_bytes()),
    ]
}

/// A header line and rows, each ended by a newline.
pub fn table(header: &str, rows: &[String]) -> String {
    let mut s = String::with_capacity(rows.iter().map(|r| r.len() + 1).sum::<usize>() + 64);
    s.push_str(header);
    s.push('\n');
    for r in rows {
        s.push_str(r);
        s.push('\n');
    }
    s
}

/// Write `files` into `dir` by the file-set rule of [`output::write_file_set`].
pub fn write(dir: &Path, files: &[(String, Vec<u8>)], inputs: &[PathBuf]) -> Result<(), String> {
    let refs: Vec<(&str, &[u8])> = files
        .iter()
        .map(|(n, b)| (n.as_str(), b.as_slice()))
        .collect();
    output::write_file_set(dir, &refs, inputs)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// Shard folders read and checked.
pub struct Merged {
    pub meta: Meta,
    /// The rows' header.
    pub header: String,
    /// Every row in task order.
    pub rows: Vec<String>,
    /// Shard 0's folder (a sensitivity study's attribution and elasticities are there).
    pub first: PathBuf,
}

/// Read and check shard folders: the shards 0..N-1 of one study, each once.
pub fn read_shards(dirs: &[PathBuf]) -> Result<Merged, MergeError> {
    let mut shards: Vec<(ShardInfo, String, &PathBuf)> = Vec::new();
    for d in dirs {
        let read = |name: &str| {
            std::fs::read_to_string(d.join(name))
                .map_err(|e| MergeError::Io(format!("{}: {e}", d.join(name).display())))
        };
        let info: ShardInfo = serde_json::from_str(&read("shard.json")?).map_err(|e| {
            MergeError::Refused(format!(
                "{}: not a shard folder's shard.json: {e}",
                d.display()
            ))
        })?;
        shards.push((info, read("rows.csv")?, d));
    }
    let Some((first, _, first_dir)) = shards.first() else {
        return Err(MergeError::Refused("no shard folders given".into()));
    };
    let (meta, count) = (first.meta.clone(), first.count);
    // Refused up front: `--shard` never writes such a count, and a slot per shard is kept below.
    if count == 0 || count > MAX_SHARDS {
        return Err(MergeError::Refused(format!(
            "{}: shard count {count} is outside 1..={MAX_SHARDS}",
            first_dir.display()
        )));
    }
    let mut problems = Vec::new();
    for (s, _, d) in &shards[1..] {
        for (what, a, b) in differences(&meta, count, s) {
            problems.push(format!(
                "{} and {} differ in {what}: {a} vs {b}",
                first_dir.display(),
                d.display()
            ));
        }
    }
    let mut by_index: Vec<Vec<&PathBuf>> = vec![Vec::new(); count as usize];
    for (s, _, d) in &shards {
        match by_index.get_mut(s.shard as usize) {
            Some(v) if s.count == count => v.push(d),
            _ => problems.push(format!(
                "{}: shard {} of {} is out of range",
                d.display(),
                s.shard,
                s.count
            )),
        }
    }
    for (i, v) in by_index.iter().enumerate() {
        match v.len() {
            0 => problems.push(format!("shard {i}/{count} is missing")),
            1 => {}
            _ => {
                let names: Vec<String> = v.iter().map(|d| d.display().to_string()).collect();
                problems.push(format!(
                    "shard {i}/{count} is given twice: {}",
                    names.join(", ")
                ));
            }
        }
    }
    if !problems.is_empty() {
        return Err(MergeError::Refused(problems.join("\n")));
    }
    concatenate(meta, &mut shards)
}

/// The fields in which shard `s` is not of the study `meta` split in `count`.
fn differences(meta: &Meta, count: u64, s: &ShardInfo) -> Vec<(&'static str, String, String)> {
    let m = &s.meta;
    let mut v = Vec::new();
    let mut diff = |what, a: String, b: String| {
        if a != b {
            v.push((what, a, b));
        }
    };
    diff(
        "study sha256",
        meta.study_sha256.clone(),
        m.study_sha256.clone(),
    );
    diff("seed", meta.seed.to_string(), m.seed.to_string());
    diff("N", meta.tasks.to_string(), m.tasks.to_string());
    diff(
        "musclesim version",
        meta.musclesim.clone(),
        m.musclesim.clone(),
    );
    diff("generator", meta.generator.clone(), m.generator.clone());
    diff("kind", meta.kind.clone(), m.kind.clone());
    diff("shard count", count.to_string(), s.count.to_string());
    if v.is_empty() && meta != m {
        v.push(("columns", "".into(), "(differ)".into()));
    }
    v
}

fn concatenate(
    meta: Meta,
    shards: &mut [(ShardInfo, String, &PathBuf)],
) -> Result<Merged, MergeError> {
    shards.sort_by_key(|(s, _, _)| s.shard);
    let mut header = None;
    let mut rows = Vec::new();
    for (s, text, d) in shards.iter() {
        let mut lines = text.lines();
        let h = lines.next().unwrap_or("");
        if header.get_or_insert_with(|| h.to_string()) != h {
            return Err(MergeError::Refused(format!(
                "{}: rows.csv has another header",
                d.display()
            )));
        }
        let part: Vec<String> = lines.map(str::to_string).collect();
        let want = crate::study::shard::Shard::new(s.shard, s.count)
            .map(|x| x.range(meta.tasks))
            .map_err(|e| MergeError::Refused(e.to_string()))?;
        if part.len() as u64 != want.end - want.start {
            return Err(MergeError::Refused(format!(
                "{}: {} rows, but shard {}/{} has tasks {}..{} ({} rows): the shard is incomplete",
                d.display(),
                part.len(),
                s.shard,
                s.count,
                want.start,
                want.end,
                want.end - want.start
            )));
        }
        rows.extend(part);
    }
    Ok(Merged {
        meta,
        header: header.unwrap_or_default(),
        rows,
        first: shards.first().map(|s| s.2.clone()).unwrap_or_default(),
    })
}
