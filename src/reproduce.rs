//! The paper's tables from protocol outcomes: Thelen (2003) Tables 3-5 and the Results-text
//! figures, for the four subject groups and every named variant, with the effect of each
//! documented modelling choice.
//!
//! What a cell is, which group and measure it takes, the paper's value and its tolerance are
//! all data (`models/thelen2003/paper.toml`); this module only evaluates them.

use std::collections::BTreeMap;
use std::sync::OnceLock;

use rayon::prelude::*;
use serde::Deserialize;

use crate::compile::{self, LoadOptions, TextSource};
use crate::diagnostics::{Diagnostic, Diagnostics};
use crate::model::{Model, SourceFile};
use crate::protocol::{self, MeasureKey, Outcome, RunOptions, RunStats, SeriesKey, Study};
use crate::spec::protocols::{self as protocol_spec, IntegratorSpec, Labels, TorqueReference};
use crate::spec::{ModelSpec, ParsedMuscles, Sources, UrdfSpec};
use crate::subject::SubjectRequest;

pub mod derived;

/// The shipped model of the paper, embedded in the binary.
pub mod embedded {
    pub const URDF: &str = include_str!("../models/thelen2003/ankle.urdf");
    pub const MUSCLES: &str = include_str!("../models/thelen2003/muscles.xml");
    pub const PROTOCOLS: &str = include_str!("../models/thelen2003/protocols.xml");
    pub const PAPER: &str = include_str!("../models/thelen2003/paper.toml");
}

/// The files of a reproducible model: a URDF, a muscle file, a protocol file and, optionally,
/// a reference file (`paper.toml`).
#[derive(Clone, Debug)]
pub struct ModelFiles {
    pub urdf: TextSource,
    pub muscles: TextSource,
    pub protocols: TextSource,
    /// The reference file, when the folder has one: without it every protocol is run for the
    /// model's groups and nothing is compared.
    pub paper: Option<TextSource>,
    /// The URDF and the muscle file parsed, once (see [`ModelFiles::model_spec`]).
    parsed: OnceLock<Result<ModelSpec, Diagnostics>>,
}

impl ModelFiles {
    /// The shipped Thelen (2003) model.
    pub fn embedded() -> Self {
        let t = |name: &str, text: &str| TextSource {
            name: format!("<embedded>/models/thelen2003/{name}"),
            text: text.to_string(),
        };
        ModelFiles {
            urdf: t("ankle.urdf", embedded::URDF),
            muscles: t("muscles.xml", embedded::MUSCLES),
            protocols: t("protocols.xml", embedded::PROTOCOLS),
            paper: Some(t("paper.toml", embedded::PAPER)),
            parsed: OnceLock::new(),
        }
    }

    /// The URDF and the muscle file parsed (on the first call; every later call and every
    /// compile of every job takes the same parse).
    pub fn model_spec(&self) -> Result<&ModelSpec, Diagnostics> {
        self.parsed
            .get_or_init(|| ModelSpec::parse(self.urdf.clone(), self.muscles.clone()))
            .as_ref()
            .map_err(Clone::clone)
    }

    /// A model folder holding `muscles.xml`, `protocols.xml` and, optionally, `paper.toml` (the
    /// URDF is the one the muscle file names).
    pub fn from_dir(dir: &std::path::Path) -> Result<Self, Diagnostic> {
        ModelFiles::from_dir_with(&Sources::new(), dir)
    }

    /// [`ModelFiles::from_dir`], each file read once through `sources` (and the URDF and the
    /// muscle file parsed once).
    pub fn from_dir_with(sources: &Sources, dir: &std::path::Path) -> Result<Self, Diagnostic> {
        let read = |name: &str| sources.read(&dir.join(name));
        let muscles_path = dir.join("muscles.xml");
        let muscles = read("muscles.xml")?;
        let parsed = ParsedMuscles::parse(muscles.clone()).map_err(|e| {
            Diagnostic::error(
                "bad-model",
                None,
                format!("cannot find the URDF of {}: {e}", muscles.name),
            )
        })?;
        let urdf = sources.read(&parsed.urdf_path(&muscles_path))?;
        let spec = ModelSpec::join(UrdfSpec::parse(urdf.clone()), Ok(parsed));
        let protocols = read("protocols.xml")?;
        // Optional: a folder without one is run, not compared. A path that exists but cannot
        // be read is still an error.
        let paper = match dir.join("paper.toml").try_exists() {
            Ok(false) => None,
            _ => Some(read("paper.toml")?),
        };
        Ok(ModelFiles {
            urdf,
            muscles,
            protocols,
            paper,
            parsed: OnceLock::from(spec),
        })
    }

    pub fn sources(&self) -> Vec<SourceFile> {
        [
            ("urdf", Some(&self.urdf)),
            ("muscles", Some(&self.muscles)),
            ("protocols", Some(&self.protocols)),
            ("paper", self.paper.as_ref()),
        ]
        .into_iter()
        .filter_map(|(role, s)| Some((role, s?)))
        .map(|(role, s)| SourceFile {
            role,
            path: s.name.clone(),
            sha256: compile::sha256_hex(&s.text),
        })
        .collect()
    }
}

