//! Tests across the module: state derivative, evaluation, equilibrium, property tests over the
//! parameter ranges of the Delp (1990) muscles and Table 2 of the paper.

use super::*;
use proptest::prelude::*;

/// Table 2 (young males): (name, L0 m, Ls/L0, F0 N, pennation deg).
const TABLE2: [(&str, f64, f64, f64, f64); 4] = [
    ("dorsiflexors", 0.090, 2.4, 1400.0, 7.0),
    ("soleus", 0.030, 8.8, 3150.0, 25.0),
    ("gastrocnemius", 0.050, 8.3, 1750.0, 14.0),
    ("other_plantarflexors", 0.031, 10.0, 3150.0, 12.0),
];

fn table2_params(i: usize, old: bool) -> (String, MuscleParams) {
    let (name, l0, ls, f0, pen) = TABLE2[i];
    let p = if old {
        MuscleParams::old_adult(0.7 * f0, l0, ls * l0, pen.to_radians())
    } else {
        MuscleParams::young_adult(f0, l0, ls * l0, pen.to_radians())
    };
    (name.to_string(), p)
}

fn settings_variants() -> Vec<MuscleSettings> {
    vec![
        MuscleSettings::default(),
        MuscleSettings::opensim(),
        MuscleSettings {
            pennation_model: PennationModel::FixedAngle,
            ..MuscleSettings::default()
        },
        MuscleSettings {
            passive_force_below_optimal: PassiveForceBelowOptimal::Zero,
            ..MuscleSettings::default()
        },
        MuscleSettings {
            tendon_model: TendonModel::Rigid,
            ..MuscleSettings::default()
        },
    ]
}

fn all_muscles() -> Vec<Muscle> {
    let mut out = Vec::new();
    for s in settings_variants() {
        for i in 0..4 {
            for old in [false, true] {
                let (name, p) = table2_params(i, old);
                out.push(Muscle::new(name, p, s.clone()).expect("Table 2 parameters are valid"));
            }
        }
    }
    out
}

#[test]
fn activation_rate_hand_values() {
    let (n, p) = table2_params(1, false);
    let m = Muscle::new(n, p, MuscleSettings::default()).unwrap();
    // u = 1, a = 0: tau = 0.015 * 0.5
    assert!((activation_rate(&m, 1.0, 0.0) - 1.0 / 0.0075).abs() < 1e-9);
    // u = 0, a = 1: tau = 0.05 / 2
    assert!((activation_rate(&m, 0.0, 1.0) + 1.0 / 0.025).abs() < 1e-9);
    // excitation clamped to [0, 1]
    assert_eq!(activation_rate(&m, 5.0, 0.5), activation_rate(&m, 1.0, 0.5));
    // OpenSim minimum activation 0.01: an excitation below it still deactivates, as OpenSim
    // 4.6 does (its state falls at (0 - 0.01)(0.5 + 1.5 x 0.01)/tau_deact = -0.103 /s at u = 0).
    let (n, p) = table2_params(1, false);
    let m = Muscle::new(n, p, MuscleSettings::opensim()).unwrap();
    assert!((activation_rate(&m, 0.0, 0.01) + 0.103).abs() < 1e-12);
    assert!((activation_rate(&m, 0.0, 0.1) + 1.3).abs() < 1e-12);
    // Excitations below zero act as zero.
    assert_eq!(
        activation_rate(&m, -3.0, 0.1),
        activation_rate(&m, 0.0, 0.1)
    );
}

#[test]
fn derivative_finite_on_dense_grid() {
    let acts = [
        -1e3,
        -1.0,
        0.0,
        1e-12,
        0.001,
        0.01,
        0.3,
        1.0,
        1.0 + 1e-12,
        2.0,
        1e3,
    ];
    let excs = [-1.0, 0.0, 0.5, 1.0, 3.0];
    let mut count = 0usize;
    for m in all_muscles() {
        let lmin = m.minimum_normalized_fiber_length();
        let ls = m.params.tendon_slack;
        let l0 = m.params.l0;
        let mut lengths = vec![
            -1e300,
            -1e6,
            -1.0,
            0.0,
            lmin * (1.0 - 1e-12),
            lmin,
            lmin * (1.0 + 1e-12),
        ];
        for i in 0..=40 {
            lengths.push(0.05 * i as f64);
        }
        lengths.extend_from_slice(&[3.0, 10.0, 1e3, 1e6, 1e7, 1e300]);
        let mut lmts = vec![-1e300, -1.0, 0.0, 0.5 * ls, ls, 1e3, 1e300];
        for i in 0..=30 {
            // slack through over-stretched (tendon strain up to ~ 15 %)
            lmts.push(ls * (0.95 + 0.2 * i as f64 / 30.0) + l0 * (0.2 + 0.05 * i as f64));
        }
        for &a in &acts {
            for &u in &excs {
                for &lm in &lengths {
                    for &lmt in &lmts {
                        let (da, dl) = derivative(&m, u, a, lm, lmt);
                        assert!(
                            da.is_finite() && dl.is_finite(),
                            "{} {:?}: u {u} a {a} lm {lm} lmt {lmt} -> ({da}, {dl})",
                            m.name,
                            m.settings
                        );
                        let e = evaluate(&m, a, lm, lmt, 0.1);
                        assert!(e.tendon_force.is_finite() && e.tendon_force >= 0.0);
                        assert!(e.fiber_velocity.is_finite() && e.tendon_velocity.is_finite());
                        assert!(e.active_fiber_force.is_finite() && e.pennation.is_finite());
                        count += 1;
                    }
                }
            }
        }
    }
    assert!(count > 1_000_000, "{count}");
}

