//! The viewer's panels, one file each, and the window's layout.
//!
//! [`ViewerModel::ui`] lays the whole window out each frame: the toolbar on
//! top, the controls, program and scene panels on the left, the status on the
//! right, the timeline and the plots at the bottom (all in proportion to the
//! window, so the 3D view keeps most of it) and the 3D view in the centre. The
//! panels are separate `_ui` functions so the tests drive them one by one.

mod controls;
mod link;
mod log;
mod program;
mod scene;
mod status;
mod timeline;
mod toolbar;
mod view;

use super::state::ViewerModel;
use egui::Color32;

/// The colour of errors and broken rules in the panels.
pub(crate) const ERROR_RED: Color32 = Color32::from_rgb(230, 60, 60);
/// The colour of what is fine (a feasible preview, a move's timeline marker).
pub(crate) const OK_GREEN: Color32 = Color32::from_rgb(60, 170, 60);

impl ViewerModel {
    /// The whole window: toolbar, panels, plots, timeline, 3D view.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        self.stats.frames += 1;
        self.stats.plan_ms_this_frame = 0.0;
        self.pixels_per_point = ui.ctx().pixels_per_point();
        let dt = ui.input(|i| i.unstable_dt) as f64;
        self.tick(dt);
        self.poll_preview();
        let typing = ui.ctx().egui_wants_keyboard_input();
        if !typing {
            self.keyboard(ui);
        }
        if let Some(live) = &mut self.live {
            // Space is enable while held (not while typing in a field).
            live.key_held = !typing && ui.input(|i| i.key_down(egui::Key::Space));
        }
        self.live_tick();
        self.record_tick();
        if let Some(log) = &mut self.log {
            // Replaying: the log's cursor moves, the session rests.
            log.advance(dt * self.speed);
            self.paused = true;
        }
        egui::Panel::top("toolbar").show(ui, |ui| self.toolbar_ui(ui));
        // Panels in proportion to the window, so the 3D view keeps most of it.
        let screen = ui.max_rect();
        let (w, h) = (screen.width(), screen.height());
        egui::Panel::left("controls")
            .resizable(true)
            .default_size((0.21 * w).clamp(170.0, 290.0))
            .max_size((0.3 * w).max(170.0))
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    self.controls_ui(ui);
                    ui.separator();
                    self.program_ui(ui);
                    ui.separator();
                    self.scene_ui(ui);
                })
            });
        egui::Panel::right("status")
            .resizable(true)
            .default_size((0.19 * w).clamp(150.0, 270.0))
            .max_size((0.3 * w).max(150.0))
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    self.log_ui(ui);
                    self.link_ui(ui);
                    self.status_ui(ui)
                })
            });
        egui::Panel::bottom("plots")
            .exact_size((0.32 * h).clamp(110.0, 340.0))
            .show(ui, |ui| {
                self.timeline_ui(ui);
                self.plots_ui(ui);
            });
        egui::CentralPanel::default()
            .frame(egui::Frame::NONE)
            .show(ui, |ui| self.view_ui(ui));
        if self.program_editor_open {
            let mut open = true;
            egui::Window::new("Program editor")
                .open(&mut open)
                .default_width(760.0)
                .show(ui.ctx(), |ui| self.program_editor_ui(ui));
            self.program_editor_open &= open;
        }
        ui.ctx().request_repaint();
    }
}
