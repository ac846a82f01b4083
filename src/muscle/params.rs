//! Parameters, settings, the compiled [`Muscle`] and its error type.

use std::fmt;

use super::table::{Param, SettingSet};

/// How the pennation angle follows the fiber length.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PennationModel {
    /// The angle stays at its value at L0 (the Appendix's L_T = L_MT - L_M cos(alpha) read
    /// literally, with alpha constant).
    FixedAngle,
    /// Constant fiber thickness h = L0 sin(alpha0): sin(alpha) = h / L_M (OpenSim's
    /// `MuscleFixedWidthPennationModel`).
    ConstantThickness,
}

/// Tendon model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TendonModel {
    /// Elastic tendon of Eq. 5; the state is (activation, normalised fiber length).
    Compliant,
    /// Inextensible tendon of length L_s^T; the state is activation only, the fiber length
    /// follows the path and the force comes from the forward force-velocity relation.
    Rigid,
}

/// What Eq. 3 gives below the optimal fiber length.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PassiveForceBelowOptimal {
    /// Eq. 3 as printed: slightly negative below L0 (down to -1/(e^k_PE - 1), about -0.0068 for
    /// k_PE = 5).
    AsPrinted,
    /// Zero below L0 (OpenSim's `calcfpe`).
    Zero,
}

/// Resolved parameters of one muscle, SI (s, m, N, rad). Plain data.
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleParams {
    /// F_0^M, maximum isometric force (N), > 0.
    pub f0: f64,
    /// L_0^M, optimal fiber length (m), > 0.
    pub l0: f64,
    /// L_s^T, tendon slack length (m), > 0.
    pub tendon_slack: f64,
    /// alpha^M, pennation angle at L0 (rad), in [0, pi/2) (and below the maximum pennation
    /// for constant thickness).
    pub pennation: f64,
    /// V_max^M, maximum contraction velocity (L0/s), > 0.
    pub vmax: f64,
    /// tau_act, activation time constant of Eq. 2 (s), > 0.
    pub tau_act: f64,
    /// tau_deact, deactivation time constant of Eq. 2 (s), > 0.
    pub tau_deact: f64,
    /// epsilon_0^M, passive muscle strain at F0 (Eq. 3, dimensionless), > 0.
    pub eps0_muscle: f64,
    /// F_len^M, maximum normalised lengthening force (Eq. 7, dimensionless), > 1.
    pub flen: f64,
    /// k^PE, passive exponential shape factor (Eq. 3, dimensionless), > 0.
    pub k_pe: f64,
    /// gamma, active force-length shape factor (Eq. 4, dimensionless), > 0.
    pub gamma: f64,
    /// A_f, force-velocity shape factor (Eq. 7, dimensionless), > 0.
    pub a_f: f64,
    /// epsilon_0^T, tendon strain at F0 (Eq. 5, dimensionless), > 0.
    pub eps0_tendon: f64,
    /// F_toe^T, normalised tendon force at the end of the toe region (Eq. 5), in (0, 1).
    pub f_toe: f64,
    /// k_toe, toe exponential shape factor (Eq. 5, dimensionless), > 0.
    pub k_toe: f64,
}

impl MuscleParams {
    /// Young-adult parameters of the paper (Table 1 young, Appendix constants) for a muscle of
    /// Table 2: `f0` (N), `l0` (m), `tendon_slack` (m), `pennation` (rad).
    /// Vmax 10 L0/s, tau_act 15 ms, tau_deact 50 ms, eps0M 0.6, Flen 1.4, k_PE 5, gamma 0.45,
    /// A_f 0.25, eps0T 0.04, F_toe 0.33, k_toe 3: the `young_adult` column of
    /// [`crate::muscle::PARAMS`].
    pub fn young_adult(f0: f64, l0: f64, tendon_slack: f64, pennation: f64) -> Self {
        let young = |p: Param| p.info().young_adult.unwrap_or(f64::NAN);
        MuscleParams {
            f0,
            l0,
            tendon_slack,
            pennation,
            vmax: young(Param::Vmax),
            tau_act: young(Param::TauAct),
            tau_deact: young(Param::TauDeact),
            eps0_muscle: young(Param::Eps0Muscle),
            flen: young(Param::Flen),
            k_pe: young(Param::KPe),
            gamma: young(Param::Gamma),
            a_f: young(Param::AF),
            eps0_tendon: young(Param::Eps0Tendon),
            f_toe: young(Param::FToe),
            k_toe: young(Param::KToe),
        }
    }

    /// Old-adult parameters (Table 1 old): as [`MuscleParams::young_adult`] but tau_deact 60 ms,
    /// Vmax 8 L0/s, eps0M 0.5, Flen 1.8. `f0` is taken as given (the paper's 30 % loss is the
    /// caller's: pass 0.7 x the young value).
    pub fn old_adult(f0: f64, l0: f64, tendon_slack: f64, pennation: f64) -> Self {
        MuscleParams {
            tau_deact: 0.060,
            vmax: 8.0,
            eps0_muscle: 0.5,
            flen: 1.8,
            ..MuscleParams::young_adult(f0, l0, tendon_slack, pennation)
        }
    }
}

