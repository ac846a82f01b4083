//! Continuity through wrap engagement (issue 13 §1 "Continuity"). With quadrant `all`, a
//! cylinder or sphere engages where the straight segment becomes tangent to it, so the length and
//! the moment arm are continuous there: swept finely through every engagement of arm26's TRIlat
//! and BRA over the TRI cylinder and of the synthetic model's cylinder and sphere, the moment arm
//! changes by less than 1e-6 m across it. Where a half-space quadrant makes the path jump,
//! `validate` warns (`quadrant-jump`, with the muscle, the surface and the angle).

use std::path::Path;

use musclesim::compile::{load_files, LoadOptions};
use musclesim::model::{fwd_position, Data, Model};

use super::directions::arm26;

/// Largest change of the moment arm across an engagement (m).
const ARM_JUMP_TOL: f64 = 1e-6;

/// Whether muscle `m`'s wrap `k` is engaged at coordinate `c` = `x` (others at 0), its length
/// and its moment arm about `c`.
fn state(
    model: &Model,
    data: &mut Data,
    (m, k, c): (usize, usize, usize),
    x: f64,
) -> (bool, f64, f64) {
    let mut q = model.default_q();
    q[c] = x;
    fwd_position(model, &q, data).unwrap();
    let d = model.muscles[m]
        .path
        .drawn(data.kinematics(), data.joint_positions(&q), 1)
        .unwrap();
    let on = d.path.wrap_of.iter().flatten().any(|w| *w == k);
    (on, data.length(m), data.arm(m, c))
}

/// Every engagement switch of muscle `name`'s first wrap over coordinate `coord` in [lo, hi]:
/// (angle, |length change|, |moment-arm change|) across +-1e-8 of the switch, bisected to 1e-13.
fn switches(model: &Model, name: &str, coord: &str, (lo, hi): (f64, f64)) -> Vec<(f64, f64, f64)> {
    let mut data = Data::new(model);
    let key = (
        model.muscle(name).unwrap().0,
        0,
        model.coordinate(coord).unwrap().0,
    );
    let n = 2000;
    let xs: Vec<f64> = (0..=n)
        .map(|i| lo + (hi - lo) * i as f64 / n as f64)
        .collect();
    let on: Vec<bool> = xs
        .iter()
        .map(|&x| state(model, &mut data, key, x).0)
        .collect();
    let mut out = Vec::new();
    for i in 1..xs.len() {
        if on[i] == on[i - 1] {
            continue;
        }
        let (mut a, mut b) = (xs[i - 1], xs[i]);
        while b - a > 1e-13 {
            let mid = 0.5 * (a + b);
            if state(model, &mut data, key, mid).0 == on[i - 1] {
                a = mid;
            } else {
                b = mid;
            }
        }
        let h = 1e-8;
        let (_, la, ra) = state(model, &mut data, key, a - h);
        let (_, lb, rb) = state(model, &mut data, key, b + h);
        out.push((0.5 * (a + b), (lb - la).abs(), (rb - ra).abs()));
    }
    out
}

fn synthetic() -> Model {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/wrapping");
    load_files(&root.join("muscles.xml"), None, &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{e}"))
        .0
}

#[test]
fn moment_arms_have_no_jump_across_engagement_with_quadrant_all() {
    let arm = arm26("");
    let syn = synthetic();
    let cases: [(&Model, &str, &str, (f64, f64)); 4] = [
        (&arm, "TRIlat", "r_elbow_flex", (0.0, 130f64.to_radians())),
        (&arm, "BRA", "r_elbow_flex", (0.0, 130f64.to_radians())),
        (&syn, "extensor", "elbow", (-2.5, 2.5)),
        (&syn, "flexor", "elbow", (-2.5, 2.5)),
    ];
    for (model, muscle, coord, range) in cases {
        let s = switches(model, muscle, coord, range);
        assert!(
            !s.is_empty(),
            "{muscle}: the sweep passes through engagement"
        );
        for (x, dl, dr) in &s {
            eprintln!(
                "{muscle} engages at {coord} = {:.6} deg: length change {dl:e} m, moment-arm \
                 change {dr:e} m across +-1e-8 rad",
                x.to_degrees()
            );
            assert!(*dr < ARM_JUMP_TOL, "{muscle} at {x}: arm jumps {dr:e} m");
            assert!(*dl < 1e-9, "{muscle} at {x}: length jumps {dl:e} m");
        }
    }
}

#[test]
fn validate_warns_where_a_half_space_quadrant_makes_the_path_jump() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/wrapping");
    let model = synthetic();
    let text = std::fs::read_to_string(root.join("muscles.xml")).unwrap();
    let (file, _) = musclesim::spec::muscles::parse("muscles.xml", &text).unwrap();
    let ranges = musclesim::check::Ranges::from_limits(&model);
    let d = musclesim::check::semantic_warnings(&model, &file, &ranges);
    let jumps: Vec<_> = d.iter().filter(|x| x.code == "quadrant-jump").collect();
    // Only the slider over `wrist_ball` (quadrant x): the tilted cylinder's quadrant -x never
    // cuts the `moving` muscle's wrap, and the quadrant-`all` surfaces are continuous (above).
    assert_eq!(jumps.len(), 1, "{jumps:?}");
    let msg = &jumps[0].message;
    assert!(
        msg.contains("`slider`") && msg.contains("`wrist_ball`"),
        "{msg}"
    );
    assert_eq!(jumps[0].span.as_ref().unwrap().line, 39, "at the `<wrap>`");
    // The switch and the jump are the ones an independent bisection of the slide finds.
    let mm: f64 = msg
        .split("jumps by ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .unwrap()
        .parse()
        .unwrap();
    let at: f64 = msg
        .split("slide = ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .unwrap()
        .parse()
        .unwrap();
    let s = switches(&model, "slider", "slide", (-0.1, 0.1));
    let (x, dl, _) = s
        .iter()
        .copied()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    eprintln!(
        "slider over wrist_ball: jump {dl:e} m at slide = {x} m (validate: {mm} mm at {at} m)"
    );
    assert!((x - at).abs() < 5e-4, "{x} {at}");
    assert!((dl * 1e3 - mm).abs() < 1e-3, "{dl} {mm}");
    assert!(dl > 1e-3, "a real jump: {dl}");
}
