//! The viewer's panels, driven through egui_kittest: widgets change the model,
//! and wgpu snapshots (on lavapipe) of the panels match the committed ones
//! (`UPDATE_SNAPSHOTS=1 cargo test --test viewer viewer_panels::` regenerates them).

use acroboter::apps::viewer::ViewerModel;
use acroboter::inputs::Duration;
use acroboter::inputs::Scene;
use acroboter::planning::Model;
use acroboter::plant::PlantKind;
use acroboter::plant::ProgramSchedule;
use acroboter::plant::{EventKind, Session};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;

use crate::common;
use common::{session_config, temp_dir, DEMO_PATH};

/// A viewer on a double plan and plant, fans on, 3D view off.
fn model() -> ViewerModel {
    let cfg = session_config(Model::Double, PlantKind::Double, true, 200.0);
    let session = Session::new(Scene::prototype(), [0.6, 0.6, -0.82], cfg)
        .expect("a session at the start point");
    let mut m = ViewerModel::new(session);
    m.view.set_show_3d(false);
    m
}

#[test]
fn pause_button_pauses_and_step_advances_10_ms() {
    let mut h = Harness::new_ui_state(|ui, m: &mut ViewerModel| m.toolbar_ui(ui), model());
    h.run();
    assert!(!h.state().ctx.paused);
    h.get_by_label("Pause").click();
    h.run();
    assert!(h.state().ctx.paused, "the Pause button did not pause");
    let t0 = h.state().ctx.session.time_s();
    h.get_by_label("Step").click();
    h.run();
    let dt = h.state().ctx.session.time_s() - t0;
    assert!((dt - 0.01).abs() < 1e-9, "Step advanced {dt} s");
    h.get_by_label("Run").click();
    h.run();
    assert!(!h.state().ctx.paused, "the Run button did not resume");
}

#[test]
fn stabiliser_gust_and_fan_failure_reach_the_session() {
    let mut h = Harness::new_ui_state(|ui, m: &mut ViewerModel| m.controls_ui(ui), model());
    h.run();
    h.get_by_label("fan stabiliser").click();
    h.run();
    assert!(
        !h.state().ctx.session.config().stabilise,
        "the checkbox did not switch the stabiliser off"
    );
    h.get_by_label("Gust").click();
    h.run();
    h.get_by_label("3").click();
    h.run();
    let s = &h.state().ctx.session;
    assert_eq!(s.failed_fans(), vec![2], "fan 3's box did not fail fan 3");
    let kinds: Vec<&EventKind> = s.events().iter().map(|e| &e.kind).collect();
    assert!(
        kinds.contains(&&EventKind::Stabilise { on: false }),
        "events: {kinds:?}"
    );
    assert!(
        kinds
            .iter()
            .any(|k| matches!(k, EventKind::Gust { force_n, .. } if force_n[0] == 6.0)),
        "events: {kinds:?}"
    );
}

#[test]
fn keyboard_jog_previews_and_enter_executes() {
    let mut h = Harness::builder()
        .with_size([1280.0, 800.0])
        .build_ui_state(|ui, m: &mut ViewerModel| m.ui(ui), model());
    h.run_steps(2);
    let before = h.state().ctx.target_m;
    h.key_press(egui::Key::PageUp);
    h.run_steps(2);
    let m = h.state();
    assert!(
        (m.ctx.target_m[2] - before[2] - m.ctx.jog_step_m).abs() < 1e-12,
        "Page Up moved the target from {before:?} to {:?}",
        m.ctx.target_m
    );
    assert!(
        m.ctx.preview.is_some(),
        "no preview after a jog: {:?}",
        m.ctx.preview_error
    );
    h.key_press(egui::Key::Enter);
    h.run_steps(2);
    let m = h.state();
    assert_eq!(m.moves_executed(), 1, "Enter did not execute the move");
    assert!(
        m.ctx.session.moves()[0].jog,
        "the executed move is not marked as a jog"
    );
    assert!(m.ctx.preview.is_none());
}

