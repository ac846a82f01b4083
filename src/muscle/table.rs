//! The one declaration of every muscle parameter and modelling setting: its name as files,
//! subject rules, variants and `--set` spell it, its unit, its default, its accepted range (with
//! open or closed ends) and what it means. The spec reader checks each value against this table
//! once, at the attribute; [`crate::muscle::Muscle::new`] checks the SI values against the same
//! ranges; `schemas/muscles.xsd` and the README's parameter and settings tables are compared with
//! it by a test (`tests/it/param_table.rs`).
//!
//! Values here are in the files' units: `pennation_deg` and `maximum_pennation_deg` in degrees,
//! the tendon slack as a ratio to L0 or a length ([`TendonSlack`]). [`ParamSet`] and
//! [`SettingSet`] hold one muscle's parameters and one model's settings in those units, as named
//! fields; [`ParamSet::to_params`] and [`SettingSet::to_settings`] give the SI
//! [`MuscleParams`] and [`MuscleSettings`] the muscle model uses.

use std::fmt;

use super::params::{
    MuscleParams, MuscleSettings, PassiveForceBelowOptimal, PennationModel, TendonModel,
};

/// One end of a range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// No bound (the range is open towards infinity; values must still be finite).
    Unbounded,
    /// The value itself is excluded.
    Open(f64),
    /// The value itself is included.
    Closed(f64),
}

/// A range of finite numbers, each end open, closed or unbounded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub lower: Bound,
    pub upper: Bound,
}

impl Range {
    /// Any finite number.
    pub const ANY: Range = Range {
        lower: Bound::Unbounded,
        upper: Bound::Unbounded,
    };
    /// > 0.
    pub const POSITIVE: Range = Range {
        lower: Bound::Open(0.0),
        upper: Bound::Unbounded,
    };
    const fn open(lo: f64, hi: f64) -> Range {
        Range {
            lower: Bound::Open(lo),
            upper: Bound::Open(hi),
        }
    }

    /// Whether `v` is finite and inside the range.
    pub fn contains(&self, v: f64) -> bool {
        let above = match self.lower {
            Bound::Unbounded => true,
            Bound::Open(lo) => v > lo,
            Bound::Closed(lo) => v >= lo,
        };
        let below = match self.upper {
            Bound::Unbounded => true,
            Bound::Open(hi) => v < hi,
            Bound::Closed(hi) => v <= hi,
        };
        v.is_finite() && above && below
    }

    /// The range with both ends multiplied by `factor` (> 0): a range in degrees to radians.
    pub fn scaled(&self, factor: f64) -> Range {
        let s = |b: Bound| match b {
            Bound::Unbounded => Bound::Unbounded,
            Bound::Open(x) => Bound::Open(x * factor),
            Bound::Closed(x) => Bound::Closed(x * factor),
        };
        Range {
            lower: s(self.lower),
            upper: s(self.upper),
        }
    }
}

impl fmt::Display for Range {
    /// `> 0`, `in (0, 1)`, `in [0, 90)`: the README's and the diagnostics' spelling.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.lower, self.upper) {
            (Bound::Unbounded, Bound::Unbounded) => f.write_str("any finite number"),
            (Bound::Open(lo), Bound::Unbounded) => write!(f, "> {lo}"),
            (Bound::Closed(lo), Bound::Unbounded) => write!(f, ">= {lo}"),
            (Bound::Unbounded, Bound::Open(hi)) => write!(f, "< {hi}"),
            (Bound::Unbounded, Bound::Closed(hi)) => write!(f, "<= {hi}"),
            (lo, hi) => {
                let (l, a) = match lo {
                    Bound::Open(x) => ('(', x),
                    Bound::Closed(x) => ('[', x),
                    Bound::Unbounded => unreachable!("handled above"),
                };
                let (r, b) = match hi {
                    Bound::Open(x) => (')', x),
                    Bound::Closed(x) => (']', x),
                    Bound::Unbounded => unreachable!("handled above"),
                };
                write!(f, "in {l}{a}, {b}{r}")
            }
        }
    }
}

/// A per-muscle parameter (Table 2, Table 1 and the Appendix constants).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Param {
    F0,
    L0,
    TendonSlackRatio,
    PennationDeg,
    Vmax,
    TauAct,
    TauDeact,
    Eps0Muscle,
    Flen,
    KPe,
    Gamma,
    AF,
    Eps0Tendon,
    FToe,
    KToe,
}

