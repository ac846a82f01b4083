//! Clipping of polylines to the plotting rectangle (Liang-Barsky).

/// An axis-aligned rectangle in data units, `x0 < x1`, `y0 < y1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rect {
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
}

impl Rect {
    pub(crate) fn contains(&self, (x, y): (f64, f64)) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }
}

fn finite((x, y): (f64, f64)) -> bool {
    x.is_finite() && y.is_finite()
}

/// The part of segment `a`-`b` inside `r`, or `None`. Ends inside `r` are returned
/// bit-for-bit unchanged, so callers can compare them with `==`.
pub(crate) fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    r: &Rect,
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t0 = 0.0_f64;
    let mut t1 = 1.0_f64;
    // Which edge set t0 / t1: the clipped end is snapped onto it exactly, because
    // `a + t * d` loses the edge to rounding when |a| dwarfs the rectangle.
    let mut e0 = None;
    let mut e1 = None;
    // Each (p, q, edge): the segment is inside where p * t <= q.
    for (p, q, edge) in [
        (-dx, a.0 - r.x0, Edge::X(r.x0)),
        (dx, r.x1 - a.0, Edge::X(r.x1)),
        (-dy, a.1 - r.y0, Edge::Y(r.y0)),
        (dy, r.y1 - a.1, Edge::Y(r.y1)),
    ] {
        if !(p.is_finite() && q.is_finite()) {
            return None;
        }
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                if t > t0 {
                    t0 = t;
                    e0 = Some(edge);
                }
            } else if t < t1 {
                t1 = t;
                e1 = Some(edge);
            }
            if t0 > t1 {
                return None;
            }
        }
    }
    let at = |t: f64, edge: Option<Edge>| {
        let (x, y) = (a.0 + t * dx, a.1 + t * dy);
        match edge {
            Some(Edge::X(ex)) => (ex, y.clamp(r.y0, r.y1)),
            Some(Edge::Y(ey)) => (x.clamp(r.x0, r.x1), ey),
            None => (x, y),
        }
    };
    let c0 = if t0 <= 0.0 { a } else { at(t0, e0) };
    let c1 = if t1 >= 1.0 { b } else { at(t1, e1) };
    Some((c0, c1))
}

#[derive(Clone, Copy)]
enum Edge {
    X(f64),
    Y(f64),
}

/// Splits a polyline into the runs that lie inside `r`: a run ends where the line leaves the
/// rectangle or meets a non-finite point. Runs of fewer than two points are dropped.
pub(crate) fn clip_polyline(points: &[(f64, f64)], r: &Rect) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let flush = |cur: &mut Vec<(f64, f64)>, runs: &mut Vec<Vec<(f64, f64)>>| {
        if cur.len() >= 2 {
            runs.push(std::mem::take(cur));
        } else {
            cur.clear();
        }
    };
    let mut prev: Option<(f64, f64)> = None;
    for &p in points {
        if !finite(p) {
            flush(&mut cur, &mut runs);
            prev = None;
            continue;
        }
        if let Some(q) = prev {
            match clip_segment(q, p, r) {
                Some((c0, c1)) => {
                    if cur.last() != Some(&c0) {
                        flush(&mut cur, &mut runs);
                        cur.push(c0);
                    }
                    cur.push(c1);
                    if c1 != p {
                        flush(&mut cur, &mut runs);
                    }
                }
                None => flush(&mut cur, &mut runs),
            }
        } else if r.contains(p) {
            cur.push(p);
        }
        prev = Some(p);
    }
    flush(&mut cur, &mut runs);
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    const UNIT: Rect = Rect {
        x0: 0.0,
        x1: 1.0,
        y0: 0.0,
        y1: 1.0,
    };

    #[test]
    fn segment_crossing_is_cut_at_the_edges() {
        let (c0, c1) = clip_segment((-1.0, 0.5), (2.0, 0.5), &UNIT).unwrap();
        assert_eq!((c0, c1), ((0.0, 0.5), (1.0, 0.5)));
        let (d0, d1) = clip_segment((-0.5, -0.5), (0.5, 0.5), &UNIT).unwrap();
        assert!((d0.0).abs() < 1e-15 && (d0.1).abs() < 1e-15);
        assert_eq!(d1, (0.5, 0.5));
        assert!(clip_segment((2.0, 2.0), (3.0, 0.0), &UNIT).is_none());
        assert!(clip_segment((0.5, 2.0), (0.5, 3.0), &UNIT).is_none());
    }

    #[test]
    fn polyline_breaks_at_nan_and_at_exits() {
        let pts = [
            (0.1, 0.1),
            (0.2, 0.2),
            (f64::NAN, 0.3),
            (0.4, 0.4),
            (0.5, 0.5),
            (0.6, 2.0), // leaves through the top
            (0.7, 0.5), // comes back
            (0.8, 0.5),
        ];
        let runs = clip_polyline(&pts, &UNIT);
        assert_eq!(runs.len(), 3, "{runs:?}");
        assert_eq!(runs[0], vec![(0.1, 0.1), (0.2, 0.2)]);
        assert_eq!(runs[1].len(), 3);
        assert!((runs[1][2].1 - 1.0).abs() < 1e-12);
        assert!((runs[2][0].1 - 1.0).abs() < 1e-12);
        assert_eq!(runs[2][1..], [(0.7, 0.5), (0.8, 0.5)]);
    }

    #[test]
    fn far_away_points_produce_short_runs() {
        let runs = clip_polyline(&[(-1e300, 0.5), (1e300, 0.5)], &UNIT);
        assert_eq!(runs, vec![vec![(0.0, 0.5), (1.0, 0.5)]]);
        assert!(clip_polyline(&[(0.5, 0.5)], &UNIT).is_empty());
        assert!(clip_polyline(&[], &UNIT).is_empty());
    }
}
