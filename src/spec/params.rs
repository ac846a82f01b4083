//! Override names (`--set`, `--set-after`, a variant's `<set>`): a setting, a parameter of
//! every muscle, or `muscle.parameter`. The parameters and settings themselves, with their
//! units, defaults and ranges, are declared once in the muscle module ([`crate::muscle::PARAMS`],
//! [`crate::muscle::SETTINGS`]) and re-exported here.

pub use crate::muscle::{Param, Setting, SettingValue};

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

impl OverrideTarget {
    /// The name as written: `minimum_activation`, `f0`, `soleus.f0`.
    pub fn name(&self) -> String {
        match self {
            OverrideTarget::Setting(s) => s.name().to_string(),
            OverrideTarget::Param {
                muscle: None,
                param,
            } => param.name().to_string(),
            OverrideTarget::Param {
                muscle: Some(m),
                param,
            } => format!("{m}.{}", param.name()),
        }
    }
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
}
