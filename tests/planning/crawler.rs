//! The climbing unit: forward kinematics of the planned joints reproduces the
//! plan's CU path through swaps; joint motion is C²; swaps happen at rest, only
//! where needed; holes in the grid are routed around or reported.

use crate::common;
use acroboter::inputs::Scene;
use acroboter::planning::Model;
use acroboter::planning::{forward_kinematics, Gait};
use acroboter::planning::{DurationOverride, Plan, PlanOptions, Subject};
use common::{read_json, run_with_outputs, waypoint_plan, Csv};

/// A spatial plan of `w` in `scene`, each segment `seconds` long (`None`: automatic).
fn plan_in(scene: &Scene, w: &str, seconds: Option<f64>) -> Plan {
    let mut opts = PlanOptions::new(Model::Spatial);
    opts.durations = seconds.map(DurationOverride::Seconds);
    waypoint_plan(scene, w, &opts)
}

/// The move across the room used below: corner to corner and back along a wall.
const ACROSS: &str = "0.3,0.3,-0.9;3.3,3.9,-1.2;0.3,3.9,-1.0";

fn joints(p: &Plan) -> Vec<acroboter::planning::JointState> {
    p.samples
        .iter()
        .map(|s| p.gait.joints_at(s.t_s, s.cu_m, s.cu_vel_mps, s.cu_acc_mps2))
        .collect()
}

#[test]
fn forward_kinematics_of_the_gait_is_the_cu_path_through_swaps() {
    let scene = Scene::prototype();
    let p = plan_in(&scene, ACROSS, None);
    assert!(p.feasible(), "{:#?}", p.violations);
    assert!(
        p.gait.swaps.len() >= 4,
        "a move across the room swaps anchors"
    );
    let d = scene.grid.spacing_m;
    for (s, j) in p.samples.iter().zip(joints(&p)) {
        let a = [j.anchor.0 as f64 * d, j.anchor.1 as f64 * d];
        let w = forward_kinematics(d, a, j.q);
        let err = (w[0] - s.cu_m[0]).hypot(w[1] - s.cu_m[1]);
        assert!(
            err < 1e-9,
            "winch off the CU path by {err} m at t = {}",
            s.t_s
        );
        assert!(scene.anchor_present(j.anchor.0, j.anchor.1));
        let margin = scene.crawler.arm_margin_m;
        assert!(
            j.q[2] >= scene.crawler.arm_min_m && j.q[2] <= scene.crawler.arm_max_m,
            "arm {} m at t = {} (margin {margin})",
            j.q[2],
            s.t_s
        );
    }
}

#[test]
fn joint_motion_is_c2_and_swaps_happen_at_rest() {
    let scene = Scene::prototype();
    let p = plan_in(&scene, ACROSS, None);
    let js = joints(&p);
    let dt = 1.0 / p.rate_hz;
    let c = &scene.crawler;
    let swap_times: Vec<f64> = p.gait.swaps.iter().map(|s| s.t_s).collect();
    for w in js.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        // Rates change by at most what the accelerations allow over one step
        // (continuous velocity), and accelerations by a bounded jerk (continuous
        // acceleration): C².
        for (i, (acc_max, jerk)) in [
            (c.bar_accel_max_radps2, 1e3),
            (c.arm_turn_accel_max_radps2, 1e4),
            (c.arm_extension_accel_max_mps2, 1e3),
        ]
        .iter()
        .enumerate()
        {
            let dv = (b.qd[i] - a.qd[i]).abs();
            assert!(
                dv <= 1.05 * acc_max * dt + 1e-9,
                "joint {} rate jumps by {dv} at t = {}",
                i + 1,
                b.t_s
            );
            let da = (b.qdd[i] - a.qdd[i]).abs();
            assert!(
                da <= jerk * dt,
                "joint {} acceleration jumps by {da} at t = {}",
                i + 1,
                b.t_s
            );
        }
        if a.anchor != b.anchor {
            // a swap: at a listed time, the bar re-referenced by π
            assert!(
                swap_times.iter().any(|&t| (t - b.t_s).abs() <= dt + 1e-9),
                "unlisted swap at {}",
                b.t_s
            );
            let jump = acroboter::planning::wrap_angle(b.q[0] - a.q[0]);
            assert!(
                (jump.abs() - std::f64::consts::PI).abs() < 1e-9,
                "bar re-referenced by {jump}"
            );
            let da = (
                (a.anchor.0 as i64 - b.anchor.0 as i64).abs(),
                (a.anchor.1 as i64 - b.anchor.1 as i64).abs(),
            );
            assert!(
                da == (1, 0) || da == (0, 1),
                "swap to a neighbour: {:?} → {:?}",
                a.anchor,
                b.anchor
            );
        } else {
            assert!(
                (b.q[0] - a.q[0]).abs() < 1.05 * c.bar_speed_max_radps * dt + 1e-12,
                "bar jumps at {}",
                b.t_s
            );
        }
    }
}

