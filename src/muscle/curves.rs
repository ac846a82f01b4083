//! Force-length curves of muscle and tendon: Eqs. 3, 4 and 5 of the Appendix.

/// Largest exponent argument evaluated exactly. Above it `exp` is continued linearly (value and
/// slope continuous, still increasing) so that no curve overflows for finite input states;
/// below `-EXP_ARG_MAX` the Gaussian of Eq. 4 is held at e^-100. Physiological states never come
/// near: Eq. 3 reaches it only at L_M > 1 + 100 eps0/k_PE (about 13 L0 for the paper's values).
pub const EXP_ARG_MAX: f64 = 100.0;

/// `exp(x)` for x <= [`EXP_ARG_MAX`], continued linearly above: e^X (1 + x - X).
#[inline]
pub fn exp_limited(x: f64) -> f64 {
    if x <= EXP_ARG_MAX {
        x.exp()
    } else {
        EXP_ARG_MAX.exp() * (1.0 + (x - EXP_ARG_MAX))
    }
}

/// Eq. 3, passive force-length relation as printed:
/// F^PE = (exp(k_PE (L_M - 1) / eps0_M) - 1) / (exp(k_PE) - 1).
///
/// Inputs: `lm_norm` = L^M / L0 (dimensionless), `eps0_muscle` = eps0^M (> 0), `k_pe` (> 0).
/// Output: normalised passive force F^PE / F0 (dimensionless); 0 at L0, 1 at 1 + eps0_M.
/// Outside the domain: below L0 it is negative as printed (bounded by -1/(e^k_PE - 1)); the
/// exponent is continued linearly above [`EXP_ARG_MAX`]. The zero-below-L0 variant is chosen by
/// [`crate::muscle::PassiveForceBelowOptimal`] in [`crate::muscle::Muscle::passive_force`].
#[inline]
pub fn passive_force_length(lm_norm: f64, eps0_muscle: f64, k_pe: f64) -> f64 {
    (exp_limited(k_pe * (lm_norm - 1.0) / eps0_muscle) - 1.0) / k_pe.exp_m1()
}

/// Eq. 4, active force-length Gaussian: f_l = exp(-(L_M - 1)^2 / gamma).
///
/// Inputs: `lm_norm` = L^M / L0 (dimensionless), `gamma` (> 0; the paper's 0.45 enters here
/// exactly as OpenSim's `KshapeActive`). Output: f_l in (0, 1], 1 at L0.
/// Outside the domain: the exponent is held at -[`EXP_ARG_MAX`], so f_l >= e^-100 (> 0: Eq. 6
/// divides by a f_l).
#[inline]
pub fn active_force_length(lm_norm: f64, gamma: f64) -> f64 {
    let d = lm_norm - 1.0;
    (-(d * d / gamma)).max(-EXP_ARG_MAX).exp()
}

/// Toe-region constants of Eq. 5 from value and slope continuity at the end of the toe region
/// and F^T(eps0_T) = 1, for any F_toe and k_toe:
/// eps_toe = eps0 F k e^k / ((1 - F)(e^k - 1) + F k e^k), k_lin = (1 - F) / (eps0 - eps_toe).
///
/// Inputs: `eps0_tendon` (> 0), `f_toe` in (0, 1), `k_toe` (> 0). Output: (eps_toe
/// (dimensionless strain), k_lin (F0 per unit strain)). For F = 0.33, k = 3 they are
/// 0.608616 eps0 and 1.711872 / eps0 (the paper prints 0.609 and 1.712).
pub fn tendon_toe_constants(eps0_tendon: f64, f_toe: f64, k_toe: f64) -> (f64, f64) {
    let ek = k_toe.exp();
    let eps_toe =
        eps0_tendon * f_toe * k_toe * ek / ((1.0 - f_toe) * (ek - 1.0) + f_toe * k_toe * ek);
    let k_lin = (1.0 - f_toe) / (eps0_tendon - eps_toe);
    (eps_toe, k_lin)
}

