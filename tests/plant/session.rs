//! The live session: moves switched in from wherever the SU is, and replay.

use acroboter::inputs::Duration;
use acroboter::inputs::Scene;
use acroboter::planning::Model;
use acroboter::plant::PlantKind;
use acroboter::plant::{Session, SessionConfig, WarningKind};

use crate::common;

/// `model` plans on `plant`, fans off, at 500 Hz.
fn config(model: Model, plant: PlantKind) -> SessionConfig {
    common::session_config(model, plant, false, 500.0)
}

const START: [f64; 3] = [0.0, 0.0, -0.82];

#[test]
fn a_move_on_the_matching_reference_plant_reaches_its_target_exactly() {
    let mut s = Session::new(
        Scene::prototype(),
        START,
        config(Model::Double, PlantKind::Double),
    )
    .unwrap();
    s.advance(0.2);
    let target = [0.3, 0.2, -0.75];
    let plan = s.execute("A", target, Duration::Auto, false).unwrap();
    assert!(plan.feasible(), "violations: {:?}", plan.violations);
    let end = s.active().end_s();
    s.advance(end - s.time_s() + 0.5);
    let st = s.state();
    let d = ((st.su_m[0] - target[0]).powi(2)
        + (st.su_m[1] - target[1]).powi(2)
        + (st.su_m[2] - target[2]).powi(2))
    .sqrt();
    assert!(d < 1e-6, "SU {:?} is {d} m from the target", st.su_m);
    let m = &s.moves()[0];
    assert!(m.max_err_m < 1e-6, "max tracking error {} m", m.max_err_m);
    assert!(!s.moving());
}

#[test]
fn replanning_mid_move_keeps_the_desired_motion_continuous() {
    let mut s = Session::new(
        Scene::prototype(),
        START,
        config(Model::Double, PlantKind::Double),
    )
    .unwrap();
    s.execute("A", [0.4, 0.0, -0.82], Duration::Seconds(3.0), false)
        .unwrap();
    s.advance(1.2);
    assert!(s.moving());
    let before = s.active().clone();
    let t = s.time_s();
    let old = before.plan.path.eval(before.plan_time_s(t));
    s.execute("B", [0.1, 0.3, -0.8], Duration::Auto, false)
        .unwrap();
    let new = s.active().plan.path.eval(0.0);
    for axis in 0..3 {
        for order in 0..=6 {
            let (a, b) = (old[axis][order], new[axis][order]);
            assert!(
                (a - b).abs() < 1e-9 * (1.0 + a.abs()),
                "axis {axis} derivative {order}: {a} before the switch, {b} after"
            );
        }
    }
    s.advance(s.active().end_s() - s.time_s() + 0.3);
    let e = s.moves()[1].max_err_m;
    assert!(
        e < 1e-6,
        "the double plant left its plan by {e} m across the switch"
    );
}

#[test]
fn replaying_the_event_log_is_bit_identical() {
    let cfg = SessionConfig {
        stabilise: true,
        ..config(Model::Spatial, PlantKind::Rapier)
    };
    let mut a = Session::new(Scene::prototype(), START, cfg.clone()).unwrap();
    a.advance(0.1);
    a.execute("A", [0.3, 0.1, -0.8], Duration::Auto, false)
        .unwrap();
    a.advance(0.7);
    a.gust([4.0, 0.0, 0.0], 0.2);
    a.advance(0.3);
    a.set_force([0.0, 2.0, 0.0]);
    a.advance(0.25);
    a.set_force([0.0; 3]);
    a.execute("B", [0.0, 0.2, -0.8], Duration::Auto, true)
        .unwrap();
    a.set_fan_failed(2, true).unwrap();
    a.advance(1.5);
    let until = a.time_s();

    let mut b = Session::new(Scene::prototype(), START, cfg).unwrap();
    b.replay_events(a.events(), until).unwrap();
    common::assert_same_history(&a, &b);
    assert_eq!(a.events(), b.events());
}

#[test]
fn an_unreachable_target_is_a_plan_with_violations_not_a_panic() {
    let mut s = Session::new(
        Scene::prototype(),
        START,
        config(Model::Spatial, PlantKind::Double),
    )
    .unwrap();
    // Outside the room: refused, naming the coordinate and the room.
    let e = s
        .execute("far", [50.0, 0.0, -0.8], Duration::Auto, false)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("target_m[0]") && e.contains("50") && e.contains("outside the room"),
        "{e}"
    );
    // In the room but out of the crawler's reach (past the last anchor,
    // x = 3.6 m, in a room to 3.9 m) or too low for the cable: a plan with
    // violations.
    let plan = s
        .execute("far", [3.85, 4.45, -2.4], Duration::Auto, false)
        .unwrap();
    assert!(
        !plan.feasible(),
        "a target out of reach was called feasible"
    );
    assert!(
        s.warnings()
            .iter()
            .any(|w| w.kind == WarningKind::Feasibility),
        "warnings: {:?}",
        s.warnings()
    );
    assert!(s
        .execute("nan", [f64::NAN, 0.0, 0.0], Duration::Auto, false)
        .is_err());
    s.advance(0.5);
}