#[test]
fn swaps_happen_at_rest_with_the_free_gripper_on_its_anchor() {
    let scene = Scene::prototype();
    let p = plan_in(&scene, ACROSS, None);
    let d = scene.grid.spacing_m;
    for s in &p.gait.swaps {
        let before = p
            .gait
            .phases
            .iter()
            .rev()
            .find(|ph| ph.t1_s <= s.t_s + 1e-12)
            .unwrap();
        let after = p
            .gait
            .phases
            .iter()
            .find(|ph| ph.t0_s >= s.t_s - 1e-12)
            .unwrap();
        let (b, a) = (before.bar(s.t_s), after.bar(s.t_s));
        assert!(
            b[1].abs() < 1e-12 && b[2].abs() < 1e-9,
            "bar moving before the swap at {}: {b:?}",
            s.t_s
        );
        assert!(
            a[1].abs() < 1e-12 && a[2].abs() < 1e-9,
            "bar moving after the swap at {}: {a:?}",
            s.t_s
        );
        // the free end of the bar is exactly over the new anchor
        let from = [before.anchor.0 as f64 * d, before.anchor.1 as f64 * d];
        let free = [from[0] + d * b[0].cos(), from[1] + d * b[0].sin()];
        let to = [s.to.0 as f64 * d, s.to.1 as f64 * d];
        assert!(
            (free[0] - to[0]).hypot(free[1] - to[1]) < 1e-12,
            "gripper off its anchor at {}",
            s.t_s
        );
    }
}

#[test]
fn a_move_across_the_room_makes_the_swaps_it_must_and_no_others() {
    let scene = Scene::prototype();
    let p = plan_in(&scene, "0.3,1.2,-0.9;3.3,1.2,-0.9", None);
    assert!(p.feasible(), "{:#?}", p.violations);
    // The gripped anchor stays within d/2 + arm_max = 0.85 m of the winch, so it
    // must go from i ≤ 1 to i ≥ 5: at least four swaps.
    let swaps = p.gait.swaps.len();
    let rotations = p.gait.phases.iter().filter(|ph| ph.is_rotation()).count();
    assert!(swaps >= 4, "{swaps} swaps");
    // Every swap is followed by a rotation about the new anchor, and there are no
    // more swaps than rotations.
    assert!(
        swaps <= rotations,
        "{swaps} swaps for {rotations} rotations"
    );
    for s in &p.gait.swaps {
        let next = p
            .gait
            .phases
            .iter()
            .find(|ph| ph.t0_s >= s.t_s - 1e-12 && ph.is_rotation())
            .unwrap();
        assert_eq!(next.anchor, s.to, "swap at {} not used", s.t_s);
        assert!((next.t0_s - s.t_s).abs() < 1e-9);
    }
    // The straight crossing needs at most one rotation per grid spacing, plus one.
    assert!(rotations <= 6 + 1, "{rotations} rotations for 3.0 m");
    // A move within the arm's reach needs no rotation and no swap.
    let short = plan_in(&scene, "1.2,1.2,-0.9;1.35,1.3,-1.0", None);
    assert!(short.feasible());
    assert_eq!(short.gait.swaps.len(), 0);
    assert_eq!(
        short
            .gait
            .phases
            .iter()
            .filter(|ph| ph.is_rotation())
            .count(),
        0
    );
}

