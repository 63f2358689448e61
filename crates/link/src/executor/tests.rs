//! The executor's unit tests.

use super::*;
use crate::{joint_set, Duration, JointTrajectoryPoint};
use acroboter_inputs::Scene;

fn exec() -> TrajectoryExecutor {
    let scene = Scene::prototype();
    TrajectoryExecutor::new(
        PlantKind::Single,
        joint_set(&scene, PlantKind::Single),
        &[0.0, 0.0, 0.9],
    )
}

fn point(p: Vec<f64>, v: Vec<f64>, t: f64) -> JointTrajectoryPoint {
    JointTrajectoryPoint {
        positions: p,
        velocities: v,
        time_from_start: Duration::from_s(t),
        ..Default::default()
    }
}

fn traj(names: &[&str], points: Vec<JointTrajectoryPoint>) -> JointTrajectory {
    JointTrajectory {
        joint_names: names.iter().map(|s| s.to_string()).collect(),
        points,
        ..Default::default()
    }
}

/// Step `e` from `t0` to `t1` at 1 ms; every step's speed and speed change
/// checked against the limits. The largest |v| / v_max and |Δv| / (a_max dt).
fn run_checked(e: &mut TrajectoryExecutor, t0: f64, t1: f64) -> (f64, f64) {
    let dt = 1e-3;
    let mut t = t0;
    let (mut worst_v, mut worst_a) = (0.0f64, 0.0f64);
    let mut prev = e.state_at(t);
    while t < t1 - 1e-12 {
        e.step(t, dt);
        t += dt;
        let now = e.state_at(t);
        for (k, j) in e.joints().iter().enumerate() {
            worst_v = worst_v.max(now[1][k].abs() / j.speed_max_mps);
            let dv = (now[1][k] - prev[1][k]).abs();
            worst_a = worst_a.max(dv / (j.accel_max_mps2 * dt));
            // Positions move as the speeds say (no jumps).
            let dp = (now[0][k] - prev[0][k]).abs();
            assert!(
                dp <= j.speed_max_mps * dt * (1.0 + 1e-6) + 1e-12,
                "{} jumped {dp} m at {t}",
                j.name
            );
        }
        prev = now;
    }
    (worst_v, worst_a)
}

#[test]
fn hermite_meets_its_knots() {
    let a = [1.0, 0.2, 0.5, -1.0];
    let b = [3.0, 1.2, -0.3, 2.0];
    for q in [true, false] {
        let s = hermite(a, b, 1.0, q);
        assert!((s[0] - 0.2).abs() < 1e-12 && (s[1] - 0.5).abs() < 1e-12);
        let e = hermite(a, b, 3.0, q);
        assert!((e[0] - 1.2).abs() < 1e-12 && (e[1] + 0.3).abs() < 1e-12);
        if q {
            assert!((s[2] + 1.0).abs() < 1e-9 && (e[2] - 2.0).abs() < 1e-9);
        }
    }
}

#[test]
fn the_extremes_of_a_piece_are_found_between_its_knots() {
    // A cubic from rest to rest over 2 s, 0.3 m: peak speed 1.5 d / T at
    // the middle, acceleration 6 d / T² at the ends.
    let all = [f64::NEG_INFINITY; 4];
    let e = extremes([0.0, 0.0, 0.0, 0.0], [2.0, 0.3, 0.0, 0.0], false, all);
    assert!((e.v_abs.0 - 0.225).abs() < 1e-12 && (e.v_abs.1 - 1.0).abs() < 1e-6);
    assert!((e.a_abs.0 - 0.45).abs() < 1e-12);
    // A quintic overshooting its end: the position's maximum lies inside.
    let q = extremes([0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 0.0, 0.0], true, all);
    let dense = (0..=100_000)
        .map(|k| {
            hermite(
                [0.0, 0.0, 1.0, 0.0],
                [1.0, 0.0, 0.0, 0.0],
                k as f64 * 1e-5,
                true,
            )[0]
        })
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        (q.p_max.0 - dense).abs() < 1e-9,
        "{} against {dense}",
        q.p_max.0
    );
    assert!(q.p_max.1 > 0.0 && q.p_max.1 < 1.0);
}

