//! Where the legend goes: the first candidate box inside the plotting area that covers no
//! data, else outside on the right.

use super::axis::Axis;
use super::figure::LegendCorner;

/// Data-to-pixel mapping of one plotting area (pixel y grows downwards).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PixelMap {
    /// Left edge, px.
    pub left: f64,
    /// Top edge, px.
    pub top: f64,
    /// Width, px (> 0).
    pub width: f64,
    /// Height, px (> 0).
    pub height: f64,
    pub x: (f64, f64),
    pub y: (f64, f64),
}

impl PixelMap {
    pub(crate) fn new(left: f64, top: f64, width: f64, height: f64, x: &Axis, y: &Axis) -> Self {
        PixelMap {
            left,
            top,
            width: width.max(1.0),
            height: height.max(1.0),
            x: (x.lo, x.hi),
            y: (y.lo, y.hi),
        }
    }

    /// Pixel position of a data point.
    pub(crate) fn pixel(&self, (x, y): (f64, f64)) -> (f64, f64) {
        (
            self.left + (x - self.x.0) / (self.x.1 - self.x.0) * self.width,
            self.top + (self.y.1 - y) / (self.y.1 - self.y.0) * self.height,
        )
    }
}

/// A box in pixels: left, top, width, height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PxBox {
    pub left: f64,
    pub top: f64,
    pub width: f64,
    pub height: f64,
}

impl PxBox {
    fn contains_inflated(&self, (x, y): (f64, f64), pad: f64) -> bool {
        x >= self.left - pad
            && x <= self.left + self.width + pad
            && y >= self.top - pad
            && y <= self.top + self.height + pad
    }
}

/// Pixel samples of everything drawn in a plotting area, for collision tests.
#[derive(Debug, Clone, Default)]
pub(crate) struct Obstacles {
    points: Vec<(f64, f64)>,
    boxes: Vec<PxBox>,
}

/// Spacing of samples along lines, px.
const SAMPLE_PX: f64 = 3.0;
/// Most samples taken along one segment (guards huge pixel lengths).
const MAX_SAMPLES_PER_SEGMENT: usize = 2000;

impl Obstacles {
    /// Adds a polyline (already clipped, data units).
    pub(crate) fn add_run(&mut self, map: &PixelMap, run: &[(f64, f64)]) {
        for w in run.windows(2) {
            self.add_segment(map.pixel(w[0]), map.pixel(w[1]));
        }
    }

    /// Adds a segment in pixels.
    pub(crate) fn add_segment(&mut self, a: (f64, f64), b: (f64, f64)) {
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let n = if len.is_finite() {
            ((len / SAMPLE_PX).ceil() as usize).clamp(1, MAX_SAMPLES_PER_SEGMENT)
        } else {
            1
        };
        for i in 0..=n {
            let t = i as f64 / n as f64;
            self.points
                .push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
        }
    }

    /// Adds one pixel point.
    pub(crate) fn add_point(&mut self, p: (f64, f64)) {
        self.points.push(p);
    }

    /// Adds a box (e.g. the label of a reference line).
    pub(crate) fn add_box(&mut self, b: PxBox) {
        self.boxes.push(b);
    }

    /// How many samples fall within `pad` px of `b`, plus how many boxes come that close.
    pub(crate) fn hits(&self, b: &PxBox, pad: f64) -> usize {
        let points = self
            .points
            .iter()
            .filter(|&&p| b.contains_inflated(p, pad))
            .count();
        let boxes = self
            .boxes
            .iter()
            .filter(|o| {
                o.left <= b.left + b.width + pad
                    && o.left + o.width >= b.left - pad
                    && o.top <= b.top + b.height + pad
                    && o.top + o.height >= b.top - pad
            })
            .count();
        points + boxes
    }
}

/// Candidate corners in order of preference.
pub(crate) const CANDIDATES: [LegendCorner; 6] = [
    LegendCorner::UpperRight,
    LegendCorner::UpperLeft,
    LegendCorner::LowerRight,
    LegendCorner::LowerLeft,
    LegendCorner::UpperCenter,
    LegendCorner::LowerCenter,
];

