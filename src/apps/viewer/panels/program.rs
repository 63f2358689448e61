//! The Program panel: record, save, load, edit and replay move programs.

use crate::apps::viewer::ViewerModel;

impl ViewerModel {
    /// Record, save, load, edit and replay move programs.
    pub fn program_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Program");
        ui.horizontal(|ui| {
            ui.label("file");
            ui.text_edit_singleline(&mut self.program_file.path);
        });
        self.save_load_buttons(ui);
        let mut replay = false;
        if let Some(p) = &mut self.program {
            egui::Grid::new("program moves")
                .num_columns(2)
                .show(ui, |ui| {
                    for m in p.moves.iter_mut() {
                        ui.label(&m.name);
                        ui.horizontal(|ui| {
                            for k in 0..3 {
                                ui.add(egui::DragValue::new(&mut m.target_m[k]).speed(0.01));
                            }
                        });
                        ui.end_row();
                    }
                });
            replay = ui
                .button("Replay from the start")
                .on_hover_text("restart at the program's start and carry it out as listed")
                .clicked();
        }
        if replay {
            if let Err(e) = self.start_replay() {
                self.program_file.status = Some(e);
            }
        }
        if let Some(r) = &self.replay {
            ui.label(format!(
                "replay: {}/{} events, ends at {:.2} s",
                r.next,
                r.events.len(),
                r.end_s
            ));
        }
        if let Some(s) = &self.program_file.status {
            ui.label(s);
        }
    }

    /// Save the recording to the file, or load a program from it.
    fn save_load_buttons(&mut self, ui: &mut egui::Ui) {
        let path = std::path::PathBuf::from(&self.program_file.path);
        ui.horizontal(|ui| {
            if ui
                .button("Save recording")
                .on_hover_text("every move, jog and disturbance so far, as a move program")
                .clicked()
            {
                self.program_file.status = Some(match self.save_recording(&path) {
                    Ok(n) => format!("saved {n} moves to {}", path.display()),
                    Err(e) => e,
                });
            }
            if ui.button("Load").clicked() {
                self.program_file.status = Some(match self.load_program(&path) {
                    Ok(()) => format!("loaded {}", path.display()),
                    Err(e) => e,
                });
            }
        });
    }
}
