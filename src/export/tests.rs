use nalgebra::{Unit, UnitQuaternion, Vector3};

use super::osim::{body_xyz, function_xml};
use crate::diagnostics::{Diagnostics, LineIndex};
use crate::geometry::function::Function;

#[test]
fn body_fixed_angles_rebuild_the_rotation() {
    // R = Rx(a) Ry(b) Rz(c) rebuilt by the importer's own convention, on axes in every octant
    // and angles up to the gimbal edge.
    for (k, axis) in [
        Vector3::new(-0.10501355, -0.17402245, 0.97912632),
        Vector3::new(1.0, 2.0, -3.0),
        Vector3::new(-0.3, 0.9, 0.1),
    ]
    .iter()
    .enumerate()
    {
        for angle in [-3.0, -1.2, 0.0, 0.4, 1.5, 3.1] {
            let q = UnitQuaternion::from_axis_angle(&Unit::new_normalize(*axis), angle);
            let back = crate::import::chain::body_xyz(body_xyz(&q));
            let d = (q.to_rotation_matrix().matrix() - back.to_rotation_matrix().matrix())
                .abs()
                .max();
            assert!(d < 1e-15, "axis {k}, angle {angle}: {d:e}");
        }
    }
}

/// At and next to gimbal lock (R\[0,2\] = +-1: a URDF `rpy="+-pi/2 p +-pi/2"`) the angles still
/// rebuild the rotation (the first version took a and c from round-off there: 0.72 off).
#[test]
fn body_fixed_angles_rebuild_the_rotation_at_gimbal_lock() {
    use std::f64::consts::FRAC_PI_2;
    for (roll, pitch, yaw) in [
        (FRAC_PI_2, 0.77, FRAC_PI_2),
        (FRAC_PI_2, 0.3, FRAC_PI_2),
        (-FRAC_PI_2, -0.5, FRAC_PI_2),
        (-FRAC_PI_2, 0.0, -FRAC_PI_2),
        (0.4, FRAC_PI_2, 0.0),
        (0.4, -FRAC_PI_2, 1.1),
        (0.4, FRAC_PI_2 - 1e-10, 1.1),
        (0.4, FRAC_PI_2 - 1e-7, -2.0),
    ] {
        let q = UnitQuaternion::from_euler_angles(roll, pitch, yaw);
        let back = crate::import::chain::body_xyz(body_xyz(&q));
        let d = (q.to_rotation_matrix().matrix() - back.to_rotation_matrix().matrix())
            .abs()
            .max();
        assert!(d < 1e-9, "rpy ({roll}, {pitch}, {yaw}): {d:e}");
    }
}

/// Each function kind written and read back by the `.osim` reader evaluates the same.
#[test]
fn every_function_kind_reads_back_the_same() {
    let x = [-2.0, -0.5, 0.3, 1.7];
    let y = [0.01, -0.02, 0.05, 0.0];
    let spline = Function::simm_spline(&x, &y).unwrap();
    let kinds = [
        Function::constant(0.25).unwrap(),
        Function::linear(-1.5, 0.125).unwrap(),
        Function::piecewise_linear(&x, &y).unwrap(),
        spline.clone(),
        Function::polynomial(&[0.5, -1.0, 2.0]).unwrap(),
        Function::multiplier(1.07, spline).unwrap(),
    ];
    for f in &kinds {
        let mut text = String::from("<holder>\n");
        function_xml(&mut text, 1, f, Some("function"));
        text.push_str("</holder>\n");
        let index = LineIndex::new("f.xml", text.as_str());
        let el = crate::spec::xml::parse(&index, &Default::default()).unwrap();
        let mut d = Diagnostics::new();
        let back =
            crate::osim::function::read_in(&el, &mut d).unwrap_or_else(|| panic!("{d}\n{text}"));
        for t in [-3.0, -2.0, -1.1, 0.0, 0.3, 1.0, 1.7, 2.5] {
            let (a, b) = (f.eval(t), back.function.eval(t));
            assert_eq!((a.value, a.d1, a.d2), (b.value, b.d1, b.d2), "{f:?} at {t}");
        }
    }
}
