//! Drawing a [`Figure`] with plotters into an SVG string or a PNG byte buffer.

use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::element::{DashedPathElement, PathElement};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{register_font, FontStyle};
use plotters_bitmap_pixel::RGBPixel;

use super::axis::{Axis, Extent};
use super::clip::{clip_polyline, Rect};
use super::figure::{Chart, Color as RgbColor, Figure, Legend, LegendCorner, Series, SeriesStyle};
use super::legend::{corner_box, free_corner, Obstacles, PixelMap, PxBox};
use super::PlotError;

mod plotters_bitmap_pixel {
    pub use plotters::backend::RGBPixel;
}

/// DejaVu Sans (Bitstream Vera licence, see `assets/DejaVuSans-LICENSE.txt`).
const FONT_TTF: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/DejaVuSans.ttf"
));
const FAMILY: &str = "sans-serif";

/// Largest accepted figure side, px.
const MAX_SIDE: u32 = 16_384;
/// Largest accepted pixel count (a 64 Mpx RGB buffer is 192 MB).
const MAX_PIXELS: u64 = 64_000_000;
/// Smallest grid cell that still holds axes, labels and a plot.
const MIN_CELL: (u32, u32) = (240, 180);

/// Smallest plotting area (inside the frame) worth drawing, px.
const MIN_PLOT: (f64, f64) = (60.0, 40.0);
/// Largest line width and marker radius accepted, px at the reference panel; larger values
/// are drawn at this size (they would only hide the plot, and overflow pixel arithmetic).
const MAX_STROKE: u32 = 20;
const MAX_MARKER: u32 = 40;

/// Registers the embedded font once per process.
fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| register_font(FAMILY, FontStyle::Normal, FONT_TTF).is_ok());
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

fn backend_err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Backend(e.to_string())
}

/// Renders `fig` as an SVG document (UTF-8 text, `width` × `height` user units).
///
/// Errors: [`PlotError`] for an invalid figure (no panels, zero columns, size out of range,
/// cells below 240 × 180 px, invalid given range, error bars not matching points or negative)
/// or a plotters failure. Never panics.
pub fn render_svg(fig: &Figure) -> Result<String, PlotError> {
    let panels = prepare(fig)?;
    ensure_font()?;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (fig.width, fig.height)).into_drawing_area();
        draw_figure(&root, fig, &panels, 1)?;
        root.present().map_err(backend_err)?;
    }
    Ok(out)
}

/// Renders `fig` as a PNG image (8-bit RGB, `width` × `height` px) and returns the encoded
/// bytes.
///
/// The image is drawn at twice the size and averaged down 2 × 2 (plotters' rasteriser does not
/// anti-alias lines), unless the doubled image would exceed 64 Mpx; then it is drawn at size.
///
/// Errors: as [`render_svg`], plus [`PlotError::Encode`] if PNG encoding fails. Never panics.
pub fn render_png(fig: &Figure) -> Result<Vec<u8>, PlotError> {
    let panels = prepare(fig)?;
    ensure_font()?;
    let pixels = u64::from(fig.width) * u64::from(fig.height);
    let k: u32 = if 4 * pixels <= MAX_PIXELS { 2 } else { 1 };
    let (bw, bh) = (fig.width * k, fig.height * k);
    // prepare() bounded width * height by MAX_PIXELS, so this fits in memory and in u32.
    let mut big = vec![255u8; bw as usize * bh as usize * 3];
    {
        let backend = BitMapBackend::<RGBPixel>::with_buffer_and_format(&mut big, (bw, bh))
            .map_err(backend_err)?;
        let root = backend.into_drawing_area();
        draw_figure(&root, fig, &panels, k)?;
        root.present().map_err(backend_err)?;
    }
    let rgb = downsample(&big, fig.width, fig.height, k);
    let mut png = Vec::new();
    image::ImageEncoder::write_image(
        image::codecs::png::PngEncoder::new(&mut png),
        &rgb,
        fig.width,
        fig.height,
        image::ColorType::Rgb8,
    )
    .map_err(|e| PlotError::Encode(e.to_string()))?;
    Ok(png)
}

/// Averages each `k` × `k` block of the RGB image `big` (`w * k` × `h * k` px) into one pixel
/// of a `w` × `h` image.
fn downsample(big: &[u8], w: u32, h: u32, k: u32) -> Vec<u8> {
    if k == 1 {
        return big.to_vec();
    }
    let (w, h, k) = (w as usize, h as usize, k as usize);
    let stride = w * k * 3;
    let mut out = vec![0u8; w * h * 3];
    let n = (k * k) as u32;
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0u32; 3];
            for dy in 0..k {
                let row = (y * k + dy) * stride + x * k * 3;
                for dx in 0..k {
                    for (c, a) in acc.iter_mut().enumerate() {
                        *a += u32::from(big.get(row + dx * 3 + c).copied().unwrap_or(255));
                    }
                }
            }
            let o = (y * w + x) * 3;
            for (c, a) in acc.iter().enumerate() {
                // Rounded mean of n bytes is a byte.
                out[o + c] = ((a + n / 2) / n) as u8;
            }
        }
    }
    out
}

/// A plotters coordinate over `lo..hi` whose mesh lines and labels sit exactly at our ticks.
///
/// (plotters' own `with_key_points` wrapper over `f64` ranges loses the default value
/// formatter that `configure_mesh` needs.)
#[derive(Clone)]
struct Ticked {
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
}

impl Ticked {
    fn new(a: &Axis) -> Self {
        Ticked {
            lo: a.lo,
            hi: a.hi,
            ticks: a.ticks.clone(),
        }
    }
}

impl Ranged for Ticked {
    type FormatOption = plotters::coord::ranged1d::DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let t = (v - self.lo) / (self.hi - self.lo);
        let p = f64::from(limit.0) + t * (f64::from(limit.1) - f64::from(limit.0));
        // Far-off values (already clipped for lines) saturate; NaN maps to the start.
        if p.is_nan() {
            limit.0
        } else {
            p.round().clamp(-1e7, 1e7) as i32
        }
    }

    fn key_points<H: plotters::coord::ranged1d::KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// A panel's checked axes.
struct Prepared {
    x: Axis,
    y: Axis,
}

