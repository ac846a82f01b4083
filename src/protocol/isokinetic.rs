//! Isokinetic exertions (Thelen 2003, Figs. 4-5 and the Results text): the tested joint driven
//! at a constant speed across the protocol's range while the agonists are excited; the peak
//! torque and its angle, the torque-angle curve, and (for the run the `<power>` window names)
//! the mean power of [`super::power`].

use crate::simulate::{Motion, SimError};
use crate::spec::protocols::{Isokinetic, Mode};

use super::key::{Quantity, SeriesKey, Sweep};
use super::measure::{exert, Context, Exertion};
use super::{Outcome, Series};

/// The ramp of one run: from, to (rad), speed (rad/s) and its duration (s).
#[derive(Clone, Copy, Debug)]
pub struct Ramp {
    pub from: f64,
    pub to: f64,
    pub speed: f64,
    pub duration: f64,
}

impl Ramp {
    /// +1 when the coordinate rises, -1 when it falls.
    pub fn heading(&self) -> f64 {
        (self.to - self.from).signum()
    }

    /// The coordinate at time t (rad).
    pub fn at(&self, t: f64) -> f64 {
        self.from + self.heading() * self.speed * t
    }
}

/// One run of the sweep of `p` at `speed` (rad/s) in `mode`.
pub fn isokinetic(
    cx: &Context<'_>,
    p: &Isokinetic,
    speed: f64,
    mode: Mode,
) -> Result<Outcome, SimError> {
    let dir = cx.direction;
    let (a, b) = (p.range.from, p.range.to);
    let (lo, hi) = (a.min(b), a.max(b));
    // Shortening moves the coordinate in the tested direction (agonist moment arms have the
    // direction's sign, so dL = -r dq < 0).
    let forward = (mode == Mode::Shortening) == (dir.sign > 0.0);
    let (from, to) = if forward { (lo, hi) } else { (hi, lo) };
    let ramp = Ramp {
        from,
        to,
        speed,
        duration: (hi - lo) / speed,
    };
    let mut q = cx.base_q();
    let mut motions: Vec<Motion> = q.iter().map(|v| Motion::Locked(*v)).collect();
    motions[dir.coordinate] = Motion::Ramp { from, to, speed };
    q[dir.coordinate] = 0.5 * (lo + hi);
    let mut run = exert(
        cx,
        Exertion {
            reference_q: q,
            motions,
            duration: ramp.duration,
        },
    )?;
    let (t_peak, peak) = run.peak()?;
    let name = &p.common.name.value;
    let key = SeriesKey::new(name, &dir.name, Some(Sweep { mode, speed }));
    let mut out = Outcome {
        stats: run.stats,
        ..Default::default()
    };
    out.insert(key.measure(Quantity::PeakTorque), peak);
    out.insert(
        key.measure(Quantity::PeakAngleDeg),
        ramp.at(t_peak).to_degrees(),
    );
    if let Some(pw) = p.power.as_ref().filter(|pw| pw.measures(speed, mode)) {
        let power = super::power::mean_power(&mut run, &ramp, pw)?;
        let key = SeriesKey::new(name, &dir.name, None);
        out.insert(key.measure(Quantity::Power), power);
    }
    if cx.opts.skip_series {
        return Ok(out);
    }
    let dt = cx.study.integrator.output_interval;
    let n = (ramp.duration / dt).ceil() as usize;
    let (ts, taus) = run.sampled_torque(dt, n, ramp.duration)?;
    let ang = ts.iter().map(|t| ramp.at(*t).to_degrees()).collect();
    out.series.insert(
        key,
        Series {
            columns: vec![
                ("time_s".into(), ts),
                ("angle_deg".into(), ang),
                ("torque_nm".into(), taus),
            ],
        },
    );
    Ok(out)
}