/// The format of `paper.toml` this musclesim reads: 2 added `format`, `note`, `[[table]]`
/// and `[[finding]]` (the words and checks the report once had in Rust).
pub const PAPER_FORMAT: i64 = 2;

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct PaperSpec {
    /// The format version, [`PAPER_FORMAT`].
    pub format: i64,
    pub title: String,
    /// Whose values the cells hold (a paper, OpenSim, an experiment), as the report names them
    /// in its column heads and sentences; `None`: the paper's simulated values.
    pub source: Option<String>,
    /// A sentence the report's summary adds after its legend (about the groups, for example).
    pub note: Option<String>,
    /// The reference tables in report order; every cell names one.
    #[serde(default)]
    pub table: Vec<TableSpec>,
    #[serde(default = "protocols_xml")]
    pub protocols: String,
    /// Default 5 (percent of a value cell's reference value).
    #[serde(default = "five")]
    pub tolerance_percent: f64,
    /// Default 2 (percentage points of a ratio, loss or prolonged cell).
    #[serde(default = "two")]
    pub tolerance_points: f64,
    #[serde(default)]
    pub variants: Vec<String>,
    /// The groups run; none: the model's ([`derived::model_groups`]).
    #[serde(default)]
    pub group: Vec<GroupSpec>,
    #[serde(default)]
    pub cell: Vec<CellSpec>,
    #[serde(default)]
    pub choice: Vec<ChoiceSpec>,
    #[serde(default)]
    pub figure: Vec<FigureSpec>,
    /// The paper's qualitative findings, checked on the default variant's cells.
    #[serde(default)]
    pub finding: Vec<FindingSpec>,
}

fn protocols_xml() -> String {
    "protocols.xml".into()
}
fn five() -> f64 {
    5.0
}
fn two() -> f64 {
    2.0
}

impl PaperSpec {
    /// The spec of a folder without a reference file: the title, and nothing to compare (the
    /// groups and figures come from the model, see [`derived`]).
    pub fn without_reference(title: String) -> Self {
        PaperSpec {
            format: PAPER_FORMAT,
            title,
            source: None,
            note: None,
            table: Vec::new(),
            protocols: protocols_xml(),
            tolerance_percent: five(),
            tolerance_points: two(),
            variants: Vec::new(),
            group: Vec::new(),
            cell: Vec::new(),
            choice: Vec::new(),
            figure: Vec::new(),
            finding: Vec::new(),
        }
    }
}

/// One of the paper's tables.
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct TableSpec {
    /// As the cells' `table` names it (for example `Table 3`).
    pub name: String,
    /// A path name ([`crate::names`]): the CSV file's name without `.csv`.
    #[serde(deserialize_with = "path_name")]
    pub file: String,
}

/// A qualitative finding: a claim that holds when every comparison does.
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct FindingSpec {
    pub claim: String,
    pub all: Vec<Comparison>,
}

/// `cell` (or 100 minus it, with `complement`: the loss a ratio cell implies) is greater than
/// `exceeds`; both are cell ids, in the cells' units.
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Comparison {
    pub cell: toml::Spanned<String>,
    pub exceeds: toml::Spanned<String>,
    #[serde(default)]
    pub complement: bool,
}

/// A named subject: any set of the muscle file's `<subjects>` rules (an age, a sex, both, or
/// none: the file's defaults, or the model as written when it has no rules).
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct GroupSpec {
    /// A path name ([`crate::names`]): the folder of the group's series.
    #[serde(deserialize_with = "path_name")]
    pub key: String,
    pub label: String,
    #[serde(default)]
    pub age: Option<String>,
    #[serde(default)]
    pub sex: Option<String>,
}

/// The `kind` of a `[[cell]]` (`value` when it gives none).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CellKind {
    #[default]
    Value,
    Ratio,
    Loss,
    Prolonged,
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct MeasureRef {
    /// An outcome key (read by [`MeasureKey`]`::from_str`: a malformed one is a load error).
    pub measure: MeasureKey,
    /// A `[[group]]` key (checked at load, `unknown-group`).
    pub group: toml::Spanned<String>,
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Miss {
    pub value: f64,
    pub reason: String,
}

/// A cell of the paper's tables: where it stands, the paper's value and what it computes (by
/// its `kind`: a value cell takes `measure` and `group`, the others `a` and `b`; a field of
/// another kind, or a missing one, is a load error at the cell).
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(try_from = "RawCell")]
pub struct CellSpec {
    pub id: String,
    /// One of the paper file's `[[table]]` names.
    pub table: toml::Spanned<String>,
    pub row: String,
    pub column: String,
    pub json: String,
    pub paper: f64,
    pub quantity: CellQuantity,
    pub experimental: Vec<String>,
    pub inconsistency: Option<String>,
    pub scored: bool,
    pub miss: Option<Miss>,
}