#[test]
fn nan_in_gives_nan_out_not_a_panic() {
    let (n, p) = table2_params(0, false);
    let m = Muscle::new(n, p, MuscleSettings::default()).unwrap();
    assert!(derivative(&m, 0.5, 0.5, f64::NAN, 0.3).1.is_nan());
    assert!(matches!(
        equilibrium(&m, f64::NAN, 0.3),
        Err(MuscleError::NonFiniteState { .. })
    ));
}

#[test]
fn fiber_at_bound_does_not_shorten_but_may_lengthen() {
    for m in all_muscles() {
        if m.settings.tendon_model == TendonModel::Rigid {
            continue;
        }
        let lmin = m.minimum_normalized_fiber_length();
        let ls = m.params.tendon_slack;
        // slack tendon, full activation: the fiber would shorten, it is held
        let e = evaluate(&m, 1.0, lmin, 0.5 * ls, 0.0);
        assert_eq!(e.normalized_fiber_velocity, 0.0);
        assert!(e.fiber_at_lower_bound);
        assert_eq!(derivative(&m, 1.0, 1.0, lmin, 0.5 * ls).1, 0.0);
        // below the bound: evaluated at the bound
        assert_eq!(derivative(&m, 1.0, 1.0, 0.5 * lmin, 0.5 * ls).1, 0.0);
        // tendon stretched 10 %: the fiber at the bound lengthens
        let lmt = 1.1 * ls + m.minimum_fiber_length_along_tendon();
        let (_, dl) = derivative(&m, 1.0, 0.0, lmin, lmt);
        assert!(dl > 0.0, "{}: {dl}", m.name);
    }
}

#[test]
fn evaluate_agrees_with_derivative_and_balances_forces() {
    for m in all_muscles() {
        if m.settings.tendon_model == TendonModel::Rigid {
            continue;
        }
        let ls = m.params.tendon_slack;
        let l0 = m.params.l0;
        for &a in &[0.0, 0.2, 1.0] {
            for &lm in &[0.6, 1.0, 1.3] {
                let lmt = 1.03 * ls + lm * l0;
                let e = evaluate(&m, a, lm, lmt, 0.0);
                let (_, dl) = derivative(&m, 0.0, a, lm, lmt);
                assert_eq!(e.normalized_fiber_velocity, dl);
                assert!((e.fiber_velocity - dl * l0).abs() <= 1e-12 * dl.abs().max(1.0));
                // tendon force = (active + passive) cos(alpha)
                let along = (e.active_fiber_force + e.passive_fiber_force) * e.pennation.cos();
                assert!((along - e.tendon_force).abs() < 1e-9 * m.params.f0);
                assert!((e.tendon_length + e.fiber_length * e.pennation.cos() - lmt).abs() < 1e-15);
                // tendon velocity: dLT/dt = vmt - d(L cos alpha)/dt, by a finite difference of
                // the geometry along the fiber velocity
                let vmt = 0.3;
                let e = evaluate(&m, a, lm, lmt, vmt);
                let h = 1e-6;
                let along_at = |x: f64| {
                    let q = evaluate(&m, a, x, lmt, 0.0);
                    q.fiber_length * q.pennation.cos()
                };
                let d_along = (along_at(lm + h) - along_at(lm - h)) / (2.0 * h) * dl;
                assert!(
                    (e.tendon_velocity - (vmt - d_along)).abs() < 1e-6,
                    "{} {:?}",
                    e.tendon_velocity,
                    vmt - d_along
                );
            }
        }
    }
}

