//! The plots under the 3D view: a table of curve groups over the last
//! [`PlotSettings::window_s`] of history (or up to the timeline's cursor).
//!
//! [`PLOTS`] lists each group once: its plot id, title, toggle label, whether
//! it is shown at start, and its curves (name, colour, the value of a
//! [`SimSample`] in the title's unit). The fan group has a curve per fan; only
//! the scene's fans are drawn. Each frame the shown groups are laid out in a
//! grid of as many plots as fit at a readable size, with about one point per
//! pixel (more only costs tessellation), the x axes linked, and the cursor as
//! a vertical line when inspecting the past.

use super::state::ViewerModel;
use crate::plant::SimSample;
use egui::Color32;
use egui_plot::{Legend, Line, Plot, VLine};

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
    /// The title above the plot, with its unit.
    title: &'static str,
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
        title: "SU position, m",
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
        title: "tracking error, mm",
        toggle: "tracking error",
        shown: true,
        per_fan: false,
        curves: &[curve("|SU − plan|", rgb(240, 160, 40), |s| s.err_m * 1e3)],
    },
    PlotGroup {
        id: "cu",
        title: "CU position, m",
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
        title: "MC length, m",
        toggle: "MC length",
        shown: false,
        per_fan: false,
        curves: &[curve("MC", PURPLE, |s| s.mc_length_m)],
    },
    PlotGroup {
        id: "tension",
        title: "tension, N",
        toggle: "tensions",
        shown: false,
        per_fan: false,
        curves: &[
            curve("MC", PURPLE, |s| s.mc_tension_n),
            curve("CC–SU", TEAL, |s| s.link_tension_n),
        ],
    },
    PlotGroup {
        id: "swing",
        title: "swing, °",
        toggle: "swing",
        shown: true,
        per_fan: false,
        curves: &[curve("swing", rgb(220, 120, 200), |s| {
            swing_rad(s).to_degrees()
        })],
    },
    PlotGroup {
        id: "fans",
        title: "fan thrust, N",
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

/// Which plots are shown, and over how long.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotSettings {
    /// Per entry of the plot table, in toggle order (SU, tracking error, CU,
    /// MC length, tensions, swing, fan thrusts): shown.
    pub shown: [bool; PLOTS.len()],
    /// Seconds of history the plots show.
    pub window_s: f64,
}

impl Default for PlotSettings {
    fn default() -> Self {
        PlotSettings {
            shown: PLOTS.map(|g| g.shown),
            window_s: 20.0,
        }
    }
}

/// The swing angle of a sample: the SU's hanging line (from the CC, else the
/// winch) against the vertical, rad.
pub fn swing_rad(s: &SimSample) -> f64 {
    let top = if s.cc_m[0].is_finite() {
        s.cc_m
    } else {
        [s.cu_m[0], s.cu_m[1], 0.0]
    };
    let h = ((s.su_m[0] - top[0]).powi(2) + (s.su_m[1] - top[1]).powi(2)).sqrt();
    h.atan2(top[2] - s.su_m[2])
}

/// The time span the plots cover, s.
#[derive(Clone, Copy)]
struct Span {
    start_s: f64,
    end_s: f64,
    cursor_s: Option<f64>,
}

impl ViewerModel {
    /// The plots of the last `plots.window_s` of history (desired against simulated).
    pub fn plots_ui(&mut self, ui: &mut egui::Ui) {
        self.plot_toggles(ui);
        // Live: the measured robot against the plan.
        // A log: its samples up to the cursor.
        let (h, log_end) = match (&self.log, &self.live) {
            (Some(l), _) => (&l.samples, Some(l.cursor_s)),
            (None, Some(l)) => (&l.history, None),
            (None, None) => (self.session.history(), None),
        };
        let end_s = log_end
            .or(self.scrub_t_s)
            .unwrap_or_else(|| h.back().map_or(0.0, |s| s.t_s));
        let span = Span {
            start_s: end_s - self.plots.window_s,
            end_s,
            cursor_s: self.scrub_t_s,
        };
        let i0 = h.partition_point(|s| s.t_s < span.start_s);
        let i1 = h.partition_point(|s| s.t_s <= end_s + 1e-9);
        // About one point per pixel of a plot: more only costs tessellation.
        let stride = (i1.saturating_sub(i0) / 250).max(1);
        let pts: Vec<&SimSample> = h.range(i0..i1).step_by(stride).collect();
        let fans = (self.session.scene().fans.count as usize).min(6);
        let groups: Vec<&PlotGroup> = PLOTS
            .iter()
            .zip(self.plots.shown)
            .filter_map(|(g, shown)| shown.then_some(g))
            .collect();
        if !groups.is_empty() {
            plot_grid(ui, groups, &pts, fans, span);
        }
    }

    fn plot_toggles(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            for (g, shown) in PLOTS.iter().zip(self.plots.shown.iter_mut()) {
                ui.toggle_value(shown, g.toggle);
            }
            ui.add(
                egui::DragValue::new(&mut self.plots.window_s)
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
    mut groups: Vec<&PlotGroup>,
    pts: &[&SimSample],
    fans: usize,
    span: Span,
) {
    let avail = ui.available_size();
    let cols = ((avail.x / 190.0).floor() as usize).clamp(1, groups.len().min(4));
    let rows_fit = ((avail.y / 90.0).floor() as usize).max(1);
    groups.truncate(cols * rows_fit);
    let rows = groups.len().div_ceil(cols);
    let size = egui::vec2(
        (avail.x / cols as f32 - 8.0).max(60.0),
        (avail.y / rows as f32 - 24.0).max(40.0),
    );
    let link = ui.make_persistent_id("plots time");
    egui::Grid::new("plots").num_columns(cols).show(ui, |ui| {
        for (k, g) in groups.into_iter().enumerate() {
            ui.vertical(|ui| {
                ui.small(g.title);
                let curves = if g.per_fan {
                    &g.curves[..fans.min(g.curves.len())]
                } else {
                    g.curves
                };
                one_plot(ui, g.id, curves, pts, size, link, span);
            });
            if (k + 1) % cols == 0 {
                ui.end_row();
            }
        }
    });
}

/// One plot of `curves` over `pts`, `size` points, its x axis linked to `link`.
fn one_plot(
    ui: &mut egui::Ui,
    id: &str,
    curves: &[Curve],
    pts: &[&SimSample],
    size: egui::Vec2,
    link: egui::Id,
    span: Span,
) {
    Plot::new(id)
        .width(size.x)
        .height(size.y)
        .legend(
            Legend::default()
                .text_style(egui::TextStyle::Small)
                .background_alpha(0.4)
                .position(egui_plot::Corner::LeftTop),
        )
        .link_axis(link, [true, false])
        .include_x(span.start_s.max(0.0))
        .include_x(span.end_s)
        .show(ui, |pu| {
            for c in curves {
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
        });
}