/// The declaration of one parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamInfo {
    pub param: Param,
    /// Name in files, rules, variants and `--set`.
    pub name: &'static str,
    /// Unit in the file (`1` = dimensionless).
    pub unit: &'static str,
    /// The paper's young-adult value (Table 1 young, Appendix constants), used by
    /// [`MuscleParams::young_adult`]; `None` for the per-muscle values of Table 2. A file gives
    /// every parameter, on the `<muscle>` or in `<defaults>`: none is filled in from here.
    pub young_adult: Option<f64>,
    /// Accepted values, in the file's unit.
    pub range: Range,
    /// What it is and where the paper has it.
    pub doc: &'static str,
}

const fn param(
    param: Param,
    name: &'static str,
    unit: &'static str,
    young_adult: Option<f64>,
    range: Range,
    doc: &'static str,
) -> ParamInfo {
    ParamInfo {
        param,
        name,
        unit,
        young_adult,
        range,
        doc,
    }
}

/// Every parameter, in file order.
pub const PARAMS: [ParamInfo; 15] = [
    param(
        Param::F0,
        "f0",
        "N",
        None,
        Range::POSITIVE,
        "maximum isometric force F_0^M (Table 2)",
    ),
    param(
        Param::L0,
        "l0",
        "m",
        None,
        Range::POSITIVE,
        "optimal fiber length L_0^M (Table 2); scales with height",
    ),
    param(
        Param::TendonSlackRatio,
        "tendon_slack_ratio",
        "1",
        None,
        Range::POSITIVE,
        "tendon slack length over optimal fiber length L_s^T / L_0^M (Table 2)",
    ),
    param(
        Param::PennationDeg,
        "pennation_deg",
        "deg",
        None,
        Range {
            lower: Bound::Closed(0.0),
            upper: Bound::Open(90.0),
        },
        "pennation angle at optimal fiber length alpha^M (Table 2)",
    ),
    param(
        Param::Vmax,
        "vmax",
        "L0/s",
        Some(10.0),
        Range::POSITIVE,
        "maximum contraction velocity V_max^M (Table 1; Eq. 6)",
    ),
    param(
        Param::TauAct,
        "tau_act",
        "s",
        Some(0.015),
        Range::POSITIVE,
        "activation time constant tau_act (Eq. 2)",
    ),
    param(
        Param::TauDeact,
        "tau_deact",
        "s",
        Some(0.050),
        Range::POSITIVE,
        "deactivation time constant tau_deact (Table 1; Eq. 2)",
    ),
    param(
        Param::Eps0Muscle,
        "eps0_muscle",
        "1",
        Some(0.6),
        Range::POSITIVE,
        "passive muscle strain at F_0 eps_0^M (Table 1; Eq. 3)",
    ),
    param(
        Param::Flen,
        "flen",
        "1",
        Some(1.4),
        Range {
            lower: Bound::Open(1.0),
            upper: Bound::Unbounded,
        },
        "maximum normalised lengthening force F_len^M (Table 1; Eq. 7)",
    ),
    param(
        Param::KPe,
        "k_pe",
        "1",
        Some(5.0),
        Range::POSITIVE,
        "passive exponential shape factor k^PE (Eq. 3)",
    ),
    param(
        Param::Gamma,
        "gamma",
        "1",
        Some(0.45),
        Range::POSITIVE,
        "active force-length shape factor gamma (Eq. 4)",
    ),
    param(
        Param::AF,
        "a_f",
        "1",
        Some(0.25),
        Range::POSITIVE,
        "force-velocity shape factor A_f (Eq. 7)",
    ),
    param(
        Param::Eps0Tendon,
        "eps0_tendon",
        "1",
        Some(0.04),
        Range::POSITIVE,
        "tendon strain at F_0 eps_0^T (Eq. 5)",
    ),
    param(
        Param::FToe,
        "f_toe",
        "1",
        Some(0.33),
        Range::open(0.0, 1.0),
        "normalised tendon force at the end of the toe region F_toe^T (Eq. 5)",
    ),
    param(
        Param::KToe,
        "k_toe",
        "1",
        Some(3.0),
        Range::POSITIVE,
        "toe-region exponential shape factor k_toe (Eq. 5)",
    ),
];

/// The absolute tendon slack length `tendon_slack` (m), a `<muscle>` attribute only.
pub const TENDON_SLACK_LENGTH: ParamInfo = param(
    Param::TendonSlackRatio,
    "tendon_slack",
    "m",
    None,
    Range::POSITIVE,
    "tendon slack length L_s^T, instead of tendon_slack_ratio (a <muscle> attribute only)",
);