#[test]
fn equilibrium_hand_derived_case_fiber_at_optimum() {
    // With the fiber at L0, zero velocity and a = 1 the tendon must carry F0 cos(alpha0): pick
    // L^MT so that it does, in the linear region of Eq. 5, and expect L^M = L0.
    for i in 0..4 {
        let (n, p) = table2_params(i, false);
        let m = Muscle::new(n, p, MuscleSettings::default()).unwrap();
        let cos0 = m.params.pennation.cos();
        let strain = m.toe_strain() + (cos0 - m.params.f_toe) / m.k_lin();
        let lmt = m.params.tendon_slack * (1.0 + strain) + m.params.l0 * cos0;
        let lm = equilibrium(&m, 1.0, lmt).unwrap();
        assert!((lm - 1.0).abs() < 1e-12, "{}: {lm}", m.name);
        let e = evaluate(&m, 1.0, lm, lmt, 0.0);
        assert!((e.tendon_force - m.params.f0 * cos0).abs() < 1e-8 * m.params.f0);
    }
}

#[test]
fn equilibrium_residual_small_over_grid_including_slack() {
    let mut slack_seen = 0;
    let mut taut_seen = 0;
    for m in all_muscles() {
        let ls = m.params.tendon_slack;
        let l0 = m.params.l0;
        for &a in &[0.0, 1e-4, 0.001, 0.01, 0.05, 0.2, 0.5, 0.8, 1.0] {
            for i in 0..=60 {
                let lmt = ls * 0.9 + l0 * (0.02 * i as f64 + 0.05 * (i as f64).powf(1.3) / 10.0);
                let lm = equilibrium(&m, a, lmt).unwrap_or_else(|e| panic!("{}: {e}", m.name));
                let r = equilibrium_residual(&m, a, lm, lmt);
                assert!(r.abs() < 1e-9, "{} a {a} lmt {lmt}: lm {lm} r {r}", m.name);
                if m.settings.tendon_model == TendonModel::Compliant {
                    // a fixed point of the dynamics
                    let (_, dl) = derivative(&m, a, a, lm, lmt);
                    assert!(dl.abs() < 1e-6, "{} a {a} lmt {lmt}: dl {dl}", m.name);
                    let e = evaluate(&m, a, lm, lmt, 0.0);
                    if e.tendon_slack {
                        slack_seen += 1;
                        assert_eq!(e.tendon_force, 0.0);
                    } else {
                        taut_seen += 1;
                    }
                }
            }
        }
    }
    assert!(
        slack_seen > 100 && taut_seen > 1000,
        "{slack_seen} {taut_seen}"
    );
}

#[test]
fn slack_tendon_state_is_defined() {
    for (k, settings) in settings_variants().into_iter().enumerate() {
        for i in 0..4 {
            let (n, p) = table2_params(i, false);
            let m = Muscle::new(n, p, settings.clone()).unwrap();
            let lmin = m.minimum_normalized_fiber_length();
            // shorter than tendon slack plus the shortest fiber along the line
            let lmt = m.params.tendon_slack + 0.5 * m.minimum_fiber_length_along_tendon();
            for &a in &[0.0, 0.01, 1.0] {
                let lm = equilibrium(&m, a, lmt).unwrap();
                let e = evaluate(&m, a, lm, lmt, 0.0);
                assert_eq!(e.tendon_force, 0.0, "variant {k}");
                let zero_below =
                    settings.passive_force_below_optimal == PassiveForceBelowOptimal::Zero;
                if zero_below || a >= 1.0 || settings.tendon_model == TendonModel::Rigid {
                    // the fiber takes up the whole length, bounded below by the minimum
                    assert_eq!(lm, lmin, "variant {k} a {a}");
                } else if lm > lmin {
                    // Eq. 3 as printed with a small activation: the negative passive force
                    // balances a' f_l below L0, the tendon stays slack, the fiber is at rest
                    assert!(lm < 1.0, "variant {k}: {lm}");
                    assert!(e.tendon_slack);
                    assert!(derivative(&m, a, a, lm, lmt).1.abs() < 1e-9);
                }
            }
            // rigid fiber length at the bound too
            assert!((rigid_fiber_length(&m, lmt) - m.minimum_fiber_length()).abs() < 1e-15);
        }
    }
}