#[test]
fn an_invalid_parameter_is_refused_with_its_field() {
    let mut m = model();
    m.ctx.scene_edit.su.mass_kg = -1.0;
    let err = m
        .ctx
        .session
        .set_scene(m.ctx.scene_edit.clone())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("su.mass_kg"),
        "error does not name the field: {err}"
    );
    assert!(
        m.ctx.session.scene().su.mass_kg > 0.0,
        "the bad value reached the session"
    );
}

#[test]
fn panels_snapshot() {
    let mut m = model();
    m.ctx.session.advance(0.3);
    m.ctx
        .session
        .execute("A", [0.9, 0.7, -0.8], Duration::Auto, false)
        .unwrap();
    m.ctx.session.advance(1.0);
    let mut h = Harness::builder()
        .with_size([560.0, 720.0])
        .wgpu()
        .build_ui_state(
            |ui, m: &mut ViewerModel| {
                ui.columns(2, |c| {
                    m.controls_ui(&mut c[0]);
                    m.status_ui(&mut c[1]);
                });
            },
            m,
        );
    h.run();
    h.snapshot("panels");
}

#[test]
fn a_recording_saved_from_the_viewer_loads_back_as_the_same_program() {
    let mut m = model();
    m.ctx.session.advance(0.2);
    m.ctx.target_m = [0.9, 0.6, -0.8];
    m.execute_target(false);
    m.tick(0.05);
    m.gust();
    m.jog([0.0, 0.1, 0.0]);
    m.execute_target(true);
    m.tick(0.05);
    let dir = temp_dir();
    let path = dir.path().join("rec.ron");
    assert_eq!(m.save_recording(&path).unwrap(), 2);
    m.load_program(&path).unwrap();
    let loaded = m.editor.program().cloned().unwrap();
    let recorded = acroboter::inputs::MoveProgram::from_session(&m.ctx.session);
    assert_eq!(loaded, recorded.clone().starting_at_first_action());
    // The recording starts at the first action: the 0.2 s of rest before it are cut.
    assert_eq!(loaded.moves[0].at_s, Some(0.0));
    let shift = recorded.moves[0].at_s.unwrap();
    assert!(shift >= 0.2 - 1e-9, "{shift}");
    for (a, b) in loaded.moves.iter().zip(&recorded.moves) {
        assert!((a.at_s.unwrap() - (b.at_s.unwrap() - shift)).abs() < 1e-12);
    }
    for (a, b) in loaded.disturbances.iter().zip(&recorded.disturbances) {
        assert!((a.at_s() - (b.at_s() - shift)).abs() < 1e-12);
    }
    assert!((loaded.end_s.unwrap() - (recorded.end_s.unwrap() - shift)).abs() < 1e-12);
    assert!(loaded.moves[1].jog, "the jog was not recorded as one");
}

/// The demo program on the double plant, replayed to its end (at most 5000
/// frames of `frame_s(frame)` seconds each); the model and the frames taken.
fn replayed_demo(frame_s: impl Fn(usize) -> f64) -> (ViewerModel, usize) {
    let mut m = model();
    m.load_program(std::path::Path::new(DEMO_PATH))
        .expect("the demo loads");
    m.editor.program_mut().expect("a program is loaded").plant = Some(PlantKind::Double);
    m.start_replay().expect("the replay starts");
    let mut frames = 0;
    while !m.replay_done() && frames < 5000 {
        m.tick(frame_s(frames));
        frames += 1;
    }
    (m, frames)
}

#[test]
fn a_program_replayed_in_the_viewer_matches_the_headless_run() {
    // Uneven frame times, as a window gives them.
    let (m, frames) = replayed_demo(|frame| 0.030 + (frame % 3) as f64 * 0.011);
    assert!(
        m.replay_done(),
        "the replay did not finish in {frames} frames"
    );
    let p = m.editor.program().cloned().unwrap();
    let mut headless = p.start_session(Scene::prototype(), None).unwrap();
    let schedule = p.replay_into(&mut headless).unwrap();
    let (a, b) = (m.ctx.session.history(), headless.history());
    let n = b.iter().filter(|s| s.t_s <= schedule.end_s).count();
    assert!(
        n > 100 && a.len() >= n,
        "viewer {} samples, headless {n}",
        a.len()
    );
    for (x, y) in a.iter().zip(b.iter()).take(n) {
        assert_eq!(
            format!("{x:?}"),
            format!("{y:?}"),
            "viewer and headless differ at t = {} s",
            x.t_s
        );
    }
    assert_eq!(m.ctx.session.moves().len(), p.moves.len());
}

