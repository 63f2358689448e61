//! Gamepad teleoperation input: a pad's sticks, triggers and buttons as a
//! plain [`PadState`], turned by a pure [`PadMapper`] into a [`PadCommand`] —
//! a world-frame jog velocity for the target and the safety edges (enable held,
//! enable released, stop pressed). With the `gamepad` feature, `GilrsPad`
//! reads a real pad through gilrs; the mapping itself needs no device and is
//! tested on `PadState`s. The viewer calls `GilrsPad::poll`
//! and [`PadMapper::update`] once a frame and feeds the command to its jog and
//! to the robot link.
//!
//! # The mapping
//!
//! The pad's own frame: the left stick's `x` is + to the right, `y` is + up
//! (away from the player; gilrs reports it so on every platform), both in
//! −1 … 1; the triggers are 0 (released) … 1 (pulled).
//!
//! | control | effect | frame |
//! |---|---|---|
//! | left stick up / down | target away from / towards the camera, horizontally (`invert_y` swaps) | camera yaw |
//! | left stick right / left | target to the screen's right / left, horizontally | camera yaw |
//! | right trigger | target up (+z) | world |
//! | left trigger | target down (−z) | world |
//! | enable button held (`LeftShoulder`) | motion enabled; jog only while held | — |
//! | enable button released | one `enable_released` frame | — |
//! | stop button (`RightShoulder`) | one `stop_pressed` frame; the jog stays 0 until enable is released | — |
//!
//! The camera is the viewer's orbit camera ([`crate::draw::Camera`]): its eye
//! lies at `yaw` from +x about +z as seen from the target, so it looks along
//! `−(cos yaw, sin yaw)`. With `(x, y)` the shaped stick, `v` the jog speed
//! and `ψ` the camera's yaw, the world-frame jog is
//!
//! ```text
//! forward = (−cos ψ, −sin ψ)     away from the camera
//! right   = (−sin ψ,  cos ψ)     forward × +z: the screen's right
//! jog_xy  = v · (x · right + y · forward)
//!         = v · (−x sin ψ − y cos ψ,  x cos ψ − y sin ψ)
//! jog_z   = v_z · (shaped right trigger − shaped left trigger)
//! ```
//!
//! So at the `front` preset (ψ = −π/2, the camera on −y looking along +y) the
//! stick's up is +y and its right +x; at ψ = 0 (the camera on +x) up is −x and
//! right +y. Only the yaw counts: the stick moves the target in its
//! horizontal plane whatever the pitch. (Near the poles, |pitch| > 1.5 rad, the
//! viewer's picture keeps world +y up on the screen, which matches this
//! mapping at the `top` preset's yaw −π/2.)
//!
//! Shaping: a non-finite axis is 0; each stick axis is clamped to −1 … 1 and
//! the stick's length `m` to 1. The radial deadzone `d` gives 0 for `m ≤ d`
//! and otherwise the stick's direction with length `(m − d) / (1 − d)`, so the
//! jog is continuous from 0 at the deadzone's edge to the full speed at full
//! deflection. A trigger `t` (clamped to 0 … 1) gives `max(0, (t − d) / (1 − d))`.
//! Both triggers pulled alike cancel.
//!
//! Safety: the jog is zero unless the pad is connected and the enable button
//! is held; a stop press latches the jog at zero until enable is released
//! (the robot's stop latches too, and its reset needs enable released). A
//! disconnected pad is a pad with nothing held: no jog, no enable, and an
//! `enable_released` edge if enable was held. A non-finite camera yaw gives no
//! horizontal jog; `jog_step_m` is the jog times `dt_s`, with `dt_s` taken
//! as 0 … [`MAX_STEP_S`] (a stalled frame does not leap).

#[cfg(feature = "gamepad")]
mod gilrs_pad;

#[cfg(feature = "gamepad")]
pub use gilrs_pad::GilrsPad;

pub use crate::inputs::{GamepadConfig, PadButton};

/// The longest frame a jog step integrates over, s: a frame that took longer
/// (a stall, a breakpoint) moves the target by this much time's jog only.
pub const MAX_STEP_S: f64 = 0.1;

/// The buttons held, as a set (one bit per [`PadButton`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct PadButtons(u16);

impl PadButtons {
    /// No button held.
    pub const NONE: PadButtons = PadButtons(0);

    /// The set of `buttons`.
    pub fn of(buttons: &[PadButton]) -> PadButtons {
        let mut s = PadButtons::NONE;
        for b in buttons {
            s.insert(*b);
        }
        s
    }