#[test]
fn a_new_move_continues_the_crawler_from_where_the_last_one_left_it() {
    let mut s = Session::new(
        Scene::prototype(),
        START,
        config(Model::Spatial, PlantKind::Double),
    )
    .unwrap();
    let mut switches = 0;
    for target in [[0.9, 0.4, -0.85], [1.5, 1.3, -0.9], [0.6, 1.9, -0.8]] {
        let old = s.active().clone();
        let t = s.time_s();
        s.execute("leg", target, Duration::Auto, false).unwrap();
        let new = s.active().clone();
        let phase = old.plan.gait.phase_at(old.plan_time_s(t));
        if !phase.is_rotation() {
            let p = new.plan.gait.phase_at(0.0);
            let q_old = phase.bar(old.plan_time_s(t))[0];
            let q_new = p.bar(0.0)[0];
            // The same bar on the same two anchors (gripped at either end: a
            // swap at rest is allowed), so the bar's midpoint and line agree.
            let d = s.scene().grid.spacing_m;
            let mid = |a: (u32, u32), q: f64| {
                [
                    a.0 as f64 * d + 0.5 * d * q.cos(),
                    a.1 as f64 * d + 0.5 * d * q.sin(),
                ]
            };
            let (m_old, m_new) = (mid(phase.anchor, q_old), mid(p.anchor, q_new));
            let off = (m_old[0] - m_new[0]).hypot(m_old[1] - m_new[1]);
            assert!(
                off < 1e-9,
                "the bar jumps at t = {t} s: {:?} at {q_old} rad → {:?} at {q_new} rad",
                phase.anchor,
                p.anchor
            );
            let turn = (q_new - q_old).rem_euclid(std::f64::consts::PI);
            assert!(
                turn.min(std::f64::consts::PI - turn) < 1e-9,
                "bar line turns by {turn} rad"
            );
            switches += 1;
        }
        assert!(
            new.plan.feasible(),
            "leg to {target:?}: {:?}",
            new.plan.violations
        );
        s.advance(new.end_s() - s.time_s() + 0.2);
    }
    assert!(
        switches >= 2,
        "only {switches} switches from a holding crawler were checked"
    );
}

#[test]
fn replanning_while_the_bar_turns_finishes_the_turn_without_a_jump() {
    let mut s = Session::new(
        Scene::prototype(),
        START,
        config(Model::Spatial, PlantKind::Double),
    )
    .unwrap();
    s.execute("far", [1.8, 1.2, -0.85], Duration::Auto, false)
        .unwrap();
    let mut turning = 0;
    let mut checked = 0;
    let mut continued = 0;
    // Replan every 0.25 s towards a target that wanders, as a dragging hand does.
    for i in 0..40 {
        s.advance(0.25);
        let old = s.active().clone();
        let t = s.time_s();
        let tau = old.plan_time_s(t);
        let phase = old.plan.gait.phase_at(tau).clone();
        let q_old = phase.bar(tau);
        let target = [1.8 - 0.02 * i as f64, 1.2 + 0.03 * i as f64, -0.85];
        s.execute("drag", target, Duration::Auto, false).unwrap();
        let new = s.active().clone();
        let p = new.plan.gait.phase_at(0.0);
        let q_new = p.bar(0.0);
        let warned = s
            .warnings()
            .iter()
            .any(|w| w.kind == WarningKind::Crawler && (w.t_s - t).abs() < 1e-9);
        let same_bar_swap = p.anchor != phase.anchor && {
            let d = s.scene().grid.spacing_m;
            let mid = |a: (u32, u32), q: f64| {
                [
                    a.0 as f64 * d + 0.5 * d * q.cos(),
                    a.1 as f64 * d + 0.5 * d * q.sin(),
                ]
            };
            let (a, b) = (mid(phase.anchor, q_old[0]), mid(p.anchor, q_new[0]));
            (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-9 && q_old[1] == 0.0 && q_new[1] == 0.0
        };
        let continuous = same_bar_swap
            || (p.anchor == phase.anchor && (0..3).all(|d| (q_new[d] - q_old[d]).abs() < 1e-9));
        // Every switch carries the crawler on, or says it cannot.
        assert!(
            continuous != warned,
            "t = {t} s: continuous {continuous}, warned {warned}: {:?} {q_old:?} → {:?} {q_new:?}",
            phase.anchor,
            p.anchor
        );
        if continuous {
            continued += 1;
        }
        checked += 1;
        if phase.is_rotation() && tau < phase.t1_s && continuous {
            turning += 1;
        }
    }
    assert!(
        turning >= 10 && continued >= 36,
        "of {checked} switches, {continued} carried the crawler on and {turning} of those mid-turn"
    );
}
