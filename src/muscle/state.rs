//! Evaluation of one muscle state: the contraction dynamics of the Appendix (Eqs. 3-7 with the
//! pennation model), for the compliant and the rigid tendon, and the state derivative.

use super::activation::activation_rate;
use super::model::Muscle;
use super::params::{PennationModel, TendonModel};
use super::velocity::{fiber_velocity_from_force, force_velocity};

/// Upper bound of the normalised fiber length used in any evaluation (L0). Only guards absurd
/// states of rejected integrator steps; no physiological state comes near.
pub const MAX_NORMALIZED_FIBER_LENGTH: f64 = 1e6;

/// Upper bound of the tendon strain used in any evaluation (dimensionless); a guard like
/// [`MAX_NORMALIZED_FIBER_LENGTH`].
pub const MAX_TENDON_STRAIN: f64 = 1e6;

/// Everything an output row needs about one muscle at one instant. SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MuscleEval {
    /// Activation used for the forces: the state clamped to [a_min, 1] (dimensionless).
    pub activation: f64,
    /// Fiber length L^M (m), bounded below by the minimum fiber length.
    pub fiber_length: f64,
    /// L^M / L0 (dimensionless).
    pub normalized_fiber_length: f64,
    /// Pennation angle alpha (rad).
    pub pennation: f64,
    /// Tendon length L^T = L^MT - L^M cos(alpha) (m).
    pub tendon_length: f64,
    /// Tendon strain L^T / L_s^T - 1 (dimensionless); <= 0 when slack.
    pub tendon_strain: f64,
    /// Fiber velocity dL^M/dt (m/s, negative = shortening); 0 when held at the lower bound.
    pub fiber_velocity: f64,
    /// d(L^M / L0)/dt (1/s): the derivative of the compliant state.
    pub normalized_fiber_velocity: f64,
    /// Tendon velocity dL^T/dt (m/s) given the musculotendon velocity passed to
    /// [`evaluate`].
    pub tendon_velocity: f64,
    /// Tendon force F^T F0 (N), >= 0: the force the musculotendon unit applies to its path.
    pub tendon_force: f64,
    /// Active fiber force a f_l f_v F0 (N).
    pub active_fiber_force: f64,
    /// Passive fiber force F^PE F0 (N).
    pub passive_fiber_force: f64,
    /// Active force-length multiplier f_l (Eq. 4).
    pub active_force_length: f64,
    /// Force-velocity multiplier f_v (dimensionless, 1 at zero velocity).
    pub force_velocity: f64,
    /// The fiber is at its minimum length and held there (it would shorten further).
    pub fiber_at_lower_bound: bool,
    /// The tendon is slack (strain <= 0, no force).
    pub tendon_slack: bool,
}

/// Tendon strain eps = L^T / L_s^T - 1 with L^T = L^MT - L^M cos(alpha) (Appendix), from the
/// normalised fiber length `lm` (L0), the pennation cosine `cos` and the musculotendon length
/// `lmt` (m); dimensionless, bounded above by [`MAX_TENDON_STRAIN`]. The one place of this
/// formula (the compliant state, [`tendon_force`] and the equilibrium use it).
#[inline]
pub(crate) fn tendon_strain(m: &Muscle, lm: f64, cos: f64, lmt: f64) -> f64 {
    (lmt / m.params.tendon_slack - lm * cos * m.d.l0_over_ls - 1.0).min(MAX_TENDON_STRAIN)
}

/// (L^MT - L_s^T) / L0: the fiber's projection on the line of action when the tendon is at its
/// slack length (normalised; the rigid tendon's fiber, the compliant equilibrium's bracket).
#[inline]
pub(crate) fn along_taut(m: &Muscle, lmt: f64) -> f64 {
    (lmt - m.params.tendon_slack) / m.params.l0
}

/// Intermediate quantities of the compliant-tendon state, shared by [`derivative`] and
/// [`evaluate`] (all normalised).
struct CompliantCore {
    a: f64,
    lm: f64,
    cos: f64,
    strain: f64,
    fse: f64,
    fal: f64,
    fpe: f64,
    fm: f64,
    v_norm: f64,
    clamped: bool,
}