    fn bit(b: PadButton) -> u16 {
        1 << (b as u16)
    }

    /// Whether `b` is held.
    pub fn contains(self, b: PadButton) -> bool {
        self.0 & PadButtons::bit(b) != 0
    }

    /// Mark `b` held.
    pub fn insert(&mut self, b: PadButton) {
        self.0 |= PadButtons::bit(b);
    }

    /// Mark `b` released.
    pub fn remove(&mut self, b: PadButton) {
        self.0 &= !PadButtons::bit(b);
    }

    /// Whether no button is held.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The buttons held, in [`PadButton::ALL`]'s order.
    pub fn iter(self) -> impl Iterator<Item = PadButton> {
        PadButton::ALL
            .into_iter()
            .filter(move |b| self.contains(*b))
    }
}

/// One reading of a pad, as plain data (no device behind it).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PadState {
    /// Whether a pad is there; a disconnected pad's other fields are ignored.
    pub connected: bool,
    /// The left stick: `[x, y]`, + right and + up, each −1 … 1.
    pub left_stick: [f64; 2],
    /// The left trigger, 0 (released) … 1 (pulled): lowers the target.
    pub left_trigger: f64,
    /// The right trigger, 0 (released) … 1 (pulled): raises the target.
    pub right_trigger: f64,
    /// The buttons held.
    pub buttons: PadButtons,
}

/// What a frame of pad input asks for.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PadCommand {
    /// The target's velocity, world frame, m/s (zero unless enabled and not stopped).
    pub jog_mps: [f64; 3],
    /// How far the target moves this frame: `jog_mps` × `dt_s` (at most
    /// [`MAX_STEP_S`]), world frame, m.
    pub jog_step_m: [f64; 3],
    /// Whether the enable button is held on a connected pad (send enable = true).
    pub enable_held: bool,
    /// True on the one frame the stop button goes down (send stop once).
    pub stop_pressed: bool,
    /// True on the one frame enable goes from held to not held, by a release
    /// or a disconnect (send enable = false once).
    pub enable_released: bool,
}

/// Pad states to commands, frame by frame: holds only the previous frame's
/// buttons (for the edges) and the stop latch.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PadMapper {
    enable_was_held: bool,
    stop_was_held: bool,
    stopped: bool,
}

impl PadMapper {
    /// A mapper that has seen nothing held.
    pub fn new() -> PadMapper {
        PadMapper::default()
    }

    /// Whether a stop press holds the jog at zero (until enable is released).
    pub fn stop_latched(&self) -> bool {
        self.stopped
    }

    /// The command for this frame's `pad`, with the camera's yaw (rad, as
    /// [`crate::draw::Camera::yaw_rad`]) and the frame's duration `dt_s`.
    pub fn update(
        &mut self,
        pad: &PadState,
        cfg: &GamepadConfig,
        camera_yaw_rad: f64,
        dt_s: f64,
    ) -> PadCommand {
        let held = |b| pad.connected && pad.buttons.contains(b);
        let enable = held(cfg.enable_button);
        let stop = held(cfg.stop_button);
        let stop_pressed = stop && !self.stop_was_held;
        let enable_released = self.enable_was_held && !enable;
        self.enable_was_held = enable;
        self.stop_was_held = stop;
        if !enable {
            self.stopped = false;
        }
        if stop {
            self.stopped = true;
        }
        let jog_mps = if enable && !self.stopped {
            jog_of(pad, cfg, camera_yaw_rad)
        } else {
            [0.0; 3]
        };
        let dt = if dt_s.is_finite() {
            dt_s.clamp(0.0, MAX_STEP_S)
        } else {
            0.0
        };
        PadCommand {
            jog_mps,
            jog_step_m: jog_mps.map(|v| v * dt),
            enable_held: enable,
            stop_pressed,
            enable_released,
        }
    }
}

/// `v`, or 0 when it is NaN or ±∞.
fn finite_or_zero(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        0.0
    }
}

/// A deadzone usable as a share: 0 … 0.9 (NaN: 0.9, the most).
fn usable_deadzone(deadzone: f64) -> f64 {
    if deadzone.is_nan() {
        0.9
    } else {
        deadzone.clamp(0.0, 0.9)
    }
}

/// A speed usable as such: finite and ≥ 0, else 0 (no jog).
fn usable_speed(v: f64) -> f64 {
    if v.is_finite() && v > 0.0 {
        v
    } else {
        0.0
    }
}

