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
