//! The toolbar: camera presets, Fit, the Ortho toggle and the Show menu
//! (which groups of parts the 3D view draws), Run/Pause, Step, Reset, the speed.

use crate::apps::viewer::ViewerModel;
use crate::draw::CameraPreset;

impl ViewerModel {
    /// The toolbar: camera presets, run controls, speed.
    pub fn toolbar_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.strong("acroboter");
            ui.separator();
            if let Some(live) = &mut self.live {
                live.stop_buttons(ui);
            }
            if self.log.is_none() {
                self.record_button(ui);
                ui.separator();
            }
            self.camera_buttons(ui);
            ui.separator();
            self.run_buttons(ui);
            ui.add(
                egui::Slider::new(&mut self.ctx.speed, 0.1..=10.0)
                    .logarithmic(true)
                    .text("× speed"),
            );
        });
    }

    /// A button per camera preset, and Fit (the preset's framing at the
    /// camera's own angles).
    fn camera_buttons(&mut self, ui: &mut egui::Ui) {
        for (p, name) in [
            (CameraPreset::Iso, "Iso"),
            (CameraPreset::Top, "Top"),
            (CameraPreset::Front, "Front"),
            (CameraPreset::Side, "Side"),
        ] {
            if ui.button(name).on_hover_text("camera preset").clicked() {
                self.fit_camera(p);
            }
        }
        if ui
            .button("Fit")
            .on_hover_text("frame the robot and the plan at the camera's angles")
            .clicked()
        {
            self.fit_robot();
        }
        let mut ortho = self.view.orthographic;
        if ui
            .toggle_value(&mut ortho, "Ortho")
            .on_hover_text("orthographic projection; the presets become axis-aligned")
            .changed()
        {
            self.view.set_orthographic(ortho);
        }
        ui.menu_button("Show", |ui| {
            for (name, on) in self.view.layers.entries() {
                ui.checkbox(on, name);
            }
        });
    }

    /// Run/Pause (Run also leaves the timeline's past), Step 10 ms, Reset.
    fn run_buttons(&mut self, ui: &mut egui::Ui) {
        let label = if self.ctx.paused { "Run" } else { "Pause" };
        if ui.button(label).clicked() {
            self.ctx.paused = !self.ctx.paused;
            if !self.ctx.paused {
                self.ctx.scrub_t_s = None;
            }
        }
        if ui
            .button("Step")
            .on_hover_text("advance 10 ms (paused)")
            .clicked()
        {
            self.ctx.paused = true;
            self.ctx.scrub_t_s = None;
            self.ctx.session.advance(0.01);
        }
        if ui
            .button("Reset")
            .on_hover_text("restart at the start, at rest")
            .clicked()
        {
            self.ctx.restart(true);
        }
    }
}
