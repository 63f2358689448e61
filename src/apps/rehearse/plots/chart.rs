//! A move's figure drawn with `plotters`: a title, then one panel per
//! quantity stacked over a shared time axis, each with its legend on its
//! title's line, a y axis labelled with its quantity and unit, ticks at 1, 2
//! or 5 × 10ᵏ, and the plan's violations and the session's warnings shaded
//! as translucent spans across every panel.
//!
//! How it works: [`svg`] and [`png_bytes`] draw the same [`Figure`] on
//! plotters' SVG backend and on its bitmap backend (encoded as 8-bit RGB PNG
//! with the `png` crate). Time runs on x over the move's span exactly; values
//! on y over the data's range padded by 5% and never narrower than the
//! quantity's smallest span, as the viewer's plots. Text is measured and, in
//! the PNG, drawn from the bundled Ubuntu Light (`assets/fonts`), so neither
//! output depends on a system font; the SVG keeps its text as text. Non-finite
//! values are gaps, never coordinates, so the SVG never holds `NaN`, and the
//! same figure gives the same bytes.

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::ops::Range;

/// An sRGB colour, 0 … 255 per channel (as egui's `Color32::from_rgb`).
pub type Rgb = [u8; 3];

/// One curve of a panel: its legend name, colour, dashing and points
/// (time s, value in the panel's unit; `None`: a gap).
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Its legend name.
    pub name: String,
    /// Its colour.
    pub color: Rgb,
    /// Dashed (the plan), else solid (the simulated run).
    pub dashed: bool,
    /// (time s, value) in time order; `None` or a non-finite value: a gap.
    pub points: Vec<Option<[f64; 2]>>,
}

/// One panel: a quantity over the move.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// Its id (`position`, `error`, …).
    pub id: &'static str,
    /// The heading above it.
    pub title: &'static str,
    /// The y axis's label without its unit ("SU position").
    pub axis: &'static str,
    /// The y axis's unit ("m", "mm", "°", "N").
    pub unit: &'static str,
    /// The smallest span its y axis shows, in the unit.
    pub min_span: f64,
    /// Its curves.
    pub series: Vec<Series>,
}

/// What a shaded span marks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpanKind {
    /// A limit the move's plan breaks.
    Violation,
    /// A session warning (slack cable, fan saturation, contact).
    Warning,
}

/// A shaded interval, session clock.
#[derive(Clone, Debug, PartialEq)]
pub struct Span {
    /// From, s.
    pub t0_s: f64,
    /// To, s.
    pub t1_s: f64,
    /// What it marks.
    pub kind: SpanKind,
    /// The rule or warning kind (`cu_speed`, `saturation`, …).
    pub label: String,
}

/// A move's figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// The title ("Move 1: out").
    pub title: String,
    /// A line under it (times, plan and outcome verdicts).
    pub subtitle: String,
    /// The time axis's start, s (the move's start).
    pub t0_s: f64,
    /// Its end, s (the next move's start, or the run's end).
    pub t1_s: f64,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Shaded spans.
    pub spans: Vec<Span>,
}

/// Figure width, px.
pub const WIDTH_PX: u32 = 960;
const LEFT_PX: i32 = 78;
const RIGHT_PX: i32 = 24;
const DESC_PX: i32 = 16;
const HEADER_PX: i32 = 62;
const PANEL_TITLE_PX: i32 = 26;
/// Height of a panel's plot area, px.
pub const PLOT_PX: i32 = 132;
const TICKS_PX: i32 = 30;
const FOOTER_PX: i32 = 22;

const INK: Rgb = [30, 30, 36];
const FAINT: Rgb = [110, 110, 118];
const GRID: Rgb = [226, 228, 234];
const FRAME: Rgb = [150, 152, 160];
const BACKGROUND: Rgb = [248, 249, 251];
/// The plan's violations (the viewer's error red).
pub const VIOLATION: Rgb = [230, 60, 60];
/// Session warnings (the timeline's gust orange).
pub const WARNING: Rgb = [245, 150, 20];

/// The font text is measured and rasterised with (Ubuntu Light, the font
/// egui ships; its licence beside it).
const FONT: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/fonts/Ubuntu-Light.ttf"
));

/// The figure's height for `panels` panels, px.
pub fn height_px(panels: usize) -> u32 {
    (HEADER_PX + panels as i32 * (PANEL_TITLE_PX + PLOT_PX + TICKS_PX) + FOOTER_PX) as u32
}

