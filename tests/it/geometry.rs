//! The geometry room (`musclesim::geometry`) against OpenSim 4.6 fixtures in
//! tests/data/opensim/ (written by tools/opensim_function_fixtures.py and
//! tools/opensim_wrap_fixtures.py; OpenSim is not needed at test time).

use musclesim::geometry::function::Function;
use std::collections::BTreeMap;

fn data(name: &str) -> String {
    let path = format!("{}/tests/data/opensim/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn list(v: &str) -> Vec<f64> {
    v.split(';').map(|a| a.parse().unwrap()).collect()
}

/// The functions declared in the fixture's `# function NAME KIND key=value ...` header lines.
fn fixture_functions(text: &str) -> BTreeMap<String, Function> {
    let mut out: BTreeMap<String, Function> = BTreeMap::new();
    for line in text.lines().filter_map(|l| l.strip_prefix("# function ")) {
        let mut words = line.split_whitespace();
        let name = words.next().unwrap().to_string();
        let kind = words.next().unwrap();
        let p: BTreeMap<&str, &str> = words.map(|w| w.split_once('=').unwrap()).collect();
        let num = |k: &str| p[k].parse::<f64>().unwrap();
        let f = match kind {
            "Constant" => Function::constant(num("value")),
            "LinearFunction" => Function::linear(num("slope"), num("intercept")),
            "PiecewiseLinearFunction" => Function::piecewise_linear(&list(p["x"]), &list(p["y"])),
            "SimmSpline" => Function::simm_spline(&list(p["x"]), &list(p["y"])),
            "PolynomialFunction" => Function::polynomial(&list(p["coefficients"])),
            "MultiplierFunction" => Function::multiplier(num("scale"), out[p["inner"]].clone()),
            other => panic!("unknown kind {other}"),
        };
        out.insert(name, f.unwrap());
    }
    out
}

#[test]
fn functions_equal_opensim_to_1e12() {
    let text = data("opensim_functions.csv");
    let functions = fixture_functions(&text);
    assert_eq!(functions.len(), 12);
    let mut rows = 0;
    let mut worst = [0.0f64; 3];
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let c: Vec<&str> = line.split(',').collect();
        let x: f64 = c[1].parse().unwrap();
        let want: Vec<f64> = c[2..5].iter().map(|a| a.parse().unwrap()).collect();
        let got = functions[c[0]].eval(x);
        for (k, (g, w)) in [got.value, got.d1, got.d2].iter().zip(&want).enumerate() {
            let err = (g - w).abs() / (1.0 + w.abs());
            worst[k] = worst[k].max(err);
            assert!(
                err <= 1e-12,
                "{} at x={x}: derivative {k}: {g} vs OpenSim {w}",
                c[0]
            );
        }
        rows += 1;
    }
    assert_eq!(rows, 553);
    eprintln!(
        "functions vs OpenSim: worst value {:.1e}, d1 {:.1e}, d2 {:.1e}",
        worst[0], worst[1], worst[2]
    );
}

use musclesim::geometry::wrap::{cylinder::Cylinder, sphere::Sphere, Quadrant, Surface, WrapError};
use nalgebra::{Rotation3, Vector3};

