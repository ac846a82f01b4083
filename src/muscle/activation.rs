//! Activation dynamics: Eqs. 1 and 2 of the Appendix.

use super::model::Muscle;

/// Eq. 2, activation-dependent time constant (s):
/// tau_act (0.5 + 1.5 a) if u > a, tau_deact / (0.5 + 1.5 a) otherwise.
///
/// Inputs: excitation `u` and activation `a` (dimensionless), `tau_act`, `tau_deact` (s, > 0).
/// Output: tau_a (s), in [0.5 tau_act, 2 tau_act] or [tau_deact / 2, 2 tau_deact].
/// Outside the domain: `a` is clamped to [0, 1] inside the factor (0.5 + 1.5 a), so the time
/// constant stays positive and finite for every finite input (a rejected integrator step may
/// visit a < 0). The branch compares the unclamped values.
#[inline]
pub fn activation_time_constant(u: f64, a: f64, tau_act: f64, tau_deact: f64) -> f64 {
    let factor = 0.5 + 1.5 * a.clamp(0.0, 1.0);
    if u > a {
        tau_act * factor
    } else {
        tau_deact / factor
    }
}

/// Eq. 1, activation rate da/dt = (u - a) / tau_a(a, u) (1/s).
///
/// Inputs: the muscle (tau_act, tau_deact, minimum activation), excitation `u` and activation
/// `a` (dimensionless). The excitation is clamped to [0, 1] (as OpenSim 4.6's Thelen2003Muscle
/// does under a prescribed controller: an excitation below the minimum activation still drives
/// deactivation; `tests/it/opensim_protocol.rs`); Eq. 2 is evaluated at the activation clamped
/// to [a_min, 1]; the numerator uses the unclamped activation, so a state outside [0, 1] is
/// driven back. Forces use the activation clamped to [a_min, 1]. Output finite for every
/// finite input.
#[inline]
pub fn activation_rate(m: &Muscle, u: f64, a: f64) -> f64 {
    let a_min = m.settings.minimum_activation;
    let u_c = u.clamp(0.0, 1.0);
    let a_c = a.clamp(a_min, 1.0);
    let tau = activation_time_constant(u_c, a_c, m.params.tau_act, m.params.tau_deact);
    (u_c - a) / tau
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq2_time_constants() {
        // activation: tau_act (0.5 + 1.5 a)
        assert!((activation_time_constant(1.0, 0.0, 0.015, 0.05) - 0.0075).abs() < 1e-18);
        assert!((activation_time_constant(1.0, 0.5, 0.015, 0.05) - 0.01875).abs() < 1e-17);
        assert!((activation_time_constant(1.0, 0.99, 0.015, 0.05) - 0.015 * 1.985).abs() < 1e-17);
        // deactivation: tau_deact / (0.5 + 1.5 a); u == a counts as deactivation
        assert!((activation_time_constant(0.0, 1.0, 0.015, 0.05) - 0.025).abs() < 1e-17);
        assert!((activation_time_constant(0.0, 0.0, 0.015, 0.05) - 0.1).abs() < 1e-17);
        assert!((activation_time_constant(0.3, 0.3, 0.015, 0.06) - 0.06 / 0.95).abs() < 1e-17);
        // out of range activations stay positive
        assert!(activation_time_constant(1.0, -5.0, 0.015, 0.05) > 0.0);
        assert!(activation_time_constant(0.0, 7.0, 0.015, 0.05) > 0.0);
    }
}