/// What a cell computes from the outcomes.
#[derive(Clone, Debug, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CellQuantity {
    /// One measure of one group, in `unit` (`ms`: a time in s shown in ms; otherwise the
    /// measure's own unit).
    Value {
        measure: MeasureRef,
        unit: Option<String>,
    },
    /// `100 a / b` (percent).
    Ratio { a: MeasureRef, b: MeasureRef },
    /// `100 (1 - a / b)` (percent).
    Loss { a: MeasureRef, b: MeasureRef },
    /// `100 (a / b - 1)` (percent).
    Prolonged { a: MeasureRef, b: MeasureRef },
}

/// A `[[cell]]` as toml reads it, before its kind decides which fields it takes.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCell {
    id: String,
    table: toml::Spanned<String>,
    row: String,
    column: String,
    json: String,
    paper: f64,
    #[serde(default)]
    kind: CellKind,
    unit: Option<String>,
    measure: Option<MeasureKey>,
    group: Option<toml::Spanned<String>>,
    a: Option<MeasureRef>,
    b: Option<MeasureRef>,
    #[serde(default)]
    experimental: Vec<String>,
    inconsistency: Option<String>,
    #[serde(default = "yes")]
    scored: bool,
    miss: Option<Miss>,
}

fn yes() -> bool {
    true
}

impl TryFrom<RawCell> for CellSpec {
    type Error = String;

    fn try_from(c: RawCell) -> Result<Self, String> {
        let quantity = cell_quantity(&c).map_err(|e| format!("cell `{}`: {e}", c.id))?;
        Ok(CellSpec {
            id: c.id,
            table: c.table,
            row: c.row,
            column: c.column,
            json: c.json,
            paper: c.paper,
            quantity,
            experimental: c.experimental,
            inconsistency: c.inconsistency,
            scored: c.scored,
            miss: c.miss,
        })
    }
}

/// The quantity of a cell of its kind, or why its fields do not make one.
fn cell_quantity(c: &RawCell) -> Result<CellQuantity, String> {
    let kind = match c.kind {
        CellKind::Value => "value",
        CellKind::Ratio => "ratio",
        CellKind::Loss => "loss",
        CellKind::Prolonged => "prolonged",
    };
    let given = |fields: &[(&str, bool)]| -> Vec<String> {
        fields
            .iter()
            .filter(|(_, g)| *g)
            .map(|(n, _)| format!("`{n}`"))
            .collect()
    };
    if c.kind == CellKind::Value {
        let wrong = given(&[("a", c.a.is_some()), ("b", c.b.is_some())]);
        if !wrong.is_empty() {
            return Err(format!(
                "a value cell takes `measure` and `group`, not {}",
                wrong.join(" or ")
            ));
        }
        let (Some(measure), Some(group)) = (&c.measure, &c.group) else {
            return Err("a value cell needs `measure` and `group`".into());
        };
        let measure = MeasureRef {
            measure: measure.clone(),
            group: group.clone(),
        };
        let unit = c.unit.clone();
        return Ok(CellQuantity::Value { measure, unit });
    }
    let wrong = given(&[
        ("measure", c.measure.is_some()),
        ("group", c.group.is_some()),
        ("unit", c.unit.is_some()),
    ]);
    if !wrong.is_empty() {
        return Err(format!(
            "a {kind} cell takes `a` and `b` (in percent), not {}",
            wrong.join(", ")
        ));
    }
    let (Some(a), Some(b)) = (c.a.clone(), c.b.clone()) else {
        return Err(format!("a {kind} cell needs `a` and `b`"));
    };
    Ok(match c.kind {
        CellKind::Ratio => CellQuantity::Ratio { a, b },
        CellKind::Loss => CellQuantity::Loss { a, b },
        _ => CellQuantity::Prolonged { a, b },
    })
}

impl CellSpec {
    /// The cell's kind.
    pub fn kind(&self) -> CellKind {
        match self.quantity {
            CellQuantity::Value { .. } => CellKind::Value,
            CellQuantity::Ratio { .. } => CellKind::Ratio,
            CellQuantity::Loss { .. } => CellKind::Loss,
            CellQuantity::Prolonged { .. } => CellKind::Prolonged,
        }
    }

    /// Whether a value is within the paper's tolerance.
    pub fn within(&self, spec: &PaperSpec, v: f64) -> bool {
        match self.kind() {
            CellKind::Value => {
                (v - self.paper).abs() <= spec.tolerance_percent / 100.0 * self.paper.abs()
            }
            _ => (v - self.paper).abs() <= spec.tolerance_points,
        }
    }

    /// The unit shown.
    pub fn unit(&self) -> &str {
        match &self.quantity {
            CellQuantity::Value { unit, .. } => unit.as_deref().unwrap_or(""),
            _ => "%",
        }
    }

    /// Difference from the paper: percent for values, points for the others.
    pub fn difference(&self, v: f64) -> (f64, &'static str) {
        match self.kind() {
            CellKind::Value => (100.0 * (v - self.paper) / self.paper, "%"),
            _ => (v - self.paper, "pt"),
        }
    }
}

#[derive(Clone, Debug, Default, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ChoiceSpec {
    pub name: String,
    #[serde(default)]
    pub sets: Vec<String>,
    pub torque: Option<String>,
    pub twitch_lag: Option<f64>,
}