#[test]
fn ctrl_drag_on_the_su_pulls_it_with_a_spring_and_release_lets_go() {
    ctrl_drag_pulls(1.0);
}

#[test]
fn ctrl_drag_picks_the_su_on_a_high_dpi_screen_too() {
    ctrl_drag_pulls(2.0);
}

/// Ctrl+drag from the SU's projected position (window points) at `ppp` pixels per point.
fn ctrl_drag_pulls(ppp: f32) {
    use acroboter::apps::viewer::Drag;
    let mut h = Harness::builder()
        .with_size([1280.0, 800.0])
        .with_pixels_per_point(ppp)
        .build_ui_state(|ui, m: &mut ViewerModel| m.ui(ui), model());
    // Let the panels settle (egui sizes them from the previous frames).
    h.run_steps(8);
    let su = h.state().ctx.session.state().su_m;
    let p = h.state().view.to_window_pt(su).expect("the SU is in view");
    let ctrl = egui::Modifiers::CTRL;
    // Ctrl held down through the press and the drag.
    h.event(egui::Event::ModifiersChanged(ctrl));
    h.event(egui::Event::PointerMoved(p));
    h.event(egui::Event::PointerButton {
        pos: p,
        button: egui::PointerButton::Primary,
        pressed: true,
        modifiers: ctrl,
    });
    h.run_steps(1);
    for k in 1..=10 {
        h.event(egui::Event::PointerMoved(
            p + egui::vec2(8.0 * k as f32, 0.0),
        ));
        h.run_steps(1);
    }
    assert!(
        matches!(h.state().view.drag(), Drag::Pull { .. }),
        "drag is {:?}",
        h.state().view.drag()
    );
    let f = h.state().ctx.session.force_n();
    assert!(f[0].hypot(f[1]) > 0.5, "the pull's force is only {f:?} N");
    let q = p + egui::vec2(80.0, 0.0);
    h.event(egui::Event::PointerButton {
        pos: q,
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: ctrl,
    });
    h.event(egui::Event::ModifiersChanged(egui::Modifiers::default()));
    h.run_steps(2);
    assert_eq!(
        h.state().ctx.session.force_n(),
        [0.0; 3],
        "the force stayed after the release"
    );
    let pulls = h
        .state()
        .ctx
        .session
        .events()
        .iter()
        .filter(|e| matches!(e.kind, EventKind::Force { .. }))
        .count();
    assert!(
        pulls >= 2,
        "the pull was not recorded ({pulls} force events)"
    );
    assert_eq!(h.state().moves_executed(), 0, "a pull executed a move");
    assert_eq!(h.state().view.pixels_per_point(), ppp);
}