#[test]
fn the_largest_trajectory_is_accepted_when_it_is_near_no_limit() {
    let mut e = exec();
    // A slow wave on every joint, 65 536 points at 100 Hz, near no limit,
    // ending at rest. How long the check takes is measured by
    // `cargo bench --bench link -- executor_check`.
    e.accept(&TrajectoryExecutor::largest_wave(), 0.0, None)
        .unwrap();
    let end_s = MAX_TRAJECTORY_POINTS as f64 * 0.01;
    let (worst_v, worst_a) = run_checked(&mut e, 0.0, 2.0);
    assert!(worst_v <= 1.0 && worst_a <= 1.0, "{worst_v} {worst_a}");
    assert!(e.state_at(end_s + 1.0)[1].iter().all(|v| v.abs() < 1e-9));
}

#[test]
fn the_bernstein_hull_holds_the_polynomial() {
    for (a, b, q) in [
        ([0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 0.0, 0.0], true),
        ([0.0, 0.2, -0.5, 3.0], [0.3, -0.1, 0.2, -2.0], true),
        ([1.0, 0.0, 0.4, 0.0], [3.0, 0.5, 0.0, 0.0], false),
    ] {
        let c = poly(a, b, q);
        let (lo, hi) = hull(c);
        for k in 0..=1000 {
            let t = a[0] + (b[0] - a[0]) * k as f64 / 1000.0;
            let p = hermite(a, b, t, q)[0];
            let s = k as f64 / 1000.0;
            let pc = c.iter().rev().fold(0.0, |acc, x| acc * s + x);
            assert!((p - pc).abs() < 1e-12, "{p} {pc}");
            assert!(
                p >= lo - 1e-12 && p <= hi + 1e-12,
                "{p} outside {lo} … {hi}"
            );
        }
    }
}

#[test]
fn a_partial_trajectory_moves_its_joints_only_and_holds_at_the_end() {
    let mut e = exec();
    e.accept(
        &traj(&["cu_y"], vec![point(vec![0.3], vec![0.0], 2.0)]),
        1.0,
        None,
    )
    .unwrap();
    let mid = e.state_at(2.0);
    assert_eq!([mid[0][0], mid[0][2]], [0.0, 0.9]);
    assert!((mid[0][1] - 0.15).abs() < 1e-12);
    assert!(!e.done(2.5) && e.done(3.0));
    assert_eq!(e.state_at(9.0)[0], vec![0.0, 0.3, 0.9]);
}

#[test]
fn bad_trajectories_are_refused_with_a_reason() {
    let mut e = exec();
    let ok = point(vec![0.1], vec![], 1.0);
    let cases = [
        (vec!["cu_z"], vec![ok.clone()], "unknown joint"),
        (
            vec!["mc", "mc"],
            vec![point(vec![1.0, 1.0], vec![], 1.0)],
            "twice",
        ),
        (
            vec!["mc"],
            vec![point(vec![f64::NAN], vec![], 1.0)],
            "finite",
        ),
        (
            vec!["mc"],
            vec![ok.clone(), point(vec![1.0], vec![], 0.5)],
            "not after",
        ),
        (
            vec!["mc"],
            vec![point(vec![1.0, 2.0], vec![], 1.0)],
            "positions",
        ),
        (vec!["mc"], vec![], "no points"),
    ];
    for (names, points, why) in cases {
        let err = e.accept(&traj(&names, points), 0.0, None).unwrap_err();
        assert_eq!(err.kind, RefusalKind::Malformed);
        assert!(err.text.contains(why), "{err} (wanted {why})");
    }
    assert_eq!(e.state_at(5.0)[0], vec![0.0, 0.0, 0.9]);
    let past = traj(&["mc"], vec![point(vec![1.0], vec![], 1.0)]);
    let err = e.accept(&past, 5.0, Some(2.0)).unwrap_err();
    assert_eq!(err.kind, RefusalKind::InThePast);
    assert!(
        err.text.contains("in the past") && err.text.contains("2.0000 s ago"),
        "{err}"
    );
}

