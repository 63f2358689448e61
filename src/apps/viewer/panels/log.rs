//! The log panel and timeline (`view --log`): the file, which channel gives
//! the robot, what is missing or broken; play, pause and scrub the log.

use super::ERROR_RED;
use crate::apps::viewer::LogReplay;

impl LogReplay {
    /// The log panel.
    pub fn ui(&self, ui: &mut egui::Ui) {
        let log = self;
        ui.heading("Recorded log");
        ui.label(&log.path);
        ui.label(format!(
            "robot from {}{}",
            log.actual_topic,
            if log.has_plan {
                ", plan (ghost) from /planned/su_pose"
            } else {
                ""
            }
        ));
        ui.label(format!(
            "{:.2} s of {:.2} s, {} samples",
            log.cursor_s,
            log.duration_s,
            log.samples.len()
        ));
        for m in &log.missing {
            ui.colored_label(ERROR_RED, format!("not in the log: {m}"));
        }
        if let Some(b) = &log.broken {
            ui.colored_label(ERROR_RED, b);
        }
        ui.separator();
    }

    /// The log's timeline: Play/Pause and a cursor over the whole log.
    pub(crate) fn timeline_ui(&mut self, ui: &mut egui::Ui) {
        let log = self;
        ui.horizontal(|ui| {
            let label = if log.playing { "Pause" } else { "Play" };
            if ui.button(label).clicked() {
                if !log.playing && log.cursor_s >= log.duration_s {
                    log.cursor_s = 0.0;
                }
                log.playing = !log.playing;
            }
            let width = (ui.available_width() - 90.0).max(50.0);
            ui.spacing_mut().slider_width = width;
            let resp = ui.add(
                egui::Slider::new(&mut log.cursor_s, 0.0..=log.duration_s.max(1e-3))
                    .suffix(" s")
                    .fixed_decimals(2),
            );
            if resp.dragged() {
                log.playing = false;
            }
        });
    }
}
