//! The controls panel: the move (target, execute, cancel, jog step), the plan
//! model and plant (applied by a restart), the stabiliser, the disturbances
//! (gust, failed fans) and the last error.

use super::ERROR_RED;
use crate::apps::viewer::ViewerModel;
use crate::inputs::Model;
use crate::plant::PlantKind;

impl ViewerModel {
    /// Plan model, plant, stabiliser, disturbances, fans.
    pub fn controls_ui(&mut self, ui: &mut egui::Ui) {
        self.move_section(ui);
        ui.separator();
        self.model_section(ui);
        ui.separator();
        self.disturbance_section(ui);
        if let Some(e) = &self.ctx.last_error {
            ui.colored_label(ERROR_RED, e);
        }
    }

    /// The target (editing it previews the move), Execute, Cancel, the jog step.
    fn move_section(&mut self, ui: &mut egui::Ui) {
        ui.heading("Move");
        ui.horizontal(|ui| {
            ui.label("target");
            for k in 0..3 {
                if ui
                    .add(
                        egui::DragValue::new(&mut self.ctx.target_m[k])
                            .speed(0.01)
                            .suffix(" m"),
                    )
                    .changed()
                {
                    self.ctx.replan_preview();
                }
            }
        });
        ui.horizontal(|ui| {
            if ui.button("Execute (Enter)").clicked() {
                self.execute_target(false);
            }
            if ui.button("Cancel (Esc)").clicked() {
                self.cancel_target();
            }
        });
        ui.add(
            egui::DragValue::new(&mut self.ctx.jog_step_m)
                .speed(0.005)
                .range(0.001..=1.0)
                .prefix("jog step ")
                .suffix(" m"),
        );
    }

    /// The plan model and plant to restart with, Apply, the stabiliser (live).
    fn model_section(&mut self, ui: &mut egui::Ui) {
        ui.heading("Model and plant");
        egui::ComboBox::from_label("plan model")
            .selected_text(self.ctx.pending.model.name())
            .show_ui(ui, |ui| {
                for m in [Model::Single, Model::Double, Model::Planar, Model::Spatial] {
                    ui.selectable_value(&mut self.ctx.pending.model, m, m.name());
                }
            });
        egui::ComboBox::from_label("plant")
            .selected_text(format!("{:?}", self.ctx.pending.plant).to_lowercase())
            .show_ui(ui, |ui| {
                for p in [PlantKind::Single, PlantKind::Double, PlantKind::Rapier] {
                    ui.selectable_value(
                        &mut self.ctx.pending.plant,
                        p,
                        format!("{p:?}").to_lowercase(),
                    );
                }
            });
        let differs = self.ctx.pending.model != self.ctx.session.config().model
            || self.ctx.pending.plant != self.ctx.session.config().plant;
        if ui
            .add_enabled(differs, egui::Button::new("Apply (restarts at the target)"))
            .clicked()
        {
            self.ctx.restart(false);
        }
        let mut stab = self.ctx.session.config().stabilise;
        if ui.checkbox(&mut stab, "fan stabiliser").changed() {
            self.ctx.session.set_stabilise(stab);
            self.ctx.pending.stabilise = stab;
        }
    }

    /// The gust's force, heading and duration, Gust, and a box per fan to fail it.
    fn disturbance_section(&mut self, ui: &mut egui::Ui) {
        ui.heading("Disturbances");
        ui.label("Ctrl+drag the SU to pull it with a spring.");
        let g = &mut self.gust;
        ui.horizontal(|ui| {
            ui.add(
                egui::DragValue::new(&mut g.force_n)
                    .speed(0.1)
                    .range(0.0..=50.0)
                    .suffix(" N"),
            );
            ui.add(
                egui::DragValue::new(&mut g.heading_deg)
                    .speed(1.0)
                    .range(-180.0..=180.0)
                    .suffix("°"),
            );
            ui.add(
                egui::DragValue::new(&mut g.duration_s)
                    .speed(0.01)
                    .range(0.01..=5.0)
                    .suffix(" s"),
            );
        });
        if ui.button("Gust").clicked() {
            self.gust();
        }
        ui.label("failed fans:");
        ui.horizontal_wrapped(|ui| {
            let failed = self.ctx.session.failed_fans();
            for i in 0..self.ctx.session.scene().fans.count as usize {
                let mut f = failed.contains(&i);
                if ui.checkbox(&mut f, format!("{}", i + 1)).changed() {
                    if let Err(e) = self.ctx.session.set_fan_failed(i, f) {
                        self.ctx.last_error = Some(e.to_string());
                    }
                }
            }
        });
    }
}
