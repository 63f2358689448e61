//! The plots under the 3D view: a table of curve groups over the last
//! [`PlotSettings::window_s`] of history (or up to the timeline's cursor).
//!
//! [`PLOTS`] lists each group once: its plot id, title, unit, the smallest
//! span its y axis shows, toggle label, whether it is shown at start, and its
//! curves (name, colour, the value of a [`SimSample`] in the unit). The fan
//! group has a curve per fan; only the scene's fans are drawn. Each frame the
//! shown groups are laid out in a grid of as many plots as fit at a readable
//! size (or one, maximised, over the whole strip), with about one point per
//! pixel (more only costs tessellation). Each plot has its legend above it,
//! outside the data (click a name to hide or show its curve), axis labels
//! with units, a y span never under the group's minimum (so 0.02° of noise
//! looks like noise, not violent swinging), the hovered value with its name
//! and time; the x axes and the hover cursor are linked across the plots,
//! the timeline's cursor is a vertical line on all of them, and a click in a
//! plot moves the timeline's cursor there.

use super::context::ViewerContext;
use super::LogReplay;
use crate::plant::SimSample;
use egui::Color32;
use egui_plot::{uniform_grid_spacer, AxisHints, Line, Plot, VLine};

/// One curve of a plot: its legend name, colour and value (in the plot's unit).
pub(crate) struct Curve {
    name: &'static str,
    color: Color32,
    value: fn(&SimSample) -> f64,
}

/// One plot: a group of curves with a title (and unit) and a toggle.
pub(crate) struct PlotGroup {
    /// The plot's egui id.
    id: &'static str,
    /// The title above the plot.
    title: &'static str,
    /// The y axis's unit.
    unit: &'static str,
    /// The smallest span the y axis shows, in the unit.
    min_span: f64,
    /// The toggle's label.
    toggle: &'static str,
    /// Shown when the viewer starts.
    shown: bool,
    /// One curve per fan: only the first `fans.count` (at most 6) are drawn.
    per_fan: bool,
    curves: &'static [Curve],
}

const fn rgb(r: u8, g: u8, b: u8) -> Color32 {
    Color32::from_rgb(r, g, b)
}

const RED: Color32 = rgb(230, 80, 80);
const GREEN: Color32 = rgb(80, 180, 80);
const BLUE: Color32 = rgb(80, 120, 240);
const PURPLE: Color32 = rgb(160, 120, 240);
const TEAL: Color32 = rgb(60, 190, 190);

const fn curve(name: &'static str, color: Color32, value: fn(&SimSample) -> f64) -> Curve {
    Curve { name, color, value }
}

/// Every plot the viewer can show, in the order of the toggles and the grid.
pub(crate) const PLOTS: [PlotGroup; 7] = [
    PlotGroup {
        id: "su",
        title: "SU position",
        unit: "m",
        min_span: 0.05,
        toggle: "SU x y z",
        shown: true,
        per_fan: false,
        curves: &[
            curve("x", RED, |s| s.su_m[0]),
            curve("x desired", rgb(255, 170, 170), |s| s.su_des_m[0]),
            curve("y", GREEN, |s| s.su_m[1]),
            curve("y desired", rgb(170, 240, 170), |s| s.su_des_m[1]),
            curve("z", BLUE, |s| s.su_m[2]),
            curve("z desired", rgb(170, 190, 255), |s| s.su_des_m[2]),
        ],
    },
    PlotGroup {
        id: "err",
        title: "tracking error",
        unit: "mm",
        min_span: 5.0,
        toggle: "tracking error",
        shown: true,
        per_fan: false,
        curves: &[curve("|SU − plan|", rgb(240, 160, 40), |s| s.err_m * 1e3)],
    },
    PlotGroup {
        id: "cu",
        title: "CU position",
        unit: "m",
        min_span: 0.05,
        toggle: "CU x y",
        shown: false,
        per_fan: false,
        curves: &[
            curve("x", RED, |s| s.cu_m[0]),
            curve("y", GREEN, |s| s.cu_m[1]),
        ],
    },
    PlotGroup {
        id: "mc",
        title: "MC length",
        unit: "m",
        min_span: 0.05,
        toggle: "MC length",
        shown: false,
        per_fan: false,
        curves: &[curve("MC", PURPLE, |s| s.mc_length_m)],
    },
    PlotGroup {
        id: "tension",
        title: "tension",
        unit: "N",
        min_span: 2.0,
        toggle: "tensions",
        shown: false,
        per_fan: false,
        curves: &[
            curve("MC", PURPLE, |s| s.mc_tension_n),
            curve("CC–SU", TEAL, |s| s.link_tension_n.unwrap_or(f64::NAN)),
        ],
    },
    PlotGroup {
        id: "swing",
        title: "swing",
        unit: "°",
        min_span: 2.0,
        toggle: "swing",
        shown: true,
        per_fan: false,
        curves: &[curve("swing", rgb(220, 120, 200), |s| {
            s.swing_rad().to_degrees()
        })],
    },
    PlotGroup {
        id: "fans",
        title: "fan thrust",
        unit: "N",
        min_span: 1.0,
        toggle: "fan thrusts",
        shown: true,
        per_fan: true,
        curves: &[
            curve("fan 1", RED, |s| s.fan_thrust_n[0]),
            curve("fan 2", GREEN, |s| s.fan_thrust_n[1]),
            curve("fan 3", BLUE, |s| s.fan_thrust_n[2]),
            curve("fan 4", rgb(230, 180, 40), |s| s.fan_thrust_n[3]),
            curve("fan 5", rgb(160, 80, 220), |s| s.fan_thrust_n[4]),
            curve("fan 6", TEAL, |s| s.fan_thrust_n[5]),
        ],
    },
];

