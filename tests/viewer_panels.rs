//! The viewer's panels, driven through egui_kittest: widgets change the model,
//! and wgpu snapshots (on lavapipe) of the panels match the committed ones
//! (`UPDATE_SNAPSHOTS=1 cargo test --test viewer_panels` regenerates them).

use acroboter::inverse::Model;
use acroboter::moves::Duration;
use acroboter::scene::Scene;
use acroboter::session::{EventKind, Session, SessionConfig};
use acroboter::sim::PlantKind;
use acroboter::viewer::ViewerModel;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;

fn model() -> ViewerModel {
    let cfg = SessionConfig {
        model: Model::Double,
        plant: PlantKind::Double,
        stabilise: true,
        smoothness: None,
        rate_hz: Some(200.0),
    };
    let mut m = ViewerModel::new(Session::new(Scene::prototype(), [0.6, 0.6, -0.82], cfg).unwrap());
    m.show_3d = false;
    m
}

#[test]
fn pause_button_pauses_and_step_advances_10_ms() {
    let mut h = Harness::new_ui_state(|ui, m: &mut ViewerModel| m.toolbar_ui(ui), model());
    h.run();
    assert!(!h.state().paused);
    h.get_by_label("Pause").click();
    h.run();
    assert!(h.state().paused, "the Pause button did not pause");
    let t0 = h.state().session.time_s();
    h.get_by_label("Step").click();
    h.run();
    let dt = h.state().session.time_s() - t0;
    assert!((dt - 0.01).abs() < 1e-9, "Step advanced {dt} s");
    h.get_by_label("Run").click();
    h.run();
    assert!(!h.state().paused, "the Run button did not resume");
}

#[test]
fn stabiliser_gust_and_fan_failure_reach_the_session() {
    let mut h = Harness::new_ui_state(|ui, m: &mut ViewerModel| m.controls_ui(ui), model());
    h.run();
    h.get_by_label("fan stabiliser").click();
    h.run();
    assert!(
        !h.state().session.config().stabilise,
        "the checkbox did not switch the stabiliser off"
    );
    h.get_by_label("Gust").click();
    h.run();
    h.get_by_label("3").click();
    h.run();
    let s = &h.state().session;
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
    let before = h.state().target_m;
    h.key_press(egui::Key::PageUp);
    h.run_steps(2);
    let m = h.state();
    assert!(
        (m.target_m[2] - before[2] - m.jog_step_m).abs() < 1e-12,
        "Page Up moved the target from {before:?} to {:?}",
        m.target_m
    );
    assert!(
        m.preview.is_some(),
        "no preview after a jog: {:?}",
        m.preview_error
    );
    h.key_press(egui::Key::Enter);
    h.run_steps(2);
    let m = h.state();
    assert_eq!(m.moves_executed(), 1, "Enter did not execute the move");
    assert!(
        m.session.moves()[0].jog,
        "the executed move is not marked as a jog"
    );
    assert!(m.preview.is_none());
}

#[test]
fn an_invalid_parameter_is_refused_with_its_field() {
    let mut m = model();
    m.scene_edit.su.mass_kg = -1.0;
    let err = m
        .session
        .set_scene(m.scene_edit.clone())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("su.mass_kg"),
        "error does not name the field: {err}"
    );
    assert!(
        m.session.scene().su.mass_kg > 0.0,
        "the bad value reached the session"
    );
}

#[test]
fn panels_snapshot() {
    let mut m = model();
    m.session.advance(0.3);
    m.session
        .execute("A", [0.9, 0.7, -0.8], Duration::Auto, false)
        .unwrap();
    m.session.advance(1.0);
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
