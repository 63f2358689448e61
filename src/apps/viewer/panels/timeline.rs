//! The timeline: the recorded history as a bar with a marker per move (green,
//! red where the move broke a rule), each gust as an orange span and each fan
//! failure as a magenta tick (in the bar's lower half), and the cursor; click or
//! drag to inspect a past instant (pauses), "Live" to return.

use super::{ERROR_RED, OK_GREEN};
use crate::apps::viewer::ViewerModel;
use egui::Sense;

impl ViewerModel {
    /// The timeline: the recorded history with a marker per move; click or
    /// drag to inspect a past instant (pauses), "Live" to return.
    pub fn timeline_ui(&mut self, ui: &mut egui::Ui) {
        if let Some(log) = &mut self.log {
            return log.timeline_ui(ui);
        }
        ui.horizontal(|ui| {
            let h = self.ctx.session.history();
            let (t0, t1) = (
                h.front().map_or(0.0, |s| s.t_s),
                h.back().map_or(0.0, |s| s.t_s).max(1e-3),
            );
            let live = self.ctx.scrub_t_s.is_none();
            if ui.selectable_label(live, "Live").clicked() {
                self.ctx.scrub_t_s = None;
                self.ctx.paused = false;
            }
            let width = (ui.available_width() - 8.0).max(50.0);
            let (rect, resp) =
                ui.allocate_exact_size(egui::vec2(width, 22.0), Sense::click_and_drag());
            self.paint_timeline(ui, rect, (t0, t1));
            if let Some(pos) = resp.interact_pointer_pos() {
                if resp.clicked() || resp.dragged() {
                    let f = ((pos.x - rect.left()) / rect.width()).clamp(0.0, 1.0) as f64;
                    self.ctx.scrub_t_s = Some(t0 + f * (t1 - t0));
                    self.ctx.paused = true;
                }
            }
        });
    }

    /// The bar over `rect` for the span `t0 … t1` (s): a marker per move and the cursor.
    fn paint_timeline(&self, ui: &egui::Ui, rect: egui::Rect, (t0, t1): (f64, f64)) {
        let p = ui.painter_at(rect);
        p.rect_filled(rect, 3.0, ui.visuals().extreme_bg_color);
        let x_of = |t: f64| {
            rect.left() + ((t - t0) / (t1 - t0).max(1e-9)).clamp(0.0, 1.0) as f32 * rect.width()
        };
        for m in self.ctx.session.moves() {
            let x = x_of(m.t0_s);
            let color = if m.violations.is_empty() {
                OK_GREEN
            } else {
                ERROR_RED
            };
            p.line_segment(
                [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
                egui::Stroke::new(2.0, color),
            );
        }
        let low = rect.center().y;
        for e in self.ctx.session.events() {
            match &e.kind {
                crate::plant::EventKind::Gust { duration_s, .. } => {
                    let (a, b) = (x_of(e.t_s), x_of(e.t_s + duration_s));
                    p.rect_filled(
                        egui::Rect::from_min_max(
                            egui::pos2(a, low),
                            egui::pos2(b.max(a + 3.0), rect.bottom()),
                        ),
                        0.0,
                        egui::Color32::from_rgb(245, 150, 20),
                    );
                }
                crate::plant::EventKind::Fan { failed: true, .. } => {
                    let x = x_of(e.t_s);
                    p.line_segment(
                        [egui::pos2(x, low), egui::pos2(x, rect.bottom())],
                        egui::Stroke::new(3.0, egui::Color32::from_rgb(200, 40, 200)),
                    );
                }
                _ => {}
            }
        }
        let cursor = self.ctx.scrub_t_s.unwrap_or(t1);
        let x = x_of(cursor);
        p.line_segment(
            [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
            egui::Stroke::new(2.5, ui.visuals().strong_text_color()),
        );
        p.text(
            rect.left_center() + egui::vec2(4.0, 0.0),
            egui::Align2::LEFT_CENTER,
            format!("{cursor:.2} s"),
            egui::FontId::monospace(11.0),
            ui.visuals().text_color(),
        );
    }
}
