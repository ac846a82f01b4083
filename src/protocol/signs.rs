//! Moment-arm signs against a direction's roles: the warnings `prepare` adds to a protocol file.
//!
//! A muscle's role in a direction (agonist, antagonist, neither; [`super::roles`]) is either the
//! sign of its moment arm about the tested coordinate at the exertion's reference posture (the
//! sign rule), or the direction's `agonists="..."` / `antagonists="..."` lists. Moment arms are
//! r = -dL/dq of the position stage (`model::fwd_position`); nothing here is an equation of
//! Thelen (2003). Two warnings, each at the `<direction>`:
//!
//! - `sign-change` (the sign rule): a muscle's moment arm changes sign over the angles the
//!   file's protocols test the direction at (test angles, ranges), so the rule makes it an
//!   agonist in some exertions and an antagonist in others. Given with the muscle and the angle
//!   of the first change (bisected to 1e-6 of the sweep step).
//! - `wrong-sign` (the lists): a listed agonist's moment arm has the sign opposite to the
//!   direction's (a listed antagonist's, the direction's sign) somewhere in the joint's range
//!   (its URDF limits, else the protocols' angles). Given with the muscle, the angle of the
//!   largest wrong-signed arm and that arm.
//!
//! An arm within `check::SIGN_THRESHOLD` (1e-6 m) of zero has no sign, as in `validate`'s
//! `moment-arm-sign`. Sweeps take at most [`MAX_SAMPLES`] postures at steps of at most
//! `validate`'s (`check::REVOLUTE_STEP`, 1 deg, or `check::PRISMATIC_STEP`, 1 mm), so the work is
//! bounded whatever the file says.

use crate::check::{format_coordinate, PRISMATIC_STEP, REVOLUTE_STEP, SIGN_THRESHOLD};
use crate::diagnostics::{Diagnostic, Diagnostics};
use crate::model::{fwd_position, Data, Model};
use crate::spec::protocols::{DirectionSpec, ProtocolFile};

use super::Direction;

/// Most postures of one sweep (a wider range is swept at a coarser step).
pub const MAX_SAMPLES: usize = 721;

/// What the sweeps of one direction share: the model, the held posture, one Data.
struct Probe<'a> {
    model: &'a Model,
    dir: &'a Direction,
    q: Vec<f64>,
    data: Data,
}

impl Probe<'_> {
    /// The moment arms (m) of `muscles` about the direction's coordinate at value `x`, times
    /// the direction's sign; `None` when the position stage fails there.
    fn arms(&mut self, x: f64, muscles: &[usize]) -> Option<Vec<f64>> {
        self.q[self.dir.coordinate] = x;
        fwd_position(self.model, &self.q, &mut self.data).ok()?;
        Some(
            muscles
                .iter()
                .map(|&m| self.data.arm(m, self.dir.coordinate) * self.dir.sign)
                .collect(),
        )
    }

    /// The sign (-1, 0, 1) of muscle `m`'s signed arm at `x` (0 where the stage fails).
    fn sign(&mut self, x: f64, m: usize) -> i8 {
        self.arms(x, &[m]).map_or(0, |a| sign_of(a[0]))
    }

    /// The value between `a` and `b` where muscle `m`'s sign leaves the one it has at `a`,
    /// bisected to `tol`.
    fn crossing(&mut self, (mut a, mut b): (f64, f64), m: usize, tol: f64) -> f64 {
        let s = self.sign(a, m);
        while (b - a).abs() > tol {
            let c = 0.5 * (a + b);
            if self.sign(c, m) == s {
                a = c;
            } else {
                b = c;
            }
        }
        0.5 * (a + b)
    }

    fn fmt(&self, x: f64) -> String {
        format_coordinate(self.model.coordinates[self.dir.coordinate].revolute, x)
    }
}

fn sign_of(r: f64) -> i8 {
    if r > SIGN_THRESHOLD {
        1
    } else if r < -SIGN_THRESHOLD {
        -1
    } else {
        0
    }
}

/// Values from `lo` to `hi` (both included) at steps of at most the coordinate's sweep step,
/// at most [`MAX_SAMPLES`] of them.
fn sweep(lo: f64, hi: f64, revolute: bool) -> Vec<f64> {
    let step = if revolute {
        REVOLUTE_STEP
    } else {
        PRISMATIC_STEP
    };
    let n = (((hi - lo) / step).ceil() as usize).clamp(1, MAX_SAMPLES - 1);
    (0..=n)
        .map(|i| lo + (hi - lo) * i as f64 / n as f64)
        .collect()
}

/// The values a file's protocols test direction `name` at, sorted, once each: each test angle,
/// and a sweep of each range.
fn tested_values(file: &ProtocolFile, name: &str, revolute: bool) -> Vec<f64> {
    let mut xs = Vec::new();
    for p in &file.protocols {
        for t in p.tests().iter().filter(|t| t.direction.value == name) {
            if let Some(a) = &t.angle {
                xs.push(a.value);
            }
            if let Some(r) = p.range() {
                xs.extend(sweep(r.from.min(r.to), r.from.max(r.to), revolute));
            }
        }
    }
    xs.retain(|x| x.is_finite());
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    xs
}