/// The size of `fig`'s images, px.
pub fn size_px(fig: &Figure) -> (u32, u32) {
    (WIDTH_PX, height_px(fig.panels.len()))
}

/// Ticks over `[lo, hi]`, about `target` of them: the step (1, 2 or 5 × 10ᵏ)
/// and the multiples of it inside the range.
pub fn nice_ticks(lo: f64, hi: f64, target: f64) -> (f64, Vec<f64>) {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return (1.0, Vec::new());
    }
    let raw = span / target.max(1.0);
    let p = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|s| *s >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * p);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    let ticks = (first..=last).map(|k| k as f64 * step).collect();
    (step, ticks)
}

/// A tick's label with as many decimals as `step` needs, never `-0`.
pub fn tick_label(value: f64, step: f64) -> String {
    let decimals = if step > 0.0 && step < 1.0 {
        (-step.log10() - 1e-9).ceil().max(0.0) as usize
    } else {
        0
    };
    let s = format!("{value:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// The y range of `panel`: its finite values padded by 5%, at least its
/// smallest span, centred (`(-1, 1)` without a finite value).
pub fn y_range(panel: &Panel) -> (f64, f64) {
    let (lo, hi) = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().flatten())
        .map(|p| p[1])
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return (
            -panel.min_span.max(1e-9) / 2.0,
            panel.min_span.max(1e-9) / 2.0,
        );
    }
    let mid = lo / 2.0 + hi / 2.0;
    let half = (hi / 2.0 - lo / 2.0) * 1.05;
    let half = half.max(panel.min_span / 2.0).clamp(1e-9, f64::MAX / 4.0);
    (mid - half, mid + half)
}

/// The time axis of `fig`: its span, widened to 1 ms when it has none.
pub fn time_range(fig: &Figure) -> (f64, f64) {
    let (t0, t1) = (fig.t0_s, fig.t1_s);
    match (t0.is_finite(), t1.is_finite()) {
        (true, true) if t1 - t0 >= 1e-3 => (t0, t1),
        (true, _) => (t0, t0 + 1e-3),
        _ => (0.0, 1e-3),
    }
}

/// The points of `points` split at the gaps (`None` or a non-finite
/// coordinate): the runs a curve draws.
pub fn finite_runs(points: impl IntoIterator<Item = Option<[f64; 2]>>) -> Vec<Vec<[f64; 2]>> {
    let mut runs: Vec<Vec<[f64; 2]>> = vec![Vec::new()];
    for p in points {
        match p {
            Some(p) if p[0].is_finite() && p[1].is_finite() => {
                if let Some(r) = runs.last_mut() {
                    r.push(p);
                }
            }
            _ => {
                if runs.last().is_some_and(|r| !r.is_empty()) {
                    runs.push(Vec::new());
                }
            }
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// The bundled font as plotters' sans-serif (once per process).
fn register_font() -> Result<(), String> {
    static DONE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .map_err(|_| "the bundled font assets/fonts/Ubuntu-Light.ttf does not load".to_string())
    })
    .clone()
}

/// A linear axis over `lo..hi` with its ticks at `ticks` (plotters' own
/// choice of ticks replaced by [`nice_ticks`]'s).
struct Axis {
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
}

impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;
    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let f = (v - self.lo) / (self.hi - self.lo);
        limit.0 + (f * f64::from(limit.1 - limit.0)).round() as i32
    }
    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }
    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

fn font(size_px: f64, c: Rgb) -> TextStyle<'static> {
    ("sans-serif", size_px).into_font().color(&rgb(c))
}

