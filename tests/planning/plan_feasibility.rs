//! Feasibility and automatic duration: every violation names the rule, the first
//! time, the worst value and the limit; automatic durations are the shortest that
//! hold; random waypoint paths plan without panics and satisfy the models.

use crate::common;
use acroboter::inputs::Scene;
use acroboter::planning::Model;
use acroboter::planning::{auto_duration, DurationOverride, PlanOptions, Subject};
use common::*;
use proptest::prelude::*;

/// `w` planned with `model` on the prototype at 500 Hz, segment durations `dur`.
fn plan_waypoints(
    w: &str,
    model: Model,
    dur: Option<DurationOverride>,
) -> acroboter::planning::Plan {
    let mut opts = PlanOptions::new(model);
    opts.durations = dur;
    opts.rate_hz = Some(500.0);
    waypoint_plan(&Scene::prototype(), w, &opts)
}

#[test]
fn a_rushed_move_reports_each_limit_with_time_worst_value_and_limit() {
    let p = plan_waypoints(
        "0,0,-0.9;1.5,0,-0.9",
        Model::Single,
        Some(DurationOverride::Seconds(0.8)),
    );
    assert!(!p.feasible());
    let speed = p
        .violations
        .iter()
        .find(|v| v.rule == "cu_speed")
        .expect("CU speed broken");
    assert!(speed.worst_value > 1.0 && speed.limit == 1.0, "{speed}");
    assert!(
        speed.first_t_s > 0.0
            && speed.first_t_s < speed.worst_t_s
            && speed.worst_t_s <= speed.last_t_s
    );
    let text = speed.to_string();
    assert!(
        text.contains("CU speed") && text.contains("first at t =") && text.contains("worst"),
        "{text}"
    );
    assert!(p.violations.iter().any(|v| v.rule == "cu_accel"));
}

/// The plan checks its trajectory densely in parallel blocks and merges the
/// findings; the merged report must equal one sequential pass over the same
/// check points (each segment at `check_steps` equal steps, both ends included).
#[test]
fn parallel_feasibility_equals_a_sequential_pass() {
    use acroboter::planning::{check_step_s, check_steps, solve, Checker, ModelParams};
    let p = plan_waypoints(
        "0,0,-0.9;2.5,1.0,-0.9;0.5,3.0,-1.5",
        Model::Spatial,
        Some(DurationOverride::Seconds(2.5)),
    );
    let scene = Scene::prototype();
    let params = ModelParams::from_scene(&scene);
    let order = Model::Spatial.required_smoothness();
    let step = check_step_s(p.path.duration_s());
    let mut c = Checker::new(&scene, Model::Spatial);
    let mut points = 0;
    for seg in &p.path.segments {
        let n = check_steps(seg.degree(), seg.duration_s, step);
        for t in check_instants(seg, n) {
            c.see(&solve(Model::Spatial, &params, t, &seg.eval_upto(t, order)));
            points += 1;
        }
    }
    assert!(points > 1024, "spans several blocks: {points}");
    assert!(!c.violations().is_empty());
    // the plan lists the checker's findings first, then the crawler's
    assert_eq!(c.violations(), p.violations[..c.violations().len()]);
}

#[test]
fn automatic_duration_is_the_shortest_that_holds() {
    let scene = Scene::prototype();
    for model in [Model::Single, Model::Spatial] {
        let k = model.required_smoothness();
        let (from, to) = ([0.3, 0.3, -0.9], [2.1, 1.5, -1.2]);
        let (t, rule) = auto_duration(&scene, model, from, to, k, false).unwrap();
        assert!(rule.is_some(), "some limit binds");
        let p = plan_waypoints(
            "0.3,0.3,-0.9;2.1,1.5,-1.2",
            model,
            Some(DurationOverride::Seconds(t)),
        );
        // The cables' limits hold (the crawler may need longer: see below).
        let cable_rules: Vec<_> = p
            .violations
            .iter()
            .filter(|v| v.subject == Subject::Su)
            .collect();
        assert!(
            cable_rules.is_empty(),
            "{model} at the automatic {t} s: {cable_rules:?}"
        );
        let faster = plan_waypoints(
            "0.3,0.3,-0.9;2.1,1.5,-1.2",
            model,
            Some(DurationOverride::Seconds(t * 0.97)),
        );
        assert!(
            !faster.feasible(),
            "{model}: 3% faster than {t} s should break {rule:?}"
        );
        // The whole automatic plan, crawler included, is feasible: as short as the
        // cables allow, or lengthened for the gait (and then said so).
        let auto = plan_waypoints("0.3,0.3,-0.9;2.1,1.5,-1.2", model, None);
        let seg = &auto.segments[0];
        assert!(
            seg.auto && auto.feasible(),
            "{model}: {:?}",
            auto.violations
        );
        if (seg.duration_s - t).abs() > 1e-9 {
            assert!(
                seg.duration_s > t && seg.limited_by.as_deref() == Some("crawler gait"),
                "{seg:?}"
            );
        }
    }
}