#[test]
fn a_gamepad_jogs_the_target_relative_to_the_camera_and_letting_go_carries_the_move_out() {
    use acroboter::apps::gamepad::{stick_to_world, PadButtons, PadMapper, PadState};
    use acroboter::inputs::{GamepadConfig, PadButton};
    let cfg = GamepadConfig::default();
    for yaw in [0.0f64, 1.3, -2.2] {
        let mut m = model();
        m.view.camera_mut().yaw_rad = yaw as f32;
        let t0 = m.ctx.target_m;
        let mut mapper = PadMapper::new();
        let held = PadState {
            connected: true,
            left_stick: [0.0, 1.0],
            left_trigger: 0.0,
            right_trigger: 0.0,
            buttons: PadButtons::of(&[PadButton::LeftShoulder]),
        };
        // Half a second of full stick at 20 frames/s, enable held.
        for _ in 0..10 {
            let cmd = mapper.update(&held, &cfg, m.view.camera().yaw_rad as f64, 0.05);
            m.apply_pad(&cmd);
        }
        let want = stick_to_world([0.0, 1.0], m.view.camera().yaw_rad as f64);
        let moved = [m.ctx.target_m[0] - t0[0], m.ctx.target_m[1] - t0[1]];
        for k in 0..2 {
            let expect = want[k] * cfg.jog_speed_mps * 0.5;
            assert!(
                (moved[k] - expect).abs() < 1e-9,
                "yaw {yaw}: moved {moved:?}, expected {expect} on axis {k}"
            );
        }
        assert!(m.ctx.preview.is_some(), "no preview while jogging");
        assert_eq!(m.moves_executed(), 0, "moved before the stick was let go");
        // Let go: the move is carried out once.
        let released = PadState {
            left_stick: [0.0, 0.0],
            ..held
        };
        for _ in 0..3 {
            let cmd = mapper.update(&released, &cfg, m.view.camera().yaw_rad as f64, 0.05);
            m.apply_pad(&cmd);
        }
        assert_eq!(m.moves_executed(), 1, "yaw {yaw}");
        // The stop button (not live) pauses.
        let stop = PadState {
            buttons: PadButtons::of(&[PadButton::LeftShoulder, PadButton::RightShoulder]),
            ..released
        };
        let cmd = mapper.update(&stop, &cfg, m.view.camera().yaw_rad as f64, 0.05);
        assert!(cmd.stop_pressed);
        m.apply_pad(&cmd);
        assert!(m.ctx.paused, "the stop button did not pause");
    }
}

