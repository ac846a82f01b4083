//! The compiled muscle: parameters, settings and the constants derived from them once.

use super::curves::{exp_limited, tendon_stiffness_with, tendon_toe_constants, EXP_ARG_MAX};
use super::params::{
    MuscleError, MuscleParams, MuscleSettings, PassiveForceBelowOptimal, PennationModel,
};
use super::table::{Bound, Param, Range, Setting, SettingKind, TENDON_SLACK_LENGTH};
use super::velocity::ForceVelocityShape;

/// One muscle ready for evaluation: its name, parameters, settings and derived constants
/// (toe strain, k_lin, fiber thickness, minimum fiber length, ...). Built by
/// [`Muscle::new`], which validates everything; never edited afterwards (change the parameters
/// and build again).
#[derive(Clone, Debug, PartialEq)]
pub struct Muscle {
    /// Name used in every error message.
    pub name: String,
    /// Parameters (SI). Private beside the derived cache `d`, which depends on them: read
    /// them with [`Muscle::params`]; to change one, build a new muscle.
    pub(super) params: MuscleParams,
    /// Settings; read with [`Muscle::settings`].
    pub(super) settings: MuscleSettings,
    pub(super) d: Derived,
}

/// Constants that depend only on parameters and settings.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Derived {
    /// eps_toe^T (strain).
    pub eps_toe: f64,
    /// k_lin (F0 per unit strain).
    pub k_lin: f64,
    /// Normalised fiber thickness h / L0 = sin(alpha0) (constant thickness), 0 for fixed angle.
    pub thickness_norm: f64,
    /// sin of the maximum pennation.
    pub sin_max_pennation: f64,
    /// cos(alpha0) (fixed angle).
    pub cos_fixed: f64,
    /// Minimum fiber length / L0.
    pub lm_min_norm: f64,
    /// Minimum fiber length along the tendon / L0.
    pub lm_min_along_norm: f64,
    /// L0 / L_s^T.
    pub l0_over_ls: f64,
    /// Force-velocity shape (Eq. 7 constants and regularisation).
    pub fv: ForceVelocityShape,
    /// F_toe / (e^k_toe - 1) (F0).
    pub toe_scale: f64,
    /// k_toe / eps_toe (1 / strain).
    pub toe_rate: f64,
    /// 1 / (e^k_PE - 1).
    pub pe_scale: f64,
    /// k_PE / eps0_M (1 / L0).
    pub pe_rate: f64,
    /// 1 / gamma.
    pub inv_gamma: f64,
}

/// Radians per degree, as `f64::to_radians` multiplies.
const DEG: f64 = std::f64::consts::PI / 180.0;

/// Each parameter against its declared range ([`crate::muscle::PARAMS`]; the pennation's
/// degree range in radians, the slack against the `tendon_slack` length range), in declaration
/// order.
fn parameter_errors(name: &str, p: &MuscleParams) -> Vec<MuscleError> {
    let values = [
        (Param::F0, p.f0),
        (Param::L0, p.l0),
        (Param::TendonSlackRatio, p.tendon_slack),
        (Param::PennationDeg, p.pennation),
        (Param::Vmax, p.vmax),
        (Param::TauAct, p.tau_act),
        (Param::TauDeact, p.tau_deact),
        (Param::Eps0Muscle, p.eps0_muscle),
        (Param::Flen, p.flen),
        (Param::KPe, p.k_pe),
        (Param::Gamma, p.gamma),
        (Param::AF, p.a_f),
        (Param::Eps0Tendon, p.eps0_tendon),
        (Param::FToe, p.f_toe),
        (Param::KToe, p.k_toe),
    ];
    let mut errors = Vec::new();
    for (param, value) in values {
        let (field, range, unit) = match param {
            Param::PennationDeg => ("pennation", param.info().range.scaled(DEG), " rad"),
            Param::TendonSlackRatio => ("tendon_slack", TENDON_SLACK_LENGTH.range, " m"),
            _ => (param.name(), param.info().range, ""),
        };
        if !range.contains(value) {
            errors.push(MuscleError::InvalidParameter {
                muscle: name.to_string(),
                parameter: field,
                value,
                requirement: format!("{range}{unit}"),
            });
        }
    }
    errors
}

