//! Figures of Thelen (2003) as data, rendered to SVG and PNG.
//!
//! The paper's results section (Figs. 2-6: joint torque against time for twitch and rapid
//! isometric contractions, peak torque against ankle angle, normalised torque against angular
//! velocity with experimental means ± SD, moment arms against angle, and the muscle curves of
//! the Appendix) is made of plain line charts. This module describes such a figure as data
//! ([`Figure`] of [`Chart`] panels of [`Series`]) and renders it with `plotters` into memory:
//! [`render_svg`] returns the SVG text and [`render_png`] the PNG-encoded bytes. Nothing here
//! touches the file system; the caller writes files (atomically if it wants).
//!
//! The module implements no equation of the paper, so it has no table of symbols. Values are
//! plotted in whatever unit the caller chose (figures show degrees and N·m where the library
//! holds radians and N·m: convert before plotting and say the unit in the axis label).
//!
//! # Layout
//! * Panels fill a grid of `columns` columns, row by row; every cell has the same size.
//! * Each panel has its title on top, the optional one-line [`Chart::note`] under the title, a
//!   framed plotting area with light grid lines at the ticks, axis labels, and a legend.
//! * Font sizes, marker sizes and line widths are given for a 900 × 600 px panel and scale with
//!   the panel (factor `min(w / 900, h / 600)`, clamped to 0.5..=3).
//! * Text uses DejaVu Sans, compiled in (`assets/DejaVuSans.ttf`, licence beside it) and
//!   registered as `"sans-serif"` on first use, so the PNG needs no system fonts and the degree
//!   sign, ± and Greek letters render. The SVG names the family `sans-serif` and leaves the
//!   glyphs to the viewer.
//!
//! # Ranges and ticks
//! A range the caller gives is used as is (it must be finite with `lo < hi`). Otherwise the
//! range covers every finite point of every series (markers including their error bars) and
//! every reference line, widened by 5 % of the span on each side; it stops at zero when all
//! data are on one side of zero (so torque from rest starts on the axis). When only one axis range is
//! given, the other covers the points that fall inside the given one. No data gives 0..1 (an
//! empty axis); all-equal values give `v ± 10 %` (`± 1` around zero). Ticks are multiples of
//! 1, 2 or 5 × 10^k, about six per axis, all printed with the same number of decimals
//! (scientific notation beyond 10^6 in magnitude or for steps below 10^-4).
//!
//! # Data outside the range, non-finite data
//! Points with a non-finite coordinate are skipped; a line breaks there. Lines are clipped at
//! the frame; markers whose centre lies outside the range are not drawn; error bars are cut at
//! the frame, and a cut end has no cap (so a cap always means the true end of the bar). A
//! non-finite error bar value means "no bar for that point".
//!
//! # Legend
//! Series with an empty label are left out of the legend. With [`Legend::Auto`] the legend goes
//! into the first corner (upper right, upper left, lower right, lower left, then top and bottom
//! centre) where it covers no line, marker, error bar or reference-line label; if every
//! candidate covers something it goes to the right of the plotting area, which then narrows.
//! A legend too wide to leave a 60 px plot beside it is drawn inside, upper right, instead.
//!
//! # Other limits
//! * Figures: 1..=16384 px per side, at most 64 Mpx; grid cells at least 240 × 180 px.
//! * Line widths are clamped to 1..=20 px and marker radii to 1..=40 px (reference panel).
//! * Control characters in texts (newlines included) are drawn as spaces.
//!
//! # Departures from plotters' defaults, and why
//! * Ticks are computed here (not by plotters) so that every label of an axis has the same
//!   number of decimals.
//! * Lines are clipped here, because plotters rasterises segments that reach far outside the
//!   frame (cost grows with their pixel length) and does not break lines at NaN.
//! * The legend is drawn here, to pick its place from the data and to show dashes and error
//!   bars in the legend samples.

mod axis;
mod clip;
mod figure;
mod legend;
mod render;

pub use figure::{palette, Chart, Color, Figure, Legend, LegendCorner, Series, SeriesStyle};
pub use render::{render_png, render_svg};

/// Why a figure could not be rendered.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlotError {
    /// The figure has no panel.
    #[error("figure has no panels")]
    NoPanels,
    /// `columns` is zero.
    #[error("figure has zero columns")]
    ZeroColumns,
    /// The figure's pixel size is zero or too large to rasterise.
    #[error("figure size {width}x{height} px is outside 1..={max_side} px per side or above {max_pixels} pixels")]
    InvalidSize {
        /// Requested width, px.
        width: u32,
        /// Requested height, px.
        height: u32,
        /// Largest accepted side, px.
        max_side: u32,
        /// Largest accepted pixel count.
        max_pixels: u64,
    },
    /// A grid cell is too small to hold a chart.
    #[error("panel cells of {width}x{height} px are smaller than the minimum {min_width}x{min_height} px")]
    PanelTooSmall {
        /// Cell width, px.
        width: u32,
        /// Cell height, px.
        height: u32,
        /// Minimum cell width, px.
        min_width: u32,
        /// Minimum cell height, px.
        min_height: u32,
    },
    /// A given or computed axis range is not finite or is empty.
    #[error(
        "panel {panel} (\"{title}\"): {axis} range {lo}..{hi} is not a finite, non-empty range"
    )]
    InvalidRange {
        /// 0-based panel index.
        panel: usize,
        /// Panel title.
        title: String,
        /// `"x"` or `"y"`.
        axis: &'static str,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// A series' error bars do not match its points.
    #[error("panel {panel}, series \"{series}\": {problem}")]
    InvalidErrorBars {
        /// 0-based panel index.
        panel: usize,
        /// Series label.
        series: String,
        /// What is wrong (count mismatch or a negative half-width).
        problem: String,
    },
    /// The embedded font could not be registered with plotters.
    #[error("the embedded DejaVu Sans font could not be loaded")]
    Font,
    /// plotters failed while drawing.
    #[error("drawing failed: {0}")]
    Backend(String),
    /// The PNG encoder failed.
    #[error("PNG encoding failed: {0}")]
    Encode(String),
}
