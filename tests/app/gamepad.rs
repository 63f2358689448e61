//! Gamepad teleoperation input without a device: pad states through the
//! mapper (the enable and stop edges over every button sequence, the stick
//! against the camera computed independently, deadzones, triggers,
//! disconnects, non-finite axes) and the configuration file (defaults, the
//! shipped example, unknown fields and out-of-range values with their place).

use acroboter::apps::gamepad::{
    PadButton, PadButtons, PadCommand, PadMapper, PadState, MAX_STEP_S,
};
use acroboter::draw::Camera;
use acroboter::inputs::{FileKind, GamepadConfig, LoadError, Origin};
use std::f64::consts::{FRAC_PI_2, PI};

use crate::common;

const EPS: f64 = 1e-9;

fn cfg() -> GamepadConfig {
    GamepadConfig::default()
}

/// A connected pad with the stick at `stick` and the enable held.
fn enabled(stick: [f64; 2]) -> PadState {
    PadState {
        connected: true,
        left_stick: stick,
        buttons: PadButtons::of(&[PadButton::LeftShoulder]),
        ..PadState::default()
    }
}

/// One frame through a fresh mapper.
fn once(pad: &PadState, c: &GamepadConfig, yaw: f64) -> PadCommand {
    PadMapper::new().update(pad, c, yaw, 0.01)
}