/// Each numeric setting against its declared range ([`crate::muscle::SETTINGS`]; the maximum
/// pennation in radians), the force-velocity threshold also above 1/flen, the equilibrium
/// tolerance positive.
fn setting_errors(name: &str, p: &MuscleParams, s: &MuscleSettings) -> Vec<MuscleError> {
    let declared = |x: Setting| match x.info().kind {
        SettingKind::Number { range, .. } => range,
        SettingKind::Choice { .. } => Range::ANY,
    };
    let threshold = Range {
        lower: Bound::Open(1.0 / p.flen),
        upper: Bound::Open(1.0),
    };
    let checks = [
        (
            Setting::MinimumActivation,
            "minimum_activation",
            s.minimum_activation,
        ),
        (
            Setting::FvExtrapolationThreshold,
            "fv_extrapolation_threshold",
            s.fv_extrapolation_threshold,
        ),
        (
            Setting::FvActivationFloor,
            "fv_activation_floor",
            s.fv_activation_floor,
        ),
        (
            Setting::MinimumFiberLengthRatio,
            "minimum_fiber_length_ratio",
            s.minimum_fiber_length_ratio,
        ),
        (
            Setting::MaximumPennationDeg,
            "maximum_pennation",
            s.maximum_pennation,
        ),
        (
            Setting::InitialActivation,
            "initial_activation",
            s.initial_activation,
        ),
    ];
    let mut errors = Vec::new();
    let mut push = |setting: &'static str, value: f64, requirement: String| {
        errors.push(MuscleError::InvalidSetting {
            muscle: name.to_string(),
            setting,
            value,
            requirement,
        })
    };
    for (setting, field, value) in checks {
        let range = match setting {
            Setting::MaximumPennationDeg => declared(setting).scaled(DEG),
            _ => declared(setting),
        };
        if !range.contains(value) {
            push(field, value, range.to_string());
        } else if setting == Setting::FvExtrapolationThreshold && !threshold.contains(value) {
            push(field, value, format!("{threshold} (above 1/flen)"));
        }
    }
    if !Range::POSITIVE.contains(s.equilibrium_tolerance) {
        push(
            "equilibrium_tolerance",
            s.equilibrium_tolerance,
            "> 0 (F0 units)".to_string(),
        );
    }
    errors
}

/// The constants that depend only on parameters and settings (computed once, at build).
fn derive(p: &MuscleParams, s: &MuscleSettings) -> Derived {
    let (eps_toe, k_lin) = tendon_toe_constants(p.eps0_tendon, p.f_toe, p.k_toe);
    let sin_max_pennation = s.maximum_pennation.sin();
    let (thickness_norm, lm_min_norm, lm_min_along_norm) = match s.pennation_model {
        PennationModel::ConstantThickness => {
            let h = p.pennation.sin();
            let lmin = s.minimum_fiber_length_ratio.max(h / sin_max_pennation);
            let sin_phi = (h / lmin).min(sin_max_pennation);
            (h, lmin, lmin * (1.0 - sin_phi * sin_phi).sqrt())
        }
        PennationModel::FixedAngle => {
            let lmin = s.minimum_fiber_length_ratio;
            (0.0, lmin, lmin * p.pennation.cos())
        }
    };
    Derived {
        eps_toe,
        k_lin,
        thickness_norm,
        sin_max_pennation,
        cos_fixed: p.pennation.cos(),
        lm_min_norm,
        lm_min_along_norm,
        l0_over_ls: p.l0 / p.tendon_slack,
        fv: ForceVelocityShape {
            a_f: p.a_f,
            f_len: p.flen,
            extrapolation_threshold: s.fv_extrapolation_threshold,
            activation_floor: s.fv_activation_floor,
        },
        toe_scale: p.f_toe / p.k_toe.exp_m1(),
        toe_rate: p.k_toe / eps_toe,
        pe_scale: 1.0 / p.k_pe.exp_m1(),
        pe_rate: p.k_pe / p.eps0_muscle,
        inv_gamma: 1.0 / p.gamma,
    }
}

impl Muscle {
    /// Validates `params` and `settings` (finite, in the declared ranges of
    /// [`crate::muscle::PARAMS`] and [`crate::muscle::SETTINGS`], in SI units) and derives the
    /// constants. Errors: the first of [`Muscle::check`]'s list.
    pub fn new(
        name: impl Into<String>,
        params: MuscleParams,
        settings: MuscleSettings,
    ) -> Result<Muscle, MuscleError> {
        let name = name.into();
        if let Some(e) = Muscle::check(&name, &params, &settings).into_iter().next() {
            return Err(e);
        }
        let d = derive(&params, &settings);
        Ok(Muscle {
            name,
            params,
            settings,
            d,
        })
    }

    /// Every [`MuscleError::InvalidParameter`] and [`MuscleError::InvalidSetting`] of `params`
    /// and `settings` (empty when [`Muscle::new`] accepts them), each naming the muscle, the
    /// field, the value and the requirement.
    pub fn check(name: &str, params: &MuscleParams, settings: &MuscleSettings) -> Vec<MuscleError> {
        let mut errors = parameter_errors(name, params);
        errors.extend(setting_errors(name, params, settings));
        if settings.pennation_model == PennationModel::ConstantThickness
            && params.pennation >= settings.maximum_pennation
        {
            errors.push(MuscleError::InvalidParameter {
                muscle: name.to_string(),
                parameter: "pennation",
                value: params.pennation,
                requirement: "it must be below the maximum pennation for constant thickness"
                    .to_string(),
            });
        }
        errors
    }