#[test]
fn a_click_in_a_plot_moves_the_timeline_cursor_and_a_legend_name_hides_its_curve() {
    let mut m = model();
    m.ctx.session.advance(4.0);
    // One plot over the strip: the SU's.
    m.plots.maximised = Some(0);
    let mut h = Harness::builder()
        .with_size([900.0, 320.0])
        .build_ui_state(|ui, m: &mut ViewerModel| m.plots_ui(ui), m);
    h.run_steps(2);
    assert_eq!(h.state().ctx.scrub_t_s, None);
    // The legend is outside the data, one clickable name per curve.
    h.get_by_label("— y desired").click();
    h.run_steps(2);
    assert_eq!(h.state().plots.hidden[0], 1 << 3, "y desired not hidden");
    h.get_by_label("— y desired").click();
    h.run_steps(2);
    assert_eq!(h.state().plots.hidden[0], 0, "y desired not shown again");
    // A click in the plot: the timeline's cursor goes to that time, paused.
    let at = egui::pos2(450.0, 200.0);
    h.hover_at(at);
    h.run();
    for pressed in [true, false] {
        h.event(egui::Event::PointerButton {
            pos: at,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
        h.run();
    }
    h.run_steps(2);
    let t = h
        .state()
        .ctx
        .scrub_t_s
        .expect("the click did not move the cursor");
    assert!((0.5..3.9).contains(&t), "the cursor went to {t} s of 4 s");
    assert!(h.state().ctx.paused);
    // The maximise button goes back to the grid.
    h.get_by_label("grid").click();
    h.run();
    assert_eq!(h.state().plots.maximised, None);
}

#[test]
fn the_program_editor_adds_duplicates_reorders_deletes_and_badges_each_move() {
    let mut m = model();
    m.load_program(std::path::Path::new(DEMO_PATH)).unwrap();
    m.editor.program_mut().unwrap().plant = Some(PlantKind::Double);
    let n0 = m.editor.program().unwrap().moves.len();
    assert!(n0 >= 2);
    let first = m.editor.program().unwrap().moves[0].name.clone();
    let second = m.editor.program().unwrap().moves[1].name.clone();
    let mut h = Harness::builder()
        .with_size([1000.0, 700.0])
        .build_ui_state(|ui, m: &mut ViewerModel| m.program_editor_ui(ui), m);
    h.run_steps(2);
    // Badges: every move of the demo is planned and feasible.
    h.state_mut().update_program_checks();
    let checks = h.state().editor.checks().checks.clone();
    assert_eq!(checks.len(), n0);
    assert!(checks.iter().all(|c| c.feasible()), "{checks:?}");
    h.run_steps(2);
    assert_eq!(
        h.get_all_by_label_contains("ok ").count(),
        n0,
        "one ok badge per move"
    );
    // Reorder: the first move's "down" swaps it with the second.
    h.get_all_by_label("down").next().unwrap().click();
    h.run_steps(2);
    let names: Vec<String> = h
        .state()
        .editor
        .program()
        .unwrap()
        .moves
        .iter()
        .map(|m| m.name.clone())
        .collect();
    assert_eq!(
        (names[0].as_str(), names[1].as_str()),
        (second.as_str(), first.as_str())
    );
    // Duplicate the (new) first, then delete the copy.
    h.get_all_by_label("copy").next().unwrap().click();
    h.run_steps(2);
    let p = h.state().editor.program().cloned().unwrap();
    assert_eq!(p.moves.len(), n0 + 1);
    assert_eq!(p.moves[1].target_m, p.moves[0].target_m);
    assert!(p.moves[1].name.ends_with("(copy)"));
    h.get_all_by_label("delete").nth(1).unwrap().click();
    h.run_steps(2);
    assert_eq!(h.state().editor.program().unwrap().moves.len(), n0);
    // Add a move at the gizmo: out of reach, so its badge says it fails.
    h.state_mut().ctx.target_m = [40.0, 0.5, -0.8];
    h.get_by_label("Add move").click();
    h.run_steps(2);
    assert_eq!(h.state().editor.program().unwrap().moves.len(), n0 + 1);
    h.state_mut().update_program_checks();
    let last = h.state().editor.checks().checks.last().cloned().unwrap();
    assert!(
        !last.feasible(),
        "a move out of the room is feasible: {last:?}"
    );
    h.run_steps(2);
    assert_eq!(h.get_all_by_label("fails").count(), 1);
    // A fixed duration instead of auto.
    h.get_all_by_label("auto").next().unwrap().click();
    h.run_steps(2);
    assert_eq!(
        h.state().editor.program().unwrap().moves[0].duration,
        Duration::Seconds(3.0)
    );
    // Disturbances in their own list: add a gust and a fan failure, delete the gust.
    let nd = h.state().editor.program().unwrap().disturbances.len();
    h.get_by_label("Add gust").click();
    h.run_steps(2);
    h.get_by_label("Add fan failure").click();
    h.run_steps(2);
    let d = h.state().editor.program().unwrap().disturbances.clone();
    assert_eq!(d.len(), nd + 2);
    assert!(matches!(
        d[nd],
        acroboter::inputs::ProgramDisturbance::Gust { .. }
    ));
    assert!(matches!(
        d[nd + 1],
        acroboter::inputs::ProgramDisturbance::Fan {
            fan: 1,
            failed: true,
            ..
        }
    ));
    h.state_mut().update_program_checks();
    h.run_steps(2);
    h.snapshot("program_editor");
}

#[test]
fn a_click_on_a_moves_number_jumps_the_timeline_to_it() {
    // Not replayed yet: the cursor stays, the panel says when the move starts.
    let mut idle = model();
    idle.load_program(std::path::Path::new(DEMO_PATH)).unwrap();
    idle.update_program_checks();
    idle.jump_to_move(1);
    assert_eq!(idle.ctx.scrub_t_s, None);
    let said = idle.editor.file().status.clone().unwrap_or_default();
    assert!(
        said.contains("move 2 has not been carried out") && said.contains("starts at"),
        "{said}"
    );
    let (m, _) = replayed_demo(|_| 0.05);
    let starts: Vec<f64> = m.ctx.session.moves().iter().map(|r| r.t0_s).collect();
    assert!(starts.len() >= 2);
    let mut h = Harness::builder()
        .with_size([400.0, 700.0])
        .build_ui_state(|ui, m: &mut ViewerModel| m.program_ui(ui), m);
    h.run_steps(2);
    h.get_by_label("2").click();
    h.run_steps(2);
    assert_eq!(h.state().ctx.scrub_t_s, Some(starts[1]));
    assert!(h.state().ctx.paused);
    h.get_by_label("1").click();
    h.run_steps(2);
    assert_eq!(h.state().ctx.scrub_t_s, Some(starts[0]));
}
