//! The status panel: frame rate, clock, tracking, counts, the preview's
//! feasibility (and the rules it breaks) and the session's warnings.

use super::{ERROR_RED, OK_GREEN};
use crate::apps::viewer::ViewerModel;
use crate::plant::WarningKind;
use egui::Color32;

impl ViewerModel {
    /// Frame rate, clock, tracking, counts, preview, warnings.
    pub fn status_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Status");
        egui::Grid::new("status grid")
            .num_columns(2)
            .show(ui, |ui| self.status_grid(ui));
        ui.separator();
        self.preview_status(ui);
        ui.separator();
        ui.heading("Warnings");
        let w = self.ctx.session.warnings();
        // The plan in force: smoothness below what its model needs shows as
        // jumps of the CU at the joins (as `acroboter plan` warns).
        let plan_warnings = self
            .ctx
            .session
            .plans()
            .last()
            .map(|a| a.plan.warnings())
            .unwrap_or_default();
        if w.is_empty() && plan_warnings.is_empty() {
            ui.label("none");
        } else if !w.is_empty() {
            ui.label(format!(
                "{} (newest first)",
                crate::inputs::counted(w.len() as u64, "warning")
            ));
        }
        for p in plan_warnings.iter().take(4) {
            ui.colored_label(Color32::from_rgb(220, 160, 30), format!("[plan] {p}"));
        }
        if plan_warnings.len() > 4 {
            ui.label(format!(
                "… and {} more of the plan",
                plan_warnings.len() - 4
            ));
        }
        // Intervals, newest first, in a scrolled list of their own.
        egui::ScrollArea::vertical()
            .id_salt("warnings")
            .max_height(160.0)
            .show(ui, |ui| {
                for x in w.iter().rev() {
                    let color = match x.kind {
                        WarningKind::Feasibility
                        | WarningKind::Contact
                        | WarningKind::Divergence => ERROR_RED,
                        _ => Color32::from_rgb(220, 160, 30),
                    };
                    ui.colored_label(color, format!("[{}] {}", x.kind, x.summary()));
                }
            });
    }

    /// The grid of name–value rows, for the shown sample.
    fn status_grid(&self, ui: &mut egui::Ui) {
        let s = self.ctx.shown_sample();
        let mut row = |name: &str, value: String| {
            ui.label(name);
            ui.label(value);
            ui.end_row();
        };
        row("frame rate", format!("{:.0} Hz", self.ctx.stats.fps));
        row(
            "simulated time",
            format!("{:.2} s", self.ctx.session.time_s()),
        );
        if let Some(t) = self.ctx.scrub_t_s {
            row("inspecting", format!("{t:.2} s"));
        }
        let state = if self.ctx.paused {
            "paused"
        } else if self.ctx.session.moving() {
            "moving"
        } else {
            "holding"
        };
        row("state", state.to_string());
        row("tracking error", format!("{:.2} mm", s.err_m * 1e3));
        row(
            "SU",
            format!("{:.3}, {:.3}, {:.3} m", s.su_m[0], s.su_m[1], s.su_m[2]),
        );
        row("swing", format!("{:.2}°", s.swing_rad().to_degrees()));
        row(
            "MC",
            format!("{:.3} m, {:.1} N", s.mc_length_m, s.mc_tension_n),
        );
        row(
            "plans / moves",
            format!(
                "{} / {}",
                self.ctx.session.plans_made(),
                self.moves_executed()
            ),
        );
        row(
            "last plan",
            format!("{:.1} ms", self.ctx.stats.last_plan_ms),
        );
    }

    /// The previewed move: its duration and target, feasible or the rules it breaks.
    fn preview_status(&self, ui: &mut egui::Ui) {
        if let Some(p) = &self.ctx.preview {
            ui.label(format!(
                "preview: {:.2} s to {:.2}, {:.2}, {:.2}",
                p.path.duration_s(),
                self.ctx.target_m[0],
                self.ctx.target_m[1],
                self.ctx.target_m[2]
            ));
            if p.feasible() {
                ui.colored_label(OK_GREEN, "feasible");
            } else {
                ui.colored_label(ERROR_RED, "not feasible:");
                for v in p.violations.iter().take(6) {
                    ui.colored_label(
                        ERROR_RED,
                        format!(
                            "{} {:.3} {} (limit {:.3}) at t = {:.2} s",
                            v.what, v.worst_value, v.unit, v.limit, v.worst_t_s
                        ),
                    );
                }
            }
        }
        if let Some(e) = &self.ctx.preview_error {
            ui.colored_label(ERROR_RED, e);
        }
    }
}