/// A figure of `paper.toml`, by its `kind` (an unknown kind, or a field another kind takes, is
/// a load error at the place toml gives).
#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FigureSpec {
    /// Curves over time (Figs. 2-3): named columns of each series, one panel per series.
    Time(TimeFigure),
    /// Isometric and isokinetic torque-angle curves, one panel per direction (Fig. 4).
    TorqueAngle(TorqueAngleFigure),
    /// Power (torque times angular velocity) over the angle on isokinetic shortening runs,
    /// one panel per direction.
    Power(PowerFigure),
    /// Peak torque over velocity, normalised by an isometric peak, one panel per direction
    /// (Fig. 5).
    TorqueVelocity(TorqueVelocityFigure),
    /// One series' column `y` over its column `x`, one curve per group.
    SeriesXy(SeriesXyFigure),
    /// Every muscle's moment arm about a joint over an angle range (reference group's model).
    MomentArms(MomentArmsFigure),
}

impl FigureSpec {
    /// The file name without its extension (a path name).
    pub fn file(&self) -> &str {
        match self {
            FigureSpec::Time(f) => &f.file,
            FigureSpec::TorqueAngle(f) => &f.file,
            FigureSpec::Power(f) => &f.file,
            FigureSpec::TorqueVelocity(f) => &f.file,
            FigureSpec::SeriesXy(f) => &f.file,
            FigureSpec::MomentArms(f) => &f.file,
        }
    }

