//! Recorded motions (`simulate --prescribe COORD=FILE`): the first byte picks the format (`c`
//! CSV, anything else OpenSim storage), the rest is the file. A parsed series has at least
//! four finite, increasing times and finite values, and its spline gives finite q, v and a at
//! and between the samples.
#![no_main]

use std::hint::black_box;

use libfuzzer_sys::fuzz_target;
use musclesim::simulate::Motion;
use musclesim::spec::motion::{parse_motion, MotionFormat, MIN_ROWS, MIN_TIME_STEP};

fuzz_target!(|data: &[u8]| {
    let Some((first, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let format = if *first == b'c' {
        MotionFormat::Csv
    } else {
        MotionFormat::Storage
    };
    let columns = ["q".to_string(), "q_deg".to_string()];
    let s = match parse_motion(text, "motion", format, &columns) {
        Ok(s) => s,
        Err(e) => {
            assert!(e.has_errors());
            black_box(e);
            return;
        }
    };
    assert!(s.t.len() >= MIN_ROWS && s.t.len() == s.values.len());
    assert!(s.t.windows(2).all(|w| w[1] - w[0] >= MIN_TIME_STEP), "{:?}", s.t);
    assert!(s.values.iter().all(|v| v.is_finite()));
    let m = Motion::spline(&s.t, &s.values).expect("a valid series makes a spline");
    let mut probes = s.t.clone();
    for w in s.t.windows(2) {
        probes.push(0.5 * (w[0] + w[1]));
    }
    for p in probes {
        let (q, v, a) = m.at(p);
        assert!(q.is_finite() && v.is_finite() && a.is_finite(), "at {p}: {q} {v} {a}");
    }
});