fn near(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

// ------------------------------------------------------------ enable × stop

/// One frame of a button sequence: connected, enable held, stop held, and a
/// button that means nothing held too.
#[derive(Clone, Copy, Debug)]
struct Frame {
    connected: bool,
    enable: bool,
    stop: bool,
    other: bool,
}

impl Frame {
    fn of(code: usize) -> Frame {
        Frame {
            connected: code & 1 != 0,
            enable: code & 2 != 0,
            stop: code & 4 != 0,
            other: code & 8 != 0,
        }
    }

    fn pad(self) -> PadState {
        let mut b = PadButtons::NONE;
        if self.enable {
            b.insert(PadButton::LeftShoulder);
        }
        if self.stop {
            b.insert(PadButton::RightShoulder);
        }
        if self.other {
            b.insert(PadButton::South);
        }
        PadState {
            connected: self.connected,
            left_stick: [0.0, 1.0],
            left_trigger: 0.0,
            right_trigger: 1.0,
            buttons: b,
        }
    }
}

/// Every sequence of four frames over connected × enable × stop × another
/// button (16⁴ sequences): the edges and the jog against a model written out
/// frame by frame.
#[test]
fn enable_and_stop_edges_over_every_button_sequence() {
    let c = cfg();
    let frames = 4;
    let states = 16usize;
    let mut sequences = 0;
    for seq in 0..states.pow(frames) {
        let mut m = PadMapper::new();
        let mut code = seq;
        let (mut en_before, mut stop_before, mut latched) = (false, false, false);
        let (mut presses, mut stop_edges, mut releases, mut release_edges) = (0, 0, 0, 0);
        for i in 0..frames {
            let f = Frame::of(code % states);
            code /= states;
            let cmd = m.update(&f.pad(), &c, 0.4, 0.01);
            let en = f.connected && f.enable;
            let stop = f.connected && f.stop;
            if !en {
                latched = false;
            }
            latched |= stop;
            assert_eq!(cmd.enable_held, en, "seq {seq} frame {i}: {f:?}");
            assert_eq!(
                cmd.stop_pressed,
                stop && !stop_before,
                "seq {seq} frame {i}"
            );
            assert_eq!(cmd.enable_released, en_before && !en, "seq {seq} frame {i}");
            assert_eq!(m.stop_latched(), latched, "seq {seq} frame {i}");
            let moving = cmd.jog_mps != [0.0; 3];
            assert_eq!(moving, en && !latched, "seq {seq} frame {i}: {cmd:?}");
            if moving {
                assert!(near(cmd.jog_mps[2], c.z_speed_mps, EPS));
            }
            presses += usize::from(stop && !stop_before);
            stop_edges += usize::from(cmd.stop_pressed);
            releases += usize::from(en_before && !en);
            release_edges += usize::from(cmd.enable_released);
            en_before = en;
            stop_before = stop;
        }
        // Each press and each release fires exactly one edge.
        assert_eq!(presses, stop_edges, "seq {seq}");
        assert_eq!(releases, release_edges, "seq {seq}");
        sequences += 1;
    }
    assert_eq!(sequences, 65_536);
}

#[test]
fn holding_stop_fires_once_and_a_release_sends_one_false() {
    let c = cfg();
    let mut m = PadMapper::new();
    let mut stop = enabled([0.0, 1.0]);
    stop.buttons.insert(PadButton::RightShoulder);
    let fired: Vec<bool> = (0..5)
        .map(|_| m.update(&stop, &c, 0.0, 0.01).stop_pressed)
        .collect();
    assert_eq!(fired, [true, false, false, false, false]);
    // stop let go, enable still held: still latched, no jog
    let cmd = m.update(&enabled([0.0, 1.0]), &c, 0.0, 0.01);
    assert!(cmd.enable_held && !cmd.stop_pressed && cmd.jog_mps == [0.0; 3]);
    // release: one false, then nothing
    let idle = PadState {
        connected: true,
        ..PadState::default()
    };
    let rel: Vec<bool> = (0..3)
        .map(|_| m.update(&idle, &c, 0.0, 0.01).enable_released)
        .collect();
    assert_eq!(rel, [true, false, false]);
    // press enable again: the latch is gone, the jog is back
    let cmd = m.update(&enabled([0.0, 1.0]), &c, 0.0, 0.01);
    assert!(near(cmd.jog_mps[0], -c.jog_speed_mps, EPS), "{cmd:?}");
}

#[test]
fn other_buttons_as_enable_and_stop() {
    let c = GamepadConfig {
        enable_button: PadButton::South,
        stop_button: PadButton::East,
        ..cfg()
    };
    let mut m = PadMapper::new();
    let shoulder = enabled([1.0, 0.0]);
    assert!(!m.update(&shoulder, &c, 0.0, 0.01).enable_held);
    let mut south = shoulder;
    south.buttons = PadButtons::of(&[PadButton::South, PadButton::RightShoulder]);
    let cmd = m.update(&south, &c, 0.0, 0.01);
    assert!(cmd.enable_held && !cmd.stop_pressed);
    south.buttons.insert(PadButton::East);
    assert!(m.update(&south, &c, 0.0, 0.01).stop_pressed);
}

// ------------------------------------------------------ disconnects, NaN, dt

#[test]
fn a_disconnect_while_held_releases_once_and_stops_the_jog() {
    let c = cfg();
    let mut m = PadMapper::new();
    let held = enabled([0.5, 0.5]);
    assert!(m.update(&held, &c, 1.0, 0.01).enable_held);
    let mut gone = held; // the last reading, buttons still "held"
    gone.connected = false;
    let cmds: Vec<PadCommand> = (0..3).map(|_| m.update(&gone, &c, 1.0, 0.01)).collect();
    assert!(cmds[0].enable_released);
    for cmd in &cmds {
        assert!(!cmd.enable_held && !cmd.stop_pressed);
        assert_eq!(cmd.jog_mps, [0.0; 3]);
        assert_eq!(cmd.jog_step_m, [0.0; 3]);
    }
    assert!(!cmds[1].enable_released && !cmds[2].enable_released);
    // back, enable held: enabled again, no release edge
    let back = m.update(&held, &c, 1.0, 0.01);
    assert!(back.enable_held && !back.enable_released && back.jog_mps != [0.0; 3]);
    // a disconnected pad with stop "held" fires no stop
    let mut stop_gone = gone;
    stop_gone.buttons.insert(PadButton::RightShoulder);
    assert!(
        !PadMapper::new()
            .update(&stop_gone, &c, 0.0, 0.01)
            .stop_pressed
    );
}

#[test]
fn non_finite_axes_count_as_zero() {
    let c = cfg();
    let v = c.jog_speed_mps;
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        // x bad, y full up: the full forward jog (ψ = −π/2: +y)
        let cmd = once(&enabled([bad, 1.0]), &c, -FRAC_PI_2);
        assert!(
            near(cmd.jog_mps[0], 0.0, EPS) && near(cmd.jog_mps[1], v, EPS),
            "{cmd:?}"
        );
        let cmd = once(&enabled([bad, bad]), &c, 0.3);
        assert_eq!(cmd.jog_mps, [0.0; 3]);
        let mut pad = enabled([0.0, 0.0]);
        pad.left_trigger = bad;
        pad.right_trigger = bad;
        assert_eq!(once(&pad, &c, 0.3).jog_mps, [0.0; 3]);
        pad.right_trigger = 1.0;
        assert!(near(once(&pad, &c, 0.3).jog_mps[2], c.z_speed_mps, EPS));
        // a bad yaw or dt never turns into a bad command
        let cmd = PadMapper::new().update(&enabled([1.0, 0.3]), &c, bad, bad);
        assert!(cmd
            .jog_mps
            .iter()
            .chain(&cmd.jog_step_m)
            .all(|x| x.is_finite()));
        assert_eq!(cmd.jog_step_m, [0.0; 3]);
    }
}