impl Param {
    pub const ALL: [Param; 15] = {
        let mut all = [Param::F0; 15];
        let mut i = 0;
        while i < 15 {
            all[i] = PARAMS[i].param;
            i += 1;
        }
        all
    };

    /// Its declaration.
    pub fn info(self) -> &'static ParamInfo {
        &PARAMS[self as usize]
    }

    pub fn name(self) -> &'static str {
        self.info().name
    }

    pub fn from_name(s: &str) -> Option<Param> {
        PARAMS.iter().find(|p| p.name == s).map(|p| p.param)
    }

    pub fn names() -> impl Iterator<Item = &'static str> {
        PARAMS.iter().map(|p| p.name)
    }

    /// Unit as printed in reports.
    pub fn unit(self) -> &'static str {
        self.info().unit
    }

    /// `Ok` when `v` is in the declared range; else what is expected (`a number > 0`).
    pub fn check(self, v: f64) -> Result<(), String> {
        let r = self.info().range;
        if r.contains(v) {
            Ok(())
        } else {
            Err(format!("a number {r}"))
        }
    }
}

impl fmt::Display for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A tendon slack length as the file gives it: a ratio to L0 (Table 2) or a length (m).
/// Carried through the subject rules so that `scale` writes back the same form.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TendonSlack {
    /// L_s^T / L0 (dimensionless): invariant with height.
    Ratio(f64),
    /// L_s^T (m): scales with height.
    Length(f64),
}

impl TendonSlack {
    /// L_s^T (m) for the optimal fiber length `l0` (m).
    pub fn length(self, l0: f64) -> f64 {
        match self {
            TendonSlack::Ratio(r) => r * l0,
            TendonSlack::Length(l) => l,
        }
    }

    /// L_s^T / L0 for the optimal fiber length `l0` (m).
    pub fn ratio(self, l0: f64) -> f64 {
        match self {
            TendonSlack::Ratio(r) => r,
            TendonSlack::Length(l) => l / l0,
        }
    }
}

/// One muscle's parameters in the files' units (pennation in degrees, the tendon slack as
/// written), every field present.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamSet {
    /// F_0^M (N).
    pub f0: f64,
    /// L_0^M (m).
    pub l0: f64,
    /// L_s^T as a ratio or a length.
    pub tendon_slack: TendonSlack,
    /// alpha^M at L0 (deg).
    pub pennation_deg: f64,
    /// V_max^M (L0/s).
    pub vmax: f64,
    /// tau_act (s).
    pub tau_act: f64,
    /// tau_deact (s).
    pub tau_deact: f64,
    /// eps_0^M.
    pub eps0_muscle: f64,
    /// F_len^M.
    pub flen: f64,
    /// k^PE.
    pub k_pe: f64,
    /// gamma.
    pub gamma: f64,
    /// A_f.
    pub a_f: f64,
    /// eps_0^T.
    pub eps0_tendon: f64,
    /// F_toe^T.
    pub f_toe: f64,
    /// k_toe.
    pub k_toe: f64,
}

impl ParamSet {
    /// Build from a lookup of every parameter but the slack, and the slack; `Err` lists the
    /// parameters the lookup lacks.
    pub fn from_lookup(
        get: impl Fn(Param) -> Option<f64>,
        tendon_slack: TendonSlack,
    ) -> Result<ParamSet, Vec<Param>> {
        let missing: Vec<Param> = Param::ALL
            .into_iter()
            .filter(|p| *p != Param::TendonSlackRatio && get(*p).is_none())
            .collect();
        if !missing.is_empty() {
            return Err(missing);
        }
        let v = |p: Param| get(p).unwrap_or(f64::NAN);
        Ok(ParamSet {
            f0: v(Param::F0),
            l0: v(Param::L0),
            tendon_slack,
            pennation_deg: v(Param::PennationDeg),
            vmax: v(Param::Vmax),
            tau_act: v(Param::TauAct),
            tau_deact: v(Param::TauDeact),
            eps0_muscle: v(Param::Eps0Muscle),
            flen: v(Param::Flen),
            k_pe: v(Param::KPe),
            gamma: v(Param::Gamma),
            a_f: v(Param::AF),
            eps0_tendon: v(Param::Eps0Tendon),
            f_toe: v(Param::FToe),
            k_toe: v(Param::KToe),
        })
    }