/// Which plots are shown, over how long, which curves are hidden.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotSettings {
    /// Per entry of the plot table, in toggle order (SU, tracking error, CU,
    /// MC length, tensions, swing, fan thrusts): shown.
    pub shown: [bool; PLOTS.len()],
    /// Per entry of the plot table: bit `k` set hides curve `k`.
    pub hidden: [u8; PLOTS.len()],
    /// The plot shown alone over the whole strip (None: the grid).
    pub maximised: Option<usize>,
    /// Seconds of history the plots show.
    pub window_s: f64,
}

impl Default for PlotSettings {
    fn default() -> Self {
        PlotSettings {
            shown: PLOTS.map(|g| g.shown),
            hidden: [0; PLOTS.len()],
            maximised: None,
            window_s: 20.0,
        }
    }
}

/// The time span the plots cover, s.
#[derive(Clone, Copy)]
struct Span {
    start_s: f64,
    end_s: f64,
    cursor_s: Option<f64>,
}

/// What the plots did this frame that the model must hear of.
#[derive(Default)]
struct PlotActions {
    /// A click in a plot: the timeline's cursor goes there, s.
    scrub_to_s: Option<f64>,
    /// A legend entry clicked: (group, curve).
    toggle_curve: Option<(usize, usize)>,
    /// A plot's maximise button clicked (group).
    toggle_maximised: Option<usize>,
}

/// Grid steps for `bounds` with about `ticks` labelled lines: the labelled
/// step 1, 2 or 5 × 10ᵏ, a fine one a fifth of it, a coarse one ten times it.
pub fn nice_steps(bounds: (f64, f64), ticks: f64) -> [f64; 3] {
    let span = (bounds.1 - bounds.0).abs();
    let raw = if span.is_finite() && span > 0.0 {
        span / ticks.max(1.0)
    } else {
        1.0
    };
    let p = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p);
    [step / 5.0, step, step * 10.0]
}

/// A tick's label with as many decimals as its step needs (0.5 → `-0.5`,
/// never `-0`).
fn tick_label(mark: egui_plot::GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let decimals = if mark.step_size > 0.0 {
        (-mark.step_size.log10() - 1e-9).ceil().max(0.0) as usize
    } else {
        0
    };
    let text = format!("{:.*}", decimals, mark.value);
    // -0.0 prints as "-0".
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        text.trim_start_matches('-').to_string()
    } else {
        text
    }
}

/// The y range that shows `values` with at least `min_span` of span.
pub fn y_range(values: impl Iterator<Item = f64>, min_span: f64) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return None;
    }
    let (mid, half) = ((lo + hi) / 2.0, ((hi - lo) / 2.0).max(min_span / 2.0));
    Some((mid - half, mid + half))
}