#[test]
fn rigid_tendon_forces() {
    for pm in [
        PennationModel::ConstantThickness,
        PennationModel::FixedAngle,
    ] {
        let s = MuscleSettings {
            tendon_model: TendonModel::Rigid,
            pennation_model: pm,
            ..MuscleSettings::default()
        };
        let (n, p) = table2_params(1, false);
        let m = Muscle::new(n, p, s).unwrap();
        let cos0 = m.params.pennation.cos();
        let lmt = m.params.tendon_slack + m.params.l0 * cos0;
        assert!((rigid_fiber_length(&m, lmt) - m.params.l0).abs() < 1e-15);
        let iso = evaluate(&m, 1.0, f64::NAN, lmt, 0.0);
        assert!((iso.tendon_force - m.params.f0 * cos0).abs() < 1e-9);
        assert_eq!(derivative(&m, 1.0, 1.0, 0.3, lmt).1, 0.0);
        // shortening lowers, lengthening raises the force, bounded by Flen
        let short = evaluate(&m, 1.0, 0.0, lmt, -0.1);
        let long = evaluate(&m, 1.0, 0.0, lmt, 0.1);
        assert!(short.tendon_force < iso.tendon_force && long.tendon_force > iso.tendon_force);
        assert!(long.force_velocity < m.params.flen * 1.05);
        // beyond the maximum shortening velocity the fiber does not push
        let fast = evaluate(&m, 1.0, 0.0, lmt, -10.0);
        assert_eq!(fast.force_velocity, 0.0);
        // velocity kinematics: dLM/dt from dLMT/dt by a finite difference of the geometry
        let h = 1e-7;
        let dl = (rigid_fiber_length(&m, lmt + h) - rigid_fiber_length(&m, lmt - h)) / (2.0 * h);
        assert!((short.fiber_velocity - dl * -0.1).abs() < 1e-9);
    }
}

fn delp_params() -> impl Strategy<Value = MuscleParams> {
    // Ranges of delp1990_muscle_params.csv and Tables 1-2 of the paper.
    (
        (100.0..4000.0f64, 0.02..0.12f64, 1.0..12.0f64, 0.0..0.45f64),
        (8.0..10.0f64, 0.04..0.06f64, 0.5..0.6f64, 1.4..1.8f64),
        (0.033..0.04f64, 4.0..5.0f64, 0.45..0.5f64, 0.25..0.3f64),
    )
        .prop_map(
            |((f0, l0, ls, pen), (vmax, td, e0m, flen), (e0t, kpe, g, af))| MuscleParams {
                f0,
                l0,
                tendon_slack: ls * l0,
                pennation: pen,
                vmax,
                tau_act: 0.015,
                tau_deact: td,
                eps0_muscle: e0m,
                flen,
                k_pe: kpe,
                gamma: g,
                a_f: af,
                eps0_tendon: e0t,
                f_toe: 0.33,
                k_toe: 3.0,
            },
        )
}

fn any_settings() -> impl Strategy<Value = MuscleSettings> {
    (0usize..5).prop_map(|i| settings_variants()[i].clone())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn prop_equilibrium_converges(p in delp_params(), s in any_settings(),
                                  a in 0.0..1.0f64, x in -0.3..2.2f64) {
        let m = Muscle::new("prop", p, s).unwrap();
        let lmt = m.params.tendon_slack * 1.0 + x * m.params.l0;
        let lm = equilibrium(&m, a, lmt).unwrap();
        let r = equilibrium_residual(&m, a, lm, lmt);
        prop_assert!(r.abs() < 1e-9, "lm {} r {}", lm, r);
        prop_assert!(lm >= m.minimum_normalized_fiber_length());
    }

    #[test]
    fn prop_derivative_finite(p in delp_params(), s in any_settings(),
                              u in -2.0..3.0f64, a in -2.0..3.0f64,
                              lm in -10.0..50.0f64, x in -20.0..20.0f64) {
        let m = Muscle::new("prop", p, s).unwrap();
        let lmt = m.params.tendon_slack + x * m.params.l0;
        let (da, dl) = derivative(&m, u, a, lm, lmt);
        prop_assert!(da.is_finite() && dl.is_finite());
    }

    #[test]
    fn prop_force_velocity_round_trip(p in delp_params(), a in 0.0..1.0f64,
                                      fl in 0.01..1.0f64, fv in -0.3..2.0f64) {
        let m = Muscle::new("prop", p, MuscleSettings::default()).unwrap();
        let shape = m.force_velocity_shape();
        let ae = a.max(shape.activation_floor);
        let v = fiber_velocity_from_force(ae * fl * fv, a, fl, &shape);
        prop_assert!((force_velocity(v, a, &shape) - fv).abs() < 1e-12);
    }

    #[test]
    fn prop_tendon_identities(e0 in 0.01..0.1f64, f in 0.05..0.9f64, k in 0.5..8.0f64) {
        let (et, kl) = tendon_toe_constants(e0, f, k);
        prop_assert!(et > 0.0 && et < e0);
        prop_assert!((tendon_force_strain_with(e0, et, kl, f, k) - 1.0).abs() < 1e-12);
        let toe_slope = tendon_stiffness_with(et, et, kl, f, k);
        prop_assert!(((toe_slope - kl) / kl).abs() < 1e-12);
    }
}