    fn field(&mut self, p: Param) -> Option<&mut f64> {
        Some(match p {
            Param::F0 => &mut self.f0,
            Param::L0 => &mut self.l0,
            Param::TendonSlackRatio => return None,
            Param::PennationDeg => &mut self.pennation_deg,
            Param::Vmax => &mut self.vmax,
            Param::TauAct => &mut self.tau_act,
            Param::TauDeact => &mut self.tau_deact,
            Param::Eps0Muscle => &mut self.eps0_muscle,
            Param::Flen => &mut self.flen,
            Param::KPe => &mut self.k_pe,
            Param::Gamma => &mut self.gamma,
            Param::AF => &mut self.a_f,
            Param::Eps0Tendon => &mut self.eps0_tendon,
            Param::FToe => &mut self.f_toe,
            Param::KToe => &mut self.k_toe,
        })
    }

    /// The value of `p` in the file's unit (`tendon_slack_ratio` of a length: length / L0).
    pub fn get(&self, p: Param) -> f64 {
        match p {
            Param::F0 => self.f0,
            Param::L0 => self.l0,
            Param::TendonSlackRatio => self.tendon_slack.ratio(self.l0),
            Param::PennationDeg => self.pennation_deg,
            Param::Vmax => self.vmax,
            Param::TauAct => self.tau_act,
            Param::TauDeact => self.tau_deact,
            Param::Eps0Muscle => self.eps0_muscle,
            Param::Flen => self.flen,
            Param::KPe => self.k_pe,
            Param::Gamma => self.gamma,
            Param::AF => self.a_f,
            Param::Eps0Tendon => self.eps0_tendon,
            Param::FToe => self.f_toe,
            Param::KToe => self.k_toe,
        }
    }

    /// `p` = `v` (a `<set>` rule or an override); `tendon_slack_ratio` makes the slack a ratio.
    pub fn set(&mut self, p: Param, v: f64) {
        match self.field(p) {
            Some(x) => *x = v,
            None => self.tendon_slack = TendonSlack::Ratio(v),
        }
    }

    /// `p` x= `factor` (a `<scale>` rule); `tendon_slack_ratio` scales the slack in its form.
    pub fn scale(&mut self, p: Param, factor: f64) {
        match self.field(p) {
            Some(x) => *x *= factor,
            None => {
                self.tendon_slack = match self.tendon_slack {
                    TendonSlack::Ratio(r) => TendonSlack::Ratio(r * factor),
                    TendonSlack::Length(l) => TendonSlack::Length(l * factor),
                }
            }
        }
    }

    /// Height scaling by `k`: L0 and an absolute slack length scale, a ratio is invariant.
    pub fn scale_lengths(&mut self, k: f64) {
        self.l0 *= k;
        if let TendonSlack::Length(l) = &mut self.tendon_slack {
            *l *= k;
        }
    }

    /// The SI parameters of the muscle model (pennation in radians, the slack a length).
    pub fn to_params(&self) -> MuscleParams {
        MuscleParams {
            f0: self.f0,
            l0: self.l0,
            tendon_slack: self.tendon_slack.length(self.l0),
            pennation: self.pennation_deg.to_radians(),
            vmax: self.vmax,
            tau_act: self.tau_act,
            tau_deact: self.tau_deact,
            eps0_muscle: self.eps0_muscle,
            flen: self.flen,
            k_pe: self.k_pe,
            gamma: self.gamma,
            a_f: self.a_f,
            eps0_tendon: self.eps0_tendon,
            f_toe: self.f_toe,
            k_toe: self.k_toe,
        }
    }
}

/// A model-level modelling setting (the choices the paper leaves open).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Setting {
    MinimumActivation,
    PennationModel,
    TendonModel,
    FvExtrapolationThreshold,
    FvActivationFloor,
    MinimumFiberLengthRatio,
    MaximumPennationDeg,
    PassiveForceBelowOptimal,
    InitialActivation,
}

/// What a setting holds: a number in a range, or one of named choices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SettingKind {
    Number {
        default: f64,
        range: Range,
    },
    Choice {
        /// The default's name.
        default: &'static str,
        /// Every name accepted.
        choices: &'static [&'static str],
    },
}

/// The declaration of one setting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SettingInfo {
    pub setting: Setting,
    pub name: &'static str,
    /// Unit of a number (`1` = dimensionless), `-` for a choice.
    pub unit: &'static str,
    pub kind: SettingKind,
    pub doc: &'static str,
}