/// The stick after the radial deadzone (see the module note): length 0 up to
/// `deadzone`, then growing linearly to 1 at full deflection, direction kept.
pub fn shape_stick(stick: [f64; 2], deadzone: f64) -> [f64; 2] {
    let d = usable_deadzone(deadzone);
    let [x, y] = stick.map(|v| finite_or_zero(v).clamp(-1.0, 1.0));
    let m = x.hypot(y);
    if m <= d || m == 0.0 {
        return [0.0; 2];
    }
    let k = ((m.min(1.0) - d) / (1.0 - d)) / m;
    [x * k, y * k]
}

/// A trigger after the deadzone: 0 up to `deadzone`, then linearly to 1.
pub fn shape_trigger(t: f64, deadzone: f64) -> f64 {
    let d = usable_deadzone(deadzone);
    let t = finite_or_zero(t).clamp(0.0, 1.0);
    if t <= d {
        0.0
    } else {
        (t - d) / (1.0 - d)
    }
}

/// A stick direction (`x` right, `y` away from the camera) in the world's
/// horizontal plane for a camera at `camera_yaw_rad` (see the module note).
pub fn stick_to_world(stick: [f64; 2], camera_yaw_rad: f64) -> [f64; 2] {
    let (s, c) = camera_yaw_rad.sin_cos();
    let [x, y] = stick;
    [-x * s - y * c, x * c - y * s]
}

/// The jog a connected, enabled pad asks for, world frame, m/s.
fn jog_of(pad: &PadState, cfg: &GamepadConfig, camera_yaw_rad: f64) -> [f64; 3] {
    let [x, mut y] = shape_stick(pad.left_stick, cfg.deadzone);
    if cfg.invert_y {
        y = -y;
    }
    let v = usable_speed(cfg.jog_speed_mps);
    let xy = if camera_yaw_rad.is_finite() {
        stick_to_world([x, y], camera_yaw_rad).map(|c| c * v)
    } else {
        [0.0; 2]
    };
    let up = shape_trigger(pad.right_trigger, cfg.deadzone);
    let down = shape_trigger(pad.left_trigger, cfg.deadzone);
    let z = (up - down) * usable_speed(cfg.z_speed_mps);
    // `+ 0.0` turns a −0 into 0, so a still stick reads as exactly zero.
    [xy[0] + 0.0, xy[1] + 0.0, z + 0.0]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buttons_are_a_set() {
        let mut s = PadButtons::of(&[PadButton::South, PadButton::DPadRight]);
        assert!(s.contains(PadButton::South) && s.contains(PadButton::DPadRight));
        assert!(!s.contains(PadButton::East));
        s.remove(PadButton::South);
        assert_eq!(s.iter().collect::<Vec<_>>(), vec![PadButton::DPadRight]);
        s.remove(PadButton::DPadRight);
        assert!(s.is_empty());
        let all = PadButtons::of(&PadButton::ALL);
        assert_eq!(all.iter().count(), PadButton::ALL.len());
    }

    #[test]
    fn shaping_is_continuous_at_the_deadzone_edge() {
        let d = 0.2;
        assert_eq!(shape_stick([0.2, 0.0], d), [0.0, 0.0]);
        let just = shape_stick([0.2 + 1e-9, 0.0], d);
        assert!(just[0] > 0.0 && just[0] < 1e-8, "{just:?}");
        assert_eq!(shape_stick([1.0, 0.0], d), [1.0, 0.0]);
        // a square gate's corner is clamped to length 1
        let c = shape_stick([1.0, 1.0], d);
        assert!((c[0].hypot(c[1]) - 1.0).abs() < 1e-12);
        assert_eq!(shape_trigger(0.2, d), 0.0);
        assert!((shape_trigger(0.6, d) - 0.5).abs() < 1e-12);
        assert_eq!(shape_trigger(2.0, d), 1.0);
        assert_eq!(shape_trigger(f64::NAN, d), 0.0);
    }

    #[test]
    fn a_config_that_skipped_its_checks_still_jogs_safely() {
        let cfg = GamepadConfig {
            deadzone: f64::NAN,
            jog_speed_mps: f64::INFINITY,
            z_speed_mps: -1.0,
            ..GamepadConfig::default()
        };
        let pad = PadState {
            connected: true,
            left_stick: [1.0, 0.0],
            right_trigger: 1.0,
            buttons: PadButtons::of(&[cfg.enable_button]),
            ..PadState::default()
        };
        let c = PadMapper::new().update(&pad, &cfg, 0.3, 0.01);
        assert!(c.jog_mps.iter().all(|v| v.is_finite()), "{c:?}");
        assert_eq!(c.jog_mps, [0.0; 3]);
    }
}