    /// Toe strain eps_toe^T of Eq. 5 derived from continuity (dimensionless).
    /// The parameters (SI) the muscle was built from.
    pub fn params(&self) -> &MuscleParams {
        &self.params
    }

    /// The settings the muscle was built with.
    pub fn settings(&self) -> &MuscleSettings {
        &self.settings
    }

    pub fn toe_strain(&self) -> f64 {
        self.d.eps_toe
    }

    /// Linear tendon stiffness k_lin of Eq. 5 (F0 per unit strain).
    pub fn k_lin(&self) -> f64 {
        self.d.k_lin
    }

    /// Minimum fiber length (m): max(ratio L0, h / sin(max pennation)) for constant thickness,
    /// ratio L0 for a fixed angle.
    pub fn minimum_fiber_length(&self) -> f64 {
        self.d.lm_min_norm * self.params.l0
    }

    /// Minimum normalised fiber length (L0).
    pub fn minimum_normalized_fiber_length(&self) -> f64 {
        self.d.lm_min_norm
    }

    /// Minimum fiber length projected on the line of action (m).
    pub fn minimum_fiber_length_along_tendon(&self) -> f64 {
        self.d.lm_min_along_norm * self.params.l0
    }

    /// Fiber thickness h = L0 sin(alpha0) (m) of the constant-thickness model (0 for a fixed
    /// angle).
    pub fn fiber_thickness(&self) -> f64 {
        self.d.thickness_norm * self.params.l0
    }

    /// Force-velocity shape of this muscle (for [`crate::muscle::force_velocity`] and
    /// [`crate::muscle::fiber_velocity_from_force`]).
    pub fn force_velocity_shape(&self) -> ForceVelocityShape {
        self.d.fv
    }

    /// Eq. 4 for this muscle: f_l at `lm_norm` (L0).
    #[inline]
    pub fn active_force_length(&self, lm_norm: f64) -> f64 {
        // Eq. 4 with 1/gamma precomputed (same guard as `curves::active_force_length`).
        let d = lm_norm - 1.0;
        (-(d * d * self.d.inv_gamma)).max(-EXP_ARG_MAX).exp()
    }

    /// Eq. 3 for this muscle at `lm_norm` (L0), with the below-L0 setting applied
    /// (F0 units).
    #[inline]
    pub fn passive_force(&self, lm_norm: f64) -> f64 {
        match self.settings.passive_force_below_optimal {
            PassiveForceBelowOptimal::Zero if lm_norm <= 1.0 => 0.0,
            // Eq. 3 with the constants precomputed (as `curves::passive_force_length`).
            _ => (exp_limited(self.d.pe_rate * (lm_norm - 1.0)) - 1.0) * self.d.pe_scale,
        }
    }

    /// Eq. 5 for this muscle (see [`crate::muscle::tendon_force_strain`]).
    #[inline]
    pub fn tendon_force_norm(&self, strain: f64) -> f64 {
        // Eq. 5 with the constants precomputed (as `curves::tendon_force_strain_with`).
        if strain <= 0.0 {
            0.0
        } else if strain <= self.d.eps_toe {
            self.d.toe_scale * (self.d.toe_rate * strain).exp_m1()
        } else {
            self.d.k_lin * (strain - self.d.eps_toe) + self.params.f_toe
        }
    }

    /// Slope of Eq. 5, dF^T/d eps (F0 per unit strain).
    pub fn tendon_stiffness_norm(&self, strain: f64) -> f64 {
        tendon_stiffness_with(
            strain,
            self.d.eps_toe,
            self.d.k_lin,
            self.params.f_toe,
            self.params.k_toe,
        )
    }

    /// Cosine of the pennation angle at `lm_norm` (L0, already bounded below by the minimum):
    /// sqrt(1 - (h / L_M)^2) capped at the maximum pennation (constant thickness), cos(alpha0)
    /// (fixed angle).
    #[inline]
    pub(crate) fn cos_pennation(&self, lm_norm: f64) -> f64 {
        match self.settings.pennation_model {
            PennationModel::FixedAngle => self.d.cos_fixed,
            PennationModel::ConstantThickness => {
                let s = (self.d.thickness_norm / lm_norm).min(self.d.sin_max_pennation);
                (1.0 - s * s).sqrt()
            }
        }
    }
}

