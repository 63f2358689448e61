//! The fan stabiliser with failed fans: whatever fans are left, it
//! damps what it still can and never does worse than no stabiliser at all.
//! For every one of the 63 subsets of failed fans short of all six, on two
//! moves with the SU pushed off its path, the stabilised run's largest SU
//! error is at most the open-loop run's plus 1 mm, on the `double` plant and
//! on the `rapier` platform; with all six fans it is less than half of it.
//! (Before the fix, fans 1, 3, 4 and 6 failed on the first move: 703 mm
//! stabilised against 121 mm open loop on `double`; on `rapier`, 2.9 m.)

use crate::common;
use acroboter::inputs::Scene;
use acroboter::planning::{Model, Plan, PlanOptions};
use acroboter::plant::{simulate, Disturbance, PlantKind, SimOptions};
use common::waypoint_plan;

/// The move, and a second one: longer, diagonal, climbing, pushed
/// while it still moves.
const PATHS: [(&str, &str); 2] = [
    (
        "1.2,1.2,-0.9;1.6,1.5,-0.9",
        "t=1.5,dur=0.3,fx=-2.83,fy=2.83",
    ),
    ("1.8,1.2,-0.8;1.3,1.7,-1.0", "t=0.8,dur=0.3,fx=2.83,fy=2.83"),
];

/// The 63 subsets of the six fans (0-based) that leave at least one working.
fn failed_subsets() -> impl Iterator<Item = Vec<usize>> {
    (0u32..63).map(|mask| (0..6).filter(|i| mask & (1 << i) != 0).collect())
}

/// Largest SU error (m) of `plan` on `plant`, pushed by `push`, with `failed`
/// fans, stabilised or not.
fn max_err(
    scene: &Scene,
    plan: &Plan,
    plant: PlantKind,
    push: Disturbance,
    failed: &[usize],
    stabilise: bool,
) -> f64 {
    let mut o = SimOptions::new(scene, plant);
    o.disturbances.push(push);
    o.failed_fans = failed.to_vec();
    o.stabilise = stabilise;
    simulate(scene, plan, &o)
        .unwrap_or_else(|e| panic!("simulate {plant:?}, failed {failed:?}: {e}"))
        .metrics
        .max_err_m
}

/// For each path, every failed-fan subset: (path, failed, open loop, stabilised), m.
fn sweep(plant: PlantKind, model: Model) -> Vec<(usize, Vec<usize>, f64, f64)> {
    let scene = Scene::prototype();
    let mut out = Vec::new();
    for (k, (waypoints, push)) in PATHS.iter().enumerate() {
        let plan = waypoint_plan(&scene, waypoints, &PlanOptions::new(model));
        let push = Disturbance::parse(push).expect("push");
        let open = max_err(&scene, &plan, plant, push, &[], false);
        for failed in failed_subsets() {
            let closed = max_err(&scene, &plan, plant, push, &failed, true);
            out.push((k, failed, open, closed));
        }
    }
    out
}

/// Every run of the sweep within `tol_m` of its open loop, and the six fans
/// at least halving it; prints the figures.
fn check(rows: &[(usize, Vec<usize>, f64, f64)], tol_m: f64) {
    let mut worse = Vec::new();
    for (k, failed, open, closed) in rows {
        let fans: Vec<usize> = failed.iter().map(|i| i + 1).collect();
        println!(
            "path {k} failed {fans:?}: open {:.2} mm, stabilised {:.2} mm",
            open * 1e3,
            closed * 1e3
        );
        if *closed > open + tol_m {
            worse.push(format!(
                "path {k}, failed fans {fans:?} (1-based): stabilised {:.2} mm > open loop {:.2} mm",
                closed * 1e3,
                open * 1e3
            ));
        }
    }
    assert!(
        worse.is_empty(),
        "worse than open loop:\n{}",
        worse.join("\n")
    );
    for (k, _, open, closed) in rows.iter().filter(|r| r.1.is_empty()) {
        assert!(
            closed * 2.0 < *open,
            "path {k}: {closed} m vs open {open} m"
        );
    }
}

#[test]
fn with_any_fans_failed_the_stabiliser_is_never_worse_than_open_loop_on_double() {
    check(&sweep(PlantKind::Double, Model::Double), 1e-3);
}

/// The rapier plate's yaw is free (the orienting cables meet at the CC) and
/// the present rope model spins it up from any small yaw kick; the allocation
/// never gives a moment where the fans cannot give it alone, so it passes.
#[test]
fn with_any_fans_failed_the_stabiliser_is_never_worse_than_open_loop_on_rapier() {
    check(&sweep(PlantKind::Rapier, Model::Spatial), 1e-3);
}