/// acos(0.1) in degrees (84.26 deg), as `f64::acos(0.1).to_degrees()` gives it.
const ACOS_TENTH_DEG: f64 = 84.260_829_522_733_22;

/// Every setting, in file order. Defaults: the independent implementation's regularisation
/// (`tests/data/modelling_choices.md`), so that results compare cell by cell.
pub const SETTINGS: [SettingInfo; 9] = [
    SettingInfo {
        setting: Setting::MinimumActivation,
        name: "minimum_activation",
        unit: "1",
        kind: SettingKind::Number {
            default: 0.0,
            range: Range {
                lower: Bound::Closed(0.0),
                upper: Bound::Open(1.0),
            },
        },
        doc: "lower clamp of activation (OpenSim: 0.01)",
    },
    SettingInfo {
        setting: Setting::PennationModel,
        name: "pennation_model",
        unit: "-",
        kind: SettingKind::Choice {
            default: "constant_thickness",
            choices: &["fixed_angle", "constant_thickness"],
        },
        doc: "pennation angle fixed, or fiber thickness constant",
    },
    SettingInfo {
        setting: Setting::TendonModel,
        name: "tendon_model",
        unit: "-",
        kind: SettingKind::Choice {
            default: "compliant",
            choices: &["compliant", "rigid"],
        },
        doc: "elastic tendon of Eq. 5, or inextensible",
    },
    SettingInfo {
        setting: Setting::FvExtrapolationThreshold,
        name: "fv_extrapolation_threshold",
        unit: "1",
        kind: SettingKind::Number {
            default: 0.95,
            range: Range::open(0.0, 1.0),
        },
        doc: "force-velocity inverse linear above this fraction of F_len a f_l; also above 1/flen",
    },
    SettingInfo {
        setting: Setting::FvActivationFloor,
        name: "fv_activation_floor",
        unit: "1",
        kind: SettingKind::Number {
            default: 0.001,
            range: Range {
                lower: Bound::Open(0.0),
                upper: Bound::Closed(1.0),
            },
        },
        doc: "activation floor inside the force-velocity inverse only (Eq. 6 is singular at 0)",
    },
    SettingInfo {
        setting: Setting::MinimumFiberLengthRatio,
        name: "minimum_fiber_length_ratio",
        unit: "1",
        kind: SettingKind::Number {
            default: 0.01,
            range: Range::open(0.0, 1.0),
        },
        doc: "lower bound of the fiber length as a fraction of L0",
    },
    SettingInfo {
        setting: Setting::MaximumPennationDeg,
        name: "maximum_pennation_deg",
        unit: "deg",
        kind: SettingKind::Number {
            default: ACOS_TENTH_DEG,
            range: Range::open(0.0, 90.0),
        },
        doc: "largest pennation of the constant-thickness model (default acos(0.1))",
    },
    SettingInfo {
        setting: Setting::PassiveForceBelowOptimal,
        name: "passive_force_below_optimal",
        unit: "-",
        kind: SettingKind::Choice {
            default: "zero",
            choices: &["zero", "as_printed"],
        },
        doc: "Eq. 3 below L0: zero (as OpenSim) or as printed (slightly negative)",
    },
    SettingInfo {
        setting: Setting::InitialActivation,
        name: "initial_activation",
        unit: "1",
        kind: SettingKind::Number {
            default: 0.0,
            range: Range {
                lower: Bound::Closed(0.0),
                upper: Bound::Closed(1.0),
            },
        },
        doc: "activation at t = 0 where a protocol sets none, at least minimum_activation (OpenSim: default_activation)",
    },
];

/// One setting's value, typed by the setting it belongs to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SettingValue {
    MinimumActivation(f64),
    PennationModel(PennationModel),
    TendonModel(TendonModel),
    FvExtrapolationThreshold(f64),
    FvActivationFloor(f64),
    MinimumFiberLengthRatio(f64),
    MaximumPennationDeg(f64),
    PassiveForceBelowOptimal(PassiveForceBelowOptimal),
    InitialActivation(f64),
}

impl Setting {
    pub const ALL: [Setting; 9] = [
        Setting::MinimumActivation,
        Setting::PennationModel,
        Setting::TendonModel,
        Setting::FvExtrapolationThreshold,
        Setting::FvActivationFloor,
        Setting::MinimumFiberLengthRatio,
        Setting::MaximumPennationDeg,
        Setting::PassiveForceBelowOptimal,
        Setting::InitialActivation,
    ];

