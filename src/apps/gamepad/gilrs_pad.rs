//! A real pad through gilrs (the `gamepad` feature; gilrs links libudev on
//! Linux): each poll drains gilrs' events, which keeps its cached state
//! current, and reads the first connected pad's left stick, analog triggers
//! and buttons into a [`PadState`].
//!
//! gilrs' default filters (its own per-axis deadzone, jitter) are off, so the
//! configuration's radial deadzone is the only one. gilrs names the shoulder
//! buttons `LeftTrigger`/`RightTrigger` and the analog triggers
//! `LeftTrigger2`/`RightTrigger2` (read as button values 0 … 1); its stick
//! `y` is + up on every platform, as [`PadState`] wants.

use super::{PadButton, PadButtons, PadState};
use gilrs::{Axis, Button, Gamepad, Gilrs, GilrsBuilder};

/// The first connected gamepad, read through gilrs.
pub struct GilrsPad {
    gilrs: Gilrs,
}

impl GilrsPad {
    /// Open gilrs; an error says why no pad can be read (no backend on this
    /// platform, no access to the input devices).
    pub fn new() -> Result<GilrsPad, String> {
        GilrsBuilder::new()
            .with_default_filters(false)
            .build()
            .map(|gilrs| GilrsPad { gilrs })
            .map_err(|e| format!("gamepad: cannot open gilrs: {e}"))
    }

    /// This frame's reading: gilrs' pending events drained, then the first
    /// connected pad's state (`connected: false` when there is none).
    pub fn poll(&mut self) -> PadState {
        while self.gilrs.next_event().is_some() {}
        match self.gilrs.gamepads().next() {
            Some((_, pad)) => read(&pad),
            None => PadState::default(),
        }
    }
}

fn read(pad: &Gamepad<'_>) -> PadState {
    let mut buttons = PadButtons::NONE;
    for b in PadButton::ALL {
        if pad.is_pressed(gilrs_button(b)) {
            buttons.insert(b);
        }
    }
    let trigger = |b: Button| pad.button_data(b).map_or(0.0, |d| f64::from(d.value()));
    PadState {
        connected: pad.is_connected(),
        left_stick: [
            f64::from(pad.value(Axis::LeftStickX)),
            f64::from(pad.value(Axis::LeftStickY)),
        ],
        left_trigger: trigger(Button::LeftTrigger2),
        right_trigger: trigger(Button::RightTrigger2),
        buttons,
    }
}

/// gilrs' name for a button.
fn gilrs_button(b: PadButton) -> Button {
    match b {
        PadButton::South => Button::South,
        PadButton::East => Button::East,
        PadButton::North => Button::North,
        PadButton::West => Button::West,
        PadButton::LeftShoulder => Button::LeftTrigger,
        PadButton::RightShoulder => Button::RightTrigger,
        PadButton::LeftThumb => Button::LeftThumb,
        PadButton::RightThumb => Button::RightThumb,
        PadButton::Select => Button::Select,
        PadButton::Start => Button::Start,
        PadButton::DPadUp => Button::DPadUp,
        PadButton::DPadDown => Button::DPadDown,
        PadButton::DPadLeft => Button::DPadLeft,
        PadButton::DPadRight => Button::DPadRight,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_button_has_its_own_gilrs_button() {
        let seen: std::collections::HashSet<Button> =
            PadButton::ALL.iter().map(|b| gilrs_button(*b)).collect();
        assert_eq!(seen.len(), PadButton::ALL.len());
    }

    /// On a machine without a pad (CI) gilrs opens or says why not; either
    /// way nothing panics and a poll reads no pad or a finite one.
    #[test]
    fn opening_and_polling_without_a_pad() {
        match GilrsPad::new() {
            Ok(mut pad) => {
                for _ in 0..3 {
                    let s = pad.poll();
                    assert!(s.left_stick.iter().all(|v| v.is_finite()), "{s:?}");
                    assert!(s.connected || s == PadState::default(), "{s:?}");
                }
            }
            Err(e) => assert!(e.starts_with("gamepad: "), "{e}"),
        }
    }
}