/// Checks the figure and computes every panel's axes before anything is drawn.
fn prepare(fig: &Figure) -> Result<Vec<Prepared>, PlotError> {
    let size_err = PlotError::InvalidSize {
        width: fig.width,
        height: fig.height,
        max_side: MAX_SIDE,
        max_pixels: MAX_PIXELS,
    };
    if fig.width == 0 || fig.height == 0 || fig.width > MAX_SIDE || fig.height > MAX_SIDE {
        return Err(size_err);
    }
    if u64::from(fig.width) * u64::from(fig.height) > MAX_PIXELS {
        return Err(size_err);
    }
    if fig.panels.is_empty() {
        return Err(PlotError::NoPanels);
    }
    if fig.columns == 0 {
        return Err(PlotError::ZeroColumns);
    }
    let (cols, rows) = grid(fig);
    let cell = (fig.width / cols, fig.height / rows);
    if cell.0 < MIN_CELL.0 || cell.1 < MIN_CELL.1 {
        return Err(PlotError::PanelTooSmall {
            width: cell.0,
            height: cell.1,
            min_width: MIN_CELL.0,
            min_height: MIN_CELL.1,
        });
    }
    fig.panels
        .iter()
        .enumerate()
        .map(|(i, c)| prepare_panel(i, c))
        .collect()
}

/// Grid columns and rows, each at least 1 and at most `u32::MAX`.
fn grid(fig: &Figure) -> (u32, u32) {
    let cols = fig.columns.max(1);
    let rows = fig.panels.len().div_ceil(cols).max(1);
    (
        u32::try_from(cols).unwrap_or(u32::MAX),
        u32::try_from(rows).unwrap_or(u32::MAX),
    )
}

/// One panel's error bars checked and its axes computed.
fn prepare_panel(index: usize, chart: &Chart) -> Result<Prepared, PlotError> {
    let range_err = |axis: &'static str, (lo, hi): (f64, f64)| PlotError::InvalidRange {
        panel: index,
        title: chart.title.clone(),
        axis,
        lo,
        hi,
    };
    check_error_bars(index, chart)?;
    let auto = |axis, e: Extent| {
        Axis::auto(e).ok_or_else(|| range_err(axis, e.bounds().unwrap_or((f64::NAN, f64::NAN))))
    };
    let x = match chart.x_range {
        Some(r) => Axis::fixed(r.0, r.1).ok_or_else(|| range_err("x", r))?,
        None => auto("x", x_extent(chart))?,
    };
    let y = match chart.y_range {
        Some(r) => Axis::fixed(r.0, r.1).ok_or_else(|| range_err("y", r))?,
        None => auto("y", y_extent(chart))?,
    };
    Ok(Prepared { x, y })
}

/// Error bars, where a series has them: one per point, none negative.
fn check_error_bars(index: usize, chart: &Chart) -> Result<(), PlotError> {
    for s in &chart.series {
        let SeriesStyle::Markers {
            error_bars: Some(e),
            ..
        } = &s.style
        else {
            continue;
        };
        let problem = if e.len() != s.points.len() {
            Some(format!(
                "{} error bars for {} points",
                e.len(),
                s.points.len()
            ))
        } else {
            e.iter()
                .position(|&v| v < 0.0)
                .map(|k| format!("error bar {k} is negative ({})", e[k]))
        };
        if let Some(problem) = problem {
            return Err(PlotError::InvalidErrorBars {
                panel: index,
                series: s.label.clone(),
                problem,
            });
        }
    }
    Ok(())
}

/// Whether `v` lies in the given range (any `v` when there is none).
fn in_range(v: f64, r: Option<(f64, f64)>) -> bool {
    r.is_none_or(|(lo, hi)| v >= lo && v <= hi)
}

/// The x values to cover: every point whose y is finite and inside a given y range, and the
/// vertical reference lines.
fn x_extent(chart: &Chart) -> Extent {
    let mut e = Extent::default();
    for s in &chart.series {
        for &(px, py) in &s.points {
            if py.is_finite() && in_range(py, chart.y_range) {
                e.add(px);
            }
        }
    }
    for (v, _) in &chart.vlines {
        e.add(*v);
    }
    e
}

/// The y values to cover: every point whose x is finite and inside a given x range, with its
/// error bar, and the horizontal reference lines.
fn y_extent(chart: &Chart) -> Extent {
    let mut e = Extent::default();
    for s in &chart.series {
        let bars = match &s.style {
            SeriesStyle::Markers {
                error_bars: Some(b),
                ..
            } => Some(b),
            _ => None,
        };
        for (k, &(px, py)) in s.points.iter().enumerate() {
            if !(px.is_finite() && in_range(px, chart.x_range)) {
                continue;
            }
            e.add(py);
            if let Some(b) = bars.and_then(|b| b.get(k)).filter(|b| b.is_finite()) {
                if py.is_finite() {
                    e.add(py - b);
                    e.add(py + b);
                }
            }
        }
    }
    for (v, _) in &chart.hlines {
        e.add(*v);
    }
    e
}

fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure,
    panels: &[Prepared],
    k: u32,
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(backend_err)?;
    let (cols, rows) = grid(fig);
    let cells = root.split_evenly((rows as usize, cols as usize));
    for ((chart, prep), cell) in fig.panels.iter().zip(panels).zip(cells.iter()) {
        draw_panel(cell, chart, prep, f64::from(k))?;
    }
    Ok(())
}

fn rgb(c: RgbColor) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// Text style of `px` pixels in `color`, anchored at `pos`.
fn text(px: f64, color: RGBColor, pos: Pos) -> TextStyle<'static> {
    TextStyle {
        font: (FAMILY, px).into_font(),
        color: color.to_backend_color(),
        pos,
    }
}

/// `s` with control characters (newlines, NUL, ...) replaced by spaces: every text is drawn
/// on one line, and XML forbids most control characters.
fn one_line(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}

/// Rounded pixel count, at least 1.
fn px(v: f64) -> u32 {
    v.round().max(1.0) as u32
}

/// Sizes of one panel's furniture, px, from the reference sizes at 900 × 600.
struct Sizes {
    s: f64,
    title: f64,
    note: f64,
    desc: f64,
    tick: f64,
    legend: f64,
}

impl Sizes {
    /// Sizes for a cell of `w` × `h` device px drawn at `k` device px per output px.
    fn for_cell(w: u32, h: u32, k: f64) -> Sizes {
        let s = (f64::from(w) / (900.0 * k))
            .min(f64::from(h) / (600.0 * k))
            .clamp(0.5, 3.0)
            * k;
        Sizes {
            s,
            title: 24.0 * s,
            note: 17.0 * s,
            desc: 20.0 * s,
            tick: 17.0 * s,
            legend: 17.0 * s,
        }
    }
}