/// Modelling settings. `Default` is the independent implementation's choice set of
/// `modelling_choices.md` ("Regularisation used in both"); [`MuscleSettings::opensim`] is
/// OpenSim 4.6's `Thelen2003Muscle`.
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleSettings {
    /// Lower clamp of activation and excitation (dimensionless), in [0, 1). Default 0.
    pub minimum_activation: f64,
    /// Pennation model. Default constant thickness.
    pub pennation_model: PennationModel,
    /// Tendon model. Default compliant.
    pub tendon_model: TendonModel,
    /// The force-velocity inverse is extended linearly above this fraction of
    /// F_len a f_l (dimensionless), in (1/F_len, 1). Default 0.95.
    pub fv_extrapolation_threshold: f64,
    /// Activation floor used only inside the force-velocity inverse (dimensionless), in (0, 1].
    /// Default 0.001.
    pub fv_activation_floor: f64,
    /// Lower bound of the fiber length as a fraction of L0, in (0, 1). Default 0.01.
    pub minimum_fiber_length_ratio: f64,
    /// Maximum pennation angle (rad), in (0, pi/2); with constant thickness it bounds the fiber
    /// length below at h / sin(max). Default acos(0.1) (84.26 deg).
    pub maximum_pennation: f64,
    /// Eq. 3 below L0. Default zero (as OpenSim and the independent implementation).
    pub passive_force_below_optimal: PassiveForceBelowOptimal,
    /// Activation at t = 0 where the caller gives none (dimensionless), in [0, 1]; the state
    /// starts at max(this, `minimum_activation`). Default 0 (the minimum); OpenSim's
    /// `default_activation` (0.05) maps onto it.
    pub initial_activation: f64,
    /// Largest accepted |residual| of [`crate::muscle::equilibrium`] (normalised force, F0
    /// units), > 0. Default 1e-10.
    pub equilibrium_tolerance: f64,
}

impl Default for MuscleSettings {
    /// The declared defaults of [`crate::muscle::SETTINGS`] (maximum pennation acos(0.1)).
    fn default() -> Self {
        SettingSet::default().to_settings()
    }
}

impl MuscleSettings {
    /// The activation a run starts from where the caller gives none (dimensionless): the
    /// file's `initial_activation` raised to `minimum_activation`, the floor every activation
    /// is clamped to. The one owner of that rule: the simulator starts here, and export writes
    /// it as OpenSim's `default_activation` (OpenSim integrates its activation state from the
    /// value as written and only clamps what it reports, so a `default_activation` below the
    /// floor would start OpenSim's run lower than ours).
    pub fn starting_activation(&self) -> f64 {
        self.initial_activation.max(self.minimum_activation)
    }

    /// OpenSim 4.6 `Thelen2003Muscle` defaults: minimum activation 0.01 (activation clamped to
    /// [0.01, 1], excitation to [0, 1]), constant thickness, compliant tendon,
    /// fv extrapolation above 0.95 F_len a f_l, maximum pennation acos(0.1), passive force zero
    /// below L0. OpenSim has no separate fv activation floor (the 0.01 clamp is above any floor
    /// below it); the floor kept here (0.001) is then never active.
    pub fn opensim() -> Self {
        MuscleSettings {
            minimum_activation: 0.01,
            passive_force_below_optimal: PassiveForceBelowOptimal::Zero,
            ..MuscleSettings::default()
        }
    }
}

/// Errors of this module. `Display` names the muscle and the offending value or state.
#[derive(Clone, Debug, PartialEq)]
pub enum MuscleError {
    /// A parameter is not finite or outside its range.
    InvalidParameter {
        /// Muscle name.
        muscle: String,
        /// Field name of [`MuscleParams`].
        parameter: &'static str,
        /// Value given.
        value: f64,
        /// What the value must satisfy.
        requirement: String,
    },
    /// A setting is not finite or outside its range.
    InvalidSetting {
        /// Muscle name.
        muscle: String,
        /// Field name of [`MuscleSettings`].
        setting: &'static str,
        /// Value given.
        value: f64,
        /// What the value must satisfy.
        requirement: String,
    },
    /// Activation or musculotendon length given to the equilibrium is not finite.
    NonFiniteState {
        /// Muscle name.
        muscle: String,
        /// Activation given (dimensionless).
        activation: f64,
        /// Musculotendon length given (m).
        musculotendon_length: f64,
    },
    /// The fiber-tendon equilibrium root finder did not reach the tolerance.
    EquilibriumNotConverged {
        /// Muscle name.
        muscle: String,
        /// Activation (dimensionless).
        activation: f64,
        /// Musculotendon length (m).
        musculotendon_length: f64,
        /// Last bracket, normalised fiber length (L0).
        bracket: (f64, f64),
        /// Best normalised fiber length found (L0).
        fiber_length: f64,
        /// Residual there (F0 units).
        residual: f64,
        /// Iterations used.
        iterations: usize,
    },
}

impl fmt::Display for MuscleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MuscleError::InvalidParameter {
                muscle,
                parameter,
                value,
                requirement,
            } => write!(
                f,
                "muscle `{muscle}`: parameter {parameter} = {value} is invalid: {requirement}"
            ),
            MuscleError::InvalidSetting {
                muscle,
                setting,
                value,
                requirement,
            } => write!(
                f,
                "muscle `{muscle}`: setting {setting} = {value} is invalid: {requirement}"
            ),
            MuscleError::NonFiniteState {
                muscle,
                activation,
                musculotendon_length,
            } => write!(
                f,
                "muscle `{muscle}`: equilibrium needs a finite state, got activation {activation}, \
                 musculotendon length {musculotendon_length} m"
            ),
            MuscleError::EquilibriumNotConverged {
                muscle,
                activation,
                musculotendon_length,
                bracket,
                fiber_length,
                residual,
                iterations,
            } => write!(
                f,
                "muscle `{muscle}`: fiber-tendon equilibrium did not converge at activation \
                 {activation}, musculotendon length {musculotendon_length} m: after {iterations} \
                 iterations the normalised fiber length {fiber_length} (bracket [{}, {}]) leaves \
                 a residual of {residual} F0",
                bracket.0, bracket.1
            ),
        }
    }
}

impl std::error::Error for MuscleError {}