/// Eq. 5 with explicit constants (see [`tendon_toe_constants`]):
/// F^T = F_toe / (e^k_toe - 1) (exp(k_toe eps / eps_toe) - 1) for 0 < eps <= eps_toe,
/// k_lin (eps - eps_toe) + F_toe above, 0 for eps <= 0 (a slack tendon carries nothing).
///
/// Inputs: `strain` = L^T / L_s^T - 1, `eps_toe`, `k_lin`, `f_toe`, `k_toe`. Output F^T / F0.
#[inline]
pub fn tendon_force_strain_with(
    strain: f64,
    eps_toe: f64,
    k_lin: f64,
    f_toe: f64,
    k_toe: f64,
) -> f64 {
    if strain <= 0.0 {
        0.0
    } else if strain <= eps_toe {
        f_toe / k_toe.exp_m1() * (k_toe * strain / eps_toe).exp_m1()
    } else {
        k_lin * (strain - eps_toe) + f_toe
    }
}

/// Slope dF^T/d eps of [`tendon_force_strain_with`] (F0 per unit strain); 0 for eps <= 0.
#[inline]
pub fn tendon_stiffness_with(strain: f64, eps_toe: f64, k_lin: f64, f_toe: f64, k_toe: f64) -> f64 {
    if strain <= 0.0 {
        0.0
    } else if strain <= eps_toe {
        f_toe / k_toe.exp_m1() * (k_toe / eps_toe) * (k_toe * strain / eps_toe).exp()
    } else {
        k_lin
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn active_force_length_is_one_at_optimum_and_gaussian() {
        assert_eq!(active_force_length(1.0, 0.45), 1.0);
        let v = active_force_length(1.5, 0.45);
        assert!((v - (-0.25f64 / 0.45).exp()).abs() < 1e-15);
        // symmetric about L0
        assert!((active_force_length(0.7, 0.45) - active_force_length(1.3, 0.45)).abs() < 1e-15);
        // floor far away, never zero
        assert!(active_force_length(1e6, 0.45) > 0.0);
    }

    #[test]
    fn passive_force_length_identities() {
        for &(e0, k) in &[(0.6, 5.0), (0.5, 5.0), (0.6, 4.0)] {
            assert_eq!(passive_force_length(1.0, e0, k), 0.0);
            assert!((passive_force_length(1.0 + e0, e0, k) - 1.0).abs() < 1e-14);
            // as printed: slightly negative below L0, bounded by -1/(e^k - 1)
            let below = passive_force_length(0.5, e0, k);
            assert!(below < 0.0 && below > -1.0 / k.exp_m1());
        }
        assert!(passive_force_length(1e6, 0.6, 5.0).is_finite());
    }

    #[test]
    fn toe_constants_match_printed_rounding() {
        let (eps_toe, k_lin) = tendon_toe_constants(1.0, 0.33, 3.0);
        assert!((eps_toe - 0.608616).abs() < 5e-7, "{eps_toe}");
        assert!((k_lin - 1.711872).abs() < 5e-7, "{k_lin}");
        // OpenSim's closed form for F = 0.33, k = 3: 99 e^3 / (166 e^3 - 67)
        let e3 = 3f64.exp();
        assert!((eps_toe - 99.0 * e3 / (166.0 * e3 - 67.0)).abs() < 1e-15);
    }

    #[test]
    fn tendon_identities_for_various_toe_shapes() {
        for &(e0, f, k) in &[
            (0.04, 0.33, 3.0),
            (0.033, 0.33, 3.0),
            (0.05, 0.2, 1.5),
            (0.1, 0.6, 6.0),
        ] {
            let (et, kl) = tendon_toe_constants(e0, f, k);
            let ft = |s: f64| tendon_force_strain_with(s, et, kl, f, k);
            assert!((ft(e0) - 1.0).abs() < 1e-12, "F(eps0) = {}", ft(e0));
            assert!((ft(et) - f).abs() < 1e-15);
            assert_eq!(ft(0.0), 0.0);
            assert_eq!(ft(-0.1), 0.0);
            // value continuity just above the toe
            let h = 1e-9 * et;
            assert!((ft(et + h) - ft(et) - kl * h).abs() < 1e-15);
            assert!((ft(et - h) - ft(et) + kl * h).abs() < 1e-15);
            // slope continuity, analytic
            let toe_slope = f / k.exp_m1() * (k / et) * k.exp();
            assert!(((toe_slope - kl) / kl).abs() < 1e-12, "{toe_slope} vs {kl}");
            let s_lo = tendon_stiffness_with(et, et, kl, f, k);
            let s_hi = tendon_stiffness_with(et * (1.0 + 1e-15), et, kl, f, k);
            assert!(((s_lo - s_hi) / kl).abs() < 1e-12);
        }
    }
}