const INK: RGBColor = RGBColor(0, 0, 0);
const NOTE_INK: RGBColor = RGBColor(80, 80, 80);
const GRID: RGBColor = RGBColor(228, 228, 228);
const REF_INK: RGBColor = RGBColor(120, 120, 120);

/// One legend entry.
struct Entry<'a> {
    label: String,
    style: &'a SeriesStyle,
}

/// Legend geometry, px.
struct LegendBox {
    width: f64,
    height: f64,
    pad: f64,
    sample: f64,
    gap: f64,
    row: f64,
}

/// A panel's legend: its entries (series with a label), their text style and the box size.
struct LegendParts<'a> {
    entries: Vec<Entry<'a>>,
    style: TextStyle<'static>,
    lb: LegendBox,
}

impl<'a> LegendParts<'a> {
    /// The entries of `chart` and the size of the box that holds them.
    fn measure<DB: DrawingBackend>(
        body: &DrawingArea<DB, Shift>,
        chart: &'a Chart,
        z: &Sizes,
    ) -> Result<LegendParts<'a>, PlotError> {
        let s = z.s;
        let entries: Vec<Entry> = chart
            .series
            .iter()
            .filter(|se| !se.label.is_empty())
            .map(|se: &Series| Entry {
                label: one_line(&se.label),
                style: &se.style,
            })
            .collect();
        let style = text(z.legend, INK, Pos::new(HPos::Left, VPos::Center));
        let mut text_w = 0u32;
        for e in &entries {
            let (tw, _) = body
                .estimate_text_size(&e.label, &style)
                .map_err(backend_err)?;
            text_w = text_w.max(tw);
        }
        let pad = 9.0 * s;
        let sample = 38.0 * s;
        let gap = 9.0 * s;
        let row = z.legend * 1.55;
        let lb = LegendBox {
            width: pad + sample + gap + f64::from(text_w) + pad,
            height: 2.0 * pad + row * entries.len() as f64 - 0.25 * z.legend,
            pad,
            sample,
            gap,
            row,
        };
        Ok(LegendParts { entries, style, lb })
    }
}

enum Place {
    None,
    Inside(LegendCorner),
    Right,
}

/// Margins and label areas around a panel's plotting area, px.
struct Margins {
    top: f64,
    bottom: f64,
    left: f64,
    right: f64,
    /// Height of the x tick labels and description under the plot.
    x_area: f64,
    /// Width of the y tick labels and description left of the plot.
    y_area: f64,
}

impl Margins {
    /// The label areas from the widest y tick label; the right margin without a legend.
    fn measure<DB: DrawingBackend>(
        body: &DrawingArea<DB, Shift>,
        prep: &Prepared,
        z: &Sizes,
    ) -> Result<Margins, PlotError> {
        let s = z.s;
        let tick_style = text(z.tick, INK, Pos::new(HPos::Left, VPos::Top));
        let mut widest = 0u32;
        for &t in &prep.y.ticks {
            let (tw, _) = body
                .estimate_text_size(&prep.y.format(t), &tick_style)
                .map_err(backend_err)?;
            widest = widest.max(tw);
        }
        Ok(Margins {
            top: 10.0 * s,
            bottom: 8.0 * s,
            left: 10.0 * s,
            right: 28.0 * s,
            x_area: z.tick + z.desc + 22.0 * s,
            y_area: f64::from(widest) + z.desc + 26.0 * s,
        })
    }

    /// Width and height of the plotting area in a body of `bw` × `bh` px.
    fn plot_size(&self, (bw, bh): (u32, u32)) -> (f64, f64) {
        (
            f64::from(bw) - self.left - self.right - self.y_area,
            f64::from(bh) - self.top - self.bottom - self.x_area,
        )
    }
}

/// The plotters chart of one panel, on our ticks.
type PanelChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Ticked, Ticked>>;

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &Chart,
    prep: &Prepared,
    k: f64,
) -> Result<(), PlotError> {
    let (w, h) = area.dim_in_pixel();
    let z = Sizes::for_cell(w, h, k);
    let header = draw_header(area, chart, &z)?;
    let (_, body) = area.split_vertically(header);
    let mut margins = Margins::measure(&body, prep, &z)?;
    let legend = LegendParts::measure(&body, chart, &z)?;
    let xr = Rect {
        x0: prep.x.lo,
        x1: prep.x.hi,
        y0: prep.y.lo,
        y1: prep.y.hi,
    };
    // Clipped geometry of every series, shared by the collision test and the drawing.
    let runs: Vec<Vec<Vec<(f64, f64)>>> = chart
        .series
        .iter()
        .map(|se| match se.style {
            SeriesStyle::Line { .. } => clip_polyline(&se.points, &xr),
            SeriesStyle::Markers { .. } => Vec::new(),
        })
        .collect();
    let sketch = Sketch {
        body: &body,
        chart,
        prep,
        z: &z,
        k,
    };
    let place = sketch.place_legend(&mut margins, &legend, &runs, &xr)?;
    // Tick labels so long that no plot is left: refuse rather than draw garbage.
    let (plot_w, plot_h) = margins.plot_size(body.dim_in_pixel());
    if plot_w < MIN_PLOT.0 * k || plot_h < MIN_PLOT.1 * k {
        return Err(PlotError::PanelTooSmall {
            width: (f64::from(w) / k) as u32,
            height: (f64::from(h) / k) as u32,
            min_width: MIN_CELL.0,
            min_height: MIN_CELL.1,
        });
    }
    let mut cc = draw_axes(&body, chart, prep, &margins, &z)?;
    draw_reference_lines(&mut cc, chart, prep, &z)?;
    for (se, se_runs) in chart.series.iter().zip(&runs) {
        match &se.style {
            SeriesStyle::Line { .. } => draw_line_series(&mut cc, &se.style, se_runs, z.s)?,
            SeriesStyle::Markers { .. } => draw_marker_series(&mut cc, se, &xr, z.s)?,
        }
    }
    // Frame on top of the data edges.
    cc.draw_series(std::iter::once(Rectangle::new(
        [(prep.x.lo, prep.y.lo), (prep.x.hi, prep.y.hi)],
        INK.stroke_width(px(z.s)),
    )))
    .map_err(backend_err)?;
    draw_placed_legend(&body, &cc, prep, place, &legend, z.s)
}

