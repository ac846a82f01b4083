//! Axis ranges, tick positions and tick labels.

/// Smallest and largest finite value seen on one axis.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Extent {
    bounds: Option<(f64, f64)>,
}

impl Extent {
    /// `(min, max)` of the values added, if any.
    pub(crate) fn bounds(&self) -> Option<(f64, f64)> {
        self.bounds
    }

    /// Widens the extent to include `v`; non-finite values are ignored.
    pub(crate) fn add(&mut self, v: f64) {
        if !v.is_finite() {
            return;
        }
        self.bounds = Some(match self.bounds {
            None => (v, v),
            Some((lo, hi)) => (lo.min(v), hi.max(v)),
        });
    }
}

/// A finished axis: range, tick positions and how to print them.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub ticks: Vec<f64>,
    step: f64,
    decimals: usize,
    scientific: bool,
}

/// Target number of tick intervals per axis.
const TARGET_TICKS: f64 = 6.0;
/// Largest number of ticks ever produced (guards absurd spans).
const MAX_TICKS: usize = 40;

/// A step of 1, 2 or 5 × 10^k close to `span / TARGET_TICKS`. `span` must be finite and > 0.
fn nice_step(span: f64) -> f64 {
    let raw = span / TARGET_TICKS;
    let mag = 10f64.powf(raw.log10().floor());
    let norm = raw / mag;
    let m = if norm < 1.5 {
        1.0
    } else if norm < 3.0 {
        2.0
    } else if norm < 7.0 {
        5.0
    } else {
        10.0
    };
    m * mag
}

/// Whether `lo..hi` is a usable axis range: finite ends, finite positive span that is not lost
/// in the rounding of the ends.
pub(crate) fn range_is_valid(lo: f64, hi: f64) -> bool {
    let span = hi - lo;
    lo.is_finite()
        && hi.is_finite()
        && span.is_finite()
        && span > 0.0
        && span > 1e-12 * lo.abs().max(hi.abs())
        && span > f64::MIN_POSITIVE
}

impl Axis {
    /// An axis on the caller's range `lo..hi`, unchanged. `None` when the range is invalid
    /// (see [`range_is_valid`]).
    pub(crate) fn fixed(lo: f64, hi: f64) -> Option<Axis> {
        if !range_is_valid(lo, hi) {
            return None;
        }
        Some(Axis::with_step(lo, hi, nice_step(hi - lo)))
    }

    /// An automatic axis covering `extent` (see the module docs for the rules). `None` when the
    /// data span overflows.
    pub(crate) fn auto(extent: Extent) -> Option<Axis> {
        let (min, max) = match extent.bounds {
            None => return Axis::fixed(0.0, 1.0),
            Some(b) => b,
        };
        let (min, max) = if range_is_valid(min, max) {
            (min, max)
        } else {
            // All values equal (or equal up to rounding): open a window around them.
            let half = if min.abs() > 0.0 {
                0.1 * min.abs()
            } else {
                1.0
            };
            (min - half, max + half)
        };
        let pad = 0.05 * (max - min);
        let (plo, phi) = (min - pad, max + pad);
        if !range_is_valid(plo, phi) {
            return None;
        }
        let step = nice_step(phi - plo);
        let (mut lo, mut hi) = (plo, phi);
        if min >= 0.0 && lo < 0.0 {
            lo = 0.0;
        }
        if max <= 0.0 && hi > 0.0 {
            hi = 0.0;
        }
        if !range_is_valid(lo, hi) {
            return None;
        }
        Some(Axis::with_step(lo, hi, step))
    }

    fn with_step(lo: f64, hi: f64, step: f64) -> Axis {
        let first = (lo / step - 1e-9).ceil();
        let last = (hi / step + 1e-9).floor();
        let mut ticks = Vec::new();
        if first.is_finite() && last.is_finite() && last >= first && last - first < MAX_TICKS as f64
        {
            // Exact multiples k * step; -0 printed as 0 by the formatter.
            let n = (last - first) as usize;
            ticks.extend((0..=n).map(|i| (first + i as f64) * step));
        }
        let magnitude = lo.abs().max(hi.abs());
        let scientific = magnitude >= 1e6 || step < 1e-4;
        let decimals = if scientific {
            // Mantissa digits enough to tell neighbouring ticks apart.
            let d = magnitude.log10().floor() - (step.log10() + 1e-9).floor();
            d.clamp(0.0, 6.0) as usize
        } else {
            (-(step.log10() + 1e-9).floor()).max(0.0) as usize
        };
        Axis {
            lo,
            hi,
            ticks,
            step,
            decimals,
            scientific,
        }
    }

