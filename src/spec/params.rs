//! The names of muscle parameters and modelling settings, as files, subject rules, variants and
//! `--set` spell them, with their units and the ranges the loader accepts.

use std::fmt;

/// A per-muscle parameter (Table 2, Table 1 and the Appendix constants).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Param {
    /// F0^M, maximum isometric force (N). Table 2.
    F0,
    /// L0^M, optimal fiber length (m). Table 2.
    L0,
    /// L_s^T / L0^M, tendon slack length over optimal fiber length. Table 2.
    TendonSlackRatio,
    /// alpha^M, pennation at optimal fiber length (degrees in files). Table 2.
    PennationDeg,
    /// V_max^M, maximum contraction velocity (L0/s). Table 1.
    Vmax,
    /// tau_act (s). Appendix, Eq. 2.
    TauAct,
    /// tau_deact (s). Table 1, Eq. 2.
    TauDeact,
    /// eps0^M, passive strain at F0. Table 1, Eq. 3.
    Eps0Muscle,
    /// F_len^M, maximum normalised lengthening force. Table 1, Eq. 7.
    Flen,
    /// k^PE, passive exponential shape factor. Eq. 3.
    KPe,
    /// gamma, active force-length shape factor. Eq. 4.
    Gamma,
    /// A_f, force-velocity shape factor. Eq. 7.
    AF,
    /// eps0^T, tendon strain at F0. Eq. 5.
    Eps0Tendon,
    /// F_toe^T, normalised tendon force at the end of the toe region. Eq. 5.
    FToe,
    /// k_toe, toe-region exponential shape factor. Eq. 5.
    KToe,
}

impl Param {
    pub const ALL: [Param; 15] = [
        Param::F0,
        Param::L0,
        Param::TendonSlackRatio,
        Param::PennationDeg,
        Param::Vmax,
        Param::TauAct,
        Param::TauDeact,
        Param::Eps0Muscle,
        Param::Flen,
        Param::KPe,
        Param::Gamma,
        Param::AF,
        Param::Eps0Tendon,
        Param::FToe,
        Param::KToe,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Param::F0 => "f0",
            Param::L0 => "l0",
            Param::TendonSlackRatio => "tendon_slack_ratio",
            Param::PennationDeg => "pennation_deg",
            Param::Vmax => "vmax",
            Param::TauAct => "tau_act",
            Param::TauDeact => "tau_deact",
            Param::Eps0Muscle => "eps0_muscle",
            Param::Flen => "flen",
            Param::KPe => "k_pe",
            Param::Gamma => "gamma",
            Param::AF => "a_f",
            Param::Eps0Tendon => "eps0_tendon",
            Param::FToe => "f_toe",
            Param::KToe => "k_toe",
        }
    }

    pub fn from_name(s: &str) -> Option<Param> {
        Param::ALL.iter().copied().find(|p| p.name() == s)
    }

    pub fn names() -> impl Iterator<Item = &'static str> {
        Param::ALL.iter().map(|p| p.name())
    }

    /// Unit as printed in reports.
    pub fn unit(self) -> &'static str {
        match self {
            Param::F0 => "N",
            Param::L0 => "m",
            Param::PennationDeg => "deg",
            Param::Vmax => "L0/s",
            Param::TauAct | Param::TauDeact => "s",
            _ => "1",
        }
    }

    /// The accepted range, as (test, description of what is expected).
    pub fn check(self, v: f64) -> Result<(), &'static str> {
        if !v.is_finite() {
            return Err("a finite number");
        }
        let ok = match self {
            Param::PennationDeg => (0.0..90.0).contains(&v),
            Param::FToe => v > 0.0 && v < 1.0,
            _ => v > 0.0,
        };
        if ok {
            Ok(())
        } else {
            Err(match self {
                Param::PennationDeg => "an angle in [0, 90) degrees",
                Param::FToe => "a number in (0, 1)",
                _ => "a positive number",
            })
        }
    }

    /// Whether the parameter is a length that scales with subject height.
    pub fn is_length(self) -> bool {
        matches!(self, Param::L0)
    }
}

impl fmt::Display for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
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
}

impl Setting {
    pub const ALL: [Setting; 8] = [
        Setting::MinimumActivation,
        Setting::PennationModel,
        Setting::TendonModel,
        Setting::FvExtrapolationThreshold,
        Setting::FvActivationFloor,
        Setting::MinimumFiberLengthRatio,
        Setting::MaximumPennationDeg,
        Setting::PassiveForceBelowOptimal,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Setting::MinimumActivation => "minimum_activation",
            Setting::PennationModel => "pennation_model",
            Setting::TendonModel => "tendon_model",
            Setting::FvExtrapolationThreshold => "fv_extrapolation_threshold",
            Setting::FvActivationFloor => "fv_activation_floor",
            Setting::MinimumFiberLengthRatio => "minimum_fiber_length_ratio",
            Setting::MaximumPennationDeg => "maximum_pennation_deg",
            Setting::PassiveForceBelowOptimal => "passive_force_below_optimal",
        }
    }

    pub fn from_name(s: &str) -> Option<Setting> {
        Setting::ALL.iter().copied().find(|p| p.name() == s)
    }

    pub fn names() -> impl Iterator<Item = &'static str> {
        Setting::ALL.iter().map(|p| p.name())
    }

    /// Parse and range-check a value given as text.
    pub fn parse(self, text: &str) -> Result<SettingValue, String> {
        match self {
            Setting::PennationModel => match text {
                "fixed_angle" => Ok(SettingValue::Pennation(PennationChoice::FixedAngle)),
                "constant_thickness" => {
                    Ok(SettingValue::Pennation(PennationChoice::ConstantThickness))
                }
                _ => Err("`fixed_angle` or `constant_thickness`".into()),
            },
            Setting::TendonModel => match text {
                "compliant" => Ok(SettingValue::Tendon(TendonChoice::Compliant)),
                "rigid" => Ok(SettingValue::Tendon(TendonChoice::Rigid)),
                _ => Err("`compliant` or `rigid`".into()),
            },
            Setting::PassiveForceBelowOptimal => match text {
                "zero" => Ok(SettingValue::PassiveBelowOptimal(PassiveChoice::Zero)),
                "as_printed" => Ok(SettingValue::PassiveBelowOptimal(PassiveChoice::AsPrinted)),
                _ => Err("`zero` or `as_printed`".into()),
            },
            _ => {
                let v: f64 = text.trim().parse().map_err(|_| "a number".to_string())?;
                let (ok, what) = match self {
                    Setting::MinimumActivation => ((0.0..1.0).contains(&v), "a number in [0, 1)"),
                    Setting::FvExtrapolationThreshold => (v > 0.0 && v < 1.0, "a number in (0, 1)"),
                    Setting::FvActivationFloor => ((0.0..1.0).contains(&v), "a number in [0, 1)"),
                    Setting::MinimumFiberLengthRatio => (v > 0.0 && v < 1.0, "a number in (0, 1)"),
                    Setting::MaximumPennationDeg => {
                        (v > 0.0 && v < 90.0, "an angle in (0, 90) degrees")
                    }
                    _ => (true, ""),
                };
                if v.is_finite() && ok {
                    Ok(SettingValue::Number(v))
                } else {
                    Err(what.into())
                }
            }
        }
    }
}

