//! The twitch (Thelen 2003, Table 3, Fig. 3): a short pulse on the agonists of a locked joint;
//! contraction time = onset to peak torque, one-half relaxation time = peak to the first fall
//! to half the peak.

use crate::simulate::SimError;
use crate::spec::protocols::Twitch;

use super::isometric::{finish, hold};
use super::key::Quantity;
use super::measure::{unmeasurable, Context};
use super::Outcome;

/// A twitch of `p` at `angle` (rad): the isometric measures, contraction and half-relaxation
/// times.
pub fn twitch(cx: &Context<'_>, p: &Twitch, angle: f64) -> Result<Outcome, SimError> {
    let mut h = hold(cx, angle, p.duration.value, Quantity::ContractionTime)?;
    let duration = h.duration;
    // A peak at the end of the run is no twitch peak: the torque was still rising.
    if h.t_peak >= duration * (1.0 - 1e-9) {
        return Err(unmeasurable(
            Quantity::ContractionTime.name(),
            format!(
                "torque was still rising at the end of the run ({duration} s): no twitch peak \
                 inside it"
            ),
        ));
    }
    h.out
        .insert(h.key.measure(Quantity::ContractionTime), h.t_peak - h.t_on);
    let half = h.run.crossing(h.t_peak, 0.5 * h.peak, false)?;
    let half = half.ok_or_else(|| {
        unmeasurable(
            Quantity::HalfRelaxationTime.name(),
            format!(
                "torque never fell to half its peak ({:.6} N m) before the end of the run at \
                 {duration} s",
                0.5 * h.peak
            ),
        )
    })?;
    h.out
        .insert(h.key.measure(Quantity::HalfRelaxationTime), half - h.t_peak);
    finish(cx, h)
}
