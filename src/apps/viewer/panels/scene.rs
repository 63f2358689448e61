//! The scene panel: the scene's parameters as a table of rows (label, field,
//! drag speed, unit) in three collapsible sections, applied to planning and
//! the stabiliser live when valid; the plant keeps its masses until restarted.

use super::ERROR_RED;
use crate::apps::viewer::ViewerModel;
use crate::inputs::Scene;

/// One parameter row: its label, the field it edits, the drag speed, the unit.
struct Row {
    label: &'static str,
    field: fn(&mut Scene) -> &mut f64,
    speed: f64,
    unit: &'static str,
}

const fn row(
    label: &'static str,
    field: fn(&mut Scene) -> &mut f64,
    speed: f64,
    unit: &'static str,
) -> Row {
    Row {
        label,
        field,
        speed,
        unit,
    }
}

/// The sections: header, open at start, rows.
const SECTIONS: [(&str, bool, &[Row]); 3] = [
    (
        "masses and geometry",
        true,
        &[
            row("SU mass", |s| &mut s.su.mass_kg, 0.01, " kg"),
            row("CC mass", |s| &mut s.cc.mass_kg, 0.01, " kg"),
            row("h (CC above SU)", |s| &mut s.cc.elevation_m, 0.005, " m"),
            row(
                "c (attachments)",
                |s| &mut s.su.attachment_height_m,
                0.005,
                " m",
            ),
            row("gravity", |s| &mut s.gravity_mps2, 0.01, " m/s²"),
        ],
    ),
    (
        "limits",
        false,
        &[
            row("CU speed", |s| &mut s.limits.cu_speed_max_mps, 0.01, " m/s"),
            row(
                "CU accel",
                |s| &mut s.limits.cu_accel_max_mps2,
                0.01,
                " m/s²",
            ),
            row(
                "winch speed",
                |s| &mut s.limits.winch_speed_max_mps,
                0.01,
                " m/s",
            ),
            row(
                "cable tension min",
                |s| &mut s.limits.cable_tension_min_n,
                0.05,
                " N",
            ),
            row("swing max", |s| &mut s.limits.swing_max_rad, 0.005, " rad"),
            row("MC min", |s| &mut s.limits.mc_length_min_m, 0.005, " m"),
            row("MC max", |s| &mut s.limits.mc_length_max_m, 0.005, " m"),
        ],
    ),
    (
        "stabiliser gains",
        true,
        &[
            row("kp", |s| &mut s.sim.kp_n_per_m, 1.0, " N/m"),
            row("kd", |s| &mut s.sim.kd_ns_per_m, 0.1, " N·s/m"),
            row(
                "kd yaw",
                |s| &mut s.sim.kd_yaw_nms_per_rad,
                0.005,
                " N·m·s/rad",
            ),
            row("fan thrust max", |s| &mut s.fans.thrust_max_n, 0.05, " N"),
        ],
    ),
];

impl ViewerModel {
    /// The scene's parameters, applied to planning and the stabiliser live.
    pub fn scene_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Scene");
        let mut changed = false;
        for (header, open, rows) in SECTIONS {
            egui::CollapsingHeader::new(header)
                .default_open(open)
                .show(ui, |ui| {
                    for r in rows {
                        ui.horizontal(|ui| {
                            ui.label(r.label);
                            let v = (r.field)(&mut self.ctx.scene_edit);
                            changed |= ui
                                .add(egui::DragValue::new(v).speed(r.speed).suffix(r.unit))
                                .changed();
                        });
                    }
                });
        }
        if changed {
            match self.ctx.session.set_scene(self.ctx.scene_edit.clone()) {
                Ok(()) => self.scene_error = None,
                Err(e) => self.scene_error = Some(e.to_string()),
            }
        }
        if let Some(e) = &self.scene_error {
            ui.colored_label(ERROR_RED, format!("not applied: {e}"));
        }
        if ui
            .button("Restart the plant with these parameters")
            .on_hover_text("the plant keeps its masses until restarted")
            .clicked()
        {
            self.ctx.restart(false);
        }
    }
}