    /// Its declaration.
    pub fn info(self) -> &'static SettingInfo {
        &SETTINGS[self as usize]
    }

    pub fn name(self) -> &'static str {
        self.info().name
    }

    pub fn from_name(s: &str) -> Option<Setting> {
        SETTINGS.iter().find(|x| x.name == s).map(|x| x.setting)
    }

    pub fn names() -> impl Iterator<Item = &'static str> {
        SETTINGS.iter().map(|x| x.name)
    }

    /// Parse and range-check a value given as text; `Err` says what is expected.
    pub fn parse(self, text: &str) -> Result<SettingValue, String> {
        match self.info().kind {
            SettingKind::Choice { choices, .. } => self.choice(text).ok_or_else(|| {
                let names: Vec<String> = choices.iter().map(|c| format!("`{c}`")).collect();
                names.join(" or ")
            }),
            SettingKind::Number { range, .. } => {
                let what = || format!("a number {range}");
                let v: f64 = text.trim().parse().map_err(|_| what())?;
                if range.contains(v) {
                    Ok(self.number(v))
                } else {
                    Err(what())
                }
            }
        }
    }

    fn choice(self, text: &str) -> Option<SettingValue> {
        Some(match self {
            Setting::PennationModel => SettingValue::PennationModel(match text {
                "fixed_angle" => PennationModel::FixedAngle,
                "constant_thickness" => PennationModel::ConstantThickness,
                _ => return None,
            }),
            Setting::TendonModel => SettingValue::TendonModel(match text {
                "compliant" => TendonModel::Compliant,
                "rigid" => TendonModel::Rigid,
                _ => return None,
            }),
            Setting::PassiveForceBelowOptimal => {
                SettingValue::PassiveForceBelowOptimal(match text {
                    "zero" => PassiveForceBelowOptimal::Zero,
                    "as_printed" => PassiveForceBelowOptimal::AsPrinted,
                    _ => return None,
                })
            }
            _ => return None,
        })
    }

    /// The value `v` of a numeric setting (a choice setting takes its default).
    fn number(self, v: f64) -> SettingValue {
        match self {
            Setting::MinimumActivation => SettingValue::MinimumActivation(v),
            Setting::FvExtrapolationThreshold => SettingValue::FvExtrapolationThreshold(v),
            Setting::FvActivationFloor => SettingValue::FvActivationFloor(v),
            Setting::MinimumFiberLengthRatio => SettingValue::MinimumFiberLengthRatio(v),
            Setting::MaximumPennationDeg => SettingValue::MaximumPennationDeg(v),
            Setting::InitialActivation => SettingValue::InitialActivation(v),
            Setting::PennationModel | Setting::TendonModel | Setting::PassiveForceBelowOptimal => {
                self.default_value()
            }
        }
    }

    /// The declared default.
    pub fn default_value(self) -> SettingValue {
        match self.info().kind {
            SettingKind::Number { default, .. } => self.number(default),
            SettingKind::Choice { default, .. } => match self.choice(default) {
                Some(v) => v,
                None => unreachable!("every declared default is one of its choices"),
            },
        }
    }
}

impl fmt::Display for Setting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl SettingValue {
    /// The setting this value belongs to.
    pub fn setting(&self) -> Setting {
        match self {
            SettingValue::MinimumActivation(_) => Setting::MinimumActivation,
            SettingValue::PennationModel(_) => Setting::PennationModel,
            SettingValue::TendonModel(_) => Setting::TendonModel,
            SettingValue::FvExtrapolationThreshold(_) => Setting::FvExtrapolationThreshold,
            SettingValue::FvActivationFloor(_) => Setting::FvActivationFloor,
            SettingValue::MinimumFiberLengthRatio(_) => Setting::MinimumFiberLengthRatio,
            SettingValue::MaximumPennationDeg(_) => Setting::MaximumPennationDeg,
            SettingValue::PassiveForceBelowOptimal(_) => Setting::PassiveForceBelowOptimal,
            SettingValue::InitialActivation(_) => Setting::InitialActivation,
        }
    }
}