/// The title, then the note under it; the header's height, px.
fn draw_header<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &Chart,
    z: &Sizes,
) -> Result<u32, PlotError> {
    let (w, h) = area.dim_in_pixel();
    let s = z.s;
    let mut y = 12.0 * s;
    let centre_top = Pos::new(HPos::Center, VPos::Top);
    let cx = i32::try_from(w / 2).unwrap_or(0);
    if !chart.title.is_empty() {
        area.draw(&Text::new(
            one_line(&chart.title),
            (cx, y as i32),
            text(z.title, INK, centre_top),
        ))
        .map_err(backend_err)?;
        y += z.title * 1.3;
    }
    if let Some(note) = chart.note.as_deref().filter(|n| !n.is_empty()) {
        area.draw(&Text::new(
            note,
            (cx, y as i32),
            text(z.note, NOTE_INK, centre_top),
        ))
        .map_err(backend_err)?;
        y += z.note * 1.35;
    }
    y += 4.0 * s;
    Ok(px(y).min(h / 3))
}

/// What choosing a legend's place needs to know of its panel.
struct Sketch<'a, DB: DrawingBackend> {
    body: &'a DrawingArea<DB, Shift>,
    chart: &'a Chart,
    prep: &'a Prepared,
    z: &'a Sizes,
    k: f64,
}

impl<DB: DrawingBackend> Sketch<'_, DB> {
    /// Where the legend goes ([`Legend::Auto`]: the first free corner, else right of the
    /// plot); a legend on the right widens the right margin, unless it is too wide to leave a
    /// usable plot beside it, when it goes inside after all.
    fn place_legend(
        &self,
        margins: &mut Margins,
        legend: &LegendParts<'_>,
        runs: &[Vec<Vec<(f64, f64)>>],
        xr: &Rect,
    ) -> Result<Place, PlotError> {
        let (s, lb) = (self.z.s, &legend.lb);
        let inset = 10.0 * s;
        let mut place = match self.chart.legend {
            _ if legend.entries.is_empty() => Place::None,
            Legend::Hidden => Place::None,
            Legend::Right => Place::Right,
            Legend::Inside(c) => Place::Inside(c),
            Legend::Auto => {
                let (plot_w, plot_h) = margins.plot_size(self.body.dim_in_pixel());
                let map = PixelMap::new(
                    margins.left + margins.y_area,
                    margins.top,
                    plot_w,
                    plot_h,
                    &self.prep.x,
                    &self.prep.y,
                );
                let mut obstacles = obstacles(self.chart, runs, &map, xr, s);
                self.reference_label_obstacles(&map, &mut obstacles)?;
                match free_corner(&map, &obstacles, (lb.width, lb.height), inset, 6.0 * s) {
                    Some(c) => Place::Inside(c),
                    None => Place::Right,
                }
            }
        };
        if matches!(place, Place::Right) {
            let bw = f64::from(self.body.dim_in_pixel().0);
            let beside = bw - margins.left - margins.right - lb.width - 4.0 * s - margins.y_area;
            if beside < MIN_PLOT.0 * self.k {
                place = Place::Inside(LegendCorner::UpperRight);
            } else {
                margins.right += lb.width + 4.0 * s;
            }
        }
        Ok(place)
    }

    /// The boxes of the reference lines' labels, which the legend must not cover.
    fn reference_label_obstacles(
        &self,
        map: &PixelMap,
        obstacles: &mut Obstacles,
    ) -> Result<(), PlotError> {
        let (chart, prep, s) = (self.chart, self.prep, self.z.s);
        let label_style = text(self.z.note, REF_INK, Pos::new(HPos::Left, VPos::Top));
        let size = |label: &str| {
            self.body
                .estimate_text_size(&one_line(label), &label_style)
                .map(|(tw, th)| (f64::from(tw), f64::from(th)))
                .map_err(backend_err)
        };
        for (v, label) in &chart.vlines {
            if label.is_empty() || !(*v >= prep.x.lo && *v <= prep.x.hi) {
                continue;
            }
            let (tw, th) = size(label)?;
            let (x, y) = map.pixel((*v, prep.y.hi));
            obstacles.add_box(PxBox {
                left: x + 5.0 * s,
                top: y + 5.0 * s,
                width: tw,
                height: th,
            });
        }
        for (v, label) in &chart.hlines {
            if label.is_empty() || !(*v >= prep.y.lo && *v <= prep.y.hi) {
                continue;
            }
            let (tw, th) = size(label)?;
            let (x, y) = map.pixel((prep.x.hi, *v));
            obstacles.add_box(PxBox {
                left: x - 6.0 * s - tw,
                top: y - 4.0 * s - th,
                width: tw,
                height: th,
            });
        }
        Ok(())
    }
}

/// The chart inside its margins, with its grid, tick labels and axis descriptions drawn.
fn draw_axes<'a, DB: DrawingBackend>(
    body: &'a DrawingArea<DB, Shift>,
    chart: &Chart,
    prep: &Prepared,
    m: &Margins,
    z: &Sizes,
) -> Result<PanelChart<'a, DB>, PlotError> {
    let s = z.s;
    let mut cc = ChartBuilder::on(body)
        .margin_top(px(m.top))
        .margin_bottom(px(m.bottom))
        .margin_left(px(m.left))
        .margin_right(px(m.right))
        .x_label_area_size(px(m.x_area))
        .y_label_area_size(px(m.y_area))
        .build_cartesian_2d(Ticked::new(&prep.x), Ticked::new(&prep.y))
        .map_err(backend_err)?;
    let fx = |v: &f64| prep.x.format(*v);
    let fy = |v: &f64| prep.y.format(*v);
    cc.configure_mesh()
        .x_desc(one_line(&chart.x_label))
        .y_desc(one_line(&chart.y_label))
        .axis_desc_style(text(z.desc, INK, Pos::new(HPos::Center, VPos::Center)))
        .label_style(text(z.tick, INK, Pos::new(HPos::Center, VPos::Center)))
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .bold_line_style(GRID.stroke_width(px(s)))
        .light_line_style(TRANSPARENT)
        .axis_style(INK.stroke_width(px(s)))
        .set_all_tick_mark_size(px(6.0 * s))
        .draw()
        .map_err(backend_err)?;
    Ok(cc)
}