    pub fn title(&self) -> &str {
        match self {
            FigureSpec::Time(f) => &f.title,
            FigureSpec::TorqueAngle(f) => &f.title,
            FigureSpec::Power(f) => &f.title,
            FigureSpec::TorqueVelocity(f) => &f.title,
            FigureSpec::SeriesXy(f) => &f.title,
            FigureSpec::MomentArms(f) => &f.title,
        }
    }
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct TimeFigure {
    #[serde(deserialize_with = "path_name")]
    pub file: String,
    pub title: String,
    /// The series shown, one panel each.
    pub series: Vec<SeriesKey>,
    pub groups: Vec<String>,
    /// Columns of each series drawn over `time_s` (an `excitation` column is drawn x 100).
    pub columns: Vec<String>,
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct TorqueAngleFigure {
    #[serde(deserialize_with = "path_name")]
    pub file: String,
    pub title: String,
    pub directions: Vec<String>,
    pub groups: Vec<String>,
    /// The torque-angle protocol, when one is drawn.
    #[serde(default)]
    pub isometric: Option<String>,
    /// The isokinetic protocol, when one is drawn, and the speeds (deg/s) of its runs shown.
    #[serde(default)]
    pub isokinetic: Option<String>,
    #[serde(default)]
    pub speeds: Vec<f64>,
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct PowerFigure {
    #[serde(deserialize_with = "path_name")]
    pub file: String,
    pub title: String,
    pub directions: Vec<String>,
    pub groups: Vec<String>,
    /// The isokinetic protocol, and the speeds (deg/s) of its shortening runs shown.
    pub isokinetic: String,
    pub speeds: Vec<f64>,
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct TorqueVelocityFigure {
    #[serde(deserialize_with = "path_name")]
    pub file: String,
    pub title: String,
    pub directions: Vec<String>,
    pub groups: Vec<String>,
    pub isokinetic: String,
    /// The protocol whose peak torque of the direction normalises the curve; none: the peak
    /// torques themselves.
    #[serde(default)]
    pub normalise_by: Option<String>,
    /// A note under each chart.
    pub note: Option<String>,
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct SeriesXyFigure {
    #[serde(deserialize_with = "path_name")]
    pub file: String,
    pub title: String,
    pub series: SeriesKey,
    pub groups: Vec<String>,
    pub x: String,
    pub y: String,
    /// The y axis title (default: net torque, signed by the joint's positive direction).
    pub y_title: Option<String>,
}

#[derive(Clone, Debug, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct MomentArmsFigure {
    #[serde(deserialize_with = "path_name")]
    pub file: String,
    pub title: String,
    /// The coordinate (URDF joint) the moment arms are about.
    pub joint: String,
    /// The angle range, deg.
    pub from_deg: f64,
    pub to_deg: f64,
    /// The y axis title (default: moment arm, signed by the joint's positive direction).
    pub y_title: Option<String>,
}

/// The prefix of a deserialisation error that is a `bad-name`.
const BAD_NAME: &str = "bad-name: ";

/// A string that must be a path name (it becomes part of an output file name).
fn path_name<'de, D: serde::Deserializer<'de>>(d: D) -> Result<String, D::Error> {
    let s = String::deserialize(d)?;
    match crate::names::path_name_problem(&s) {
        None => Ok(s),
        Some(why) => Err(serde::de::Error::custom(format!(
            "{BAD_NAME}`{}` {why}: it becomes part of output file names (expected a name matching {}, not `.` or `..`, at most {} characters)",
            s.escape_debug(),
            crate::names::PATH_NAME_PATTERN,
            crate::names::PATH_NAME_MAX
        ))),
    }
}

/// The `format` key alone, read before the rest so that an older file is told so first.
#[derive(Deserialize)]
struct FormatOnly {
    format: Option<toml::Spanned<i64>>,
}

/// Parse `paper.toml`; an error points at the line of the fault.
pub fn parse_paper(src: &TextSource) -> Result<PaperSpec, Diagnostic> {
    let index = crate::diagnostics::LineIndex::new(src.name.as_str(), src.text.as_str());
    let at = |r: std::ops::Range<usize>| Some(index.span(r.start, r.len()));
    let toml_error = |e: toml::de::Error| {
        let span = e.span().and_then(at);
        match e.message().strip_prefix(BAD_NAME) {
            Some(m) => Diagnostic::error("bad-name", span, m.to_string()),
            None => Diagnostic::error("bad-paper-file", span, e.message().to_string()),
        }
    };
    let format = toml::from_str::<FormatOnly>(&src.text).map_err(toml_error)?;
    let (found, span) = match &format.format {
        Some(f) => (format!("format {}", f.get_ref()), at(f.span())),
        None => ("no `format` key (format 1)".to_string(), None),
    };
    if format.format.as_ref().map(|f| *f.get_ref()) != Some(PAPER_FORMAT) {
        return Err(Diagnostic::error(
            "unsupported-format",
            span,
            format!("the paper file has {found}; this musclesim reads format {PAPER_FORMAT}"),
        )
        .with_expected(format!("`format = {PAPER_FORMAT}`"))
        .with_hint("format 2 adds `note`, `[[table]]` (name, file) and `[[finding]]` (claim, all = [{ cell, exceeds }]): see models/thelen2003/paper.toml"));
    }
    let spec = toml::from_str::<PaperSpec>(&src.text).map_err(toml_error)?;
    check_paper(&spec, &at)?;
    if !spec.group.is_empty() {
        let keys: Vec<&str> = spec.group.iter().map(|g| g.key.as_str()).collect();
        check_cell_groups(&spec, &keys, &at)?;
    }
    Ok(spec)
}

/// Every measure of every cell names one of `keys` (the file's `[[group]]`s, or the model's
/// when the file lists none): `unknown-group` at the first that does not.
fn check_cell_groups(
    spec: &PaperSpec,
    keys: &[&str],
    at: &dyn Fn(std::ops::Range<usize>) -> Option<crate::diagnostics::Span>,
) -> Result<(), Diagnostic> {
    for c in &spec.cell {
        let refs: Vec<&MeasureRef> = match &c.quantity {
            CellQuantity::Value { measure, .. } => vec![measure],
            CellQuantity::Ratio { a, b }
            | CellQuantity::Loss { a, b }
            | CellQuantity::Prolonged { a, b } => vec![a, b],
        };
        for m in refs {
            let g = m.group.get_ref();
            if keys.contains(&g.as_str()) {
                continue;
            }
            let mut d = Diagnostic::error(
                "unknown-group",
                at(m.group.span()),
                format!(
                    "cell `{}` takes group `{g}`, which is not a group of the run",
                    c.id
                ),
            )
            .with_expected(crate::spec::reader::one_of(keys));
            if let Some(h) = crate::diagnostics::did_you_mean(g, keys.iter().copied()) {
                d = d.with_hint(h);
            }
            return Err(d);
        }
    }
    Ok(())
}

/// The reference file of `files` parsed, or the spec of a folder without one; its groups the
/// model's when it lists none (checked against its cells), its figures the protocols' when it
/// lists none. Returns the spec, and whether its figures come from the protocols.
fn reference_spec(
    files: &ModelFiles,
    mfile: &crate::spec::muscles::MuscleFile,
    pfile: &protocol_spec::ProtocolFile,
) -> Result<(PaperSpec, bool), Diagnostic> {
    let mut paper = match &files.paper {
        Some(src) => parse_paper(src)?,
        None => PaperSpec::without_reference(
            mfile
                .name
                .clone()
                .unwrap_or_else(|| files.muscles.name.clone()),
        ),
    };
    if paper.group.is_empty() {
        paper.group = derived::model_groups(mfile);
        if let Some(src) = &files.paper {
            let index = crate::diagnostics::LineIndex::new(src.name.as_str(), src.text.as_str());
            let at = |r: std::ops::Range<usize>| Some(index.span(r.start, r.len()));
            let keys: Vec<&str> = paper.group.iter().map(|g| g.key.as_str()).collect();
            check_cell_groups(&paper, &keys, &at)?;
        }
    }
    let from_protocols = paper.figure.is_empty();
    if from_protocols {
        paper.figure = derived::protocol_figures(pfile, &paper.group);
    }
    Ok((paper, from_protocols))
}

/// Every cell's table is listed, and every finding compares cells that exist.
fn check_paper(
    spec: &PaperSpec,
    at: &dyn Fn(std::ops::Range<usize>) -> Option<crate::diagnostics::Span>,
) -> Result<(), Diagnostic> {
    let tables: Vec<&str> = spec.table.iter().map(|t| t.name.as_str()).collect();
    if let Some(c) = spec
        .cell
        .iter()
        .find(|c| !tables.contains(&c.table.get_ref().as_str()))
    {
        return Err(Diagnostic::error(
            "unknown-table",
            at(c.table.span()),
            format!(
                "cell `{}` is in table `{}`, which no `[[table]]` lists",
                c.id,
                c.table.get_ref()
            ),
        )
        .with_expected(crate::spec::reader::one_of(&tables)));
    }
    let ids: Vec<&str> = spec.cell.iter().map(|c| c.id.as_str()).collect();
    for f in &spec.finding {
        for id in f.all.iter().flat_map(|c| [&c.cell, &c.exceeds]) {
            if !ids.contains(&id.get_ref().as_str()) {
                let mut d = Diagnostic::error(
                    "unknown-cell",
                    at(id.span()),
                    format!(
                        "finding `{}` compares cell `{}`, which the file does not define",
                        f.claim,
                        id.get_ref()
                    ),
                )
                .with_expected("the `id` of a `[[cell]]`");
                if let Some(h) = crate::diagnostics::did_you_mean(id.get_ref(), ids.iter().copied())
                {
                    d = d.with_hint(h);
                }
                return Err(d);
            }
        }
    }
    Ok(())
}

/// One configuration: a variant, or a modelling choice on top of the default variant.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Config {
    pub name: String,
    pub variant: Option<String>,
    pub sets: Vec<String>,
    /// `--set-after` overrides (after the subject rules); not in the JSON when empty.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub sets_after: Vec<String>,
    #[serde(skip)]
    pub run: RunOptions,
}

/// The outcomes and cell values of one configuration.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ConfigResult {
    pub config: Config,
    /// Outcome per group key.
    pub outcomes: BTreeMap<String, Outcome>,
    /// Cell values in the cells' units, in `PaperSpec::cell` order.
    pub cells: Vec<f64>,
    /// Models per group (for reports: resolved parameters).
    #[serde(skip)]
    pub models: BTreeMap<String, Model>,
}

/// Everything `musclesim reproduce` computes.
#[derive(Clone, Debug)]
pub struct Reproduction {
    pub paper: PaperSpec,
    pub default_variant: Option<String>,
    /// The default variant first, then the other named variants.
    pub variants: Vec<ConfigResult>,
    /// Modelling choices applied to the default variant.
    pub choices: Vec<ConfigResult>,
    pub stats: RunStats,
    pub integrator: IntegratorSpec,
    pub sources: Vec<SourceFile>,
    pub warnings: Diagnostics,
    /// Joints the protocols hold, with their values (rad): the posture of moment-arm figures.
    pub holds: Vec<(String, f64)>,
    /// Protocols with their own integrator settings (after the run's overrides).
    pub protocol_integrators: Vec<(String, IntegratorSpec)>,
    /// The protocol file's words for its directions and joints.
    pub labels: Labels,
    /// Whether the folder had a reference file (without one nothing is compared).
    pub reference: bool,
    /// Whether the figures are built from the protocols (no `[[figure]]` in the reference
    /// file, or no reference file).
    pub figures_from_protocols: bool,
}

impl Reproduction {
    pub fn default_result(&self) -> &ConfigResult {
        &self.variants[0]
    }

    /// Number of scored cells of the default variant within tolerance, and of scored cells.
    pub fn within_count(&self) -> (usize, usize) {
        let r = self.default_result();
        let mut n = 0;
        let mut w = 0;
        for (c, v) in self.paper.cell.iter().zip(&r.cells) {
            if c.scored {
                n += 1;
                if c.within(&self.paper, *v) {
                    w += 1;
                }
            }
        }
        (w, n)
    }
}

/// What to reproduce.
#[derive(Clone, Debug, Default)]
pub struct ReproduceOptions {
    /// Only this variant (no other variants, no choices) when set.
    pub only_variant: Option<String>,
    /// Skip the modelling-choices runs.
    pub skip_choices: bool,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    pub parallel: bool,
    /// Extra overrides for every configuration.
    pub sets: Vec<String>,
    /// Extra overrides for every configuration, after the subject rules (`--set-after`).
    pub sets_after: Vec<String>,
    /// Compute the cells only, not the series behind the figures (`--json`).
    pub skip_series: bool,
    /// Multiply every protocol's tolerances by this (convergence checks).
    pub tolerance_factor: Option<f64>,
    /// Balance the URDF's non-physical inertias ([`LoadOptions::balance_inertia`]).
    pub balance_inertia: bool,
}

/// Why a reproduction failed.
#[derive(Debug, thiserror::Error)]
pub enum ReproduceError {
    #[error("{0}")]
    Load(Diagnostics),
    #[error("{group}, {config}: {source}")]
    Run {
        group: String,
        config: String,
        source: protocol::ProtocolError,
    },
    #[error("{0}")]
    Paper(String),
}

fn load_model(
    files: &ModelFiles,
    group: &GroupSpec,
    cfg: &Config,
    balance_inertia: bool,
) -> Result<Model, Diagnostics> {
    let opts = LoadOptions {
        subject: SubjectRequest {
            age: group.age.clone(),
            sex: group.sex.clone(),
            ..Default::default()
        },
        variant: cfg.variant.clone(),
        balance_inertia,
        ..Default::default()
    }
    .with_sets(&cfg.sets)?
    .with_sets_after(&cfg.sets_after)?;
    compile::compile_spec(files.model_spec()?, &opts).map(|(m, _)| m)
}

/// The configurations to run: the default (or the only) variant first, the paper file's other
/// variants, then each modelling choice on the first; and how many of them are variants.
fn configurations(
    paper: &PaperSpec,
    opts: &ReproduceOptions,
    default_variant: Option<String>,
) -> Result<(Vec<Config>, usize), ReproduceError> {
    let run_base = RunOptions {
        rtol: opts.rtol,
        atol: opts.atol,
        skip_series: opts.skip_series,
        tolerance_factor: opts.tolerance_factor,
        ..Default::default()
    };
    let mut configs: Vec<Config> = Vec::new();
    let first = opts.only_variant.clone().or(default_variant.clone());
    configs.push(Config {
        name: first.clone().unwrap_or_else(|| "none".into()),
        variant: first.clone(),
        sets: opts.sets.clone(),
        sets_after: opts.sets_after.clone(),
        run: run_base.clone(),
    });
    if opts.only_variant.is_none() {
        for v in &paper.variants {
            if Some(v) != first.as_ref() {
                configs.push(Config {
                    name: v.clone(),
                    variant: Some(v.clone()),
                    sets: opts.sets.clone(),
                    sets_after: opts.sets_after.clone(),
                    run: run_base.clone(),
                });
            }
        }
    }
    let n_variants = configs.len();
    if !opts.skip_choices && opts.only_variant.is_none() {
        for c in &paper.choice {
            let mut run = run_base.clone();
            run.twitch_lag = c.twitch_lag;
            run.torque = match c.torque.as_deref() {
                None => None,
                Some("raw") => Some(TorqueReference::Raw),
                Some("minus_resting") => Some(TorqueReference::MinusResting),
                Some(o) => {
                    return Err(ReproduceError::Paper(format!(
                        "choice `{}`: unknown torque reference `{o}` (expected `raw` or `minus_resting`)",
                        c.name
                    )))
                }
            };
            let mut sets = opts.sets.clone();
            sets.extend(c.sets.iter().cloned());
            configs.push(Config {
                name: c.name.clone(),
                variant: first.clone(),
                sets,
                sets_after: opts.sets_after.clone(),
                run,
            });
        }
    }
    Ok((configs, n_variants))
}

/// Run the reproduction.
pub fn reproduce(
    files: &ModelFiles,
    opts: &ReproduceOptions,
) -> Result<Reproduction, ReproduceError> {
    let (pfile, mut warnings) = protocol_spec::parse(&files.protocols.name, &files.protocols.text)
        .map_err(ReproduceError::Load)?;
    // The default variant, from the muscle file.
    let spec = files.model_spec().map_err(ReproduceError::Load)?;
    let mfile = &spec.muscles.file;
    let (paper, figures_from_protocols) = reference_spec(files, mfile, &pfile)
        .map_err(|d| ReproduceError::Load(Diagnostics(vec![d])))?;
    warnings.extend(spec.muscles.warnings.clone());
    let default_variant = mfile.default_variant.as_ref().map(|v| v.value.clone());
    let (configs, n_variants) = configurations(&paper, opts, default_variant.clone())?;
    let jobs = Jobs {
        files,
        paper: &paper,
        protocols: &pfile,
        configs: &configs,
        opts,
    };
    let (mut per_config, stats) = jobs.run()?;
    let choices = per_config.split_off(n_variants);
    let mut sources = files.sources();
    sources.sort_by(|a, b| a.role.cmp(b.role));
    Ok(Reproduction {
        default_variant,
        variants: per_config,
        choices,
        stats,
        integrator: with_overrides(pfile.integrator.clone(), opts),
        sources,
        warnings,
        protocol_integrators: pfile
            .protocols
            .iter()
            .filter_map(|p| {
                let i = with_overrides(p.common().integrator.clone()?, opts);
                Some((p.name().value.clone(), i))
            })
            .collect(),
        labels: Labels::of(&pfile),
        holds: pfile
            .holds
            .iter()
            .map(|h| (h.joint.value.clone(), h.value))
            .collect(),
        paper,
        reference: files.paper.is_some(),
        figures_from_protocols,
    })
}

/// Every (configuration, group) of a reproduction: independent runs of the protocol file on
/// the group's model of the configuration.
struct Jobs<'a> {
    files: &'a ModelFiles,
    paper: &'a PaperSpec,
    protocols: &'a protocol_spec::ProtocolFile,
    configs: &'a [Config],
    opts: &'a ReproduceOptions,
}

impl Jobs<'_> {
    /// Run them all (in parallel when asked; the results do not depend on it) and evaluate
    /// each configuration's cells: one result per configuration, in order, and the work done.
    fn run(&self) -> Result<(Vec<ConfigResult>, RunStats), ReproduceError> {
        let (paper, configs) = (self.paper, self.configs);
        let jobs: Vec<(usize, usize)> = (0..configs.len())
            .flat_map(|c| (0..paper.group.len()).map(move |g| (c, g)))
            .collect();
        let results: Vec<Result<(Model, Outcome), ReproduceError>> = if self.opts.parallel {
            jobs.par_iter().map(|&(c, g)| self.one(c, g)).collect()
        } else {
            jobs.iter().map(|&(c, g)| self.one(c, g)).collect()
        };
        let mut per_config: Vec<ConfigResult> = configs
            .iter()
            .map(|c| ConfigResult {
                config: c.clone(),
                outcomes: BTreeMap::new(),
                cells: Vec::new(),
                models: BTreeMap::new(),
            })
            .collect();
        let mut stats = RunStats::default();
        for ((ci, gi), r) in jobs.iter().zip(results) {
            let (model, out) = r?;
            stats.add(&out.stats);
            let key = paper.group[*gi].key.clone();
            per_config[*ci].outcomes.insert(key.clone(), out);
            per_config[*ci].models.insert(key, model);
        }
        for r in &mut per_config {
            r.cells = paper
                .cell
                .iter()
                .map(|c| cell_value(c, &r.outcomes))
                .collect::<Result<_, _>>()
                .map_err(ReproduceError::Paper)?;
        }
        Ok((per_config, stats))
    }

