//! Force-velocity relation: Eqs. 6 and 7 of the Appendix, inverse (fiber velocity from force)
//! and forward (force from fiber velocity), with the regularisation of the module doc.

/// Smallest a f_l used inside the inverse, so Eq. 6 never divides by zero even for a caller
/// that passes f_l = 0 (the model itself never goes below floor x e^-100).
pub const MIN_ACTIVE_FORCE_LENGTH: f64 = 1e-200;

/// Shape of the force-velocity relation and its regularisation (all dimensionless).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceVelocityShape {
    /// A_f of Eq. 7, > 0.
    pub a_f: f64,
    /// F_len^M of Eq. 7, > 1.
    pub f_len: f64,
    /// Eq. 6 is used up to this fraction of F_len a f_l, then extended linearly; in
    /// (1/F_len, 1).
    pub extrapolation_threshold: f64,
    /// Activation floor used only here (Eq. 6 is singular at a f_l = 0), in (0, 1].
    pub activation_floor: f64,
}

/// Effective activation inside Eqs. 6-7: `activation` clamped to [floor, 1].
#[inline]
fn effective_activation(activation: f64, shape: &ForceVelocityShape) -> f64 {
    activation.clamp(shape.activation_floor, 1.0)
}

/// Eqs. 6-7 inverted for velocity: normalised fiber velocity V^M / (V_max L0) (dimensionless,
/// negative = shortening) from the normalised active fiber force F^M = F_active / F0.
///
/// V = (0.25 + 0.75 a) (F - a f_l) / b, b = a f_l + F / A_f (F <= a f_l, shortening) or
/// b = (2 + 2/A_f)(a f_l F_len - F) / (F_len - 1) (F > a f_l, lengthening).
///
/// Regularisation (value and slope continuous at both joins, as OpenSim's `calcdlceN`):
/// a is clamped to [activation_floor, 1]; for F <= 0 the shortening branch is extended by its
/// tangent at F = 0 (where V = -(0.25 + 0.75 a)); for F >= threshold F_len a f_l the lengthening
/// branch is extended by its tangent at the threshold. The result is continuous, strictly
/// increasing in F and finite for every finite input.
#[inline]
pub fn fiber_velocity_from_force(
    active_force: f64,
    activation: f64,
    fal: f64,
    shape: &ForceVelocityShape,
) -> f64 {
    let a = effective_activation(activation, shape);
    let afl = (a * fal).max(MIN_ACTIVE_FORCE_LENGTH);
    let c = 0.25 + 0.75 * a;
    // Work in x = F / (a f_l): Eq. 6 is homogeneous of degree 0 in (F, a f_l). The clamp only
    // keeps absurd inputs from overflowing.
    let x = (active_force / afl).clamp(-MAX_FORCE_RATIO, MAX_FORCE_RATIO);
    if x <= 0.0 {
        // Tangent of the shortening branch at F = 0 (b = a f_l, db/dF = 1/A_f).
        return -c + c * (1.0 + 1.0 / shape.a_f) * x;
    }
    if x <= 1.0 {
        return c * (x - 1.0) / (1.0 + x / shape.a_f);
    }
    // (2 + 2/A_f) / (F_len - 1): d b / d F = -k_len a f_l on the lengthening branch (computed
    // only here: the shortening branches above are the common case).
    let k_len = (2.0 + 2.0 / shape.a_f) / (shape.f_len - 1.0);
    let x_high = shape.extrapolation_threshold * shape.f_len;
    if x < x_high {
        c * (x - 1.0) / (k_len * (shape.f_len - x))
    } else {
        let b = k_len * (shape.f_len - x_high);
        let v_high = c * (x_high - 1.0) / b;
        let slope = c / b + c * (x_high - 1.0) * k_len / (b * b);
        v_high + slope * (x - x_high)
    }
}

/// Largest |F / (a f_l)| used by [`fiber_velocity_from_force`]; guards overflow only.
pub const MAX_FORCE_RATIO: f64 = 1e290;