/// The horizontal and vertical reference lines (dashed, grey) with their labels, under the
/// data; lines outside the range are left out.
fn draw_reference_lines<DB: DrawingBackend>(
    cc: &mut PanelChart<'_, DB>,
    chart: &Chart,
    prep: &Prepared,
    z: &Sizes,
) -> Result<(), PlotError> {
    let s = z.s;
    let ref_style = REF_INK.stroke_width(px(1.2 * s));
    let (dash, gap) = (px(7.0 * s), px(5.0 * s));
    let mut line = |ends: [(f64, f64); 2], label: &str, offset: (f64, f64), pos: Pos| {
        cc.draw_series(DashedLineSeries::new(ends, dash, gap, ref_style))
            .map_err(backend_err)?;
        if !label.is_empty() {
            let t = EmptyElement::at(ends[1])
                + Text::new(
                    one_line(label),
                    (offset.0 as i32, offset.1 as i32),
                    text(z.note, REF_INK, pos),
                );
            cc.draw_series(std::iter::once(t)).map_err(backend_err)?;
        }
        Ok::<(), PlotError>(())
    };
    for (v, label) in &chart.hlines {
        if v.is_finite() && *v >= prep.y.lo && *v <= prep.y.hi {
            line(
                [(prep.x.lo, *v), (prep.x.hi, *v)],
                label,
                (-(6.0 * s), -(4.0 * s)),
                Pos::new(HPos::Right, VPos::Bottom),
            )?;
        }
    }
    for (v, label) in &chart.vlines {
        if v.is_finite() && *v >= prep.x.lo && *v <= prep.x.hi {
            line(
                [(*v, prep.y.lo), (*v, prep.y.hi)],
                label,
                (5.0 * s, 5.0 * s),
                Pos::new(HPos::Left, VPos::Top),
            )?;
        }
    }
    Ok(())
}

/// The pen of a line series, and its dash and gap lengths when dashed, px.
fn line_pen(color: RgbColor, width: u32, s: f64) -> (ShapeStyle, u32, u32) {
    let style = rgb(color).stroke_width(px(f64::from(width.clamp(1, MAX_STROKE)) * s));
    let lw = f64::from(style.stroke_width);
    (style, px(lw * 4.0 + 6.0 * s), px(lw * 2.5 + 3.0 * s))
}

/// A line series, run by clipped run (a non-finite point or the frame breaks the line).
fn draw_line_series<DB: DrawingBackend>(
    cc: &mut PanelChart<'_, DB>,
    style: &SeriesStyle,
    runs: &[Vec<(f64, f64)>],
    s: f64,
) -> Result<(), PlotError> {
    let SeriesStyle::Line {
        color,
        width,
        dashed,
    } = style
    else {
        return Ok(());
    };
    let (pen, dash, gap) = line_pen(*color, *width, s);
    for run in runs {
        if *dashed {
            cc.draw_series(DashedLineSeries::new(run.iter().copied(), dash, gap, pen))
                .map_err(backend_err)?;
        } else {
            cc.draw_series(LineSeries::new(run.iter().copied(), pen))
                .map_err(backend_err)?;
        }
    }
    Ok(())
}

/// A marker series: each marker inside the range, with its error bar cut at the frame (a cap
/// only at a true end) and a white ring around the marker.
fn draw_marker_series<DB: DrawingBackend>(
    cc: &mut PanelChart<'_, DB>,
    se: &Series,
    xr: &Rect,
    s: f64,
) -> Result<(), PlotError> {
    let SeriesStyle::Markers {
        color,
        size,
        error_bars,
    } = &se.style
    else {
        return Ok(());
    };
    let c = rgb(*color);
    let r = px(f64::from((*size).clamp(1, MAX_MARKER)) * s);
    let bar = c.stroke_width(px(1.5 * s));
    let cap = (f64::from(r) + 3.0 * s).round() as i32;
    for (k, &(x, y)) in se.points.iter().enumerate() {
        if !xr.contains((x, y)) {
            continue;
        }
        let e = error_bars
            .as_ref()
            .and_then(|b| b.get(k).copied())
            .filter(|e| e.is_finite() && *e > 0.0);
        if let Some(e) = e {
            let (lo, hi) = (y - e, y + e);
            let (clo, chi) = (lo.max(xr.y0), hi.min(xr.y1));
            cc.draw_series(std::iter::once(PathElement::new(
                vec![(x, clo), (x, chi)],
                bar,
            )))
            .map_err(backend_err)?;
            for end in [lo, hi] {
                if end >= xr.y0 && end <= xr.y1 {
                    let capel = EmptyElement::at((x, end))
                        + PathElement::new(vec![(-cap, 0), (cap, 0)], bar);
                    cc.draw_series(std::iter::once(capel))
                        .map_err(backend_err)?;
                }
            }
        }
        // A white ring keeps markers apart from lines of the same colour.
        let ring = i32::try_from(r).unwrap_or(1) + px(1.5 * s) as i32;
        cc.draw_series([
            Circle::new((x, y), ring, WHITE.filled()),
            Circle::new((x, y), i32::try_from(r).unwrap_or(1), c.filled()),
        ])
        .map_err(backend_err)?;
    }
    Ok(())
}

/// The legend at its place, in pixels relative to the body area (the plotting area as
/// plotters laid it out).
fn draw_placed_legend<DB: DrawingBackend>(
    body: &DrawingArea<DB, Shift>,
    cc: &PanelChart<'_, DB>,
    prep: &Prepared,
    place: Place,
    legend: &LegendParts<'_>,
    s: f64,
) -> Result<(), PlotError> {
    let (prx, pry) = cc.plotting_area().get_pixel_range();
    let (bx, by) = body.get_base_pixel();
    let real = PixelMap::new(
        f64::from(prx.start - bx),
        f64::from(pry.start - by),
        f64::from(prx.end - prx.start),
        f64::from(pry.end - pry.start),
        &prep.x,
        &prep.y,
    );
    let lb = &legend.lb;
    let boxed = match place {
        Place::None => None,
        Place::Inside(c) => Some(corner_box(&real, c, lb.width, lb.height, 10.0 * s)),
        Place::Right => Some(PxBox {
            left: real.left + real.width + 14.0 * s,
            top: real.top,
            width: lb.width,
            height: lb.height,
        }),
    };
    match boxed {
        Some(b) => draw_legend(body, &b, legend, s),
        None => Ok(()),
    }
}