/// Eq. 5, tendon force-strain, with the toe constants derived from continuity (see
/// [`crate::muscle::tendon_toe_constants`]).
///
/// Inputs: the muscle (eps0_T, F_toe, k_toe), `strain` = L^T / L_s^T - 1 (dimensionless).
/// Output: F^T / F0 (dimensionless): 0 for strain <= 0 (slack), exponential toe up to eps_toe
/// (F_toe there), linear above (1 at eps0_T), unbounded linear beyond.
#[inline]
pub fn tendon_force_strain(m: &Muscle, strain: f64) -> f64 {
    m.tendon_force_norm(strain)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> MuscleParams {
        MuscleParams::young_adult(3150.0, 0.030, 8.8 * 0.030, 25f64.to_radians())
    }

    #[test]
    fn rejects_bad_parameters_with_named_field() {
        let mut p = params();
        p.flen = 0.9;
        let e = Muscle::new("soleus", p, MuscleSettings::default()).unwrap_err();
        let text = e.to_string();
        assert!(text.contains("soleus") && text.contains("flen"), "{text}");
        let mut p = params();
        p.l0 = f64::NAN;
        assert!(matches!(
            Muscle::new("x", p, MuscleSettings::default()),
            Err(MuscleError::InvalidParameter {
                parameter: "l0",
                ..
            })
        ));
        let s = MuscleSettings {
            fv_extrapolation_threshold: 1.0,
            ..MuscleSettings::default()
        };
        assert!(matches!(
            Muscle::new("x", params(), s),
            Err(MuscleError::InvalidSetting {
                setting: "fv_extrapolation_threshold",
                ..
            })
        ));
        let mut p = params();
        p.pennation = 1.5;
        assert!(Muscle::new("x", p, MuscleSettings::default()).is_err());
    }

    #[test]
    fn minimum_fiber_length_constant_thickness() {
        let m = Muscle::new("soleus", params(), MuscleSettings::default()).unwrap();
        let h = 25f64.to_radians().sin();
        let expected = h / (1.0 - 0.01f64).sqrt(); // sin(acos 0.1) = sqrt(0.99)
        assert!((m.minimum_normalized_fiber_length() - expected).abs() < 1e-15);
        // at the bound the pennation is the maximum one: cos = 0.1
        assert!((m.cos_pennation(expected) - 0.1).abs() < 1e-12);
        assert!(
            (m.minimum_fiber_length_along_tendon() / m.params.l0 - 0.1 * expected).abs() < 1e-12
        );
        // unpennated muscle: 1 % of L0
        let mut p = params();
        p.pennation = 0.0;
        let m = Muscle::new("flat", p, MuscleSettings::default()).unwrap();
        assert_eq!(m.minimum_normalized_fiber_length(), 0.01);
        assert_eq!(m.cos_pennation(0.5), 1.0);
    }

    #[test]
    fn precomputed_curves_equal_the_public_functions() {
        use crate::muscle::curves::{
            active_force_length, passive_force_length, tendon_force_strain_with,
        };
        let settings = MuscleSettings {
            passive_force_below_optimal: PassiveForceBelowOptimal::AsPrinted,
            ..MuscleSettings::default()
        };
        let m = Muscle::new("soleus", params(), settings).unwrap();
        let zero = Muscle::new("soleus", params(), MuscleSettings::default()).unwrap();
        let p = &m.params;
        for i in 0..=300 {
            let l = 0.01 * i as f64;
            let fl = active_force_length(l, p.gamma);
            assert!((m.active_force_length(l) - fl).abs() <= 1e-13 * fl);
            let fp = passive_force_length(l, p.eps0_muscle, p.k_pe);
            assert!((m.passive_force(l) - fp).abs() <= 1e-14 * fp.abs().max(1e-3));
            // The default (zero below L0, as OpenSim).
            assert_eq!(
                zero.passive_force(l),
                if l < 1.0 { 0.0 } else { m.passive_force(l) }
            );
            let e = -0.01 + 0.0003 * i as f64;
            let ft = tendon_force_strain_with(e, m.toe_strain(), m.k_lin(), p.f_toe, p.k_toe);
            assert!((m.tendon_force_norm(e) - ft).abs() <= 1e-14 * ft.max(1e-3));
        }
    }

    #[test]
    fn tendon_at_eps0_is_f0() {
        let m = Muscle::new("soleus", params(), MuscleSettings::default()).unwrap();
        assert!((tendon_force_strain(&m, 0.04) - 1.0).abs() < 1e-12);
        assert!((m.toe_strain() / 0.04 - 0.608616).abs() < 5e-7);
        assert!((m.k_lin() * 0.04 - 1.711872).abs() < 5e-7);
    }
}