#[test]
fn the_step_is_the_jog_times_the_frame_capped() {
    let c = cfg();
    let pad = enabled([0.0, 1.0]);
    let cmd = PadMapper::new().update(&pad, &c, 0.0, 0.02);
    for a in 0..3 {
        assert!(near(cmd.jog_step_m[a], cmd.jog_mps[a] * 0.02, EPS));
    }
    let slow = PadMapper::new().update(&pad, &c, 0.0, 5.0);
    assert!(near(slow.jog_step_m[0], -c.jog_speed_mps * MAX_STEP_S, EPS));
    let back = PadMapper::new().update(&pad, &c, 0.0, -1.0);
    assert_eq!(back.jog_step_m, [0.0; 3]);
}

// ------------------------------------------------------ the camera's frame

/// The horizontal unit vectors away from the camera and to the screen's right,
/// from the draw layer's camera itself (its eye and its view matrix).
fn camera_axes(yaw: f64) -> ([f64; 2], [f64; 2]) {
    let cam = Camera {
        target: glam::Vec3::new(0.3, -0.2, -1.0),
        distance: 4.0,
        yaw_rad: yaw as f32,
        pitch_rad: 0.5,
        fov_y_rad: 0.9,
        orthographic: false,
    };
    let look = cam.target - cam.eye();
    let f = glam::Vec2::new(look.x, look.y).normalize();
    let x = cam.world_from_view().x_axis;
    let r = glam::Vec2::new(x.x, x.y).normalize();
    (
        [f64::from(f.x), f64::from(f.y)],
        [f64::from(r.x), f64::from(r.y)],
    )
}

#[test]
fn the_stick_moves_the_target_as_the_camera_sees_it() {
    let c = cfg();
    let v = c.jog_speed_mps;
    let yaws = [0.0, FRAC_PI_2, PI, -FRAC_PI_2, 0.7, -2.3, 5.0, -0.9];
    for yaw in yaws {
        let (fwd, right) = camera_axes(yaw);
        for k in 0..16 {
            let a = k as f64 * PI / 8.0;
            let stick = [a.cos(), a.sin()];
            let cmd = once(&enabled(stick), &c, yaw);
            for axis in 0..2 {
                let want = v * (stick[0] * right[axis] + stick[1] * fwd[axis]);
                assert!(
                    near(cmd.jog_mps[axis], want, 1e-5),
                    "yaw {yaw}, stick {stick:?}: {:?}, want axis {axis} = {want}",
                    cmd.jog_mps
                );
            }
            assert_eq!(cmd.jog_mps[2], 0.0);
            assert!(near(cmd.jog_mps[0].hypot(cmd.jog_mps[1]), v, 1e-12));
        }
        // up on the stick takes the target away from the eye
        let cam_eye = [yaw.cos(), yaw.sin()];
        let up = once(&enabled([0.0, 1.0]), &c, yaw);
        assert!(up.jog_mps[0] * cam_eye[0] + up.jog_mps[1] * cam_eye[1] < -0.99 * v);
        // invert_y turns it round
        let inv = GamepadConfig {
            invert_y: true,
            ..cfg()
        };
        let down = once(&enabled([0.0, 1.0]), &inv, yaw);
        assert!(near(down.jog_mps[0], -up.jog_mps[0], EPS));
        assert!(near(down.jog_mps[1], -up.jog_mps[1], EPS));
    }
}