#[test]
fn motions_beyond_the_limits_are_refused_with_joint_time_value_and_limit() {
    let mut e = exec();
    let cases = [
        // A far first point at 0 s: a jump.
        (point(vec![1.5], vec![], 0.0), RefusalKind::Jump, "1.5000 m from the commanded position 0.0000 m"),
        // The same at 0.5 s: 4.5 m/s at 0.25 s against 1 m/s.
        (point(vec![1.5], vec![], 0.5), RefusalKind::SpeedLimit, "speed 4.5000 m/s at 0.2500 s (from the current state to point 1) over its limit 1.0000 m/s"),
        // 0.1 m in 0.3 s: 0.5 m/s, but 6.67 m/s² at the start.
        (point(vec![0.1], vec![], 0.3), RefusalKind::AccelLimit, "acceleration 6.6667 m/s² at 0.0000 s"),
        // Beyond the room.
        (point(vec![1e308], vec![], 1.0), RefusalKind::PositionLimit, "outside its limits"),
    ];
    for (p, kind, why) in cases {
        let err = e.accept(&traj(&["cu_x"], vec![p]), 0.0, None).unwrap_err();
        assert_eq!(err.kind, kind, "{err}");
        assert!(
            err.text.contains("joint `cu_x`") && err.text.contains(why),
            "{err} (wanted {why})"
        );
    }
    // The winch +2 m in 10 ms.
    let err = e
        .accept(
            &traj(&["mc"], vec![point(vec![2.4], vec![], 0.01)]),
            0.0,
            None,
        )
        .unwrap_err();
    assert_eq!(err.kind, RefusalKind::SpeedLimit, "{err}");
    assert!(err.text.contains("limit 0.5000 m/s"), "{err}");
    assert_eq!(e.state_at(1.0)[0], vec![0.0, 0.0, 0.9], "nothing changed");
    // A point at the start within the tolerance stands for the current state.
    e.accept(
        &traj(
            &["cu_x"],
            vec![
                point(vec![0.0005], vec![], 0.0),
                point(vec![0.3], vec![], 2.0),
            ],
        ),
        0.0,
        None,
    )
    .unwrap();
    let (v, a) = run_checked(&mut e, 0.0, 2.5);
    assert!(v <= 1.0 && a <= 1.0 + 1e-6, "{v} {a}");
    assert_eq!(e.saturations(), 0);
    assert_eq!(e.state_at(2.5)[0][0], 0.3);
}

#[test]
fn a_trajectory_that_ends_moving_is_refused_unless_allowed_then_braked_within_limits() {
    let mut e = exec();
    let moving = traj(&["cu_x"], vec![point(vec![0.4], vec![0.5], 1.0)]);
    let err = e.accept(&moving, 0.0, None).unwrap_err();
    assert_eq!(err.kind, RefusalKind::FinalVelocity);
    assert!(err.text.contains("velocity 0.5 m/s"), "{err}");
    e.set_allow_nonzero_final_velocity(true);
    e.accept(&moving, 0.0, None).unwrap();
    let (v, a) = run_checked(&mut e, 0.0, 3.0);
    assert!(v <= 1.0 && a <= 1.0 + 1e-6, "{v} {a}");
    assert_eq!(e.saturations(), 0);
    let end = e.state_at(3.0);
    assert_eq!(end[1][0], 0.0);
    assert!(
        end[0][0] > 0.4,
        "it braked past the last point: {}",
        end[0][0]
    );
    assert!(e.done(3.0));
}

