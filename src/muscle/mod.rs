//! The musculotendon model of Thelen (2003), Appendix: activation dynamics (Eqs. 1-2), passive
//! and active force-length (Eqs. 3-4), tendon force-strain (Eq. 5), force-velocity (Eqs. 6-7),
//! pennation and the static fiber-tendon equilibrium; compliant and rigid tendon. Pure
//! functions of one compiled [`Muscle`]; no I/O, no allocation in [`derivative`].
//!
//! Forces are normalised by F0 and lengths by L0 inside the curves, as in the paper; every
//! public quantity says its unit. The compliant state is (a, L^M / L0): error control works
//! best on normalised states.
//!
//! # Symbols
//!
//! | paper | Rust | unit |
//! |---|---|---|
//! | u | `u` | - |
//! | a | `a` | - |
//! | tau_act, tau_deact | `tau_act`, `tau_deact` | s |
//! | F_0^M | `f0` | N |
//! | L_0^M | `l0` | m |
//! | L_s^T | `tendon_slack` | m |
//! | alpha^M (at L0) | `pennation` | rad |
//! | V_max^M | `vmax` | L0/s |
//! | L-bar^M | `lm_norm` | L0 |
//! | L^MT | `lmt` | m |
//! | eps_0^M, k^PE | `eps0_muscle`, `k_pe` | - |
//! | gamma | `gamma` | - |
//! | eps_0^T, eps_toe^T, k_toe, F_toe^T, k_lin | `eps0_tendon`, [`Muscle::toe_strain`], `k_toe`, `f_toe`, [`Muscle::k_lin`] | -, -, -, F0, F0 |
//! | A_f, F-bar_len^M | `a_f`, `flen` | - |
//! | f_l, F-bar^PE, F-bar^T, F-bar^M | [`active_force_length`], [`passive_force_length`], [`tendon_force_strain`], `active_force` | F0 |
//! | V^M / (V_max L0) | `v_norm` | - |
//!
//! # Departures from the printed equations, and why
//!
//! - **Eq. 5 constants** are derived from value and slope continuity and F^T(eps0) = 1 for any
//!   F_toe, k_toe ([`tendon_toe_constants`]); the printed 0.609 and 1.712 are rounded
//!   (0.608616, 1.711872). OpenSim uses the same closed form, hard-wired to F_toe = 0.33,
//!   k_toe = 3. A slack tendon (strain <= 0) carries nothing.
//! - **Pennation**: the Appendix only says L^T = L^MT - L^M cos(alpha). Both readings are
//!   settings: a fixed angle, or constant fiber thickness h = L0 sin(alpha0), sin(alpha) = h / L^M
//!   (OpenSim's `MuscleFixedWidthPennationModel`). Tendon and fiber velocity follow each model
//!   (dL^M cos(alpha)/dt = dL^M/dt / cos(alpha) at constant thickness).
//! - **Minimum fiber length**: L^M >= max(ratio L0, h / sin(alpha_max)) for constant thickness
//!   (ratio L0 for a fixed angle), defaults 0.01 and acos(0.1) as OpenSim (whose bound is
//!   h / sin(alpha_max) alone for a pennated muscle, 0 for an unpennated one). A fiber at the
//!   bound does not shorten further (OpenSim's `isFiberStateClamped`: state <= bound and
//!   velocity <= 0 gives velocity 0), and every evaluation uses the bounded length.
//! - **Force-velocity inverse** (Eq. 6 solved for V from the force F^M = F^T / cos(alpha) -
//!   F^PE): inside it only, activation is floored at `fv_activation_floor` (0.001; Eq. 6 is
//!   singular at a = 0 and the paper has no floor); it is extended linearly (value and slope
//!   continuous) below F^M = 0 and above `fv_extrapolation_threshold` F_len a f_l (0.95), where
//!   Eq. 7's b goes to zero. This is exactly OpenSim's `calcdlceN`; OpenSim instead clamps the
//!   activation itself at 0.01 everywhere. The forward relation [`force_velocity`] is the exact
//!   closed-form inverse of the regularised inverse; at V = 0 its lengthening slope is twice the
//!   shortening slope (Appendix).
//! - **Activation**: Eq. 2 is evaluated at the activation clamped to [a_min, 1] (a_min = 0 by
//!   default: "activation time constants use the activation itself"), the excitation is clamped
//!   to [0, 1] (as OpenSim 4.6 does: an excitation below a_min still deactivates; measured
//!   against OpenSim in `tests/it/opensim_protocol.rs`), and the numerator of Eq. 1 uses the
//!   unclamped activation so that out-of-range states are driven back; forces use the
//!   activation clamped to [a_min, 1].
//! - **Eq. 3 below L0**: as printed it is slightly negative (down to -1/(e^k_PE - 1) =
//!   -0.0068 F0); OpenSim sets it to zero, and so does the independent implementation of
//!   `tests/data/modelling_choices.md` (its static cells agree with ours to 0.01 % only with
//!   zero; with the printed curve dorsiflexion torque is 7 % higher because the antagonists'
//!   negative passive force pushes). Setting [`PassiveForceBelowOptimal`], default zero.
//! - **Guards for states an integrator may visit** (no physiological state reaches them):
//!   exponent arguments above 100 continue linearly, Eq. 4's exponent is held at >= -100, the
//!   fiber length is bounded above at 1e6 L0 and the tendon strain at 1e6; the derivative is
//!   then finite for every finite state (NaN in gives NaN out).
//! - **Static equilibrium** ([`equilibrium`]) is the fixed point of the regularised dynamics
//!   (F^M = a' f_l with a' the floored activation), so a simulation started there stays there;
//!   with a >= floor it is the literal static equilibrium. OpenSim's `computeEquilibrium` uses
//!   Newton steps and a velocity-sharing heuristic; here Brent's method on a guaranteed bracket.
//! - **Rigid tendon**: L^MT - L_s^T along the line of action gives the fiber length; the force
//!   comes from [`force_velocity`] with f_v clamped at >= 0 and the tendon force at >= 0.
//!
//! Other differences of OpenSim 4.6's `Thelen2003Muscle`: its `KshapeActive` enters f_l
//! exactly as gamma here (exp(-(L-1)^2 / KshapeActive)); its defaults FmaxTendonStrain 0.04 and
//! Flen 1.4 equal the paper's young values.

