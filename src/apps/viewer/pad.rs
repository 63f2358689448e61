//! A gamepad in the viewer: each frame's [`PadCommand`] applied to the
//! model (the mapping itself, pad state to command, is `apps::gamepad`).
//!
//! How it works: the stick and triggers move the target as the arrow keys do
//! (a preview each frame), and letting the stick go after a jog carries the
//! move out as Enter does (live: sent to the robot only if the rules allow).
//! The enable button is live mode's third enable control (with Space and the
//! held button); the stop button is live mode's STOP (latched until Reset).
//! Without live mode the stop button pauses the simulation.

use super::state::ViewerModel;
use crate::apps::gamepad::PadCommand;

impl ViewerModel {
    /// Apply one frame's pad command.
    pub fn apply_pad(&mut self, cmd: &PadCommand) {
        if let Some(live) = &mut self.live {
            live.pad_held = cmd.enable_held;
        }
        if cmd.stop_pressed {
            if let Some(live) = &mut self.live {
                live.stop();
            } else {
                self.ctx.paused = true;
            }
        }
        let jogging = cmd.jog_step_m.iter().any(|d| *d != 0.0);
        if jogging {
            self.ctx.jog(cmd.jog_step_m);
            self.pad_jogged = true;
        } else if self.pad_jogged {
            // The stick let go: carry the jogged move out (as Enter does).
            self.pad_jogged = false;
            self.execute_target(true);
        }
    }
}