/// The warnings of every direction: `sign-change` where the sign rule is in force,
/// `wrong-sign` for the listed muscles. `q` is the held posture (holds on the defaults).
pub(super) fn warnings(
    model: &Model,
    file: &ProtocolFile,
    resolved: &[(&DirectionSpec, Direction)],
    q: &[f64],
    d: &mut Diagnostics,
) {
    for (spec, dir) in resolved {
        let mut probe = Probe {
            model,
            dir,
            q: q.to_vec(),
            data: Data::new(model),
        };
        let revolute = model.coordinates[dir.coordinate].revolute;
        let tested = tested_values(file, &dir.name, revolute);
        match &dir.agonists {
            None => sign_changes(&mut probe, spec, &tested, d),
            Some(ag) => {
                let limits = model.coordinates[dir.coordinate].limits;
                let (lo, hi) = match (limits, tested.first(), tested.last()) {
                    (Some(l), _, _) => l,
                    (None, Some(a), Some(b)) => (*a, *b),
                    _ => continue,
                };
                let xs = sweep(lo, hi, revolute);
                let implicit = dir.antagonists.is_none();
                let an = dir.antagonists.clone().unwrap_or_default();
                wrong_signs(&mut probe, spec, &xs, (ag, 1, (lo, hi)), d);
                if !implicit {
                    wrong_signs(&mut probe, spec, &xs, (&an, -1, (lo, hi)), d);
                }
            }
        }
    }
}

/// `sign-change`: muscles whose signed arm changes sign over the tested values `xs`.
fn sign_changes(p: &mut Probe<'_>, spec: &DirectionSpec, xs: &[f64], d: &mut Diagnostics) {
    let all: Vec<usize> = (0..p.model.muscles.len()).collect();
    let arms: Vec<Option<Vec<f64>>> = xs.iter().map(|&x| p.arms(x, &all)).collect();
    let (Some(lo), Some(hi)) = (xs.first(), xs.last()) else {
        return;
    };
    for m in all {
        // The last sample with a sign, and the first one after it with the other sign.
        let mut last: Option<(f64, i8)> = None;
        let mut change = None;
        for (x, a) in xs.iter().zip(&arms) {
            let Some(a) = a else { continue };
            let s = sign_of(a[m]);
            if s == 0 {
                continue;
            }
            match last {
                Some((x0, s0)) if s0 != s => {
                    change = Some((x0, *x));
                    break;
                }
                _ => last = Some((*x, s)),
            }
        }
        let Some((a, b)) = change else { continue };
        let at = p.crossing((a, b), m, 1e-6 * REVOLUTE_STEP.min((b - a).abs()));
        let (name, coord) = (
            &p.model.muscles[m].muscle.name,
            &p.model.coordinates[p.dir.coordinate].name,
        );
        d.push(
            Diagnostic::warning(
                "sign-change",
                Some(spec.span.clone()),
                format!(
                    "direction `{}` picks its agonists by moment-arm sign, and the moment arm of \
                     muscle `{name}` about `{coord}` changes sign at {} within the values its \
                     protocols test ({} .. {}): the rule makes it an agonist in some exertions \
                     and an antagonist in others",
                    p.dir.name,
                    p.fmt(at),
                    p.fmt(*lo),
                    p.fmt(*hi),
                ),
            )
            .with_hint("name the muscles with `agonists=\"...\"` and `antagonists=\"...\"`"),
        );
    }
}

/// `wrong-sign`: the muscles of `list` (role `role`: 1 agonist, -1 antagonist) whose signed
/// arm has the other sign at some of `xs`, the joint's range `range`.
fn wrong_signs(
    p: &mut Probe<'_>,
    spec: &DirectionSpec,
    xs: &[f64],
    (list, role, range): (&[usize], i8, (f64, f64)),
    d: &mut Diagnostics,
) {
    let arms: Vec<(f64, Vec<f64>)> = xs
        .iter()
        .filter_map(|&x| p.arms(x, list).map(|a| (x, a)))
        .collect();
    for (k, &m) in list.iter().enumerate() {
        // The most wrong-signed sample: largest arm * -role.
        let worst = arms
            .iter()
            .map(|(x, a)| (*x, a[k]))
            .filter(|(_, r)| sign_of(*r) == -role)
            .max_by(|a, b| (-a.1 * role as f64).total_cmp(&(-b.1 * role as f64)));
        let Some((x, r)) = worst else { continue };
        let what = if role == 1 {
            "an agonist"
        } else {
            "an antagonist"
        };
        let coord = &p.model.coordinates[p.dir.coordinate];
        d.push(
            Diagnostic::warning(
                "wrong-sign",
                Some(spec.span.clone()),
                format!(
                    "direction `{}` lists muscle `{}` as {what}, but its moment arm about `{}` \
                     has the {} sign within the joint's range ({} .. {}): {:.4} mm at {} \
                     (positive = the direction's)",
                    p.dir.name,
                    p.model.muscles[m].muscle.name,
                    coord.name,
                    if role == 1 { "opposite" } else { "direction's" },
                    p.fmt(range.0),
                    p.fmt(range.1),
                    r * 1e3,
                    p.fmt(x),
                ),
            )
            .with_hint(
                "a path that crosses the joint axis there (sometimes right), or a muscle in the \
                 wrong list",
            ),
        );
    }
}
