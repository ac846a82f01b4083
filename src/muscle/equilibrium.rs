//! Static fiber-tendon equilibrium (fiber velocity zero) by a bracketing root finder.

use super::model::Muscle;
use super::params::{MuscleError, TendonModel};
use super::state::{along_taut, fiber_length_for_along, tendon_strain};

/// Most iterations of the root finder (Brent's method; bisection alone needs about 60 on the
/// initial bracket at double precision).
const MAX_ITERATIONS: usize = 300;

/// Force balance along the tendon at zero fiber velocity (F0 units):
/// r = F^T(eps) - cos(alpha) (a' f_l + F^PE), with a' = max(a clamped to [a_min, 1], fv floor),
/// at `lm_norm` bounded below by the minimum fiber length. Zero velocity of the regularised
/// inverse means exactly F^M = a' f_l, so a root is a fixed point of [`crate::muscle::derivative`].
#[inline]
fn balance(m: &Muscle, a_eff: f64, lm_norm: f64, lmt: f64) -> f64 {
    let lm = lm_norm.max(m.d.lm_min_norm);
    let cos = m.cos_pennation(lm);
    let strain = tendon_strain(m, lm, cos, lmt);
    m.tendon_force_norm(strain) - cos * (a_eff * m.active_force_length(lm) + m.passive_force(lm))
}

fn effective_activation(m: &Muscle, a: f64) -> f64 {
    a.clamp(m.settings.minimum_activation, 1.0)
        .max(m.settings.fv_activation_floor)
}

/// Residual of the static equilibrium at a candidate state (F0 units), zero exactly at the
/// states [`equilibrium`] returns.
///
/// Compliant: r = F^T - cos(alpha)(a' f_l + F^PE) (a' as in the module doc: the activation
/// clamped to [a_min, 1] and floored at the fv activation floor); at the minimum fiber length
/// only a positive r (tendon pulling harder than the fiber at the bound) counts, since a fiber
/// at its bound is held there when it would shorten. Rigid: lm_norm minus the rigid-tendon fiber
/// length in L0.
pub fn equilibrium_residual(m: &Muscle, a: f64, lm_norm: f64, lmt: f64) -> f64 {
    match m.settings.tendon_model {
        TendonModel::Rigid => lm_norm - fiber_length_for_along(m, along_taut(m, lmt)),
        TendonModel::Compliant => {
            let r = balance(m, effective_activation(m, a), lm_norm, lmt);
            if lm_norm <= m.d.lm_min_norm {
                r.max(0.0)
            } else {
                r
            }
        }
    }
}

/// Static fiber-tendon equilibrium: the normalised fiber length (L0) at which the fiber
/// velocity is zero for activation `a` and musculotendon length `lmt` (m).
///
/// Compliant tendon: with r(L) of [`equilibrium_residual`], r > 0 means the tendon pulls
/// harder than the isometric fiber, which then lengthens.
/// - If r(L_min) <= 0 the fiber sits at its minimum length (this covers the slack tendon:
///   L^MT shorter than L_s^T plus the shortest fiber along the line; the tendon carries
///   nothing).
/// - Otherwise r < 0 at L = max(L_taut, 1), where L_taut is the fiber length that makes the
///   tendon exactly slack (there F^T = 0 and a' f_l + F^PE > 0), and Brent's method finds the
///   root in between to the tolerance of the settings. With Eq. 3 as printed and a' tiny this
///   can be a slack-tendon state with the fiber near L0 (the negative passive force balances
///   a' f_l): the tendon then carries nothing either.
///
/// Rigid tendon: [`crate::muscle::rigid_fiber_length`] / L0.
///
/// Errors: [`MuscleError::NonFiniteState`] for a non-finite input,
/// [`MuscleError::EquilibriumNotConverged`] (muscle, activation, length, bracket, residual) if
/// the root finder fails, which a continuous residual does not allow.
pub fn equilibrium(m: &Muscle, a: f64, lmt: f64) -> Result<f64, MuscleError> {
    if !a.is_finite() || !lmt.is_finite() {
        return Err(MuscleError::NonFiniteState {
            muscle: m.name.clone(),
            activation: a,
            musculotendon_length: lmt,
        });
    }
    if m.settings.tendon_model == TendonModel::Rigid {
        return Ok(fiber_length_for_along(m, along_taut(m, lmt)));
    }
    let a_eff = effective_activation(m, a);
    let f = |l: f64| balance(m, a_eff, l, lmt);
    let lo = m.d.lm_min_norm;
    let f_lo = f(lo);
    if f_lo <= 0.0 {
        return Ok(lo);
    }
    let taut = fiber_length_for_along(m, along_taut(m, lmt));
    let mut hi = taut.max(1.0).max(lo) * (1.0 + 1e-12);
    let mut f_hi = f(hi);
    let mut grow = 0;
    while f_hi >= 0.0 && grow < 64 {
        hi *= 2.0;
        f_hi = f(hi);
        grow += 1;
    }
    let fail = |x: f64, fx: f64, bracket: (f64, f64), iterations: usize| {
        MuscleError::EquilibriumNotConverged {
            muscle: m.name.clone(),
            activation: a,
            musculotendon_length: lmt,
            bracket,
            fiber_length: x,
            residual: fx,
            iterations,
        }
    };
    if f_hi.is_nan() || f_hi >= 0.0 {
        return Err(fail(hi, f_hi, (lo, hi), 0));
    }
    let root = brent(f, (lo, f_lo), (hi, f_hi));
    if root.residual.abs() <= m.settings.equilibrium_tolerance {
        Ok(root.x)
    } else {
        Err(fail(root.x, root.residual, root.bracket, root.iterations))
    }
}

struct Root {
    x: f64,
    residual: f64,
    bracket: (f64, f64),
    iterations: usize,
}

/// Brent's method (inverse quadratic interpolation, secant and bisection with Brent's
/// safeguards) on a bracket with f(a) f(b) < 0. Stops when f is exactly zero, below 1e-15, or
/// the bracket is at machine resolution.
fn brent<F: Fn(f64) -> f64>(
    f: F,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
) -> Root {
    let mut c = a;
    let mut fc = fa;
    let mut d = b - a;
    let mut e = d;
    let mut iterations = 0;
    while iterations < MAX_ITERATIONS {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 1e-16;
        let half = 0.5 * (c - b);
        if half.abs() <= tol || fb.abs() <= 1e-15 {
            break;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * half * s, 1.0 - s)
            } else {
                let q = fa / fc;
                let r = fb / fc;
                (
                    s * (2.0 * half * q * (q - r) - (b - a) * (r - 1.0)),
                    (q - 1.0) * (r - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * half * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = half;
                e = d;
            }
        } else {
            d = half;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(half) };
        fb = f(b);
        iterations += 1;
    }
    Root {
        x: b,
        residual: fb,
        bracket: (b.min(c), b.max(c)),
        iterations,
    }
}