/// The length of P-S over `surface` (surface frame): the wrap's, or straight when it does not
/// engage or a point is inside (as OpenSim).
fn wrapped_length(surface: &Surface, p: &Vector3<f64>, s: &Vector3<f64>) -> f64 {
    match surface.wrap(p, s) {
        Ok(Some(w)) => w.length,
        Ok(None) | Err(WrapError::Inside { .. }) => (p - s).norm(),
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn wraps_agree_with_opensim() {
    let text = data("opensim_wrap_fixtures.csv");
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    // worst |ours - OpenSim| per (surface, quadrant, sweep), and the sample count
    let mut worst: BTreeMap<String, (f64, usize)> = BTreeMap::new();
    for line in lines {
        let c: Vec<&str> = line.split(',').collect();
        let f = |name: &str| c[col(name)].parse::<f64>().unwrap();
        let v = |a: &str, b: &str, d: &str| Vector3::new(f(a), f(b), f(d));
        let quadrant = Quadrant::parse(c[col("quadrant")]).unwrap();
        let surface = match c[col("surface")] {
            "cylinder" => {
                Surface::Cylinder(Cylinder::new(f("radius"), f("length"), quadrant).unwrap())
            }
            "sphere" => Surface::Sphere(Sphere::new(f("radius"), quadrant).unwrap()),
            other => panic!("{other}"),
        };
        // OpenSim's xyz_body_rotation: body-fixed X, then Y, then Z.
        let rot = Rotation3::from_axis_angle(&Vector3::x_axis(), f("rx"))
            * Rotation3::from_axis_angle(&Vector3::y_axis(), f("ry"))
            * Rotation3::from_axis_angle(&Vector3::z_axis(), f("rz"));
        let origin = v("tx", "ty", "tz");
        let local = |g: Vector3<f64>| rot.inverse() * (g - origin);
        let (p, s) = (local(v("px", "py", "pz")), local(v("sx", "sy", "sz")));
        let ours = wrapped_length(&surface, &p, &s);
        let theirs = f("opensim_length");
        let key = format!(
            "{} {} {}",
            c[col("surface")],
            c[col("quadrant")],
            c[col("sweep")]
        );
        let e = worst.entry(key.clone()).or_insert((0.0, 0));
        e.0 = e.0.max((ours - theirs).abs());
        e.1 += 1;
        // Exact where OpenSim computes the geodesic: quadrant `all` and `x` in the plane
        // perpendicular to a cylinder's axis, every sphere case but `-y`, past a cylinder's end.
        // Elsewhere OpenSim's path is not the geodesic (its cylinder's apex-plane tangent
        // heights with an axial offset; its quadrant rules when both points are on the inactive
        // side: a cylinder wrap of more than a full turn, a sphere path from tangent points of
        // both ways round), so ours, the shortest, is never longer.
        let cylinder_oblique = key.starts_with("cylinder") && key.ends_with("oblique");
        let exact = !cylinder_oblique && !key.contains(" -y ");
        let what = format!("{key}: P {p:?} S {s:?}: musclesim {ours} vs OpenSim {theirs}");
        if exact {
            assert!((ours - theirs).abs() <= 1e-6, "{what}");
        } else {
            assert!(ours <= theirs + 1e-9, "{what}");
        }
    }
    for (k, (e, n)) in &worst {
        eprintln!("{k}: {n} samples, worst |L - L_OpenSim| = {e:.2e} m");
    }
    // The measured departures (module docs of geometry::wrap): the cylinder's apex-plane
    // construction with an axial offset, quadrant all and x.
    assert!(worst["cylinder all oblique"].0 < 2e-5 && worst["cylinder x oblique"].0 < 4e-3);
    assert_eq!(worst.values().map(|v| v.1).sum::<usize>(), 733);
}

/// Central differences of `wrapped_length` against the analytic gradient at a wrapped pose.
fn check_gradient(surface: &Surface, p: Vector3<f64>, s: Vector3<f64>, tol: f64) {
    let w = surface.wrap(&p, &s).unwrap().unwrap();
    let h = 1e-6;
    for k in 0..3 {
        let e = Vector3::ith(k, h);
        let dp = (wrapped_length(surface, &(p + e), &s) - wrapped_length(surface, &(p - e), &s))
            / (2.0 * h);
        let ds = (wrapped_length(surface, &p, &(s + e)) - wrapped_length(surface, &p, &(s - e)))
            / (2.0 * h);
        assert!(
            (dp - w.grad_p[k]).abs() < tol,
            "dL/dP[{k}]: {dp} vs {}",
            w.grad_p[k]
        );
        assert!(
            (ds - w.grad_s[k]).abs() < tol,
            "dL/dS[{k}]: {ds} vs {}",
            w.grad_s[k]
        );
    }
    // Envelope theorem: the gradient is the unit vector from each tangent point.
    if (p - w.t1).norm() > 0.0 {
        assert!((w.grad_p - (p - w.t1).normalize()).norm() < 1e-12);
        assert!((w.grad_s - (s - w.t2).normalize()).norm() < 1e-12);
    }
}

#[test]
fn wrap_gradients_match_central_differences() {
    let cyl = Surface::Cylinder(Cylinder::new(0.03, 0.2, Quadrant::All).unwrap());
    let sph = Surface::Sphere(Sphere::new(0.03, Quadrant::All).unwrap());
    let cyl_x = Surface::Cylinder(Cylinder::new(0.03, 0.2, Quadrant::parse("x").unwrap()).unwrap());
    let sph_y = Surface::Sphere(Sphere::new(0.03, Quadrant::parse("-y").unwrap()).unwrap());
    let cases = [
        (
            Vector3::new(0.004, 0.06, 0.0),
            Vector3::new(0.01, -0.05, 0.0),
        ),
        (
            Vector3::new(0.004, 0.06, -0.015),
            Vector3::new(-0.02, -0.045, 0.025),
        ),
        (
            Vector3::new(-0.05, 0.02, 0.01),
            Vector3::new(0.045, -0.01, -0.03),
        ),
    ];
    for (p, s) in cases {
        check_gradient(&cyl, p, s, 1e-8);
        check_gradient(&sph, p, s, 1e-8);
        check_gradient(&cyl_x, p, s, 1e-8);
        check_gradient(&sph_y, p, s, 1e-8);
    }
}

#[test]
fn gradient_is_continuous_through_engagement() {
    // S = (x, -0.08, 0.01) swept across the pose where the straight segment from P grazes the
    // surface: found by bisection to 1e-13 m, the length and its gradient on either side of it
    // (1e-9 m away) differ by less than 1e-9 m and 1e-6 (no jump; the gradient's own rate of
    // change here is about 10 per metre).
    for surface in [
        Surface::Cylinder(Cylinder::new(0.03, 0.2, Quadrant::All).unwrap()),
        Surface::Sphere(Sphere::new(0.03, Quadrant::All).unwrap()),
    ] {
        let p = Vector3::new(0.03, 0.08, 0.01);
        let at = |x: f64| Vector3::new(x, -0.08, 0.01);
        let engaged = |x: f64| surface.wrap(&p, &at(x)).unwrap().is_some();
        let grad = |x: f64| match surface.wrap(&p, &at(x)).unwrap() {
            Some(w) => w.grad_s,
            None => (at(x) - p).normalize(),
        };
        let (mut lo, mut hi) = (0.02, 0.04);
        assert!(engaged(lo) && !engaged(hi));
        while hi - lo > 1e-13 {
            let mid = 0.5 * (lo + hi);
            if engaged(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let (a, b) = (lo - 1e-9, hi + 1e-9);
        assert!(engaged(a) && !engaged(b));
        let jump_l =
            (wrapped_length(&surface, &p, &at(a)) - wrapped_length(&surface, &p, &at(b))).abs();
        let jump_g = (grad(a) - grad(b)).norm();
        assert!(
            jump_l < 1e-9 && jump_g < 1e-6,
            "{surface:?}: length jump {jump_l:e}, gradient jump {jump_g:e}"
        );
    }
}

mod ellipsoid_fixtures {
    use super::data;
    use musclesim::geometry::wrap::ellipsoid::{Ellipsoid, Method};
    use musclesim::geometry::wrap::{Quadrant, WrapError, WrapResult};
    use nalgebra::{Rotation3, Vector3};
    use std::collections::BTreeMap;

    /// One row of opensim_ellipsoid_fixtures.csv in the ellipsoid's frame.
    pub struct Sample {
        pub key: String,
        pub surface: Ellipsoid,
        pub p: Vector3<f64>,
        pub s: Vector3<f64>,
        pub opensim_length: f64,
        pub opensim_wrapped: bool,
    }

    pub fn samples() -> Vec<Sample> {
        let text = data("opensim_ellipsoid_fixtures.csv");
        let mut lines = text.lines().filter(|l| !l.starts_with('#'));
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
        lines
            .map(|line| {
                let c: Vec<&str> = line.split(',').collect();
                let f = |name: &str| c[col(name)].parse::<f64>().unwrap();
                let v = |a: &str, b: &str, d: &str| Vector3::new(f(a), f(b), f(d));
                let method = match c[col("method")] {
                    "hybrid" => Method::Hybrid,
                    "midpoint" => Method::Midpoint,
                    "axial" => Method::Axial,
                    other => panic!("{other}"),
                };
                let quadrant = Quadrant::parse(c[col("quadrant")]).unwrap();
                let surface = Ellipsoid::new(v("ax", "ay", "az"), quadrant, method).unwrap();
                let rot = Rotation3::from_axis_angle(&Vector3::x_axis(), f("rx"))
                    * Rotation3::from_axis_angle(&Vector3::y_axis(), f("ry"))
                    * Rotation3::from_axis_angle(&Vector3::z_axis(), f("rz"));
                let origin = v("tx", "ty", "tz");
                let local = |g: Vector3<f64>| rot.inverse() * (g - origin);
                Sample {
                    key: format!(
                        "{}x{}x{} mm {} {} {} {}",
                        f("ax") * 1e3,
                        f("ay") * 1e3,
                        f("az") * 1e3,
                        c[col("method")],
                        c[col("quadrant")],
                        c[col("pose")],
                        c[col("sweep")]
                    ),
                    surface,
                    p: local(v("px", "py", "pz")),
                    s: local(v("sx", "sy", "sz")),
                    opensim_length: f("opensim_length"),
                    opensim_wrapped: f("points") == 4.0,
                }
            })
            .collect()
    }

    pub fn length_of(
        r: Result<Option<WrapResult>, WrapError>,
        p: &Vector3<f64>,
        s: &Vector3<f64>,
    ) -> (f64, bool) {
        match r {
            Ok(Some(w)) => (w.length, true),
            Ok(None) | Err(WrapError::Inside { .. }) => ((p - s).norm(), false),
            Err(e) => panic!("{e}"),
        }
    }

    /// Every synthetic ellipsoid case against OpenSim 4.6 (tools/opensim_wrap_fixtures.py):
    /// ours (OpenSim's plane construction, its arc integrated exactly) within the issue's
    /// 1e-4 m in length with the same engagement, except the one measured miss below; and the
    /// geodesic from the same start, measured to show why it is not used (up to 4.2e-3 m off
    /// where a quadrant forces the side).
    #[test]
    fn ellipsoid_wraps_agree_with_opensim() {
        let mut worst: BTreeMap<String, (f64, f64, usize)> = BTreeMap::new();
        let (mut misses, mut n) = (Vec::new(), 0);
        for x in samples() {
            let (ours, wrapped) = length_of(x.surface.wrap(&x.p, &x.s), &x.p, &x.s);
            let (geo, _) = length_of(x.surface.wrap_geodesic(&x.p, &x.s), &x.p, &x.s);
            let e = worst.entry(x.key.clone()).or_default();
            let d = (ours - x.opensim_length).abs();
            e.0 = e.0.max(d);
            e.1 = e.1.max((geo - x.opensim_length).abs());
            e.2 += 1;
            n += 1;
            if d > 1e-4 || wrapped != x.opensim_wrapped {
                misses.push(format!(
                    "{}: P {:?} S {:?}: {ours} vs OpenSim {}",
                    x.key,
                    x.p.as_slice(),
                    x.s.as_slice(),
                    x.opensim_length
                ));
            }
        }
        for (k, (o, g, n)) in &worst {
            eprintln!("{k}: {n} samples, |L - L_OpenSim| ours {o:.2e} m, geodesic {g:.2e} m");
        }
        assert_eq!(n, 1201);
        // Measured miss: the sphere-shaped ellipsoid, quadrant -y, one insertion of the oblique
        // sweep (in both poses). OpenSim's tangent-point iteration, started from the mirrored
        // c1, converges to the tangent point on the far side of P's two; ours takes the pair
        // that wraps one way round the side of c1, or the nearer to the start; OpenSim's is
        // 23.5 mm shorter there.
        for m in &misses {
            eprintln!("miss: {m}");
        }
        assert!(misses.len() <= 2, "{misses:#?}");
        assert!(
            misses
                .iter()
                .all(|m| m.starts_with("25x25x25 mm hybrid -y")),
            "{misses:#?}"
        );
    }
}