#[inline(always)]
fn compliant_core(m: &Muscle, a: f64, lm_norm: f64, lmt: f64) -> CompliantCore {
    let d = &m.d;
    let a_c = a.clamp(m.settings.minimum_activation, 1.0);
    let at_bound = lm_norm <= d.lm_min_norm;
    let lm = lm_norm.clamp(d.lm_min_norm, MAX_NORMALIZED_FIBER_LENGTH);
    let cos = m.cos_pennation(lm);
    let strain = tendon_strain(m, lm, cos, lmt);
    let fse = m.tendon_force_norm(strain);
    let fal = m.active_force_length(lm);
    let fpe = m.passive_force(lm);
    // Force balance along the tendon: the active fiber force the tendon demands.
    let fm = fse / cos - fpe;
    let v = fiber_velocity_from_force(fm, a_c, fal, &d.fv);
    // A fiber at its bound does not shorten further.
    let clamped = at_bound && v <= 0.0;
    CompliantCore {
        a: a_c,
        lm,
        cos,
        strain,
        fse,
        fal,
        fpe,
        fm,
        v_norm: if clamped { 0.0 } else { v },
        clamped,
    }
}

/// Tendon force (N) of a compliant-tendon muscle at normalised fiber length `lm_norm` and
/// musculotendon length `lmt` (m): Eq. 5 at L^T = L^MT - L^M cos(alpha), the same value as
/// [`evaluate`]'s `tendon_force`, without the force-velocity inverse. Rigid tendon: the force at
/// activation `a` with the fiber isometric (f_v = 1), use [`evaluate`] for moving paths.
#[inline]
pub fn tendon_force(m: &Muscle, a: f64, lm_norm: f64, lmt: f64) -> f64 {
    match m.settings.tendon_model {
        TendonModel::Compliant => {
            let d = &m.d;
            let lm = lm_norm.clamp(d.lm_min_norm, MAX_NORMALIZED_FIBER_LENGTH);
            let cos = m.cos_pennation(lm);
            let strain = tendon_strain(m, lm, cos, lmt);
            m.tendon_force_norm(strain) * m.params.f0
        }
        TendonModel::Rigid => evaluate(m, a, lm_norm, lmt, 0.0).tendon_force,
    }
}

/// State derivative (da/dt (1/s), d(L^M/L0)/dt (1/s)) of Eqs. 1 and 6 at excitation `u`,
/// activation `a`, normalised fiber length `lm_norm` (L0) and musculotendon length `lmt` (m).
///
/// Compliant tendon: the tendon force from Eq. 5 at L^T = L^MT - L^M cos(alpha), the active
/// fiber force F^T / cos(alpha) - F^PE, the fiber velocity from the regularised inverse of
/// Eqs. 6-7. The fiber length is bounded to [minimum, 1e6] L0 and a fiber at its minimum does
/// not shorten. Rigid tendon: the second component is 0 (the fiber length is not a state).
///
/// Finite for every finite input; NaN inputs give NaN. Allocates nothing.
#[inline]
pub fn derivative(m: &Muscle, u: f64, a: f64, lm_norm: f64, lmt: f64) -> (f64, f64) {
    let da = activation_rate(m, u, a);
    match m.settings.tendon_model {
        TendonModel::Rigid => (da, 0.0),
        TendonModel::Compliant => {
            let c = compliant_core(m, a, lm_norm, lmt);
            (da, c.v_norm * m.params.vmax)
        }
    }
}

/// Fiber length (m) of the rigid-tendon model at musculotendon length `lmt` (m): the fiber
/// takes up L^MT - L_s^T along the line of action, L^M = sqrt((L^MT - L_s^T)^2 + h^2) (constant
/// thickness) or (L^MT - L_s^T) / cos(alpha0) (fixed angle), bounded below by the minimum fiber
/// length (then the tendon is slack). Also valid as a geometric guess for a compliant muscle.
pub fn rigid_fiber_length(m: &Muscle, lmt: f64) -> f64 {
    m.params.l0 * fiber_length_for_along(m, along_taut(m, lmt))
}

/// Normalised fiber length whose projection on the line of action is `along_norm` (L0),
/// bounded below by the minimum.
pub(crate) fn fiber_length_for_along(m: &Muscle, along_norm: f64) -> f64 {
    if along_norm <= m.d.lm_min_along_norm {
        return m.d.lm_min_norm;
    }
    let lm = match m.settings.pennation_model {
        PennationModel::ConstantThickness => along_norm.hypot(m.d.thickness_norm),
        PennationModel::FixedAngle => along_norm / m.d.cos_fixed,
    };
    lm.max(m.d.lm_min_norm)
}

