//! A move's figure laid out: a title, then one panel per quantity stacked
//! over a shared time axis, each with its legend above it, a y axis labelled
//! with its quantity and unit, ticks at 1, 2 or 5 × 10ᵏ, and the plan's
//! violations and the session's warnings shaded as translucent spans across
//! every panel.
//!
//! How it works: [`layout`] maps each panel's data to pixels (time on x over
//! the move's span, exactly; values on y over the data's range padded by 5%
//! and never narrower than the quantity's smallest span, as the viewer's
//! plots) and gives a [`Drawing`]. Each panel's group carries the mapping as
//! `data-` attributes (`t0-s`, `t1-s`, `y0`, `y1`) and its plot area as a
//! rect of class `area`, so a reader can turn pixels back into values.

use super::draw::{finite_runs, Anchor, Drawing, Rgb, Shape};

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
    /// Its id (`position`, `error`, …; the SVG group's `data-quantity`).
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
const LEFT_PX: f64 = 78.0;
const RIGHT_PX: f64 = 24.0;
const HEADER_PX: f64 = 62.0;
const PANEL_TITLE_PX: f64 = 26.0;
/// Height of a panel's plot area, px.
pub const PLOT_PX: f64 = 132.0;
const TICKS_PX: f64 = 30.0;
const FOOTER_PX: f64 = 22.0;

const INK: Rgb = [30, 30, 36];
const FAINT: Rgb = [110, 110, 118];
const GRID: Rgb = [226, 228, 234];
const FRAME: Rgb = [150, 152, 160];
/// The plan's violations (the viewer's error red).
pub const VIOLATION: Rgb = [230, 60, 60];
/// Session warnings (the timeline's gust orange).
pub const WARNING: Rgb = [245, 150, 20];