/// `fig` drawn on `root` (see the module notes).
fn draw<DB: DrawingBackend>(
    fig: &Figure,
    root: &DrawingArea<DB, Shift>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&rgb(BACKGROUND))?;
    let (t0, t1) = time_range(fig);
    let right = WIDTH_PX as i32 - RIGHT_PX;
    root.draw_text(&fig.title, &font(22.0, INK), (LEFT_PX - 60, 8))?;
    root.draw_text(&fig.subtitle, &font(15.0, FAINT), (LEFT_PX - 60, 36))?;
    // A legend entry: a swatch (solid, dashed or a shaded box) and its name,
    // right-aligned at `x`; the entry's left edge.
    let legend = |area: &DrawingArea<DB, Shift>,
                  x: i32,
                  y: i32,
                  name: &str,
                  swatch: &dyn Fn(i32) -> Vec<DynElement<'static, DB, (i32, i32)>>|
     -> Result<i32, DrawingAreaErrorKind<DB::ErrorType>> {
        let style = font(14.0, INK);
        let (w, _) = area.estimate_text_size(name, &style)?;
        let lx = x - 28 - w as i32 - 16;
        for e in swatch(lx) {
            area.draw(&e)?;
        }
        area.draw_text(name, &style, (lx + 28, y))?;
        Ok(lx)
    };
    let mut lx = right;
    for (kind, name, color) in [
        (SpanKind::Warning, "warning", WARNING),
        (SpanKind::Violation, "plan violation", VIOLATION),
    ] {
        if fig.spans.iter().any(|s| s.kind == kind) {
            let boxed = move |x: i32| {
                vec![
                    Rectangle::new([(x, 14), (x + 22, 27)], rgb(color).mix(0.35).filled())
                        .into_dyn(),
                ]
            };
            lx = legend(root, lx, 12, name, &boxed)?;
        }
    }
    let (x_step, x_ticks) = nice_ticks(t0, t1, 10.0);
    let n = fig.panels.len();
    let (_, mut rest) = root.split_vertically(HEADER_PX);
    for (k, panel) in fig.panels.iter().enumerate() {
        let last = k + 1 == n;
        let footer = if last { FOOTER_PX } else { 0 };
        let (area, below) = rest.split_vertically(PANEL_TITLE_PX + PLOT_PX + TICKS_PX + footer);
        rest = below;
        area.draw_text(panel.title, &font(16.0, INK), (LEFT_PX, 6))?;
        let mut lx = right;
        for s in panel.series.iter().rev() {
            let (color, dashed) = (rgb(s.color), s.dashed);
            let line = move |x: i32| {
                let style = color.stroke_width(3);
                if dashed {
                    [(x, x + 6), (x + 9, x + 14), (x + 17, x + 22)]
                        .map(|(a, b)| PathElement::new(vec![(a, 14), (b, 14)], style).into_dyn())
                        .into()
                } else {
                    vec![PathElement::new(vec![(x, 14), (x + 22, 14)], style).into_dyn()]
                }
            };
            lx = legend(&area, lx, 6, &s.name, &line)?;
        }
        let (y0, y1) = y_range(panel);
        let (y_step, y_ticks) = nice_ticks(y0, y1, 5.0);
        let mut chart = ChartBuilder::on(&area)
            .margin_top(PANEL_TITLE_PX)
            .margin_right(RIGHT_PX)
            // Room for the rotated axis name, whose glyphs reach left of its anchor.
            .margin_left(DESC_PX)
            .x_label_area_size(TICKS_PX + footer)
            .y_label_area_size(LEFT_PX - DESC_PX)
            .build_cartesian_2d(
                Axis {
                    lo: t0,
                    hi: t1,
                    ticks: x_ticks.clone(),
                },
                Axis {
                    lo: y0,
                    hi: y1,
                    ticks: y_ticks.clone(),
                },
            )?;
        chart.plotting_area().fill(&WHITE)?;
        let x_fmt = |t: &f64| tick_label(*t, x_step);
        let y_fmt = |v: &f64| tick_label(*v, y_step);
        let y_desc = format!("{} ({})", panel.axis, panel.unit);
        let mut mesh = chart.configure_mesh();
        mesh.bold_line_style(rgb(GRID))
            .light_line_style(TRANSPARENT)
            .axis_style(rgb(FRAME))
            .x_labels(x_ticks.len() + 1)
            .y_labels(y_ticks.len() + 1)
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .label_style(font(13.0, INK))
            .axis_desc_style(font(14.0, INK))
            .y_desc(y_desc);
        if last {
            mesh.x_desc("time on the session clock (s)");
        }
        mesh.draw()?;
        // The spans, under the curves, at least 2 px wide so an instant shows.
        let s_per_px = (t1 - t0) / chart.plotting_area().get_pixel_range().0.len().max(1) as f64;
        for s in &fig.spans {
            if !(s.t0_s.is_finite() && s.t1_s.is_finite()) || s.t1_s < t0 || s.t0_s > t1 {
                continue;
            }
            let (a, b) = (s.t0_s.max(t0), s.t1_s.min(t1));
            let (a, b) = if b - a < 2.0 * s_per_px {
                let m = (a + b) / 2.0;
                ((m - s_per_px).max(t0), (m + s_per_px).min(t1))
            } else {
                (a, b)
            };
            let (color, alpha) = match s.kind {
                SpanKind::Violation => (VIOLATION, 0.22),
                SpanKind::Warning => (WARNING, 0.18),
            };
            chart.draw_series([Rectangle::new(
                [(a, y0), (b, y1)],
                rgb(color).mix(alpha).filled(),
            )])?;
        }
        // Far outside the axes is as good as at their edge (and finite).
        let (ty, tt) = ((y1 - y0) * 10.0, (t1 - t0) * 10.0);
        let clamp = |p: Option<[f64; 2]>| {
            p.map(|[t, v]| [t.clamp(t0 - tt, t1 + tt), v.clamp(y0 - ty, y1 + ty)])
        };
        for s in &panel.series {
            let style = rgb(s.color).stroke_width(2);
            for run in finite_runs(s.points.iter().copied().map(clamp)) {
                let pts = run.iter().map(|p| (p[0], p[1]));
                match (run.len(), s.dashed) {
                    (1, _) => {
                        chart.draw_series([Circle::new(
                            (run[0][0], run[0][1]),
                            2,
                            style.filled(),
                        )])?;
                    }
                    (_, true) => {
                        chart.draw_series(DashedLineSeries::new(pts, 5, 4, style))?;
                    }
                    (_, false) => {
                        chart.draw_series(LineSeries::new(pts, style))?;
                    }
                }
            }
        }
        chart.draw_series([Rectangle::new(
            [(t0, y0), (t1, y1)],
            rgb(FRAME).stroke_width(1),
        )])?;
    }
    root.present()
}