impl PlotSettings {
    /// The plots of the last `window_s` of history (desired against
    /// simulated): of the log up to its cursor when one is replayed, else of
    /// `live_history` (the measured robot against the plan) when live, else
    /// of the session.
    pub(crate) fn ui(
        &mut self,
        ui: &mut egui::Ui,
        ctx: &mut ViewerContext,
        mut log: Option<&mut LogReplay>,
        live_history: Option<&std::collections::VecDeque<SimSample>>,
    ) {
        self.toggles(ui);
        let (h, log_end) = match (&log, live_history) {
            (Some(l), _) => (&l.samples, Some(l.cursor_s)),
            (None, Some(l)) => (l, None),
            (None, None) => (ctx.session.history(), None),
        };
        let end_s = log_end
            .or(ctx.scrub_t_s)
            .unwrap_or_else(|| h.back().map_or(0.0, |s| s.t_s));
        let span = Span {
            start_s: end_s - self.window_s,
            end_s,
            cursor_s: ctx.scrub_t_s.or(log_end),
        };
        let i0 = h.partition_point(|s| s.t_s < span.start_s);
        let i1 = h.partition_point(|s| s.t_s <= end_s + 1e-9);
        // About one point per pixel of a plot: more only costs tessellation.
        let stride = (i1.saturating_sub(i0) / 250).max(1);
        let pts: Vec<&SimSample> = h.range(i0..i1).step_by(stride).collect();
        let fans = (ctx.session.scene().fans.count as usize).min(6);
        let groups: Vec<usize> = match self.maximised {
            Some(k) if self.shown[k] => vec![k],
            _ => (0..PLOTS.len()).filter(|&k| self.shown[k]).collect(),
        };
        if groups.is_empty() {
            return;
        }
        let actions = plot_grid(ui, &groups, &pts, fans, span, self);
        if let Some(t) = actions.scrub_to_s {
            match &mut log {
                Some(l) => {
                    l.cursor_s = t.clamp(0.0, l.duration_s);
                    l.playing = false;
                }
                None if live_history.is_none() => {
                    let now = ctx.session.time_s();
                    ctx.scrub_t_s = Some(t.clamp(0.0, now));
                    ctx.paused = true;
                }
                None => {}
            }
        }
        if let Some((g, c)) = actions.toggle_curve {
            self.hidden[g] ^= 1 << c;
        }
        if let Some(g) = actions.toggle_maximised {
            self.maximised = match self.maximised {
                Some(k) if k == g => None,
                _ => Some(g),
            };
        }
    }

    /// A toggle per plot and the window's length.
    fn toggles(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            for (g, shown) in PLOTS.iter().zip(self.shown.iter_mut()) {
                ui.toggle_value(shown, g.toggle);
            }
            ui.add(
                egui::DragValue::new(&mut self.window_s)
                    .range(1.0..=600.0)
                    .prefix("window ")
                    .suffix(" s"),
            );
        });
    }
}

/// As many plots as fit at a readable size (the rest left out), in a grid.
fn plot_grid(
    ui: &mut egui::Ui,
    groups: &[usize],
    pts: &[&SimSample],
    fans: usize,
    span: Span,
    settings: &PlotSettings,
) -> PlotActions {
    let avail = ui.available_size();
    let cols = ((avail.x / 220.0).floor() as usize).clamp(1, groups.len().min(4));
    let rows_fit = ((avail.y / 110.0).floor() as usize).max(1);
    let groups = &groups[..groups.len().min(cols * rows_fit)];
    let rows = groups.len().div_ceil(cols);
    let size = egui::vec2(
        (avail.x / cols as f32 - 8.0).max(60.0),
        (avail.y / rows as f32 - 40.0).max(40.0),
    );
    let link = ui.make_persistent_id("plots time");
    let mut actions = PlotActions::default();
    egui::Grid::new("plots").num_columns(cols).show(ui, |ui| {
        for (k, &gi) in groups.iter().enumerate() {
            let g = &PLOTS[gi];
            ui.vertical(|ui| {
                let curves = if g.per_fan {
                    &g.curves[..fans.min(g.curves.len())]
                } else {
                    g.curves
                };
                let hidden = settings.hidden[gi];
                legend_row(ui, gi, g, curves, hidden, settings.maximised, &mut actions);
                let clicked = one_plot(ui, g, curves, hidden, pts, size, link, span);
                if clicked.is_some() {
                    actions.scrub_to_s = clicked;
                }
            });
            if (k + 1) % cols == 0 {
                ui.end_row();
            }
        }
    });
    actions
}

/// The plot's title and legend above it, outside the data: each curve's
/// name in its colour (dimmed when hidden; a click toggles it), and the
/// maximise button.
fn legend_row(
    ui: &mut egui::Ui,
    gi: usize,
    g: &PlotGroup,
    curves: &[Curve],
    hidden: u8,
    maximised: Option<usize>,
    actions: &mut PlotActions,
) {
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 6.0;
        let max = maximised == Some(gi);
        let b = ui
            .small_button(if max { "grid" } else { "max" })
            .on_hover_text(if max {
                "back to the grid"
            } else {
                "maximise this plot"
            });
        if b.clicked() {
            actions.toggle_maximised = Some(gi);
        }
        ui.label(egui::RichText::new(g.title).small().strong());
        for (c, curve) in curves.iter().enumerate() {
            let off = hidden & (1 << c) != 0;
            let color = if off {
                Color32::from_gray(110)
            } else {
                curve.color
            };
            let text = egui::RichText::new(format!("— {}", curve.name))
                .small()
                .color(color);
            let text = if off { text.strikethrough() } else { text };
            let r = ui
                .add(egui::Label::new(text).sense(egui::Sense::click()))
                .on_hover_text(if off {
                    "show this curve"
                } else {
                    "hide this curve"
                });
            if r.clicked() {
                actions.toggle_curve = Some((gi, c));
            }
        }
    });
}