/// The figure's height for `panels` panels, px.
pub fn height_px(panels: usize) -> u32 {
    (HEADER_PX + panels as f64 * (PANEL_TITLE_PX + PLOT_PX + TICKS_PX) + FOOTER_PX) as u32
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

fn text(
    at: [f64; 2],
    s: String,
    size: f64,
    color: Rgb,
    anchor: Anchor,
    class: &'static str,
) -> Shape {
    Shape::Text {
        at_px: at,
        text: s,
        size_px: size,
        color,
        anchor,
        vertical: false,
        class,
    }
}

fn line(a: [f64; 2], b: [f64; 2], color: Rgb, width: f64, class: &'static str) -> Shape {
    Shape::Path {
        runs: vec![vec![a, b]],
        color,
        width_px: width,
        dash_px: None,
        class,
    }
}

/// A legend entry's width at 12 px, px (an estimate that fits both renderings).
fn legend_width(name: &str) -> f64 {
    30.0 + 6.4 * name.chars().count() as f64 + 16.0
}

/// Lay `fig` out (see the module notes).
pub fn layout(fig: &Figure) -> Drawing {
    let w = WIDTH_PX as f64;
    let mut sh = Vec::new();
    let (t0, t1) = time_range(fig);
    let (ax0, ax1) = (LEFT_PX, w - RIGHT_PX);
    let x_of = |t: f64| ax0 + (t - t0) / (t1 - t0) * (ax1 - ax0);
    sh.push(text(
        [LEFT_PX - 60.0, 26.0],
        fig.title.clone(),
        19.0,
        INK,
        Anchor::Start,
        "title",
    ));
    sh.push(text(
        [LEFT_PX - 60.0, 46.0],
        fig.subtitle.clone(),
        12.5,
        FAINT,
        Anchor::Start,
        "subtitle",
    ));
    // The spans' legend, at the right of the header, when there are spans.
    let mut lx = ax1;
    for (kind, name, color) in [
        (SpanKind::Warning, "warning", WARNING),
        (SpanKind::Violation, "plan violation", VIOLATION),
    ] {
        if fig.spans.iter().any(|s| s.kind == kind) {
            lx -= legend_width(name);
            sh.push(Shape::Rect {
                xywh_px: [lx, 15.0, 22.0, 13.0],
                fill: Some((color, 0.35)),
                stroke: None,
                class: "legend-span",
                data: vec![("name", name.to_string())],
            });
            sh.push(text(
                [lx + 28.0, 26.0],
                name.to_string(),
                12.0,
                INK,
                Anchor::Start,
                "legend",
            ));
        }
    }
    let (x_step, x_ticks) = nice_ticks(t0, t1, 10.0);
    let n = fig.panels.len();
    for (k, panel) in fig.panels.iter().enumerate() {
        let top = HEADER_PX + k as f64 * (PANEL_TITLE_PX + PLOT_PX + TICKS_PX);
        let (ay0, ay1) = (top + PANEL_TITLE_PX, top + PANEL_TITLE_PX + PLOT_PX);
        let (y0, y1) = y_range(panel);
        let y_of = |v: f64| ay1 - (v - y0) / (y1 - y0) * (ay1 - ay0);
        sh.push(Shape::Begin {
            class: "panel",
            data: vec![
                ("quantity", panel.id.to_string()),
                ("unit", panel.unit.to_string()),
                ("t0-s", format!("{t0}")),
                ("t1-s", format!("{t1}")),
                ("y0", format!("{y0}")),
                ("y1", format!("{y1}")),
            ],
        });
        sh.push(text(
            [ax0, top + 18.0],
            panel.title.to_string(),
            14.0,
            INK,
            Anchor::Start,
            "panel-title",
        ));
        // The legend, right-aligned on the title's line.
        let mut lx = ax1;
        for s in panel.series.iter().rev() {
            lx -= legend_width(&s.name);
            let mid = top + 14.0;
            sh.push(Shape::Path {
                runs: vec![vec![[lx, mid], [lx + 22.0, mid]]],
                color: s.color,
                width_px: 2.5,
                dash_px: s.dashed.then_some(5.0),
                class: "legend-swatch",
            });
            sh.push(text(
                [lx + 28.0, top + 18.0],
                s.name.clone(),
                12.0,
                INK,
                Anchor::Start,
                "legend",
            ));
        }
        sh.push(Shape::Rect {
            xywh_px: [ax0, ay0, ax1 - ax0, ay1 - ay0],
            fill: Some(([255, 255, 255], 1.0)),
            stroke: None,
            class: "area",
            data: Vec::new(),
        });
        // Grid and ticks.
        let (y_step, y_ticks) = nice_ticks(y0, y1, 5.0);
        for &v in &y_ticks {
            let y = y_of(v);
            sh.push(line([ax0, y], [ax1, y], GRID, 1.0, "grid"));
            sh.push(line([ax0 - 5.0, y], [ax0, y], FRAME, 1.0, "tick"));
            sh.push(text(
                [ax0 - 8.0, y + 4.0],
                tick_label(v, y_step),
                11.5,
                INK,
                Anchor::End,
                "ytick",
            ));
        }
        for &t in &x_ticks {
            let x = x_of(t);
            sh.push(line([x, ay0], [x, ay1], GRID, 1.0, "grid"));
            sh.push(line([x, ay1], [x, ay1 + 5.0], FRAME, 1.0, "tick"));
            sh.push(text(
                [x, ay1 + 18.0],
                tick_label(t, x_step),
                11.5,
                INK,
                Anchor::Middle,
                "xtick",
            ));
        }
        // The spans, under the curves.
        for s in &fig.spans {
            if !(s.t0_s.is_finite() && s.t1_s.is_finite()) || s.t1_s < t0 || s.t0_s > t1 {
                continue;
            }
            let (a, b) = (x_of(s.t0_s.max(t0)), x_of(s.t1_s.min(t1)));
            // At least 2 px wide, so an instant shows.
            let (a, b) = if b - a < 2.0 {
                let m = (a + b) / 2.0;
                ((m - 1.0).max(ax0), (m + 1.0).min(ax1))
            } else {
                (a, b)
            };
            let (class, color, alpha) = match s.kind {
                SpanKind::Violation => ("violation", VIOLATION, 0.22),
                SpanKind::Warning => ("warning", WARNING, 0.18),
            };
            sh.push(Shape::Rect {
                xywh_px: [a, ay0, b - a, ay1 - ay0],
                fill: Some((color, alpha)),
                stroke: None,
                class,
                data: vec![
                    ("label", s.label.clone()),
                    ("t0-s", format!("{}", s.t0_s)),
                    ("t1-s", format!("{}", s.t1_s)),
                ],
            });
        }
        for s in &panel.series {
            // Far outside the figure is as good as at its edge (and finite).
            let px = |[t, v]: [f64; 2]| [x_of(t).clamp(-1e4, 1e4), y_of(v).clamp(-1e4, 1e4)];
            let runs = finite_runs(s.points.iter().map(|p| p.map(px)));
            sh.push(Shape::Begin {
                class: "series",
                data: vec![("name", s.name.clone())],
            });
            sh.push(Shape::Path {
                runs,
                color: s.color,
                width_px: if s.dashed { 1.6 } else { 1.8 },
                dash_px: s.dashed.then_some(5.0),
                class: "curve",
            });
            sh.push(Shape::End);
        }
        sh.push(Shape::Rect {
            xywh_px: [ax0, ay0, ax1 - ax0, ay1 - ay0],
            fill: None,
            stroke: Some((FRAME, 1.0)),
            class: "frame",
            data: Vec::new(),
        });
        sh.push(Shape::Text {
            at_px: [LEFT_PX - 56.0, (ay0 + ay1) / 2.0],
            text: format!("{} ({})", panel.axis, panel.unit),
            size_px: 12.0,
            color: INK,
            anchor: Anchor::Middle,
            vertical: true,
            class: "ylabel",
        });
        if k + 1 == n {
            sh.push(text(
                [(ax0 + ax1) / 2.0, ay1 + TICKS_PX + 8.0],
                "time on the session clock (s)".to_string(),
                12.5,
                INK,
                Anchor::Middle,
                "xlabel",
            ));
        }
        sh.push(Shape::End);
    }
    Drawing {
        width_px: WIDTH_PX,
        height_px: height_px(n),
        background: [248, 249, 251],
        title: fig.title.clone(),
        shapes: sh,
    }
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