/// `fig` as a standalone SVG file's text.
pub fn svg(fig: &Figure) -> Result<String, String> {
    register_font()?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size_px(fig)).into_drawing_area();
        draw(fig, &root).map_err(|e| format!("the figure {:?} as SVG: {e}", fig.title))?;
    }
    Ok(text)
}

/// `fig` as PNG bytes (8-bit RGB).
pub fn png_bytes(fig: &Figure) -> Result<Vec<u8>, String> {
    register_font()?;
    let (w, h) = size_px(fig);
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        draw(fig, &root).map_err(|e| format!("the figure {:?} as PNG: {e}", fig.title))?;
    }
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(&rgb).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_1_2_5_times_a_power_of_ten_inside_the_range() {
        let (step, t) = nice_ticks(0.0, 3.7, 10.0);
        assert_eq!(step, 0.5);
        assert_eq!(t.first(), Some(&0.0));
        assert!((t.last().copied().unwrap_or(0.0) - 3.5).abs() < 1e-12);
        let (step, t) = nice_ticks(-0.013, 0.021, 5.0);
        assert!((step - 0.01).abs() < 1e-15, "{step}");
        assert_eq!(t.len(), 4);
        assert_eq!(tick_label(-0.0, 0.01), "0.00");
        assert_eq!(tick_label(0.3000000004, 0.1), "0.3");
        assert_eq!(tick_label(20.0, 5.0), "20");
        assert!(nice_ticks(1.0, 1.0, 5.0).1.is_empty());
        assert!(nice_ticks(f64::NAN, 1.0, 5.0).1.is_empty());
    }

    #[test]
    fn gaps_and_non_finite_points_split_the_runs() {
        let runs = finite_runs([
            Some([0.0, 1.0]),
            Some([1.0, f64::NAN]),
            Some([2.0, 2.0]),
            None,
            None,
            Some([3.0, 3.0]),
            Some([4.0, f64::INFINITY]),
        ]);
        assert_eq!(
            runs,
            vec![vec![[0.0, 1.0]], vec![[2.0, 2.0]], vec![[3.0, 3.0]]]
        );
        assert!(finite_runs([None, Some([f64::NAN, 0.0])]).is_empty());
    }

    #[test]
    fn a_panel_without_finite_values_gets_its_smallest_span() {
        let p = Panel {
            id: "x",
            title: "x",
            axis: "x",
            unit: "m",
            min_span: 0.05,
            series: vec![Series {
                name: "x".into(),
                color: [0, 0, 0],
                dashed: false,
                points: vec![Some([0.0, f64::NAN]), None],
            }],
        };
        assert_eq!(y_range(&p), (-0.025, 0.025));
    }
}
