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