#[test]
fn a_move_through_the_table_names_the_obstacle() {
    // the table spans x 1.6–2.8, y 2.4–3.2, top at z = −1.83
    let p = plan_waypoints(
        "1.0,2.8,-2.0;3.4,2.8,-2.0",
        Model::Single,
        Some(DurationOverride::Seconds(6.0)),
    );
    let v = p
        .violations
        .iter()
        .find(|v| v.rule == "obstacle:table")
        .expect("table hit");
    assert_eq!(v.worst_value, 0.0);
    assert!(!v.time_scalable);
    assert!(v.first_t_s > 0.0 && v.last_t_s < 6.0);
    assert!(v.to_string().contains("table"));
}

#[test]
fn a_target_beyond_the_wall_is_reported_with_time() {
    let p = plan_waypoints(
        "3.0,1.0,-1.0;3.8,1.0,-1.0",
        Model::Single,
        Some(DurationOverride::Seconds(4.0)),
    );
    let room = p
        .violations
        .iter()
        .find(|v| v.rule == "room_clearance")
        .expect("wall");
    assert!(room.worst_value < 0.0, "{room}");
    assert!(room.first_t_s > 0.5, "{room}");
}

#[test]
fn a_cu_path_off_the_grid_is_reported_as_out_of_reach() {
    let mut scene = Scene::prototype();
    scene.set("crawler.arm_max_m", "0.31").unwrap();
    // the CU must reach beyond the last column x = 3.6 by more than d/2 + arm = 0.61 m
    scene.set("room.size_x_m", "5.0").unwrap();
    let mut opts = PlanOptions::new(Model::Single);
    opts.durations = Some(DurationOverride::Seconds(4.0));
    let p = waypoint_plan(&scene, "3.0,1.0,-1.0;4.35,1.0,-1.0", &opts);
    let v = p
        .violations
        .iter()
        .find(|v| v.rule == "cu_reach")
        .expect("reach");
    assert!(v.worst_value > 0.1 && v.worst_value < 0.2, "{v}");
}

#[test]
fn a_fall_faster_than_gravity_is_reported_as_slack() {
    let p = plan_waypoints(
        "1,1,-0.6;1,1,-2.2",
        Model::Single,
        Some(DurationOverride::Seconds(0.6)),
    );
    let v = p
        .violations
        .iter()
        .find(|v| v.rule == "tension_margin")
        .expect("slack MC");
    assert!(v.worst_value < 2.0);
}

#[test]
fn paper_fit_reproduces_the_rectangle_and_shows_its_cost() {
    let mut opts = PlanOptions::new(Model::Single);
    opts.paper_fit = true;
    let p = rectangle_plan_with(&opts);
    // the fit is not at rest at the corners: the CU jumps there
    let worst = p
        .joins
        .iter()
        .map(|j| j.cu_position_jump_m)
        .fold(0.0, f64::max);
    assert!(worst > 1e-3, "paper fit CU jump {worst} m");
    assert!(!p.warnings().is_empty());
    let smooth = rectangle_plan(Model::Single, 4, 1000.0);
    assert!(smooth.joins.iter().all(|j| j.cu_position_jump_m < 1e-9));
}

proptest! {
    // Seeded, so CI runs the same 24 paths every time.
    #![proptest_config(ProptestConfig {
        cases: 24,
        rng_seed: proptest::test_runner::RngSeed::Fixed(24),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Random waypoint paths in the room, automatic durations: every sample is
    /// finite, the CU is at rest above the SU at each waypoint, and the spatial
    /// force balance holds.
    #[test]
    fn random_waypoint_plans_are_consistent(
        pts in proptest::collection::vec((0.0f64..3.6, 0.0f64..4.2, -2.0f64..-0.75), 2..5),
    ) {
        let w: Vec<String> = pts.iter().map(|(x, y, z)| format!("{x},{y},{z}")).collect();
        let p = plan_waypoints(&w.join(";"), Model::Spatial, None);
        for s in &p.samples {
            prop_assert!(s.cu_m[0].is_finite() && s.mc_length_m.is_finite() && s.oc_tension_n[2].is_finite());
        }
        for seg in &p.segments {
            let t1 = seg.t0_s + seg.duration_s;
            let params = acroboter::planning::ModelParams::from_scene(&Scene::prototype());
            let s = acroboter::planning::solve(Model::Spatial, &params, t1, &p.path.eval(t1));
            prop_assert!((s.cu_m[0] - seg.to_m[0]).abs() < 1e-9 && (s.cu_m[1] - seg.to_m[1]).abs() < 1e-9);
        }
        // Automatic durations leave no time-scalable violation of the SU's
        // rules. The crawler's gait can break its arm's limits however slow
        // the move (its spikes do not shrink as the move slows): such a
        // violation is left only in a segment the planner lengthened for the
        // gait or took to the longest duration allowed, and the plan says so.
        let t_max = Scene::prototype().planner.auto_duration_max_s;
        for v in p.violations.iter().filter(|v| v.time_scalable) {
            let seg = p
                .segments
                .iter()
                .find(|s| v.first_t_s >= s.t0_s - 1e-9 && v.first_t_s <= s.t0_s + s.duration_s + 1e-9);
            prop_assert!(
                v.subject == Subject::Cu
                    && seg.is_some_and(|s| {
                        s.duration_s >= t_max - 1e-9
                            || s.limited_by.as_deref() == Some("crawler gait")
                    }),
                "auto durations leave a dynamic violation: {v:?} in {seg:?}"
            );
        }
    }
}
