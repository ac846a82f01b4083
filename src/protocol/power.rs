//! Mean power (Thelen 2003, Table 5): over the `<power>` window of the isokinetic run it
//! names, `P = (1 / (t1 - t0)) int_t0^t1 tau(t) omega dt`, with `t0`, `t1` the times at which
//! the ramp passes the window's angles and `omega` the ramp speed.

use crate::simulate::SimError;
use crate::spec::protocols::{Mode, PowerSpec};

use super::isokinetic::Ramp;
use super::key::Quantity;
use super::measure::{unmeasurable, Exerted};

impl PowerSpec {
    /// Whether this window is measured on the run at `speed` (rad/s) in `mode`.
    pub fn measures(&self, speed: f64, mode: Mode) -> bool {
        (self.speed - speed).abs() < 1e-12 && self.mode == mode
    }
}

/// The mean power (W) of the run over the window.
pub fn mean_power(run: &mut Exerted<'_>, ramp: &Ramp, pw: &PowerSpec) -> Result<f64, SimError> {
    let (from, speed, duration) = (ramp.from, ramp.speed, ramp.duration);
    let heading = ramp.heading();
    // Times at which the ramp passes the window's angles.
    let ta = ((pw.from - from) * heading / speed).clamp(0.0, duration);
    let tb = ((pw.to - from) * heading / speed).clamp(0.0, duration);
    let (t0, t1) = (ta.min(tb), ta.max(tb));
    if !(t1 > t0) {
        return Err(unmeasurable(
            Quantity::Power.name(),
            format!(
                "the window {} to {} deg is not crossed by the ramp from {} to {} deg",
                pw.from.to_degrees(),
                pw.to.to_degrees(),
                from.to_degrees(),
                ramp.to.to_degrees()
            ),
        ));
    }
    let work = run.torque_integral(t0, t1)? * speed;
    Ok(work / (t1 - t0))
}