/// Eqs. 6-7 forward: the force-velocity multiplier f_v = F^M / (a f_l) (dimensionless) at the
/// normalised fiber velocity `v_norm` = V^M / (V_max L0) (negative = shortening), the exact
/// inverse of [`fiber_velocity_from_force`] (same regularisation, same activation clamp), in
/// closed form: f_v = (c + v) / (c - v / A_f) for -c <= v <= 0 (c = 0.25 + 0.75 a),
/// f_v = (c + k F_len v) / (c + k v) for 0 < v up to the threshold (k = (2 + 2/A_f)/(F_len - 1)),
/// and the linear extensions outside. It does not depend on f_l. Below v = -c it is negative
/// (the extension of the inverse); callers that need a non-pushing fiber clamp it at 0.
#[inline]
pub fn force_velocity(v_norm: f64, activation: f64, shape: &ForceVelocityShape) -> f64 {
    let a = effective_activation(activation, shape);
    let c = 0.25 + 0.75 * a;
    let v = v_norm;
    let k_len = (2.0 + 2.0 / shape.a_f) / (shape.f_len - 1.0);
    let t = shape.extrapolation_threshold;
    // Velocity at the lengthening join, for a f_l = 1 (the multiplier does not depend on it).
    let b_high = k_len * shape.f_len * (1.0 - t);
    let v_high = c * (t * shape.f_len - 1.0) / b_high;
    if v < -c {
        (v + c) / (c * (1.0 + 1.0 / shape.a_f))
    } else if v <= 0.0 {
        (c + v) / (c - v / shape.a_f)
    } else if v < v_high {
        (c + k_len * shape.f_len * v) / (c + k_len * v)
    } else {
        let slope = c / b_high + c * (t * shape.f_len - 1.0) * k_len / (b_high * b_high);
        t * shape.f_len + (v - v_high) / slope
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape(flen: f64) -> ForceVelocityShape {
        ForceVelocityShape {
            a_f: 0.25,
            f_len: flen,
            extrapolation_threshold: 0.95,
            activation_floor: 0.001,
        }
    }

    #[test]
    fn isometric_and_max_shortening() {
        let s = shape(1.4);
        for &a in &[0.001, 0.01, 0.3, 1.0] {
            for &fl in &[0.2, 1.0] {
                assert!(fiber_velocity_from_force(a * fl, a, fl, &s).abs() < 1e-15);
                let c = 0.25 + 0.75 * a;
                assert!((fiber_velocity_from_force(0.0, a, fl, &s) + c).abs() < 1e-15);
            }
            assert!((force_velocity(0.0, a, &s) - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn lengthening_slope_is_twice_shortening_slope_at_zero_velocity() {
        for &flen in &[1.4, 1.8] {
            let s = shape(flen);
            for &a in &[0.05, 0.5, 1.0] {
                // one-sided difference quotients with Richardson extrapolation (error O(h^2))
                let f0 = force_velocity(0.0, a, &s);
                let q = |h: f64| (force_velocity(h, a, &s) - f0) / h;
                let long = 2.0 * q(1e-6) - q(2e-6);
                let short = 2.0 * q(-1e-6) - q(-2e-6);
                assert!((long / short - 2.0).abs() < 1e-6, "{long} / {short}");
                // analytic: shortening dfv/dv = (1 + 1/A_f) / c at v = 0
                let c = 0.25 + 0.75 * a;
                assert!((short - (1.0 + 4.0) / c).abs() / short < 1e-6);
                let k = (2.0 + 2.0 / 0.25) / (flen - 1.0);
                assert!((long - k * (flen - 1.0) / c).abs() / long < 1e-6);
            }
        }
    }

    #[test]
    fn round_trip_inside_and_outside_invertible_range() {
        for &flen in &[1.4, 1.8] {
            let s = shape(flen);
            for &a in &[0.0f64, 0.001, 0.02, 0.4, 1.0] {
                for &fl in &[0.05, 0.6, 1.0] {
                    let ae = a.max(0.001);
                    // forces from well below zero to well above the threshold
                    for i in 0..=400 {
                        let fv = -0.5 + 2.5 * i as f64 / 400.0;
                        let force = ae * fl * fv;
                        let v = fiber_velocity_from_force(force, a, fl, &s);
                        let back = force_velocity(v, a, &s);
                        assert!(
                            (back - fv).abs() < 1e-12,
                            "a {a} fl {fl} fv {fv} back {back}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn continuous_and_increasing_across_joins() {
        let s = shape(1.4);
        let (a, fl) = (0.7, 0.8);
        let afl = a * fl;
        for &join in &[0.0, afl, 0.95 * 1.4 * afl] {
            // value continuity at all joins
            let h = 1e-9;
            let lo = fiber_velocity_from_force(join - h, a, fl, &s);
            let mid = fiber_velocity_from_force(join, a, fl, &s);
            let hi = fiber_velocity_from_force(join + h, a, fl, &s);
            assert!(lo < mid && mid < hi);
            assert!(hi - lo < 1e-6);
            if join == afl {
                // zero velocity: the slope doubles on purpose (Appendix), tested elsewhere
                continue;
            }
            // slope continuity at the extension joins: one-sided difference quotients agree
            let d = 1e-6;
            let left = (mid - fiber_velocity_from_force(join - d, a, fl, &s)) / d;
            let right = (fiber_velocity_from_force(join + d, a, fl, &s) - mid) / d;
            assert!(
                (left - right).abs() / left < 1e-4,
                "join {join}: {left} {right}"
            );
        }
    }

    #[test]
    fn finite_for_extreme_inputs() {
        let s = shape(1.8);
        for &f in &[-1e30, -1.0, 0.0, 1.0, 1e30] {
            for &a in &[-3.0, 0.0, 1.0, 5.0] {
                for &fl in &[0.0, 1e-300, 1.0] {
                    assert!(fiber_velocity_from_force(f, a, fl, &s).is_finite());
                }
            }
        }
        for &v in &[-1e30, -1.0, 0.0, 1.0, 1e30] {
            assert!(force_velocity(v, 0.0, &s).is_finite());
        }
    }
}
