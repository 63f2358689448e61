//! The link panel (live mode): the endpoint, the link's state, the round
//! trip and loss, watchdog trips, the measured SU and its distance from the
//! plan, the held Enable button, the live speed limit; with a stock
//! ros2_control robot, that its controller has no watchdog of its own and the
//! stop trajectories the app sent; and the Stop and Reset buttons the
//! toolbar always shows in live mode.

use super::{ERROR_RED, OK_GREEN};
use crate::apps::live::LinkState;
use crate::apps::viewer::live::LIVE_SPEED_MAX_MPS;
use crate::apps::viewer::Live;
use egui::{Color32, RichText};

fn state_color(s: LinkState) -> Color32 {
    match s {
        LinkState::Enabled => OK_GREEN,
        LinkState::Connected => Color32::from_rgb(60, 120, 200),
        LinkState::Stale => Color32::from_rgb(220, 150, 30),
        LinkState::Disconnected | LinkState::Stopped | LinkState::Fault => ERROR_RED,
    }
}

/// A robot event as the panel draws it: in the monospace font (Hack), which
/// has every glyph the robot's events use (the `→` of a change of state is
/// not in the proportional font, Ubuntu Light).
pub(crate) fn event_text(e: &str) -> RichText {
    RichText::new(e).font(event_font())
}

/// The font of the robot's events.
pub(crate) fn event_font() -> egui::FontId {
    egui::FontId::monospace(10.5)
}

fn ms(s: Option<f64>) -> String {
    s.map_or("–".into(), |s| format!("{:.1} ms", s * 1e3))
}

impl Live {
    /// The link panel.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let live = self;
        let st = &live.status;
        ui.heading("Robot link");
        ui.label(format!("endpoint {}", st.endpoint));
        ui.label(
            RichText::new(st.state.name().to_uppercase())
                .strong()
                .size(18.0)
                .color(state_color(st.state)),
        );
        if let Some(r) = &st.robot_state {
            ui.label(format!("robot: {r}"));
        }
        if let Some(rc) = &st.ros2_control {
            // A stock controller: the app is the only one that stops it.
            ui.colored_label(
                Color32::from_rgb(220, 150, 30),
                format!(
                    "stock joint_trajectory_controller ({}): no watchdog of its own",
                    rc.trajectory_topic
                ),
            );
            ui.small(format!(
                "This app sends a stop trajectory on release, STOP, Ctrl+C and joint states \
                 lost; if the app dies or the link is cut both ways, the last trajectory \
                 runs to its end. Enable goes on {} for a robot-side watchdog.",
                rc.enable_topic
            ));
            let last = rc
                .last_stop
                .as_ref()
                .map_or("none yet".into(), |(why, after_s, dur_s)| {
                    format!(
                        "{why}: sent {:.1} ms after, braking {:.0} ms{}",
                        after_s * 1e3,
                        dur_s * 1e3,
                        rc.last_time_to_rest_s.map_or(String::new(), |t| format!(
                            ", at rest {:.0} ms after",
                            t * 1e3
                        ))
                    )
                });
            ui.small(format!(
                "stop trajectories sent: {} (last: {last})",
                rc.stops_sent
            ));
        }
        if let Some(e) = &st.error {
            ui.colored_label(ERROR_RED, e);
        }
        egui::Grid::new("link figures").show(ui, |ui| {
            ui.label("round trip");
            ui.label(format!(
                "{} (median {})",
                ms(st.rtt_last_s),
                ms(st.rtt_p50_s)
            ));
            ui.end_row();
            ui.label("loss");
            ui.label(format!("{:.0} %", st.loss * 100.0));
            ui.end_row();
            ui.label("watchdog trips");
            ui.label(st.watchdog_trips.to_string());
            ui.end_row();
            ui.label("limit clamps");
            ui.label(st.clamps.to_string());
            ui.end_row();
            ui.label("state age");
            ui.label(if st.state_age_s.is_finite() {
                format!("{:.0} ms", st.state_age_s * 1e3)
            } else {
                "–".into()
            });
            ui.end_row();
            if let Some(su) = st.measured.as_ref().and_then(|m| m.su_m) {
                ui.label("SU measured");
                ui.label(format!("{:.3}, {:.3}, {:.3} m", su[0], su[1], su[2]));
                ui.end_row();
            }
            if let Some(s) = live.history.back() {
                ui.label("from the plan");
                ui.label(format!("{:.1} mm", s.err_m * 1e3));
                ui.end_row();
            }
        });
        ui.add_space(4.0);
        // Enable is a dead-man: held down, never toggled.
        let held = live.client.enable_held();
        let button = egui::Button::new(
            RichText::new(if held {
                "ENABLED (held)"
            } else {
                "Hold to enable"
            })
            .strong(),
        )
        .fill(if held {
            OK_GREEN
        } else {
            Color32::from_gray(70)
        })
        .min_size(egui::vec2(ui.available_width(), 34.0));
        let resp = ui.add(button);
        live.button_held = resp.is_pointer_button_down_on();
        live.enable_button_rect = Some(resp.rect);
        ui.small("or hold Space; releasing stops the robot");
        ui.add(
            egui::Slider::new(&mut live.speed_max_mps, 0.05..=LIVE_SPEED_MAX_MPS)
                .text("SU speed limit, m/s"),
        );
        ui.small(format!("{} move(s) sent", live.moves_sent));
        if let Some(m) = &live.message {
            ui.label(m);
        }
        if !live.status.events.is_empty() {
            ui.collapsing("robot events", |ui| {
                for e in live.status.events.iter().rev().take(8) {
                    ui.label(event_text(e));
                }
            });
        }
        ui.separator();
    }

    /// Stop (always shown in live mode) and Reset, for the toolbar.
    pub(crate) fn stop_buttons(&mut self, ui: &mut egui::Ui) {
        let latched = self.client.stop_latched();
        let stop = egui::Button::new(
            RichText::new(if latched { "STOPPED" } else { "STOP" })
                .strong()
                .color(Color32::WHITE),
        )
        .fill(ERROR_RED)
        .min_size(egui::vec2(90.0, 22.0));
        let resp = ui
            .add(stop)
            .on_hover_text("stop the robot: latched until Reset");
        self.stop_button_rect = Some(resp.rect);
        // Acts on the press, not the release.
        if (resp.is_pointer_button_down_on() && !latched) || resp.clicked() {
            self.stop();
        }
        let reset = ui
            .add_enabled(latched, egui::Button::new("Reset"))
            .on_hover_text("clear the latched stop (release enable first)");
        self.reset_button_rect = Some(reset.rect);
        if reset.clicked() {
            self.reset();
        }
        ui.separator();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_robot_events_are_drawn_in_a_font_that_has_their_glyphs() {
        let ctx = egui::Context::default();
        let mut out = ctx.run_ui(egui::RawInput::default(), |_| {});
        out.textures_delta.clear();
        let event = "state stopped → idle; trajectory refused: cu_x 3.900 m ≤ limit";
        assert!(ctx.fonts_mut(|f| f.has_glyphs(&event_font(), event)));
        // The reason for the choice: the proportional font lacks the arrow.
        let proportional = egui::FontId::proportional(10.5);
        assert!(!ctx.fonts_mut(|f| f.has_glyph(&proportional, '→')));
    }
}
