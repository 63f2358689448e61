//! Gamepad configuration files (`assets/gamepad.ron`): the deadzone, the jog
//! speeds, which shoulder button is the enable and which the stop.
//!
//! How it works: the file goes through the inputs' one RON loader (file:line:col
//! for a syntax error or an unknown field, the 16 MiB cap); every field has a
//! default, so an empty `()` is the default configuration. Each number is
//! checked against its row of the ranges table (`gamepad.deadzone`,
//! `gamepad.jog_speed_mps`, `gamepad.z_speed_mps`) and a broken rule names the
//! field, its value and the rule, placed at its line and column. What the
//! numbers do to a pad's sticks and triggers is the apps layer's business
//! (`apps::gamepad::PadMapper`); only the file and its rules live here.

use super::loader::{parse, read_text, FileKind, LoadError, Origin};
use super::ranges::within;
use super::rules::{bad, Bad};
use serde::{Deserialize, Serialize};

/// A gamepad button, by its place on the pad (gilrs' and SDL's layout: `South`
/// is the lower face button, A on an Xbox pad, × on a PlayStation pad).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum PadButton {
    /// The lower face button (Xbox A, PlayStation ×).
    South,
    /// The right face button (Xbox B, PlayStation ○).
    East,
    /// The upper face button (Xbox Y, PlayStation △).
    North,
    /// The left face button (Xbox X, PlayStation □).
    West,
    /// The left shoulder button (LB, L1), above the left trigger.
    LeftShoulder,
    /// The right shoulder button (RB, R1), above the right trigger.
    RightShoulder,
    /// The left stick pressed in (L3).
    LeftThumb,
    /// The right stick pressed in (R3).
    RightThumb,
    /// Select / Back / Share.
    Select,
    /// Start / Menu / Options.
    Start,
    /// The d-pad's up.
    DPadUp,
    /// The d-pad's down.
    DPadDown,
    /// The d-pad's left.
    DPadLeft,
    /// The d-pad's right.
    DPadRight,
}

impl PadButton {
    /// Every button, in declaration order.
    pub const ALL: [PadButton; 14] = [
        PadButton::South,
        PadButton::East,
        PadButton::North,
        PadButton::West,
        PadButton::LeftShoulder,
        PadButton::RightShoulder,
        PadButton::LeftThumb,
        PadButton::RightThumb,
        PadButton::Select,
        PadButton::Start,
        PadButton::DPadUp,
        PadButton::DPadDown,
        PadButton::DPadLeft,
        PadButton::DPadRight,
    ];
}

/// How a gamepad drives the target: the file `assets/gamepad.ron`, every
/// field optional.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GamepadConfig {
    /// The left stick's radial deadzone, as a share of full deflection: a
    /// deflection up to it jogs nothing, and the rest is rescaled so the jog
    /// grows from 0 at its edge to the full speed at full deflection (the
    /// triggers use the same share). Default 0.15.
    pub deadzone: f64,
    /// The target's horizontal speed at full stick, m/s. Default 0.25.
    pub jog_speed_mps: f64,
    /// The target's vertical speed at a fully pulled trigger, m/s. Default 0.15.
    pub z_speed_mps: f64,
    /// The button held to enable motion (a dead man's switch). Default
    /// `LeftShoulder`.
    pub enable_button: PadButton,
    /// The button that stops the robot (pressed once; the robot latches).
    /// Default `RightShoulder`.
    pub stop_button: PadButton,
    /// Whether pushing the stick up moves the target towards the camera
    /// instead of away from it. Default `false`.
    pub invert_y: bool,
}

impl Default for GamepadConfig {
    fn default() -> GamepadConfig {
        GamepadConfig {
            deadzone: 0.15,
            jog_speed_mps: 0.25,
            z_speed_mps: 0.15,
            enable_button: PadButton::LeftShoulder,
            stop_button: PadButton::RightShoulder,
            invert_y: false,
        }
    }
}

impl GamepadConfig {
    /// Parse and check a configuration's text (`file` names it in errors).
    pub fn from_ron_str(text: &str, file: &str) -> Result<GamepadConfig, LoadError> {
        let c: GamepadConfig = parse(text, "GamepadConfig").map_err(|e| e.in_file(file))?;
        c.check()
            .map_err(|b| invalid(Origin::place(file, text, &b.field), b))?;
        Ok(c)
    }

    /// Read a configuration file.
    pub fn load(path: &std::path::Path) -> Result<GamepadConfig, LoadError> {
        let (file, text) = read_text(path)?;
        GamepadConfig::from_ron_str(&text, &file)
    }

    /// Every number within its range, and the enable and the stop on two
    /// different buttons; `file` names the source in errors.
    pub fn validate(&self, file: &str) -> Result<(), LoadError> {
        self.check()
            .map_err(|b| invalid(Origin::File(file.to_string()), b))
    }

    fn check(&self) -> Result<(), Bad> {
        within("gamepad.deadzone", "deadzone", self.deadzone)?;
        within("gamepad.jog_speed_mps", "jog_speed_mps", self.jog_speed_mps)?;
        within("gamepad.z_speed_mps", "z_speed_mps", self.z_speed_mps)?;
        if self.enable_button == self.stop_button {
            return Err(bad(
                "stop_button",
                format!("{:?}", self.stop_button),
                "must differ from `enable_button`: one button cannot both enable and stop",
            ));
        }
        Ok(())
    }
}

/// The broken rule `b` of a gamepad configuration, its value given at `origin`.
fn invalid(origin: Origin, b: Bad) -> LoadError {
    LoadError::invalid(FileKind::Gamepad, origin, b)
}
