//! Limits on the work an input may ask for. Every count that sizes an allocation or a loop and
//! is derived from numbers a user wrote (a file attribute or a command-line flag) is checked
//! against one of these before anything is allocated; beyond it the input is refused with a
//! diagnostic at the attribute (files) or naming the flag (command line). The README's
//! "Limits" table lists the same values.
//!
//! The limits are far above anything a dynamometer study needs (the shipped protocols have
//! series of at most 2 001 rows, sweeps of 61 angles and 32 simulations per protocol) and far
//! below what exhausts memory (a series row is a few numbers, so 10^6 rows are tens of MB).

/// Largest input file, bytes (64 MiB), counted on the bytes read (devices and pipes too).
pub const MAX_FILE_BYTES: u64 = 64 * 1024 * 1024;

/// Most rows of one output time series: run duration / output interval + 1 (`simulate
/// --t-end / --output-interval`, a protocol's duration or sweep time / `output_interval`).
pub const MAX_SERIES_ROWS: usize = 1_000_000;

/// Most angles of one sweep: |to - from| / step + 1 (a `torque_angle` protocol's `step_deg`,
/// `inspect --step-deg`).
pub const MAX_SWEEP_POINTS: usize = 100_000;

/// Most simulations one protocol asks for: tests x speeds x modes.
pub const MAX_SIMULATIONS_PER_PROTOCOL: usize = 10_000;

/// Most samples of an excitation table (`simulate --excitation muscle=file.csv`).
pub const MAX_EXCITATION_SAMPLES: usize = 1_000_000;

/// Most rows of a recorded motion (`simulate --prescribe COORD=FILE`).
pub const MAX_MOTION_ROWS: usize = 1_000_000;

/// Most columns of a recorded motion's label line (an OpenSim states file of a full-body model
/// has a few hundred).
pub const MAX_MOTION_COLUMNS: usize = 10_000;

/// Longest line of a recorded motion, bytes.
pub const MAX_LINE_BYTES: usize = 1024 * 1024;

/// Plausible body height of a subject (`--height`), m: outside it the value is refused (175 is
/// centimetres, not a 175 m subject).
pub const SUBJECT_HEIGHT_M: (f64, f64) = (0.4, 2.8);

/// Plausible body mass of a subject (`--mass`), kg.
pub const SUBJECT_MASS_KG: (f64, f64) = (2.0, 400.0);

/// Farthest a path point may lie from its link's origin, m (after subject scaling). Beyond
/// 0.5 m `validate` warns (`far-path-point`); beyond this the model is refused
/// (`path-point-out-of-range`).
pub const MAX_PATH_POINT_DISTANCE_M: f64 = 10.0;

/// Most worker threads (`--jobs`): more only adds threads with nothing to do (10 000 took over
/// 30 s for the 96 simulations of `reproduce --json`).
pub const MAX_JOBS: usize = 256;

/// The number of grid points from 0 to `extent` in steps of `step`, both ends included
/// (`floor(extent / step + 1e-9) + 1`, so an extent that is a whole number of steps is not
/// rounded up), or `None` when it is not finite or above `max`. `extent` >= 0 and `step` > 0
/// are the caller's to check; a NaN gives `None`.
pub fn grid_points(extent: f64, step: f64, max: usize) -> Option<usize> {
    let n = extent / step;
    // `!(n <= max)` rejects NaN as well as too many.
    if !(n.is_finite() && n >= 0.0 && n < max as f64) {
        return None;
    }
    Some((n + 1e-9).floor() as usize + 1)
}

/// `x` > 0 rounded up to three significant digits, for a hint ("an interval of at least
/// 1.81e-3 s") that is itself within the limit.
pub fn round_up_3(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    let unit = 10f64.powf(x.log10().floor() - 2.0);
    // The 1e-9 keeps a value that is already three digits (2.5e-6) from going up by round-off.
    (x / unit - 1e-9).ceil() * unit
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_points_counts_both_ends_and_refuses_beyond_the_limit() {
        assert_eq!(grid_points(1.0, 1e-3, MAX_SERIES_ROWS), Some(1001));
        assert_eq!(grid_points(60.0, 1.0, MAX_SWEEP_POINTS), Some(61));
        assert_eq!(grid_points(0.0, 1.0, 10), Some(1));
        assert_eq!(grid_points(1.0, 1e-12, MAX_SERIES_ROWS), None);
        assert_eq!(grid_points(1.0, 0.0, MAX_SERIES_ROWS), None);
        assert_eq!(grid_points(f64::NAN, 1.0, MAX_SERIES_ROWS), None);
        assert_eq!(grid_points(f64::INFINITY, 1.0, MAX_SERIES_ROWS), None);
        // Just below and at the limit.
        assert_eq!(grid_points(9.0, 1.0, 10), Some(10));
        assert_eq!(grid_points(10.0, 1.0, 10), None);
    }

    #[test]
    fn round_up_3_keeps_three_digits_and_never_rounds_down() {
        assert_eq!(
            format!("{:.2e}", round_up_3(1.8000180001800019e-3)),
            "1.81e-3"
        );
        assert_eq!(format!("{:.2e}", round_up_3(2.5e-6)), "2.50e-6");
        assert!(round_up_3(1.8000180001800019e-3) >= 1.8000180001800019e-3);
    }
}