    /// Configuration `ci` on group `gi`: its model, and the protocols' outcomes on it.
    fn one(&self, ci: usize, gi: usize) -> Result<(Model, Outcome), ReproduceError> {
        let cfg = &self.configs[ci];
        let group = &self.paper.group[gi];
        let model = load_model(self.files, group, cfg, self.opts.balance_inertia)
            .map_err(ReproduceError::Load)?;
        let (study, _): (Study, _) =
            protocol::prepare(&model, self.protocols).map_err(ReproduceError::Load)?;
        let out =
            protocol::run_study(&model, &study, &cfg.run).map_err(|e| ReproduceError::Run {
                group: group.label.clone(),
                config: cfg.name.clone(),
                source: e,
            })?;
        Ok((model, out))
    }
}

/// Integrator settings with the run's tolerance overrides (absolute, then the factor).
fn with_overrides(mut i: IntegratorSpec, opts: &ReproduceOptions) -> IntegratorSpec {
    if let Some(r) = opts.rtol {
        i.rtol = r;
    }
    if let Some(a) = opts.atol {
        i.atol = a;
    }
    if let Some(f) = opts.tolerance_factor {
        i.rtol *= f;
        i.atol *= f;
    }
    i
}

fn measure(m: &MeasureRef, outcomes: &BTreeMap<String, Outcome>) -> Result<f64, String> {
    outcomes
        .get(m.group.get_ref())
        .ok_or_else(|| format!("no group `{}`", m.group.get_ref()))?
        .values
        .get(&m.measure)
        .copied()
        .ok_or_else(|| {
            format!(
                "no measure `{}` (the protocol file does not produce it)",
                m.measure
            )
        })
}

