//! The viewer's panels, one file each, and the window's layout.
//!
//! [`ViewerModel::ui`] lays the whole window out each frame: the toolbar on
//! top, the controls, program and scene panels on the left, the status on the
//! right, the timeline and the plots at the bottom (all in proportion to the
//! window, so the 3D view keeps most of it) and the 3D view in the centre. The
//! panels are separate `_ui` functions so the tests drive them one by one.
//! The panels of the session (toolbar, controls, scene, status, timeline)
//! draw from the model; the parts with state of their own draw themselves
//! with the context passed in: the 3D view ([`View3d`], `view.rs`), the
//! Program panel and its editor ([`ProgramEditor`], `program.rs`), the link
//! panel (`Live`, `link.rs`) and the log panel (`LogReplay`, `log.rs`).

mod controls;
mod link;
mod log;
mod program;
mod scene;
mod status;
mod timeline;
mod toolbar;
mod view;

pub(crate) use program::save_recording;
pub use program::ProgramEditor;
pub(crate) use view::SceneSources;
pub use view::View3d;

use super::state::ViewerModel;
use egui::Color32;

/// The colour of errors and broken rules in the panels.
pub(crate) const ERROR_RED: Color32 = Color32::from_rgb(230, 60, 60);
/// The colour of what is fine (a feasible preview, a move's timeline marker).
pub(crate) const OK_GREEN: Color32 = Color32::from_rgb(60, 170, 60);

impl ViewerModel {
    /// The whole window: toolbar, panels, plots, timeline, 3D view.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        self.ctx.stats.frames += 1;
        self.ctx.stats.plan_ms_this_frame = 0.0;
        self.view.pixels_per_point = ui.ctx().pixels_per_point();
        let dt = ui.input(|i| i.unstable_dt) as f64;
        self.tick(dt);
        self.ctx.poll_preview();
        let typing = ui.ctx().egui_wants_keyboard_input();
        if !typing {
            let keys = self.view.keyboard(ui, self.ctx.jog_step_m);
            if keys.jog_m != [0.0; 3] {
                self.ctx.jog(keys.jog_m);
            }
            if keys.execute {
                self.execute_target(true);
            }
            if keys.cancel {
                self.cancel_target();
            }
        }
        if let Some(live) = &mut self.live {
            // Space is enable while held (not while typing in a field).
            live.key_held = !typing && ui.input(|i| i.key_down(egui::Key::Space));
        }
        self.live_tick();
        self.record_tick();
        if let Some(log) = &mut self.log {
            // Replaying: the log's cursor moves, the session rests.
            log.advance(dt * self.ctx.speed);
            self.ctx.paused = true;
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
                    if let Some(log) = &self.log {
                        log.ui(ui);
                    }
                    if let Some(live) = &mut self.live {
                        live.ui(ui);
                    }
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
        if self.editor.editor_open {
            let mut open = true;
            egui::Window::new("Program editor")
                .open(&mut open)
                .default_width(760.0)
                .show(ui.ctx(), |ui| self.program_editor_ui(ui));
            self.editor.editor_open &= open;
        }
        ui.ctx().request_repaint();
    }

    /// Once a frame in live mode: the link's snapshot and the ghost (see
    /// `Live::tick`); the view frames the robot when the ghost first moved to it.
    pub(crate) fn live_tick(&mut self) {
        if let Some(live) = &mut self.live {
            if live.tick(&mut self.ctx) {
                self.view.refit_later();
            }
        }
    }

    /// The Program panel.
    pub fn program_ui(&mut self, ui: &mut egui::Ui) {
        if self.editor.ui(ui, &mut self.ctx) {
            // The program starts where it says: frame the robot there.
            self.view.refit_later();
        }
    }

    /// Move the timeline's cursor to where move `i` started, when the
    /// session has carried it out in a replay of the program; else say
    /// when it will start and that a replay shows it.
    pub fn jump_to_move(&mut self, i: usize) {
        self.editor.jump_to_move(&mut self.ctx, i);
    }

    /// The program editor (a window of its own).
    pub fn program_editor_ui(&mut self, ui: &mut egui::Ui) {
        self.editor.editor_ui(ui, &mut self.ctx);
    }

    /// Re-plan the program's moves in the edited scene when it differs from
    /// the one last checked.
    pub fn update_program_checks(&mut self) {
        self.editor.update_checks(&self.ctx.scene_edit);
    }

    /// The plots (of the log, the link or the session).
    pub fn plots_ui(&mut self, ui: &mut egui::Ui) {
        let live_history = self.live.as_ref().map(|l| &l.history);
        self.plots
            .ui(ui, &mut self.ctx, self.log.as_mut(), live_history);
    }

    /// The 3D view and its input.
    pub fn view_ui(&mut self, ui: &mut egui::Ui) {
        let rect = ui.available_rect_before_wrap();
        let resp = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        self.view.view_rect = rect;
        let live = &mut self.live;
        self.view.input(ui, &resp, &mut self.ctx, &mut |ctx| {
            super::controller::execute_target(ctx, live.as_mut(), false)
        });
        let src = SceneSources {
            log: self.log.as_ref(),
            live: self.live.as_ref(),
            program: self.editor.program.as_ref(),
        };
        self.view.paint(ui, rect, &self.ctx, &src);
    }
}