impl fmt::Display for SettingValue {
    /// As a file spells it; numbers in Rust's shortest round-trip form.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SettingValue::MinimumActivation(v)
            | SettingValue::FvExtrapolationThreshold(v)
            | SettingValue::FvActivationFloor(v)
            | SettingValue::MinimumFiberLengthRatio(v)
            | SettingValue::MaximumPennationDeg(v)
            | SettingValue::InitialActivation(v) => write!(f, "{v:?}"),
            SettingValue::PennationModel(PennationModel::FixedAngle) => f.write_str("fixed_angle"),
            SettingValue::PennationModel(PennationModel::ConstantThickness) => {
                f.write_str("constant_thickness")
            }
            SettingValue::TendonModel(TendonModel::Compliant) => f.write_str("compliant"),
            SettingValue::TendonModel(TendonModel::Rigid) => f.write_str("rigid"),
            SettingValue::PassiveForceBelowOptimal(PassiveForceBelowOptimal::Zero) => {
                f.write_str("zero")
            }
            SettingValue::PassiveForceBelowOptimal(PassiveForceBelowOptimal::AsPrinted) => {
                f.write_str("as_printed")
            }
        }
    }
}

/// A model's settings in the files' units (maximum pennation in degrees), every field present.
#[derive(Clone, Debug, PartialEq)]
pub struct SettingSet {
    pub minimum_activation: f64,
    pub pennation_model: PennationModel,
    pub tendon_model: TendonModel,
    pub fv_extrapolation_threshold: f64,
    pub fv_activation_floor: f64,
    pub minimum_fiber_length_ratio: f64,
    /// Degrees.
    pub maximum_pennation_deg: f64,
    pub passive_force_below_optimal: PassiveForceBelowOptimal,
    /// Activation at t = 0 where the caller sets none (raised to `minimum_activation`).
    pub initial_activation: f64,
}

impl Default for SettingSet {
    /// Every declared default of [`SETTINGS`].
    fn default() -> Self {
        let mut s = SettingSet {
            minimum_activation: 0.0,
            pennation_model: PennationModel::ConstantThickness,
            tendon_model: TendonModel::Compliant,
            fv_extrapolation_threshold: 0.0,
            fv_activation_floor: 0.0,
            minimum_fiber_length_ratio: 0.0,
            maximum_pennation_deg: 0.0,
            passive_force_below_optimal: PassiveForceBelowOptimal::Zero,
            initial_activation: 0.0,
        };
        for x in Setting::ALL {
            s.set(x.default_value());
        }
        s
    }
}

impl SettingSet {
    /// Take `v` for its setting.
    pub fn set(&mut self, v: SettingValue) {
        match v {
            SettingValue::MinimumActivation(x) => self.minimum_activation = x,
            SettingValue::PennationModel(x) => self.pennation_model = x,
            SettingValue::TendonModel(x) => self.tendon_model = x,
            SettingValue::FvExtrapolationThreshold(x) => self.fv_extrapolation_threshold = x,
            SettingValue::FvActivationFloor(x) => self.fv_activation_floor = x,
            SettingValue::MinimumFiberLengthRatio(x) => self.minimum_fiber_length_ratio = x,
            SettingValue::MaximumPennationDeg(x) => self.maximum_pennation_deg = x,
            SettingValue::PassiveForceBelowOptimal(x) => self.passive_force_below_optimal = x,
            SettingValue::InitialActivation(x) => self.initial_activation = x,
        }
    }

    /// The value of setting `s`.
    pub fn get(&self, s: Setting) -> SettingValue {
        match s {
            Setting::MinimumActivation => SettingValue::MinimumActivation(self.minimum_activation),
            Setting::PennationModel => SettingValue::PennationModel(self.pennation_model),
            Setting::TendonModel => SettingValue::TendonModel(self.tendon_model),
            Setting::FvExtrapolationThreshold => {
                SettingValue::FvExtrapolationThreshold(self.fv_extrapolation_threshold)
            }
            Setting::FvActivationFloor => SettingValue::FvActivationFloor(self.fv_activation_floor),
            Setting::MinimumFiberLengthRatio => {
                SettingValue::MinimumFiberLengthRatio(self.minimum_fiber_length_ratio)
            }
            Setting::MaximumPennationDeg => {
                SettingValue::MaximumPennationDeg(self.maximum_pennation_deg)
            }
            Setting::PassiveForceBelowOptimal => {
                SettingValue::PassiveForceBelowOptimal(self.passive_force_below_optimal)
            }
            Setting::InitialActivation => SettingValue::InitialActivation(self.initial_activation),
        }
    }

