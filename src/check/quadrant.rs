//! `quadrant-jump`: where a path wrap over a surface with a half-space quadrant (`x`, `-x`, ...)
//! engages or lets go, the length can jump, and with it the moment arm.
//!
//! With quadrant `all` a cylinder or sphere engages where the straight segment becomes tangent
//! to the surface, so the length and its derivative are continuous there (the wrapped length
//! equals the straight one at tangency; `tests/it/engagement.rs` holds the moment arm to 1e-6 m
//! across engagement). A half-space quadrant switches the wrap by the side of the surface the
//! path is on (OpenSim's `WrapCylinder`/`WrapSphere` quadrant rule, `geometry::wrap`), which
//! may happen while the wrapped path is far from the straight one: the length is then
//! discontinuous. Each switch of engagement between two samples of a coordinate is bisected to
//! [`SWITCH_TOL`] and the length compared on its two sides; a jump above [`JUMP_THRESHOLD`] is
//! one warning per muscle and wrap (the largest, with the coordinate, its value and the size).

use super::{format_coordinate, Emitter, Ranges};
use crate::model::{fwd_position, Data, Model};
use crate::spec::muscles::MuscleSpec;

/// Width (rad or m) to which a switch of engagement is bisected.
pub const SWITCH_TOL: f64 = 1e-10;
/// A length change across a switch larger than this (m) is a jump (continuity across
/// engagement holds to round-off, far below it).
pub const JUMP_THRESHOLD: f64 = 1e-6;

/// Whether each of muscle `m`'s wraps is engaged at `q`, and its length; `None` where the
/// position stage or the path fails.
fn engaged(model: &Model, data: &mut Data, m: usize, q: &[f64]) -> Option<(Vec<bool>, f64)> {
    fwd_position(model, q, data).ok()?;
    let unit = &model.muscles[m];
    let d = unit
        .path
        .drawn(data.kinematics(), data.joint_positions(q), 1)?;
    let mut on = vec![false; unit.path.wraps.len()];
    for w in d.path.wrap_of.iter().flatten() {
        on[*w] = true;
    }
    Some((on, data.length(m)))
}

/// The `quadrant-jump` warnings of muscle `m` over the sampled range of each coordinate it
/// crosses.
pub(super) fn warn_quadrant_jumps(
    model: &Model,
    data: &mut Data,
    m: usize,
    ranges: &Ranges,
    spec: Option<&MuscleSpec>,
    em: &mut Emitter,
) {
    let unit = &model.muscles[m];
    let half: Vec<usize> = (0..unit.path.wraps.len())
        .filter(|&k| !quadrant_is_all(&unit.path.wraps[k].surface))
        .collect();
    if half.is_empty() {
        return;
    }
    // Per wrap: the largest jump, at (coordinate, value).
    let mut worst: Vec<Option<(f64, usize, f64)>> = vec![None; unit.path.wraps.len()];
    let mut q = ranges.posture.clone();
    for &c in &unit.coordinates {
        let mut at = |x: f64, q: &mut Vec<f64>| {
            q.clone_from(&ranges.posture);
            q[c] = x;
            engaged(model, data, m, q)
        };
        let xs = ranges.samples(model, c);
        let states: Vec<Option<(Vec<bool>, f64)>> = xs.iter().map(|&x| at(x, &mut q)).collect();
        for i in 1..xs.len() {
            let (Some(s0), Some(s1)) = (&states[i - 1], &states[i]) else {
                continue;
            };
            for &k in half.iter().filter(|&&k| s0.0[k] != s1.0[k]) {
                // Bisect the switch of wrap k, keeping `a` on s0's side.
                let (mut a, mut b) = (xs[i - 1], xs[i]);
                let (mut la, mut lb) = (s0.1, s1.1);
                while (b - a).abs() > SWITCH_TOL {
                    let mid = 0.5 * (a + b);
                    let Some((on, l)) = at(mid, &mut q) else {
                        break;
                    };
                    if on[k] == s0.0[k] {
                        (a, la) = (mid, l);
                    } else {
                        (b, lb) = (mid, l);
                    }
                }
                let jump = (lb - la).abs();
                if jump > JUMP_THRESHOLD && worst[k].is_none_or(|(j, _, _)| jump > j) {
                    worst[k] = Some((jump, c, 0.5 * (a + b)));
                }
            }
        }
    }
    for (k, w) in worst.iter().enumerate() {
        let Some((jump, c, x)) = w else { continue };
        let co = &model.coordinates[*c];
        em.warn(
            "quadrant-jump",
            format!(
                "the path of muscle `{}` jumps by {:.3} mm where its wrap over surface `{}` switches at {} = {}: the length and moment arm are discontinuous there (a half-space quadrant)",
                unit.muscle.name,
                jump * 1e3,
                unit.path.wraps[k].name,
                co.name,
                format_coordinate(co.revolute, *x)
            ),
            "OpenSim's quadrant rule cuts the wrap on a plane; quadrant `all`, or a surface placed so that the path meets it only in its active half, keeps the path continuous",
            spec.and_then(|s| s.wraps.get(k)).map(|w| w.span.clone()),
        );
    }
}

fn quadrant_is_all(s: &crate::geometry::wrap::Surface) -> bool {
    s.quadrant() == crate::geometry::wrap::Quadrant::All
}