/// A cell's value in its unit.
pub fn cell_value(c: &CellSpec, outcomes: &BTreeMap<String, Outcome>) -> Result<f64, String> {
    let err = |e: String| format!("cell `{}`: {e}", c.id);
    let pair = |a: &MeasureRef, b: &MeasureRef| -> Result<(f64, f64), String> {
        Ok((
            measure(a, outcomes).map_err(err)?,
            measure(b, outcomes).map_err(err)?,
        ))
    };
    Ok(match &c.quantity {
        CellQuantity::Value { measure: m, unit } => {
            let f = match unit.as_deref() {
                Some("ms") => 1000.0,
                _ => 1.0,
            };
            measure(m, outcomes).map_err(err)? * f
        }
        CellQuantity::Ratio { a, b } => {
            let (a, b) = pair(a, b)?;
            100.0 * a / b
        }
        CellQuantity::Loss { a, b } => {
            let (a, b) = pair(a, b)?;
            100.0 * (1.0 - a / b)
        }
        CellQuantity::Prolonged { a, b } => {
            let (a, b) = pair(a, b)?;
            100.0 * (a / b - 1.0)
        }
    })
}

/// Set a value at a dotted path in a JSON object.
fn json_insert(root: &mut serde_json::Value, path: &str, v: serde_json::Value) {
    let mut cur = root;
    let parts: Vec<&str> = path.split('.').collect();
    for (i, p) in parts.iter().enumerate() {
        if i + 1 == parts.len() {
            cur[*p] = v;
            return;
        }
        if cur.get(*p).is_none() {
            cur[*p] = serde_json::json!({});
        }
        cur = &mut cur[*p];
    }
}

/// The cells of one configuration as the nested JSON object of `reproduce --json`.
pub fn cells_json(paper: &PaperSpec, cells: &[f64]) -> serde_json::Value {
    let mut root = serde_json::json!({});
    for (c, v) in paper.cell.iter().zip(cells) {
        let val = if v.is_finite() {
            serde_json::json!(v)
        } else {
            serde_json::Value::Null
        };
        json_insert(&mut root, &c.json, val);
    }
    root
}