#[test]
fn a_hole_in_the_grid_is_routed_around() {
    let mut scene = Scene::prototype();
    // Two anchors gone from row j = 2 (y = 1.2 m); the path runs between rows 1 and 2.
    scene.set("grid.missing", "[[2, 2], [3, 2]]").unwrap();
    let p = plan_in(&scene, "0.3,0.9,-0.9;3.3,0.9,-0.9", Some(20.0));
    assert!(p.feasible(), "{:#?}", p.violations);
    for j in joints(&p) {
        assert!(
            scene.anchor_present(j.anchor.0, j.anchor.1),
            "gripped missing anchor {:?} at {}",
            j.anchor,
            j.t_s
        );
    }
    for ph in &p.gait.phases {
        assert!(scene.anchor_present(ph.anchor.0, ph.anchor.1));
    }
}

#[test]
fn a_hole_too_wide_is_reported_with_time_and_place() {
    let mut scene = Scene::prototype();
    // Columns i = 2, 3, 4 gone: nothing to hold on between x = 0.6 and x = 3.0.
    let missing: Vec<String> = (2..=4)
        .flat_map(|i| (0..8).map(move |j| format!("[{i}, {j}]")))
        .collect();
    scene
        .set("grid.missing", &format!("[{}]", missing.join(",")))
        .unwrap();
    let p = plan_in(&scene, "0.3,1.2,-0.9;3.3,1.2,-0.9", Some(20.0));
    let v = p
        .violations
        .iter()
        .find(|v| v.rule == "arm_length_max")
        .expect("reported");
    // The crawler gets stuck at the gap's near edge: reported from when the winch
    // leaves its reach there (the path is at x ≈ 1.4 m then) to the end.
    assert!(
        v.subject == Subject::Cu && v.first_t_s > 2.0 && v.first_t_s < 12.0,
        "{v}"
    );
    assert!(v.su_at_worst_m[0] > 1.4, "{v}");
    assert!(v.to_string().contains("CU at"), "{v}");
}

#[test]
fn a_path_off_the_grid_is_reported_not_a_panic() {
    let mut scene = Scene::prototype();
    scene.set("room.size_x_m", "6.0").unwrap();
    let p = plan_in(&scene, "3.0,1.2,-0.9;4.9,1.2,-0.9", Some(10.0));
    let v = p
        .violations
        .iter()
        .find(|v| v.rule == "arm_length_max")
        .expect("reported");
    assert!(v.first_t_s > 1.0, "{v}");
    assert!(p.violations.iter().any(|v| v.rule == "cu_reach"));
}

#[test]
fn the_csv_shows_joints_and_anchors_and_the_summary_lists_swaps() {
    let (_dir, csv, json) = run_with_outputs(
        &[
            "plan",
            "--waypoints",
            "0.3,1.2,-0.9;3.3,1.2,-0.9",
            "--rate",
            "100",
        ],
        "g",
    );
    let table = Csv::read(&csv);
    for c in ["cu_q1", "cu_q2", "cu_q3", "anchor_i", "anchor_j"] {
        assert!(table.header.iter().any(|h| h == c), "{c}");
    }
    let ai = table.col("anchor_i");
    let anchors: std::collections::BTreeSet<String> =
        table.rows.iter().map(|r| r[ai].clone()).collect();
    assert!(
        anchors.len() >= 4,
        "anchor changes visible in the CSV: {anchors:?}"
    );
    let s = read_json(&json);
    let swaps = s["swaps"].as_array().unwrap();
    assert!(swaps.len() >= 4);
    assert!(
        swaps[0]["t_s"].as_f64().unwrap() > 0.0
            && swaps[0]["from"].is_array()
            && swaps[0]["to"].is_array()
    );
}

#[test]
fn gait_of_a_standing_su_never_moves() {
    let scene = Scene::prototype();
    let mut opts = PlanOptions::new(Model::Single);
    opts.durations = Some(DurationOverride::Seconds(3.0));
    let p = waypoint_plan(&scene, "1.5,1.5,-1.0;1.5,1.5,-1.0", &opts);
    let g = Gait::plan(&scene, &p.samples[..]).expect("within the budget");
    assert!(g.swaps.is_empty() && g.phases.iter().all(|ph| !ph.is_rotation()));
    assert!(g.violations.is_empty());
}