#[test]
fn the_presets_named() {
    let c = cfg();
    let v = c.jog_speed_mps;
    let jog = |stick, yaw| once(&enabled(stick), &c, yaw).jog_mps;
    // front (ψ = −π/2, the camera on −y): up +y, right +x
    let up = jog([0.0, 1.0], -FRAC_PI_2);
    let right = jog([1.0, 0.0], -FRAC_PI_2);
    assert!(near(up[0], 0.0, EPS) && near(up[1], v, EPS), "{up:?}");
    assert!(
        near(right[0], v, EPS) && near(right[1], 0.0, EPS),
        "{right:?}"
    );
    // side (ψ = 0, the camera on +x): up −x, right +y
    let up = jog([0.0, 1.0], 0.0);
    let right = jog([1.0, 0.0], 0.0);
    assert!(near(up[0], -v, EPS) && near(up[1], 0.0, EPS), "{up:?}");
    assert!(
        near(right[0], 0.0, EPS) && near(right[1], v, EPS),
        "{right:?}"
    );
    // ψ = π (the camera on −x): up +x, right −y
    let up = jog([0.0, 1.0], PI);
    let right = jog([1.0, 0.0], PI);
    assert!(near(up[0], v, EPS) && near(up[1], 0.0, EPS), "{up:?}");
    assert!(
        near(right[0], 0.0, EPS) && near(right[1], -v, EPS),
        "{right:?}"
    );
}

// ---------------------------------------------------- deadzone and triggers

#[test]
fn the_deadzone_edge_inside_outside_and_full() {
    for dz in [0.0, 0.15, 0.5, 0.9] {
        let c = GamepadConfig {
            deadzone: dz,
            ..cfg()
        };
        let v = c.jog_speed_mps;
        for k in 0..8 {
            let a = 0.3 + k as f64 * PI / 4.0;
            let dir = [a.cos(), a.sin()];
            let at = |m: f64| {
                let j = once(&enabled([dir[0] * m, dir[1] * m]), &c, 0.8).jog_mps;
                j[0].hypot(j[1])
            };
            if dz > 0.0 {
                assert_eq!(at(dz - 1e-6), 0.0, "dz {dz}");
                assert_eq!(at(dz * 0.5), 0.0, "dz {dz}");
            }
            let small = at(dz + 1e-6);
            assert!(small > 0.0 && small < 1e-4 * v, "dz {dz}: {small}");
            assert!(near(at(1.0), v, 1e-12), "dz {dz}");
            // continuous and linear in between
            for m in [0.25, 0.5, 0.75, 0.95] {
                if m > dz {
                    assert!(
                        near(at(m), v * (m - dz) / (1.0 - dz), 1e-12),
                        "dz {dz} m {m}"
                    );
                }
            }
            // past full deflection (a square gate's corner): still the full speed
            assert!(near(at(1.3), v, 1e-12));
        }
    }
}

#[test]
fn triggers_raise_lower_and_cancel() {
    let c = cfg();
    let vz = c.z_speed_mps;
    let z = |l: f64, r: f64| {
        let mut pad = enabled([0.0, 0.0]);
        pad.left_trigger = l;
        pad.right_trigger = r;
        once(&pad, &c, 0.0).jog_mps
    };
    assert_eq!(z(0.0, 0.0), [0.0; 3]);
    assert!(near(z(0.0, 1.0)[2], vz, EPS));
    assert!(near(z(1.0, 0.0)[2], -vz, EPS));
    for t in [0.3, 0.7, 1.0] {
        assert_eq!(z(t, t), [0.0; 3], "both at {t}");
    }
    // inside the deadzone: nothing; beyond: rescaled
    assert_eq!(z(0.0, 0.15)[2], 0.0);
    assert!(near(z(0.0, 0.575)[2], vz * 0.5, EPS));
    // triggers and stick together
    let mut pad = enabled([0.0, 1.0]);
    pad.right_trigger = 1.0;
    let j = once(&pad, &c, -FRAC_PI_2).jog_mps;
    assert!(near(j[1], c.jog_speed_mps, EPS) && near(j[2], vz, EPS));
}

// -------------------------------------------------------- the config file

#[test]
fn defaults_and_the_shipped_example() {
    let d = GamepadConfig::default();
    assert_eq!(d.deadzone, 0.15);
    assert_eq!(d.jog_speed_mps, 0.25);
    assert_eq!(d.z_speed_mps, 0.15);
    assert_eq!(d.enable_button, PadButton::LeftShoulder);
    assert_eq!(d.stop_button, PadButton::RightShoulder);
    assert!(!d.invert_y);
    for empty in ["()", "GamepadConfig()", "  ( )\n"] {
        assert_eq!(GamepadConfig::from_ron_str(empty, "e.ron").expect(empty), d);
    }
    let shipped =
        GamepadConfig::load(&common::repo_path("assets/gamepad.ron")).expect("assets/gamepad.ron");
    assert_eq!(shipped, d);
    let some = GamepadConfig::from_ron_str(
        "(deadzone: 0.3, enable_button: South, stop_button: East, invert_y: true)",
        "s.ron",
    )
    .expect("some fields");
    assert_eq!(
        (some.deadzone, some.enable_button, some.stop_button),
        (0.3, PadButton::South, PadButton::East)
    );
    assert!(some.invert_y && some.jog_speed_mps == 0.25);
    some.validate("s.ron").expect("valid");
}