/// Evaluates one state: activation `a`, normalised fiber length `lm_norm` (L0; ignored by the
/// rigid tendon), musculotendon length `lmt` (m) and lengthening speed `vmt` (m/s).
///
/// Compliant: as [`derivative`]; `vmt` only gives the tendon velocity. When the fiber is held at
/// its bound the active force reported is the isometric a f_l F0 (f_v = 1) and the bound carries
/// the rest of the balance. Rigid: the fiber length from [`rigid_fiber_length`], its velocity
/// from `vmt` (dL^M/dt = cos(alpha) dL^MT/dt for constant thickness, dL^MT/dt / cos(alpha0) for
/// a fixed angle, 0 at the bound), the active force a f_l f_v F0 with the forward relation
/// [`force_velocity`] clamped at f_v >= 0, and the tendon force (a f_l f_v + F^PE) F0 cos(alpha)
/// clamped at >= 0 (0 when the path is shorter than the tendon plus the shortest fiber).
pub fn evaluate(m: &Muscle, a: f64, lm_norm: f64, lmt: f64, vmt: f64) -> MuscleEval {
    match m.settings.tendon_model {
        TendonModel::Compliant => evaluate_compliant(m, a, lm_norm, lmt, vmt),
        TendonModel::Rigid => evaluate_rigid(m, a, lmt, vmt),
    }
}

fn pennation_angle(m: &Muscle, cos: f64) -> f64 {
    match m.settings.pennation_model {
        PennationModel::FixedAngle => m.params.pennation,
        PennationModel::ConstantThickness => cos.clamp(-1.0, 1.0).acos(),
    }
}

/// Fiber velocity along the line of action for a fiber velocity `vm` (any unit).
fn along_velocity(m: &Muscle, vm: f64, cos: f64) -> f64 {
    match m.settings.pennation_model {
        PennationModel::ConstantThickness => vm / cos,
        PennationModel::FixedAngle => vm * cos,
    }
}

fn evaluate_compliant(m: &Muscle, a: f64, lm_norm: f64, lmt: f64, vmt: f64) -> MuscleEval {
    let p = &m.params;
    let c = compliant_core(m, a, lm_norm, lmt);
    let vm = c.v_norm * p.vmax * p.l0;
    let (active_norm, fv) = if c.clamped {
        (c.a * c.fal, 1.0)
    } else {
        let a_eff = c.a.max(m.settings.fv_activation_floor);
        (c.fm, c.fm / (a_eff * c.fal))
    };
    MuscleEval {
        activation: c.a,
        fiber_length: c.lm * p.l0,
        normalized_fiber_length: c.lm,
        pennation: pennation_angle(m, c.cos),
        tendon_length: lmt - c.lm * p.l0 * c.cos,
        tendon_strain: c.strain,
        fiber_velocity: vm,
        normalized_fiber_velocity: c.v_norm * p.vmax,
        tendon_velocity: vmt - along_velocity(m, vm, c.cos),
        tendon_force: c.fse * p.f0,
        active_fiber_force: active_norm * p.f0,
        passive_fiber_force: c.fpe * p.f0,
        active_force_length: c.fal,
        force_velocity: fv,
        fiber_at_lower_bound: c.clamped,
        tendon_slack: c.strain <= 0.0,
    }
}

fn evaluate_rigid(m: &Muscle, a: f64, lmt: f64, vmt: f64) -> MuscleEval {
    let p = &m.params;
    let d = &m.d;
    let a_c = a.clamp(m.settings.minimum_activation, 1.0);
    let along = along_taut(m, lmt);
    let slack = along <= d.lm_min_along_norm;
    let lm = fiber_length_for_along(m, along).min(MAX_NORMALIZED_FIBER_LENGTH);
    let cos = m.cos_pennation(lm);
    let vm = if slack {
        0.0
    } else {
        match m.settings.pennation_model {
            PennationModel::ConstantThickness => vmt * cos,
            PennationModel::FixedAngle => vmt / cos,
        }
    };
    let v_norm = vm / (p.vmax * p.l0);
    let fal = m.active_force_length(lm);
    let fpe = m.passive_force(lm);
    let fv = force_velocity(v_norm, a_c, &d.fv).max(0.0);
    let active = a_c * fal * fv;
    let tendon = if slack {
        0.0
    } else {
        ((active + fpe) * cos).max(0.0)
    };
    MuscleEval {
        activation: a_c,
        fiber_length: lm * p.l0,
        normalized_fiber_length: lm,
        pennation: pennation_angle(m, cos),
        tendon_length: lmt - lm * p.l0 * cos,
        tendon_strain: if slack {
            (lmt - lm * p.l0 * cos) / p.tendon_slack - 1.0
        } else {
            0.0
        },
        fiber_velocity: vm,
        normalized_fiber_velocity: vm / p.l0,
        tendon_velocity: if slack { vmt } else { 0.0 },
        tendon_force: tendon * p.f0,
        active_fiber_force: active * p.f0,
        passive_fiber_force: fpe * p.f0,
        active_force_length: fal,
        force_velocity: fv,
        fiber_at_lower_bound: slack,
        tendon_slack: slack,
    }
}