/// The legend box of size `w` × `h` px at `corner` of `map`'s area, `inset` px from the frame.
pub(crate) fn corner_box(
    map: &PixelMap,
    corner: LegendCorner,
    w: f64,
    h: f64,
    inset: f64,
) -> PxBox {
    let right = map.left + map.width - inset - w;
    let centre = map.left + 0.5 * (map.width - w);
    let bottom = map.top + map.height - inset - h;
    let top = map.top + inset;
    let left = map.left + inset;
    let (l, t) = match corner {
        LegendCorner::UpperRight => (right, top),
        LegendCorner::UpperLeft => (left, top),
        LegendCorner::LowerRight => (right, bottom),
        LegendCorner::LowerLeft => (left, bottom),
        LegendCorner::UpperCenter => (centre, top),
        LegendCorner::LowerCenter => (centre, bottom),
    };
    PxBox {
        left: l,
        top: t,
        width: w,
        height: h,
    }
}

/// The first candidate corner whose box fits inside the area and covers no obstacle sample
/// (within `pad` px), or `None` when every candidate covers data.
pub(crate) fn free_corner(
    map: &PixelMap,
    obstacles: &Obstacles,
    (w, h): (f64, f64),
    inset: f64,
    pad: f64,
) -> Option<LegendCorner> {
    if w + 2.0 * inset > map.width || h + 2.0 * inset > map.height {
        return None;
    }
    CANDIDATES
        .into_iter()
        .find(|&c| obstacles.hits(&corner_box(map, c, w, h, inset), pad) == 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map() -> PixelMap {
        let x = Axis::fixed(0.0, 10.0).unwrap();
        let y = Axis::fixed(0.0, 10.0).unwrap();
        PixelMap::new(100.0, 50.0, 500.0, 400.0, &x, &y)
    }

    #[test]
    fn pixel_map_corners() {
        let m = map();
        assert_eq!(m.pixel((0.0, 0.0)), (100.0, 450.0));
        assert_eq!(m.pixel((10.0, 10.0)), (600.0, 50.0));
        assert_eq!(m.pixel((5.0, 5.0)), (350.0, 250.0));
    }

    #[test]
    fn rising_line_pushes_legend_to_upper_left() {
        // A line from lower left to upper right occupies the upper-right and lower-left
        // corners, so the first free candidate is the upper left.
        let m = map();
        let mut o = Obstacles::default();
        o.add_run(&m, &[(0.0, 0.0), (10.0, 10.0)]);
        let c = free_corner(&m, &o, (150.0, 80.0), 8.0, 4.0);
        assert_eq!(c, Some(LegendCorner::UpperLeft));
    }

    #[test]
    fn crowded_area_gives_none() {
        let m = map();
        let mut o = Obstacles::default();
        for i in 0..=20 {
            let y = i as f64 * 0.5;
            o.add_run(&m, &[(0.0, y), (10.0, y)]);
        }
        assert_eq!(free_corner(&m, &o, (150.0, 80.0), 8.0, 4.0), None);
        // A box obstacle (a label) in the upper right moves the legend on.
        let mut labelled = Obstacles::default();
        labelled.add_box(PxBox {
            left: 560.0,
            top: 60.0,
            width: 30.0,
            height: 12.0,
        });
        assert_eq!(
            free_corner(&m, &labelled, (150.0, 80.0), 8.0, 4.0),
            Some(LegendCorner::UpperLeft)
        );
        // An empty area takes the first preference.
        let empty = Obstacles::default();
        assert_eq!(
            free_corner(&m, &empty, (150.0, 80.0), 8.0, 4.0),
            Some(LegendCorner::UpperRight)
        );
        // A legend larger than the area never fits inside.
        assert_eq!(free_corner(&m, &empty, (600.0, 80.0), 8.0, 4.0), None);
    }
}