/// One plot of the shown `curves` over `pts`, `size` points, its x axis and
/// hover cursor linked to `link`; the time clicked, if it was.
#[allow(clippy::too_many_arguments)]
fn one_plot(
    ui: &mut egui::Ui,
    g: &PlotGroup,
    curves: &[Curve],
    hidden: u8,
    pts: &[&SimSample],
    size: egui::Vec2,
    link: egui::Id,
    span: Span,
) -> Option<f64> {
    let shown = || {
        curves
            .iter()
            .enumerate()
            .filter(move |(c, _)| hidden & (1 << c) == 0)
            .map(|(_, c)| c)
    };
    let range = y_range(
        shown().flat_map(|c| pts.iter().map(|s| (c.value)(s))),
        g.min_span,
    );
    let unit = g.unit;
    let mut plot = Plot::new(g.id)
        .width(size.x)
        .height(size.y)
        .custom_x_axes(vec![AxisHints::new_x()
            .label("t, s")
            .formatter(tick_label)
            .label_spacing(26.0..=40.0)])
        .custom_y_axes(vec![AxisHints::new_y()
            .label(unit)
            .formatter(tick_label)
            .label_spacing(12.0..=20.0)
            .min_thickness(36.0)])
        .x_grid_spacer(uniform_grid_spacer(|i| nice_steps(i.bounds, 4.0)))
        .y_grid_spacer(uniform_grid_spacer(|i| nice_steps(i.bounds, 3.0)))
        .link_axis(link, [true, false])
        .link_cursor(link, [true, false])
        .include_x(span.start_s.max(0.0))
        .include_x(span.end_s)
        .label_formatter(move |pos| match pos {
            egui_plot::HoverPosition::NearDataPoint {
                plot_name,
                position,
                ..
            } => Some(format!(
                "{plot_name}: {:.4} {unit}\nt = {:.2} s",
                position.y, position.x
            )),
            egui_plot::HoverPosition::Elsewhere { position } => {
                Some(format!("t = {:.2} s", position.x))
            }
        });
    if let Some((lo, hi)) = range {
        plot = plot.include_y(lo).include_y(hi);
    }
    let r = plot.show(ui, |pu| {
        for c in shown() {
            let series: Vec<[f64; 2]> = pts
                .iter()
                .map(|s| [s.t_s, (c.value)(s)])
                .filter(|p| p[1].is_finite())
                .collect();
            pu.line(Line::new(c.name, series).color(c.color));
        }
        if let Some(t) = span.cursor_s {
            pu.vline(VLine::new("", t).color(Color32::GRAY));
        }
        pu.pointer_coordinate()
    });
    if r.response.clicked() {
        r.inner.map(|p| p.x)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_steps_are_one_two_or_five_times_a_power_of_ten() {
        assert_eq!(nice_steps((0.0, 20.0), 4.0)[1], 5.0);
        assert_eq!(nice_steps((-0.9, -0.7), 3.0)[1], 0.1);
        assert_eq!(nice_steps((0.0, 7.0), 3.0)[1], 5.0);
        let s = nice_steps((0.0, 0.003), 3.0)[1];
        assert!((s - 0.001).abs() < 1e-15, "{s}");
        assert_eq!(nice_steps((1.0, 1.0), 3.0), [0.2, 1.0, 10.0]);
    }

    #[test]
    fn the_y_span_is_never_under_the_minimum_and_covers_the_data() {
        // 0.02° of noise on a swing plot: ±1°, centred.
        let (lo, hi) = y_range([0.50, 0.52, 0.51].into_iter(), 2.0).unwrap();
        assert!((hi - lo - 2.0).abs() < 1e-12 && (lo + hi - 1.02).abs() < 1e-12);
        // A real swing keeps its own span.
        let (lo, hi) = y_range([-3.0, 4.0].into_iter(), 2.0).unwrap();
        assert_eq!((lo, hi), (-3.0, 4.0));
        // NaN (an effort not measured) is left out; nothing finite: no range.
        assert_eq!(y_range([f64::NAN, 1.0].into_iter(), 0.0), Some((1.0, 1.0)));
        assert_eq!(y_range([f64::NAN].into_iter(), 1.0), None);
    }
}