impl fmt::Display for Setting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PennationChoice {
    FixedAngle,
    ConstantThickness,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TendonChoice {
    Compliant,
    Rigid,
}

/// Eq. 3 below optimal fiber length: as printed (slightly negative, down to -1/(e^k_PE - 1))
/// or zero (OpenSim's Thelen2003Muscle).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PassiveChoice {
    Zero,
    AsPrinted,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SettingValue {
    Number(f64),
    Pennation(PennationChoice),
    Tendon(TendonChoice),
    PassiveBelowOptimal(PassiveChoice),
}

impl fmt::Display for SettingValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SettingValue::Number(v) => write!(f, "{v}"),
            SettingValue::Pennation(PennationChoice::FixedAngle) => f.write_str("fixed_angle"),
            SettingValue::Pennation(PennationChoice::ConstantThickness) => {
                f.write_str("constant_thickness")
            }
            SettingValue::Tendon(TendonChoice::Compliant) => f.write_str("compliant"),
            SettingValue::Tendon(TendonChoice::Rigid) => f.write_str("rigid"),
            SettingValue::PassiveBelowOptimal(PassiveChoice::Zero) => f.write_str("zero"),
            SettingValue::PassiveBelowOptimal(PassiveChoice::AsPrinted) => {
                f.write_str("as_printed")
            }
        }
    }
}

/// What a `name=value` override (a variant's `<set>` or `--set`) refers to.
#[derive(Clone, Debug, PartialEq)]
pub enum OverrideTarget {
    Setting(Setting),
    /// A parameter of every muscle (`muscle` = None) or of one.
    Param {
        muscle: Option<String>,
        param: Param,
    },
}

/// What to say where `tendon_slack` is used as a parameter name: the absolute slack length is
/// a `<muscle>` attribute only (README, "Muscle file").
pub const TENDON_SLACK_NOTE: &str = "`tendon_slack` (m) is a `<muscle>` attribute only; \
     overrides, subject rules and variants take `tendon_slack_ratio` (L_s^T / L0)";

/// Parse an override name: `minimum_activation`, `vmax`, `gastrocnemius.tendon_slack_ratio`.
pub fn parse_override_name(name: &str) -> Result<OverrideTarget, String> {
    if let Some(s) = Setting::from_name(name) {
        return Ok(OverrideTarget::Setting(s));
    }
    if let Some(p) = Param::from_name(name) {
        return Ok(OverrideTarget::Param {
            muscle: None,
            param: p,
        });
    }
    if let Some((m, p)) = name.rsplit_once('.') {
        if let Some(param) = Param::from_name(p) {
            return Ok(OverrideTarget::Param {
                muscle: Some(m.to_string()),
                param,
            });
        }
        let note = if p == "tendon_slack" {
            format!(" ({TENDON_SLACK_NOTE})")
        } else {
            String::new()
        };
        return Err(format!("unknown parameter `{p}` in `{name}`{note}"));
    }
    Err(format!("unknown setting or parameter `{name}`"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for p in Param::ALL {
            assert_eq!(Param::from_name(p.name()), Some(p));
        }
        for s in Setting::ALL {
            assert_eq!(Setting::from_name(s.name()), Some(s));
        }
    }

    #[test]
    fn override_names() {
        assert_eq!(
            parse_override_name("gastrocnemius.tendon_slack_ratio"),
            Ok(OverrideTarget::Param {
                muscle: Some("gastrocnemius".into()),
                param: Param::TendonSlackRatio
            })
        );
        assert_eq!(
            parse_override_name("minimum_activation"),
            Ok(OverrideTarget::Setting(Setting::MinimumActivation))
        );
        assert!(parse_override_name("soleus.bogus").is_err());
        assert!(parse_override_name("bogus").is_err());
    }

    #[test]
    fn ranges() {
        assert!(Param::PennationDeg.check(90.0).is_err());
        assert!(Param::PennationDeg.check(0.0).is_ok());
        assert!(Param::F0.check(0.0).is_err());
        assert!(Param::F0.check(f64::NAN).is_err());
        assert!(Setting::MinimumActivation.parse("0").is_ok());
        assert!(Setting::PennationModel.parse("fixed").is_err());
    }
}
