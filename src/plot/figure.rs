//! The data-only description of a figure: panels, series, styles, colours.

/// An sRGB colour, 8 bits per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Color(pub u8, pub u8, pub u8);

impl Color {
    /// Black, for experimental data and reference lines.
    pub const BLACK: Color = Color(0, 0, 0);
    /// Mid grey.
    pub const GREY: Color = Color(110, 110, 110);
}

/// The Okabe-Ito colour-blind-safe palette, reordered for lines on white:
/// blue, vermillion, bluish green, reddish purple, orange, sky blue, black, yellow.
const OKABE_ITO: [Color; 8] = [
    Color(0, 114, 178),
    Color(213, 94, 0),
    Color(0, 158, 115),
    Color(204, 121, 167),
    Color(230, 159, 0),
    Color(86, 180, 233),
    Color(0, 0, 0),
    Color(240, 228, 66),
];

/// The `i`-th colour of the Okabe-Ito palette (Okabe & Ito 2008), which stays distinguishable
/// under the common colour-vision deficiencies. Order: blue, vermillion, bluish green, reddish
/// purple, orange, sky blue, black, yellow (weakest on white, hence last); `i` wraps modulo 8.
pub fn palette(i: usize) -> Color {
    OKABE_ITO[i % OKABE_ITO.len()]
}

/// How a series is drawn.
#[derive(Debug, Clone, PartialEq)]
pub enum SeriesStyle {
    /// A polyline through the points in the given order.
    Line {
        /// Stroke colour.
        color: Color,
        /// Stroke width, px at the 900 × 600 reference panel (scaled with the panel; clamped
        /// to 1..=20).
        width: u32,
        /// Dashed instead of solid.
        dashed: bool,
    },
    /// Filled circles, optionally with vertical error bars.
    Markers {
        /// Fill and error-bar colour.
        color: Color,
        /// Circle radius, px at the 900 × 600 reference panel (clamped to 1..=40).
        size: u32,
        /// Half-length of the error bar of each point (e.g. one SD), in y units: one value per
        /// point, each `>= 0`; a non-finite value means no bar for that point.
        error_bars: Option<Vec<f64>>,
    },
}

/// One curve or set of markers of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text; an empty label keeps the series out of the legend.
    pub label: String,
    /// Points `(x, y)` in the chart's units. Non-finite points are skipped (lines break).
    pub points: Vec<(f64, f64)>,
    /// Line or markers.
    pub style: SeriesStyle,
}

impl Series {
    /// A solid line series.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>, color: Color) -> Self {
        Series {
            label: label.into(),
            points,
            style: SeriesStyle::Line {
                color,
                width: 2,
                dashed: false,
            },
        }
    }

    /// A dashed line series.
    pub fn dashed(label: impl Into<String>, points: Vec<(f64, f64)>, color: Color) -> Self {
        Series {
            label: label.into(),
            points,
            style: SeriesStyle::Line {
                color,
                width: 2,
                dashed: true,
            },
        }
    }

    /// A marker series with optional error bars (± half-lengths, one per point).
    pub fn markers(
        label: impl Into<String>,
        points: Vec<(f64, f64)>,
        color: Color,
        error_bars: Option<Vec<f64>>,
    ) -> Self {
        Series {
            label: label.into(),
            points,
            style: SeriesStyle::Markers {
                color,
                size: 5,
                error_bars,
            },
        }
    }
}

/// A corner (or edge centre) of the plotting area.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LegendCorner {
    /// Upper right.
    UpperRight,
    /// Upper left.
    UpperLeft,
    /// Lower right.
    LowerRight,
    /// Lower left.
    LowerLeft,
    /// Top, centred.
    UpperCenter,
    /// Bottom, centred.
    LowerCenter,
}

/// Where the legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Legend {
    /// The first free corner, else right of the plotting area (see the module docs).
    #[default]
    Auto,
    /// Inside the plotting area at this corner, whatever it covers.
    Inside(LegendCorner),
    /// Right of the plotting area.
    Right,
    /// No legend.
    Hidden,
}

/// One panel: axes, series, reference lines.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Chart {
    /// Title above the panel (e.g. "A  Dorsiflexion"); may be empty.
    pub title: String,
    /// x-axis label with unit, e.g. "ankle angle (deg, + = dorsiflexion)" or "ankle angle (°)".
    pub x_label: String,
    /// y-axis label with unit, e.g. "torque (N·m)".
    pub y_label: String,
    /// Series, drawn in order (later ones on top).
    pub series: Vec<Series>,
    /// Fixed x range `(lo, hi)`, else automatic.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range `(lo, hi)`, else automatic.
    pub y_range: Option<(f64, f64)>,
    /// One-line caption under the title, e.g. "normalised by the rapid-isometric peak torque".
    pub note: Option<String>,
    /// Horizontal reference lines `(y, label)`, dashed grey; the label (may be empty) sits at
    /// the right end, above the line.
    pub hlines: Vec<(f64, String)>,
    /// Vertical reference lines `(x, label)`, dashed grey; the label (may be empty) sits at the
    /// top, right of the line.
    pub vlines: Vec<(f64, String)>,
    /// Legend placement.
    pub legend: Legend,
}

impl Chart {
    /// A chart with the given title and axis labels, no series, automatic ranges and legend.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Chart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Chart::default()
        }
    }
}

/// A figure: panels on a grid of equal cells.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Panels, filled row by row.
    pub panels: Vec<Chart>,
    /// Number of grid columns (>= 1); rows follow from the panel count.
    pub columns: usize,
    /// Whole figure width, px (SVG user units).
    pub width: u32,
    /// Whole figure height, px.
    pub height: u32,
}

impl Figure {
    /// Panels side by side in one row, each `panel_width` × `panel_height` px.
    pub fn row(panels: Vec<Chart>, panel_width: u32, panel_height: u32) -> Self {
        let n = panels.len().max(1);
        let columns = u32::try_from(n).unwrap_or(u32::MAX);
        Figure {
            panels,
            columns: n,
            width: panel_width.saturating_mul(columns),
            height: panel_height,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn palette_is_okabe_ito_and_wraps() {
        assert_eq!(palette(0), Color(0, 114, 178));
        assert_eq!(palette(1), Color(213, 94, 0));
        assert_eq!(palette(8), palette(0));
        let distinct: std::collections::HashSet<Color> = (0..8).map(palette).collect();
        assert_eq!(distinct.len(), 8);
    }

    #[test]
    fn row_multiplies_width() {
        let f = Figure::row(vec![Chart::default(), Chart::default()], 900, 600);
        assert_eq!((f.columns, f.width, f.height), (2, 1800, 600));
    }
}