/// Pixel samples of all series of a chart (lines, markers with their bars).
fn obstacles(
    chart: &Chart,
    runs: &[Vec<Vec<(f64, f64)>>],
    map: &PixelMap,
    r: &Rect,
    s: f64,
) -> Obstacles {
    let mut o = Obstacles::default();
    for (se, se_runs) in chart.series.iter().zip(runs) {
        for run in se_runs {
            o.add_run(map, run);
        }
        if let SeriesStyle::Markers {
            size, error_bars, ..
        } = &se.style
        {
            let rad = f64::from((*size).clamp(1, MAX_MARKER)) * s + 2.0;
            for (k, &(x, y)) in se.points.iter().enumerate() {
                if !r.contains((x, y)) {
                    continue;
                }
                let c = map.pixel((x, y));
                // The marker's outline as four extreme points plus the centre.
                o.add_point(c);
                for (dx, dy) in [(rad, 0.0), (-rad, 0.0), (0.0, rad), (0.0, -rad)] {
                    o.add_point((c.0 + dx, c.1 + dy));
                }
                let e = error_bars
                    .as_ref()
                    .and_then(|b| b.get(k).copied())
                    .filter(|e| e.is_finite() && *e > 0.0);
                if let Some(e) = e {
                    let lo = map.pixel((x, (y - e).max(r.y0)));
                    let hi = map.pixel((x, (y + e).min(r.y1)));
                    o.add_segment(lo, hi);
                }
            }
        }
    }
    o
}

/// The legend in box `b`: a white, framed box with one row per entry (sample, label).
fn draw_legend<DB: DrawingBackend>(
    body: &DrawingArea<DB, Shift>,
    b: &PxBox,
    legend: &LegendParts<'_>,
    s: f64,
) -> Result<(), PlotError> {
    let lb = &legend.lb;
    let l = b.left.round() as i32;
    let t = b.top.round() as i32;
    let r = (b.left + b.width).round() as i32;
    let bt = (b.top + b.height).round() as i32;
    body.draw(&Rectangle::new(
        [(l, t), (r, bt)],
        RGBAColor(255, 255, 255, 0.92).filled(),
    ))
    .map_err(backend_err)?;
    body.draw(&Rectangle::new(
        [(l, t), (r, bt)],
        RGBColor(170, 170, 170).stroke_width(px(s)),
    ))
    .map_err(backend_err)?;
    for (i, e) in legend.entries.iter().enumerate() {
        let cy = b.top + lb.pad + lb.row * (i as f64 + 0.5) - 0.125 * lb.row;
        let x0 = b.left + lb.pad;
        let x1 = x0 + lb.sample;
        let cyi = cy.round() as i32;
        let sample = Sample {
            x0,
            x1,
            y: cyi,
            row: lb.row,
            s,
        };
        match e.style {
            SeriesStyle::Line { .. } => sample.line(body, e.style)?,
            SeriesStyle::Markers { .. } => sample.marker(body, e.style)?,
        }
        body.draw(&Text::new(
            e.label.as_str(),
            ((x1 + lb.gap).round() as i32, cyi),
            legend.style.clone(),
        ))
        .map_err(backend_err)?;
    }
    Ok(())
}

/// Where a legend row's sample goes: from `x0` to `x1` at height `y`, px; `row` is the row
/// height and `s` the panel's scale.
struct Sample {
    x0: f64,
    x1: f64,
    y: i32,
    row: f64,
    s: f64,
}

impl Sample {
    /// A line sample, dashed like its series.
    fn line<DB: DrawingBackend>(
        &self,
        body: &DrawingArea<DB, Shift>,
        style: &SeriesStyle,
    ) -> Result<(), PlotError> {
        let SeriesStyle::Line {
            color,
            width,
            dashed,
        } = style
        else {
            return Ok(());
        };
        let (pen, dash, gap) = line_pen(*color, *width, self.s);
        let pts = vec![
            (self.x0.round() as i32, self.y),
            (self.x1.round() as i32, self.y),
        ];
        if *dashed {
            body.draw(&DashedPathElement::new(pts, dash, gap, pen))
                .map_err(backend_err)
        } else {
            body.draw(&PathElement::new(pts, pen)).map_err(backend_err)
        }
    }