    /// The tick label of `v`, with the axis' fixed number of decimals.
    pub(crate) fn format(&self, v: f64) -> String {
        let v = if v.abs() < 1e-9 * self.step { 0.0 } else { v };
        if self.scientific {
            format!("{:.*e}", self.decimals, v)
        } else {
            format!("{:.*}", self.decimals, v)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn extent(vals: &[f64]) -> Extent {
        let mut e = Extent::default();
        for &v in vals {
            e.add(v);
        }
        e
    }

    fn labels(a: &Axis) -> Vec<String> {
        a.ticks.iter().map(|&t| a.format(t)).collect()
    }

    #[test]
    fn auto_range_pads_five_percent() {
        // Ankle angles -30..20 deg: span 50, pad 2.5, step 10.
        let a = Axis::auto(extent(&[-30.0, 3.0, 20.0])).unwrap();
        assert_eq!((a.lo, a.hi), (-32.5, 22.5));
        assert_eq!(labels(&a), ["-30", "-20", "-10", "0", "10", "20"]);
    }

    #[test]
    fn auto_range_stops_at_zero_for_one_signed_data() {
        let a = Axis::auto(extent(&[0.0, 0.37, 1.0])).unwrap();
        assert_eq!(a.lo, 0.0);
        assert!((a.hi - 1.05).abs() < 1e-12, "{}", a.hi);
        assert_eq!(labels(&a), ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
        let b = Axis::auto(extent(&[-40.0, -3.0, 0.0])).unwrap();
        assert_eq!((b.lo, b.hi), (-42.0, 0.0));
        // Data that do not reach zero keep their 5 % margin on both sides.
        let c = Axis::auto(extent(&[-40.0, -3.0])).unwrap();
        assert!(
            (c.lo + 41.85).abs() < 1e-12 && (c.hi + 1.15).abs() < 1e-12,
            "{c:?}"
        );
    }

    #[test]
    fn empty_and_equal_data_give_usable_axes() {
        let e = Axis::auto(Extent::default()).unwrap();
        assert_eq!((e.lo, e.hi), (0.0, 1.0));
        let z = Axis::auto(extent(&[0.0, 0.0])).unwrap();
        assert!(z.lo < 0.0 && z.hi > 0.0);
        let c = Axis::auto(extent(&[5.0; 3])).unwrap();
        assert!(c.lo <= 4.5 && c.hi >= 5.5 && c.hi - c.lo < 2.0, "{c:?}");
        assert!(c.ticks.len() >= 3);
    }

    #[test]
    fn non_finite_values_are_ignored() {
        let a = Axis::auto(extent(&[f64::NAN, 1.0, f64::INFINITY, 2.0])).unwrap();
        assert!(a.lo <= 1.0 && a.hi >= 2.0 && a.hi < 3.0);
    }

    #[test]
    fn overflowing_span_is_rejected() {
        assert!(Axis::auto(extent(&[-f64::MAX, f64::MAX])).is_none());
        assert!(Axis::fixed(1.0, 1.0).is_none());
        assert!(Axis::fixed(2.0, 1.0).is_none());
        assert!(Axis::fixed(f64::NAN, 1.0).is_none());
        assert!(Axis::fixed(1e300, 1e300 * (1.0 + 1e-15)).is_none());
    }

    #[test]
    fn fixed_range_keeps_ends_and_uses_inner_ticks() {
        let a = Axis::fixed(-0.03, 1.47).unwrap();
        assert_eq!((a.lo, a.hi), (-0.03, 1.47));
        assert_eq!(labels(&a)[0], "0.0");
        assert_eq!(labels(&a).last().map(String::as_str), Some("1.4"));
    }

    #[test]
    fn large_and_tiny_values_use_scientific_labels() {
        let a = Axis::fixed(0.0, 3e6).unwrap();
        assert_eq!(a.format(1.5e6), "1.5e6");
        let b = Axis::fixed(0.0, 3e-5).unwrap();
        assert_eq!(b.format(1e-5), "1.0e-5");
    }

    #[test]
    fn negative_zero_prints_as_zero() {
        let a = Axis::fixed(-1.0, 1.0).unwrap();
        assert_eq!(a.format(-0.0), "0.0");
        assert_eq!(a.format(-1e-17), "0.0");
    }
}