#[test]
fn an_unknown_field_is_refused_at_its_line_and_column() {
    let text = "(\n    deadzone: 0.2,\n    jog_speed: 0.3,\n)\n";
    let e = GamepadConfig::from_ron_str(text, "pad.ron").expect_err("unknown field");
    match &e {
        LoadError::Syntax {
            file, line, col, ..
        } => {
            assert_eq!(file, "pad.ron");
            assert_eq!(*line, 3, "{e}");
            assert!((5..=15).contains(col), "{e}");
        }
        other => panic!("not a syntax error: {other}"),
    }
    let msg = e.to_string();
    assert!(msg.starts_with("pad.ron:3:"), "{msg}");
    assert!(msg.contains("jog_speed"), "{msg}");
    // an unknown button is refused too
    let e = GamepadConfig::from_ron_str("(enable_button: Turbo)", "b.ron").expect_err("button");
    assert!(e.to_string().starts_with("b.ron:1:"), "{e}");
}

#[test]
fn out_of_range_values_name_field_value_and_rule() {
    let text = "(\n  jog_speed_mps: 0.3,\n  deadzone: 0.95,\n)";
    let e = GamepadConfig::from_ron_str(text, "pad.ron").expect_err("deadzone 0.95");
    let msg = e.to_string();
    match &e {
        LoadError::Invalid {
            kind,
            origin,
            field,
            value,
            rule,
        } => {
            assert_eq!(*kind, FileKind::Gamepad, "{msg}");
            assert_eq!(
                *origin,
                Origin::Place {
                    file: "pad.ron".into(),
                    line: 3,
                    col: 13
                },
                "{msg}"
            );
            assert_eq!(field, "deadzone");
            assert_eq!(value, "0.95");
            assert!(rule.contains("from 0 to 0.9"), "{rule}");
        }
        other => panic!("not a range error: {other}"),
    }
    assert!(
        msg.starts_with("pad.ron:3:13: `deadzone` = 0.95: must be"),
        "{msg}"
    );
    for (text, field) in [
        ("(deadzone: -0.1)", "deadzone"),
        ("(deadzone: NaN)", "deadzone"),
        ("(jog_speed_mps: 0.0)", "jog_speed_mps"),
        ("(jog_speed_mps: 3.0)", "jog_speed_mps"),
        ("(z_speed_mps: inf)", "z_speed_mps"),
        ("(z_speed_mps: -0.1)", "z_speed_mps"),
    ] {
        let e = GamepadConfig::from_ron_str(text, "x.ron").expect_err(text);
        let msg = e.to_string();
        assert!(msg.contains(&format!("`{field}` = ")), "{text}: {msg}");
        assert!(msg.contains("must be a finite number"), "{text}: {msg}");
    }
    // one button cannot be both
    let e = GamepadConfig::from_ron_str("(enable_button: South, stop_button: South)", "x.ron")
        .expect_err("same button");
    assert!(e.to_string().contains("`stop_button` = South"), "{e}");
    // the edges themselves are allowed
    for ok in ["(deadzone: 0.0)", "(deadzone: 0.9)", "(jog_speed_mps: 2.0)"] {
        GamepadConfig::from_ron_str(ok, "x.ron").expect(ok);
    }
}

#[test]
fn files_on_disk_missing_and_present() {
    let dir = common::temp_dir();
    let p = dir.path().join("pad.ron");
    let e = GamepadConfig::load(&p).expect_err("missing");
    assert!(matches!(e, LoadError::Io { .. }), "{e}");
    assert!(e.to_string().contains("pad.ron: cannot read"), "{e}");
    std::fs::write(&p, "(deadzone: 2.0)").expect("write");
    let e = GamepadConfig::load(&p).expect_err("range");
    assert!(
        e.to_string().contains("pad.ron:1:12: `deadzone` = 2:"),
        "{e}"
    );
    std::fs::write(&p, "(z_speed_mps: 0.5)").expect("write");
    assert_eq!(GamepadConfig::load(&p).expect("loads").z_speed_mps, 0.5);
}