    /// A marker sample, with a capped error bar when its series has error bars.
    fn marker<DB: DrawingBackend>(
        &self,
        body: &DrawingArea<DB, Shift>,
        style: &SeriesStyle,
    ) -> Result<(), PlotError> {
        let SeriesStyle::Markers {
            color,
            size,
            error_bars,
        } = style
        else {
            return Ok(());
        };
        let (s, cyi) = (self.s, self.y);
        let c = rgb(*color);
        let rad = px(f64::from((*size).clamp(1, MAX_MARKER)) * s);
        let mx = (0.5 * (self.x0 + self.x1)).round() as i32;
        if error_bars.is_some() {
            let half = (0.42 * self.row).round() as i32;
            let cap = i32::try_from(rad).unwrap_or(1) + (3.0 * s) as i32;
            let bar = c.stroke_width(px(1.5 * s));
            body.draw(&PathElement::new(
                vec![(mx, cyi - half), (mx, cyi + half)],
                bar,
            ))
            .map_err(backend_err)?;
            for yy in [cyi - half, cyi + half] {
                body.draw(&PathElement::new(vec![(mx - cap, yy), (mx + cap, yy)], bar))
                    .map_err(backend_err)?;
            }
        }
        body.draw(&Circle::new(
            (mx, cyi),
            i32::try_from(rad).unwrap_or(1),
            c.filled(),
        ))
        .map_err(backend_err)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::figure::palette;

    fn two_panels() -> Figure {
        let curve = |k: f64| -> Vec<(f64, f64)> {
            (0..=40)
                .map(|i| {
                    let a = -30.0 + 50.0 * f64::from(i) / 40.0;
                    (a, k * (-((a + 10.0) / 30.0).powi(2)).exp())
                })
                .collect()
        };
        let mut df = Chart::new(
            "Dorsiflexion",
            "ankle angle (°, + = dorsiflexion)",
            "torque (N·m)",
        );
        df.series
            .push(Series::line("young", curve(40.0), palette(0)));
        df.series
            .push(Series::dashed("old", curve(30.0), palette(1)));
        df.series.push(Series::markers(
            "experiment",
            vec![(-20.0, 38.0), (0.0, 36.0), (15.0, 20.0)],
            palette(6),
            Some(vec![5.0, 4.0, 3.0]),
        ));
        df.note = Some("normalised by the rapid-isometric peak torque".into());
        df.hlines.push((0.0, "zero".into()));
        let mut pf = df.clone();
        pf.title = "Plantarflexion".into();
        pf.series[0].points = curve(150.0);
        Figure::row(vec![df, pf], 600, 400)
    }

    /// Blue-dominant pixels: the first palette colour (0, 114, 178) and its anti-aliased edge.
    fn is_blue([r, g, b]: [u8; 3]) -> bool {
        i32::from(b) - i32::from(r) > 80 && i32::from(b) - i32::from(g) > 30
    }

    fn decode(png: &[u8]) -> image::RgbImage {
        match image::load_from_memory_with_format(png, image::ImageFormat::Png) {
            Ok(img) => img.to_rgb8(),
            Err(e) => panic!("PNG does not decode: {e}"),
        }
    }

    /// The x attribute of the `<text>` element holding `label`.
    fn text_x(svg: &str, label: &str) -> f64 {
        let at = svg
            .find(label)
            .unwrap_or_else(|| panic!("{label} not in SVG"));
        let open = svg[..at].rfind("<text x=\"").unwrap_or(0) + 9;
        let end = open + svg[open..].find('"').unwrap_or(0);
        svg[open..end].parse().unwrap_or(f64::NAN)
    }

    #[test]
    fn svg_holds_labels_degree_sign_and_note() {
        let svg = render_svg(&two_panels()).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..40.min(svg.len())]);
        assert!(svg.contains(r#"width="1200" height="400""#));
        for needle in [
            "Dorsiflexion",
            "Plantarflexion",
            "ankle angle (°, + = dorsiflexion)",
            "torque (N·m)",
            "normalised by the rapid-isometric peak torque",
            "young",
            "experiment",
            "zero",
        ] {
            assert!(svg.contains(needle), "missing {needle}");
        }
        // Two panels -> two x-axis labels, two legends.
        assert_eq!(svg.matches("ankle angle (°").count(), 2);
        assert_eq!(
            svg.matches(">\nexperiment\n<").count() + svg.matches(">experiment<").count(),
            2
        );
    }

    #[test]
    fn png_decodes_with_the_figure_size_and_ink() {
        let fig = two_panels();
        let png = render_png(&fig).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let img = decode(&png);
        assert_eq!(img.dimensions(), (1200, 400));
        let total = img.pixels().count();
        let white = img.pixels().filter(|p| p.0 == [255, 255, 255]).count();
        let ink = total - white;
        assert!(ink > total / 50, "only {ink} of {total} pixels drawn");
        // The first palette colour (the "young" line, blue) is present in both halves.
        let blue = |x0: u32, x1: u32| {
            img.enumerate_pixels()
                .filter(|(x, _, p)| *x >= x0 && *x < x1 && is_blue(p.0))
                .count()
        };
        assert!(blue(0, 600) > 200, "left {}", blue(0, 600));
        assert!(blue(600, 1200) > 200, "right {}", blue(600, 1200));
    }

    #[test]
    fn png_text_uses_the_embedded_font() {
        // A panel whose only content is text: the title must put dark pixels in the header.
        let mut c = Chart::new("Title ° ± µ", "x (°)", "y (°)");
        c.legend = Legend::Hidden;
        let img = decode(&render_png(&Figure::row(vec![c], 900, 600)).unwrap());
        let dark_header = img
            .enumerate_pixels()
            .filter(|(_, y, p)| *y < 40 && p.0.iter().all(|&v| v < 100))
            .count();
        assert!(
            dark_header > 100,
            "{dark_header} dark pixels in the title band"
        );
    }

    #[test]
    fn degenerate_data_render_without_panicking() {
        let nan = f64::NAN;
        let inf = f64::INFINITY;
        let cases: Vec<Vec<Series>> = vec![
            vec![],
            vec![Series::line("empty", vec![], palette(0))],
            vec![Series::line(
                "flat",
                vec![(1.0, 2.0), (1.0, 2.0)],
                palette(0),
            )],
            vec![Series::line("zero", vec![(0.0, 0.0)], palette(0))],
            vec![Series::line(
                "nan",
                vec![(nan, nan), (inf, -inf)],
                palette(0),
            )],
            vec![Series::line(
                "huge",
                vec![(-1e300, 1e300), (1e300, -1e300), (0.0, 0.0)],
                palette(0),
            )],
            vec![Series::markers(
                "bars",
                vec![(0.0, 1.0), (nan, 2.0), (2.0, 3.0)],
                palette(1),
                Some(vec![nan, 1.0, inf]),
            )],
            vec![Series::markers(
                "tiny",
                vec![(1e-300, 1e-300)],
                palette(1),
                None,
            )],
        ];
        for series in cases {
            let mut c = Chart::new("t", "x", "y");
            c.series = series.clone();
            c.hlines.push((nan, "bad".into()));
            c.vlines.push((inf, String::new()));
            let fig = Figure::row(vec![c], 500, 400);
            match (render_svg(&fig), render_png(&fig)) {
                (Ok(svg), Ok(png)) => {
                    assert!(svg.contains("</svg>"));
                    assert_eq!(decode(&png).dimensions(), (500, 400));
                }
                (a, b) => {
                    // The only acceptable failure is a range that cannot be represented.
                    for r in [a.err(), b.err()].into_iter().flatten() {
                        assert!(
                            matches!(r, PlotError::InvalidRange { .. }),
                            "{series:?}: {r}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn downsample_averages_blocks() {
        // 4 x 2 image -> 2 x 1: blocks of (0, 0, 255, 255) -> 128 and all 10 -> 10.
        let mut big = Vec::new();
        for v in [0u8, 255, 10, 10, 0, 255, 10, 10] {
            big.extend([v, v, v]);
        }
        assert_eq!(downsample(&big, 2, 1, 2), vec![128, 128, 128, 10, 10, 10]);
        assert_eq!(downsample(&big, 4, 2, 1), big);
    }

    #[test]
    fn odd_styles_and_texts_render() {
        let mut c = Chart::new("", "", "");
        c.note = Some(String::new());
        c.series.push(Series {
            label: "w".repeat(400),
            points: vec![(0.0, 0.0), (1.0, 1.0)],
            style: SeriesStyle::Line {
                color: palette(0),
                width: u32::MAX,
                dashed: true,
            },
        });
        c.series.push(Series {
            label: "\u{0}<&>\n".into(),
            points: vec![(0.5, 0.5)],
            style: SeriesStyle::Markers {
                color: palette(1),
                size: u32::MAX,
                error_bars: Some(vec![0.1]),
            },
        });
        c.vlines.push((0.5, "x".repeat(300)));
        c.hlines.push((0.5, "y".repeat(300)));
        let fig = Figure::row(vec![c], 240, 180);
        let svg = render_svg(&fig).unwrap();
        assert!(svg.contains("&lt;&amp;&gt;"), "text is escaped");
        assert!(!svg.contains('\u{0}'), "control characters are replaced");
        assert_eq!(decode(&render_png(&fig).unwrap()).dimensions(), (240, 180));
    }

    #[test]
    fn overflowing_data_is_an_invalid_range_error() {
        let mut c = Chart::new("huge", "x", "y");
        c.series.push(Series::line(
            "s",
            vec![(0.0, -f64::MAX), (1.0, f64::MAX)],
            palette(0),
        ));
        let err = render_svg(&Figure::row(vec![c], 500, 400)).unwrap_err();
        assert!(
            matches!(
                err,
                PlotError::InvalidRange {
                    panel: 0,
                    axis: "y",
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn data_far_outside_a_given_range_is_clipped() {
        let mut c = Chart::new("clip", "x", "y");
        c.x_range = Some((0.0, 1.0));
        c.y_range = Some((0.0, 1.0));
        c.series.push(Series::line(
            "diag",
            vec![(-1e12, -1e12), (1e12, 1e12)],
            palette(0),
        ));
        c.series.push(Series::markers(
            "m",
            vec![(0.5, 0.5), (5.0, 5.0)],
            palette(1),
            Some(vec![10.0, 1.0]),
        ));
        let img = decode(&render_png(&Figure::row(vec![c], 500, 400)).unwrap());
        // The clipped diagonal spans the plot (about 400 px wide, 300 px high).
        let blue: Vec<(u32, u32)> = img
            .enumerate_pixels()
            .filter(|(_, _, p)| is_blue(p.0))
            .map(|(x, y, _)| (x, y))
            .collect();
        let xs = blue.iter().map(|p| p.0);
        let (x_min, x_max) = (xs.clone().min().unwrap_or(0), xs.max().unwrap_or(0));
        assert!(blue.len() > 300, "diagonal drawn: {} px", blue.len());
        assert!(x_max - x_min > 300, "diagonal spans x {x_min}..{x_max}");
    }

    #[test]
    fn invalid_figures_are_typed_errors() {
        let ok = two_panels();
        let mut f = ok.clone();
        f.panels.clear();
        assert_eq!(render_svg(&f), Err(PlotError::NoPanels));
        let mut f = ok.clone();
        f.columns = 0;
        assert_eq!(render_png(&f), Err(PlotError::ZeroColumns));
        let mut f = ok.clone();
        f.width = 0;
        assert!(matches!(render_png(&f), Err(PlotError::InvalidSize { .. })));
        let mut f = ok.clone();
        (f.width, f.height) = (100_000, 100_000);
        assert!(matches!(render_png(&f), Err(PlotError::InvalidSize { .. })));
        let mut f = ok.clone();
        f.width = 300;
        assert!(matches!(
            render_svg(&f),
            Err(PlotError::PanelTooSmall { width: 150, .. })
        ));
        let mut f = ok.clone();
        f.panels[1].y_range = Some((1.0, 1.0));
        assert!(matches!(
            render_svg(&f),
            Err(PlotError::InvalidRange {
                panel: 1,
                axis: "y",
                ..
            })
        ));
        let mut f = ok.clone();
        f.panels[0].x_range = Some((f64::NAN, 1.0));
        assert!(matches!(
            render_svg(&f),
            Err(PlotError::InvalidRange {
                panel: 0,
                axis: "x",
                ..
            })
        ));
        let mut f = ok.clone();
        f.panels[0].series[2].style = SeriesStyle::Markers {
            color: palette(0),
            size: 4,
            error_bars: Some(vec![1.0]),
        };
        match render_svg(&f) {
            Err(PlotError::InvalidErrorBars {
                panel,
                series,
                problem,
            }) => {
                assert_eq!((panel, series.as_str()), (0, "experiment"));
                assert_eq!(problem, "1 error bars for 3 points");
            }
            other => panic!("{other:?}"),
        }
        let mut f = ok;
        f.panels[1].series[2].style = SeriesStyle::Markers {
            color: palette(0),
            size: 4,
            error_bars: Some(vec![1.0, -2.0, 1.0]),
        };
        assert!(matches!(
            render_png(&f),
            Err(PlotError::InvalidErrorBars { panel: 1, .. })
        ));
    }

    #[test]
    fn crowded_chart_puts_legend_right_of_the_plot() {
        let mut c = Chart::new("crowded", "x", "y");
        for k in 0..30 {
            let y = f64::from(k);
            c.series.push(Series::line(
                if k == 0 { "first" } else { "" },
                vec![(0.0, y), (10.0, y)],
                palette(k as usize),
            ));
        }
        let fig = Figure::row(vec![c.clone()], 900, 600);
        let svg = render_svg(&fig).unwrap();
        // The x axis ends at 10; its pixel is the x of the "10" tick label.
        let legend_x = text_x(&svg, "\nfirst\n");
        let tick_10 = text_x(&svg, "\n10\n");
        assert!(
            legend_x > tick_10,
            "legend at {legend_x}, plot ends at {tick_10}"
        );

        // An empty upper right takes the legend inside the plot.
        let mut sparse = Chart::new("sparse", "x", "y");
        sparse.series.push(Series::line(
            "first",
            vec![(0.0, 0.0), (10.0, 1.0)],
            palette(0),
        ));
        sparse
            .series
            .push(Series::line("", vec![(0.0, 0.0), (10.0, 0.5)], palette(1)));
        let svg = render_svg(&Figure::row(vec![sparse], 900, 600)).unwrap();
        let legend_x = text_x(&svg, "\nfirst\n");
        let tick_10 = text_x(&svg, "\n10\n");
        assert!(
            legend_x < tick_10,
            "legend at {legend_x}, plot ends at {tick_10}"
        );
    }

    #[test]
    fn hidden_legend_draws_no_label_text() {
        let mut f = two_panels();
        for p in &mut f.panels {
            p.legend = Legend::Hidden;
        }
        let svg = render_svg(&f).unwrap();
        assert!(!svg.contains("experiment"));
        assert!(svg.contains("Dorsiflexion"));
    }
}
