//! The toolbar: camera presets and Fit, Run/Pause, Step, Reset, the speed.

use crate::apps::viewer::ViewerModel;
use crate::draw::CameraPreset;

impl ViewerModel {
    /// The toolbar: camera presets, run controls, speed.
    pub fn toolbar_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.strong("acroboter");
            ui.separator();
            self.stop_buttons(ui);
            if self.log.is_none() {
                self.record_button(ui);
                ui.separator();
            }
            self.camera_buttons(ui);
            ui.separator();
            self.run_buttons(ui);
            ui.add(
                egui::Slider::new(&mut self.speed, 0.1..=10.0)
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
            .on_hover_text("fit the robot and the room")
            .clicked()
        {
            let yaw = self.camera.yaw_rad;
            let pitch = self.camera.pitch_rad;
            self.fit_camera(CameraPreset::Iso);
            self.camera.yaw_rad = yaw;
            self.camera.pitch_rad = pitch;
        }
    }

    /// Run/Pause (Run also leaves the timeline's past), Step 10 ms, Reset.
    fn run_buttons(&mut self, ui: &mut egui::Ui) {
        let label = if self.paused { "Run" } else { "Pause" };
        if ui.button(label).clicked() {
            self.paused = !self.paused;
            if !self.paused {
                self.scrub_t_s = None;
            }
        }
        if ui
            .button("Step")
            .on_hover_text("advance 10 ms (paused)")
            .clicked()
        {
            self.paused = true;
            self.scrub_t_s = None;
            self.session.advance(0.01);
        }
        if ui
            .button("Reset")
            .on_hover_text("restart at the start, at rest")
            .clicked()
        {
            self.restart(true);
        }
    }
}
