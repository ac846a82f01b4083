//! Excitation CSV tables: parsed tables must have increasing finite times and excitations in
//! [0, 1], and evaluating them anywhere must give a value in [0, 1].
#![no_main]

use std::hint::black_box;

use libfuzzer_sys::fuzz_target;
use musclesim::simulate::ExcitationFn;
use musclesim::values::parse_excitation_csv;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let table = match parse_excitation_csv(text, "excitation.csv") {
        Ok(table) => table,
        Err(e) => {
            black_box(e);
            return;
        }
    };
    let (t, u) = (&table.t, &table.u);
    let f = ExcitationFn::Table {
        t: t.clone(),
        u: u.clone(),
    };
    assert_eq!(t.len(), u.len());
    assert!(!t.is_empty());
    assert!(t.iter().all(|x| x.is_finite()));
    assert!(
        t.windows(2).all(|w| w[0] < w[1]),
        "times not increasing: {t:?}"
    );
    assert!(u.iter().all(|x| (0.0..=1.0).contains(x)), "{u:?}");
    // Before, at, between and after the samples.
    let mut probes = vec![f64::NEG_INFINITY, f64::MIN, -1e300, 0.0, 1e300, f64::MAX];
    probes.push(f64::INFINITY);
    for w in t.windows(2) {
        // Interior points computed without forming w[1] - w[0] (which may overflow).
        for a in [0.1, 0.5, 0.9] {
            probes.push(w[0] * (1.0 - a) + w[1] * a);
        }
    }
    probes.extend(t.iter().copied());
    for p in probes {
        let v = f.value(p);
        assert!((0.0..=1.0).contains(&v), "value({p}) = {v} for {t:?} {u:?}");
        black_box(v);
    }
});