    /// The SI settings of the muscle model (maximum pennation in radians; the equilibrium
    /// tolerance, which no file sets, at its default).
    pub fn to_settings(&self) -> MuscleSettings {
        MuscleSettings {
            minimum_activation: self.minimum_activation,
            pennation_model: self.pennation_model,
            tendon_model: self.tendon_model,
            fv_extrapolation_threshold: self.fv_extrapolation_threshold,
            fv_activation_floor: self.fv_activation_floor,
            minimum_fiber_length_ratio: self.minimum_fiber_length_ratio,
            maximum_pennation: self.maximum_pennation_deg.to_radians(),
            passive_force_below_optimal: self.passive_force_below_optimal,
            initial_activation: self.initial_activation,
            equilibrium_tolerance: EQUILIBRIUM_TOLERANCE,
        }
    }
}

/// Default largest |residual| of the static equilibrium (F0 units); not a file setting.
pub const EQUILIBRIUM_TOLERANCE: f64 = 1e-10;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_order() {
        for (i, p) in Param::ALL.iter().enumerate() {
            assert_eq!(*p as usize, i);
            assert_eq!(Param::from_name(p.name()), Some(*p));
        }
        for (i, s) in Setting::ALL.iter().enumerate() {
            assert_eq!(*s as usize, i);
            assert_eq!(Setting::from_name(s.name()), Some(*s));
            assert_eq!(s.default_value().setting(), *s);
        }
    }

    #[test]
    fn ranges_have_their_ends() {
        assert!(Param::PennationDeg.check(0.0).is_ok());
        assert!(Param::PennationDeg.check(90.0).is_err());
        assert!(Param::Flen.check(1.0).is_err());
        assert!(Param::Flen.check(1.0000001).is_ok());
        assert!(Param::F0.check(f64::NAN).is_err());
        assert!(Param::F0.check(f64::INFINITY).is_err());
        assert_eq!(Param::FToe.check(1.0).unwrap_err(), "a number in (0, 1)");
        assert_eq!(Param::F0.check(0.0).unwrap_err(), "a number > 0");
        assert!(Setting::FvActivationFloor.parse("1").is_ok());
        assert_eq!(
            Setting::FvActivationFloor.parse("0").unwrap_err(),
            "a number in (0, 1]"
        );
        assert!(Setting::MinimumActivation.parse("0").is_ok());
        assert_eq!(
            Setting::PennationModel.parse("fixed").unwrap_err(),
            "`fixed_angle` or `constant_thickness`"
        );
    }

    #[test]
    fn degrees_to_radians_keep_the_ends() {
        // Muscle::new checks radians against the degree ranges scaled: 90 deg is pi/2 exactly.
        assert_eq!(90f64.to_radians(), std::f64::consts::FRAC_PI_2);
        assert_eq!(0.1f64.acos().to_degrees(), ACOS_TENTH_DEG);
    }

    #[test]
    fn defaults_are_the_muscle_defaults() {
        let s = SettingSet::default().to_settings();
        assert_eq!(s, MuscleSettings::default());
        // The degree default comes back to acos(0.1) rad to the last bit.
        assert_eq!(s.maximum_pennation, 0.1f64.acos());
        assert_eq!(s.fv_activation_floor, 0.001);
        assert_eq!(
            s.passive_force_below_optimal,
            PassiveForceBelowOptimal::Zero
        );
        for info in PARAMS.iter() {
            if let Some(v) = info.young_adult {
                assert!(info.range.contains(v), "{}", info.name);
            }
        }
    }

    #[test]
    fn tendon_slack_keeps_its_form() {
        let mut p = ParamSet::from_lookup(|_| Some(2.0), TendonSlack::Length(0.3)).unwrap();
        p.scale(Param::TendonSlackRatio, 1.1);
        assert_eq!(p.tendon_slack, TendonSlack::Length(0.3 * 1.1));
        p.scale_lengths(0.5);
        assert_eq!(p.tendon_slack, TendonSlack::Length(0.3 * 1.1 * 0.5));
        assert_eq!(p.l0, 1.0);
        p.set(Param::TendonSlackRatio, 8.0);
        assert_eq!(p.tendon_slack, TendonSlack::Ratio(8.0));
        assert_eq!(p.to_params().tendon_slack, 8.0);
        let missing = ParamSet::from_lookup(
            |q| (q != Param::Vmax).then_some(1.0),
            TendonSlack::Ratio(1.0),
        )
        .unwrap_err();
        assert_eq!(missing, [Param::Vmax]);
    }
}