#[test]
fn a_replacing_trajectory_is_joined_from_the_current_state_within_limits() {
    let mut e = exec();
    e.accept(
        &traj(&["cu_x"], vec![point(vec![1.0], vec![], 2.0)]),
        0.0,
        None,
    )
    .unwrap();
    run_checked(&mut e, 0.0, 1.0);
    let v_mid = e.state_at(1.0)[1][0];
    assert!((v_mid - 0.75).abs() < 1e-9, "{v_mid}");
    // Reversing at once (back to 0.4 m in 0.1 s): refused, the move goes on.
    let back = traj(
        &["cu_x"],
        vec![point(vec![0.5], vec![], 0.0), point(vec![0.4], vec![], 0.1)],
    );
    let err = e.accept(&back, 1.0, None).unwrap_err();
    assert!(
        matches!(err.kind, RefusalKind::AccelLimit | RefusalKind::SpeedLimit),
        "{err}"
    );
    // Reversing over 2 s: joined from 0.75 m/s, within the limits.
    let slow = traj(&["cu_x"], vec![point(vec![0.4], vec![], 2.0)]);
    e.accept(&slow, 1.0, None).unwrap();
    let (v, a) = run_checked(&mut e, 1.0, 3.5);
    assert!(v <= 1.0 && a <= 1.0 + 1e-6, "{v} {a}");
    assert_eq!(e.saturations(), 0);
    assert!((e.state_at(3.5)[0][0] - 0.4).abs() < 1e-12);
}

#[test]
fn stamps_start_the_points_skip_those_past_and_a_future_start_holds_until_then() {
    let mut e = exec();
    // Started 0.5 s ago: the points at 0 and 0.2 s are skipped, the one at 2 s due in 1.5 s.
    let t = traj(
        &["cu_x"],
        vec![
            point(vec![0.0], vec![], 0.0),
            point(vec![5.0], vec![], 0.2),
            point(vec![0.3], vec![], 2.0),
        ],
    );
    e.accept(&t, 10.0, Some(9.5)).unwrap();
    assert!((e.state_at(11.5)[0][0] - 0.3).abs() < 1e-12);
    assert!(!e.done(11.4) && e.done(11.5));
    // Starting in 1 s: holds until then, then reaches the point 1 s later.
    let mut f = exec();
    f.accept(
        &traj(&["cu_x"], vec![point(vec![0.3], vec![], 1.0)]),
        0.0,
        Some(1.0),
    )
    .unwrap();
    assert_eq!(f.state_at(0.9)[0][0], 0.0);
    assert!((f.state_at(2.0)[0][0] - 0.3).abs() < 1e-12);
}

#[test]
fn the_last_line_saturates_a_track_that_breaks_the_limits_and_counts_it() {
    let mut e = exec();
    // A track no check would pass: 1 m in 1 ms (as if accepted unchecked).
    e.tracks[0] = Track {
        knots: vec![[0.0, 0.0, 0.0, 0.0], [0.001, 1.0, 0.0, 0.0]],
        quintic: false,
    };
    let (v, a) = run_checked(&mut e, 0.0, 4.0);
    assert!(v <= 1.0 + 1e-9 && a <= 1.0 + 1e-6, "{v} {a}");
    assert!(e.saturations() > 100, "{}", e.saturations());
    let end = e.state_at(4.0);
    assert!(
        (end[0][0] - 1.0).abs() <= REJOIN_M && end[1][0].abs() < 1e-3,
        "{:?}",
        end
    );
    assert!(e.done(4.0), "rejoined its track");
    let n = e.saturations();
    run_checked(&mut e, 4.0, 4.1);
    assert_eq!(e.saturations(), n, "on its track again");
}

#[test]
fn a_controlled_stop_decelerates_at_the_limit_and_holds() {
    let mut e = exec();
    let traj = traj(
        &["cu_x"],
        vec![
            point(vec![0.5], vec![0.2], 1.0),
            point(vec![1.0], vec![0.0], 5.0),
        ],
    );
    e.accept(&traj, 0.0, None).unwrap();
    e.controlled_stop(1.0);
    let a_max = e.joints()[0].accel_max_mps2;
    let stop = 0.2 / a_max;
    let mid = e.state_at(1.0 + 0.5 * stop);
    assert!((mid[1][0] - 0.1).abs() < 1e-9 && (mid[2][0] + a_max).abs() < 1e-9);
    let end = e.state_at(1.0 + stop + 0.1);
    assert_eq!(end[1][0], 0.0);
    assert!((end[0][0] - (0.5 + 0.5 * 0.2 * stop)).abs() < 1e-12);
    assert!(e.done(1.0 + stop));
}