mod activation;
mod curves;
mod equilibrium;
mod model;
mod params;
mod state;
mod table;
mod velocity;

#[cfg(test)]
mod tests;

pub use activation::{activation_rate, activation_time_constant};
pub use curves::{
    active_force_length, exp_limited, passive_force_length, tendon_force_strain_with,
    tendon_stiffness_with, tendon_toe_constants, EXP_ARG_MAX,
};
pub use equilibrium::{equilibrium, equilibrium_residual};
pub use model::{tendon_force_strain, Muscle};
pub use params::{
    MuscleError, MuscleParams, MuscleSettings, PassiveForceBelowOptimal, PennationModel,
    TendonModel,
};
pub use state::{
    derivative, evaluate, rigid_fiber_length, tendon_force, MuscleEval,
    MAX_NORMALIZED_FIBER_LENGTH, MAX_TENDON_STRAIN,
};
pub use table::{
    Bound, Param, ParamInfo, ParamSet, Range, Setting, SettingInfo, SettingKind, SettingSet,
    SettingValue, TendonSlack, EQUILIBRIUM_TOLERANCE, PARAMS, SETTINGS, TENDON_SLACK_LENGTH,
};
pub use velocity::{
    fiber_velocity_from_force, force_velocity, ForceVelocityShape, MAX_FORCE_RATIO,
    MIN_ACTIVE_FORCE_LENGTH,
};
