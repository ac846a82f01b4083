//! OpenSim's path-point rules at the ends of a coordinate's range (issue 13), against OpenSim 4.6
//! on gait2392's knee extensors (`tests/data/opensim/models/gait2392_knee_range_ends.csv`,
//! `tools/opensim_model_fixtures.py range_ends`): a MovingPathPoint's functions take the
//! coordinate clamped to its range (`MovingPathPoint::getLocation`), so beyond the range the
//! point stays where it is at the end (`path::AxisFunction`). Ours is -dL/dq of that length;
//! OpenSim's `computeMomentArm` takes the functions' slope at the unclamped value and departs
//! from -dL/dq of its own length there (printed, measured below).

use musclesim::import::Selection;
use musclesim::model::{fwd_position, Data};

use super::import::{f, fixture, import_model, options};
use super::import_agreement::compiled;

/// OpenSim 4.6 and musclesim on one path: round-off (m).
const LENGTH_TOL: f64 = 1e-12;
/// Moment arms against central differences of OpenSim's lengths (h = 1e-5 rad): their
/// truncation and round-off, bounded per row by |fd(h) - fd(h/2)| plus this (m).
const FD_TOL: f64 = 1e-9;
/// Moment arms against `computeMomentArm` at and inside the range ends (m).
const ARM_TOL: f64 = 1e-12;

#[test]
fn knee_extensors_follow_opensim_at_and_beyond_the_knee_range() {
    let imported = import_model(
        "gait2392_thelen2003muscle.osim",
        &options(Selection::Side('r'), true),
    );
    let model = compiled(&imported, false);
    let knee = model.coordinate("knee_angle_r").unwrap().0;
    let rows = fixture("gait2392_knee_range_ends.csv");
    let mut data = Data::new(&model);
    let (mut wl, mut wfd, mut wend, mut departure) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    let mut outside = 0;
    for r in &rows {
        let mut q = model.default_q();
        q[knee] = f(r, "knee_angle_r");
        fwd_position(&model, &q, &mut data).unwrap();
        let m = model.muscle(&r["muscle"]).unwrap().0;
        let (length, arm) = (data.length(m), data.arm(m, knee));
        let dl = (length - f(r, "length_m")).abs();
        assert!(dl < LENGTH_TOL, "{r:?}: length {length} ({dl:e} m off)");
        wl = wl.max(dl);
        let offset = f(r, "offset_rad");
        if offset > 0.0 {
            // Beyond the range: -dL/dq of OpenSim's (clamped) length.
            outside += 1;
            let (fd, fdh) = (f(r, "fd_m"), f(r, "fd_half_m"));
            let d = (arm - fd).abs();
            assert!(
                d < (fd - fdh).abs() + FD_TOL,
                "{r:?}: arm {arm} ({d:e} m off fd)"
            );
            wfd = wfd.max(d);
            departure = departure.max((f(r, "opensim_m") - fd).abs());
        } else {
            // At the end and inside: OpenSim's own moment arm (the stencil at the end would
            // straddle the kink).
            let d = (arm - f(r, "opensim_m")).abs();
            assert!(
                d < ARM_TOL,
                "{r:?}: arm {arm} ({d:e} m off computeMomentArm)"
            );
            wend = wend.max(d);
        }
    }
    assert_eq!(
        outside,
        2 * 6 * 4,
        "six offsets beyond each end, four muscles"
    );
    eprintln!(
        "gait2392 knee extensors at and beyond the knee's range vs OpenSim 4.6 ({} rows): length \
         {wl:e} m; moment arm beyond the range vs -dL/dq of OpenSim's lengths {wfd:e} m, at and \
         inside the ends vs computeMomentArm {wend:e} m; computeMomentArm departs from -dL/dq \
         beyond the range by up to {departure:e} m",
        rows.len()
    );
}
