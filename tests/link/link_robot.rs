//! The simulated robot behind the link, in process: a planned move sent as a
//! joint trajectory is carried out while enable is held; without enable
//! nothing moves; the watchdog, stop, reset and release rules hold in every
//! state and at the worst moments; hostile trajectories are refused with a
//! reason or clamped, never a panic.

use acroboter::inputs::Scene;
use acroboter::link::{
    joint_names, trajectory_from_plan, Duration, JointTrajectory, JointTrajectoryPoint,
    RefusalKind, RobotOptions, RobotState, SensorNoise, SimRobot, MAX_TRAJECTORY_POINTS,
};
use acroboter::planning::{Plan, PlanOptions};
use acroboter::plant::PlantKind;

use crate::common;

const WP: &str = "0.6,0.6,-0.9;1.2,0.9,-1.0";

/// The enable signal's period while held, s.
const ENABLE_EVERY_S: f64 = 0.02;

fn plan_for(scene: &Scene, kind: PlantKind) -> Plan {
    common::waypoint_plan(scene, WP, &PlanOptions::new(kind.own_model()))
}

fn su_at(plan: &Plan, t_s: f64) -> [f64; 3] {
    let d = plan.path.eval(t_s);
    [d[0][0], d[1][0], d[2][0]]
}

fn robot_for(scene: &Scene, plan: &Plan, kind: PlantKind) -> SimRobot {
    SimRobot::new(scene.clone(), RobotOptions::new(kind, su_at(plan, 0.0))).expect("robot builds")
}

/// Advance `r` to `until_s`, sending enable=true every 20 ms while
/// `t < enable_until_s`; calls `each` after every step. The last enable sent, s.
fn run(
    r: &mut SimRobot,
    until_s: f64,
    enable_until_s: f64,
    mut each: impl FnMut(&SimRobot),
) -> f64 {
    let mut next_enable = r.time_s();
    let mut last = f64::NAN;
    while r.time_s() < until_s - 1e-9 {
        let t = r.time_s();
        if t >= next_enable - 1e-9 && t < enable_until_s {
            r.on_enable(true, t);
            last = t;
            next_enable += ENABLE_EVERY_S;
        }
        r.step(r.step_s());
        each(r);
    }
    last
}

fn cu(r: &SimRobot) -> ([f64; 2], [f64; 2]) {
    let js = r.joint_state(r.time_s());
    (
        [js.position[0], js.position[1]],
        [js.velocity[0], js.velocity[1]],
    )
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    common::norm3(common::sub3(a, b))
}

fn carried_out(kind: PlantKind) -> (f64, f64) {
    let scene = Scene::prototype();
    let plan = plan_for(&scene, kind);
    let mut r = robot_for(&scene, &plan, kind);
    let traj = trajectory_from_plan(&scene, &plan, kind, 100.0);
    assert_eq!(traj.joint_names, joint_names(kind));
    r.on_enable(true, 0.0);
    r.on_trajectory(&traj, 0.0).expect("accepted while enabled");
    assert_eq!(r.state(), RobotState::Moving);
    let end = plan.path.duration_s();
    let mut max_err: f64 = 0.0;
    run(&mut r, end, f64::INFINITY, |r| {
        max_err = max_err.max(dist(r.plant_state().su_m, su_at(&plan, r.time_s())));
    });
    let err_end = dist(r.plant_state().su_m, su_at(&plan, end));
    eprintln!(
        "{}: move {end:.3} s, SU from the plan at the end {:.3e} m, at most {:.3e} m during the move",
        kind.name(),
        err_end, max_err
    );
    run(&mut r, end + 0.1, f64::INFINITY, |_| {});
    assert_eq!(r.state(), RobotState::Enabled, "the move is over");
    assert_eq!(r.executor().clamps(), 0);
    assert_eq!(r.safety().watchdog_trips(), 0);
    assert_eq!(r.safety().rejected(), 0);
    (err_end, max_err)
}

#[test]
fn a_planned_move_is_carried_out_on_the_double_and_single_robots() {
    for kind in [PlantKind::Double, PlantKind::Single] {
        let (err_end, _) = carried_out(kind);
        assert!(
            err_end < 0.010,
            "{}: {err_end} m from the plan",
            kind.name()
        );
    }
}

#[test]
fn without_enable_nothing_moves() {
    let scene = Scene::prototype();
    let plan = plan_for(&scene, PlantKind::Double);
    let mut r = robot_for(&scene, &plan, PlantKind::Double);
    let traj = trajectory_from_plan(&scene, &plan, PlantKind::Double, 100.0);
    let (cu0, _) = cu(&r);
    let err = r.on_trajectory(&traj, 0.0).unwrap_err();
    assert!(err.text.contains("not enabled"), "{err}");
    // Enabled once, then stale: refused as well.
    r.on_enable(true, 0.0);
    r.step(0.3);
    assert_eq!(r.state(), RobotState::Tripped);
    assert!(r.on_trajectory(&traj, r.time_s()).is_err());
    let mut worst: f64 = 0.0;
    run(&mut r, plan.path.duration_s() + 0.5, 0.0, |r| {
        let (p, _) = cu(r);
        worst = worst.max((p[0] - cu0[0]).hypot(p[1] - cu0[1]));
    });
    assert!(worst < 1e-6, "the CU moved {worst} m");
    assert_eq!(r.safety().rejected(), 2);
}

/// Enable cut at `cut_frac` of the move: the trip's time after the last
/// enable, the time from the trip until the CU rests, the largest
/// deceleration after the trip, the CU's speed at the trip.
fn cut_enable(kind: PlantKind, cut_frac: f64) -> (f64, f64, f64, f64) {
    let scene = Scene::prototype();
    let plan = plan_for(&scene, kind);
    let mut r = robot_for(&scene, &plan, kind);
    let traj = trajectory_from_plan(&scene, &plan, kind, 100.0);
    r.on_enable(true, 0.0);
    r.on_trajectory(&traj, 0.0).expect("accepted");
    let cut_s = cut_frac * plan.path.duration_s();
    let last_enable = run(&mut r, cut_s, cut_s, |_| {});
    let (_, v_cut) = cu(&r);
    let speed_cut = v_cut[0].hypot(v_cut[1]);
    assert!(
        speed_cut > 0.05,
        "the CU moves at the cut ({speed_cut} m/s)"
    );
    let mut trip_s = f64::NAN;
    let mut rest_s = f64::NAN;
    let mut max_decel: f64 = 0.0;
    let mut speed_trip = f64::NAN;
    let (_, mut v_prev) = cu(&r);
    let dt = r.step_s();
    run(&mut r, cut_s + 3.0, 0.0, |r| {
        let (_, v) = cu(r);
        if r.state() == RobotState::Tripped && trip_s.is_nan() {
            // The watchdog is checked at the start of the step just taken.
            trip_s = r.time_s() - dt;
            speed_trip = v_prev[0].hypot(v_prev[1]);
        }
        if !trip_s.is_nan() {
            let dv = (v[0] - v_prev[0]).hypot(v[1] - v_prev[1]) / dt;
            max_decel = max_decel.max(dv);
            if rest_s.is_nan() && v[0] == 0.0 && v[1] == 0.0 {
                rest_s = r.time_s();
            }
        }
        v_prev = v;
    });
    assert_eq!(r.state(), RobotState::Tripped);
    assert_eq!(r.safety().watchdog_trips(), 1);
    let (p_end, v_end) = cu(&r);
    r.step(0.5);
    assert_eq!(cu(&r), (p_end, v_end), "the CU holds");
    (trip_s - last_enable, rest_s - trip_s, max_decel, speed_trip)
}

#[test]
fn cutting_enable_mid_move_stops_the_robot_within_the_watchdog() {
    let scene = Scene::prototype();
    let a_max = scene.limits.cu_accel_max_mps2;
    for kind in [PlantKind::Double, PlantKind::Single] {
        let (trip_after, rest_after, decel, speed) = cut_enable(kind, 0.3);
        let dt = scene.sim.step_s;
        eprintln!(
            "{}: enable cut, the CU at {speed:.3} m/s when tripped {:.1} ms after the last enable, CU at rest {:.1} ms later, deceleration ≤ {decel:.3} m/s²",
            kind.name(),
            trip_after * 1e3,
            rest_after * 1e3
        );
        assert!(
            trip_after <= 0.2 + dt + 1e-9,
            "tripped {trip_after} s after"
        );
        assert!(trip_after > 0.2 - 1e-9);
        assert!(
            rest_after <= speed / a_max + 2.0 * dt,
            "at rest {rest_after} s after"
        );
        assert!(decel <= a_max * (1.0 + 1e-6), "decelerated at {decel} m/s²");
    }
}

#[test]
fn stop_is_latched_until_reset_and_reset_wants_enable_released() {
    let scene = Scene::prototype();
    let kind = PlantKind::Double;
    let plan = plan_for(&scene, kind);
    let mut r = robot_for(&scene, &plan, kind);
    let traj = trajectory_from_plan(&scene, &plan, kind, 100.0);
    r.on_enable(true, 0.0);
    r.on_trajectory(&traj, 0.0).unwrap();
    let mid = 0.4 * plan.path.duration_s();
    run(&mut r, mid, f64::INFINITY, |_| {});
    r.on_stop(r.time_s());
    assert_eq!(r.state(), RobotState::Stopped);
    // Enable still held: trajectories refused, reset refused, still stopped.
    run(&mut r, mid + 1.5, f64::INFINITY, |r| {
        assert_eq!(r.state(), RobotState::Stopped)
    });
    let (_, v) = cu(&r);
    assert_eq!(v, [0.0, 0.0], "at rest after the stop");
    let err = r.on_trajectory(&traj, r.time_s()).unwrap_err();
    assert!(err.text.contains("stopped"), "{err}");
    let err = r.on_reset(r.time_s()).unwrap_err();
    assert!(err.contains("release enable"), "{err}");
    assert_eq!(r.state(), RobotState::Stopped);
    // Released, reset, pressed again: enabled; a new move is accepted.
    r.on_enable(false, r.time_s());
    assert_eq!(r.state(), RobotState::Stopped);
    r.on_reset(r.time_s()).expect("reset with enable released");
    assert_eq!(r.state(), RobotState::Idle);
    // The release came before the reset: a press now does not arm it; a
    // release after the reset, then a press, does.
    r.on_enable(true, r.time_s());
    assert_eq!(r.state(), RobotState::Idle);
    assert!(r.safety().awaiting_release());
    r.on_enable(false, r.time_s());
    r.on_enable(true, r.time_s());
    assert_eq!(r.state(), RobotState::Enabled);
    let back = JointTrajectory {
        joint_names: vec!["cu_x".into()],
        points: vec![point(vec![0.6], 1.0)],
        ..Default::default()
    };
    r.on_trajectory(&back, r.time_s())
        .expect("accepted after reset");
    assert_eq!(r.state(), RobotState::Moving);
}

#[test]
fn a_stop_during_the_trips_deceleration_continues_it_smoothly() {
    let scene = Scene::prototype();
    let kind = PlantKind::Double;
    let plan = plan_for(&scene, kind);
    let mut r = robot_for(&scene, &plan, kind);
    r.on_enable(true, 0.0);
    r.on_trajectory(&trajectory_from_plan(&scene, &plan, kind, 100.0), 0.0)
        .unwrap();
    let cut = 0.3 * plan.path.duration_s();
    run(&mut r, cut, cut, |_| {});
    while r.state() != RobotState::Tripped {
        r.step(r.step_s());
    }
    r.step(0.02); // part-way through the deceleration
    let (_, v_before) = cu(&r);
    assert!(v_before[0].hypot(v_before[1]) > 0.0, "still decelerating");
    r.on_stop(r.time_s());
    assert_eq!(r.state(), RobotState::Stopped);
    let (_, v_after) = cu(&r);
    assert_eq!(
        v_before, v_after,
        "the stop starts from the commanded state"
    );
    let a_max = scene.limits.cu_accel_max_mps2;
    let mut v_prev = v_after;
    let dt = r.step_s();
    for _ in 0..500 {
        r.step(dt);
        let (_, v) = cu(&r);
        let dv = (v[0] - v_prev[0]).hypot(v[1] - v_prev[1]) / dt;
        assert!(dv <= a_max * (1.0 + 1e-6), "{dv} m/s²");
        v_prev = v;
    }
    assert_eq!(v_prev, [0.0, 0.0]);
    // A reset while enable is stale (not held) clears the latch.
    r.on_reset(r.time_s()).expect("enable is not held");
    assert_eq!(r.state(), RobotState::Idle);
}

fn point(p: Vec<f64>, t: f64) -> JointTrajectoryPoint {
    JointTrajectoryPoint {
        positions: p,
        time_from_start: Duration::from_s(t),
        ..Default::default()
    }
}

#[test]
fn a_partial_joint_trajectory_moves_only_its_joints() {
    let scene = Scene::prototype();
    let kind = PlantKind::Double;
    let mut r = SimRobot::new(scene, RobotOptions::new(kind, [0.6, 0.6, -0.9])).unwrap();
    let before = r.joint_state(0.0).position;
    let mc = before[2] + 0.1;
    r.on_enable(true, 0.0);
    let traj = JointTrajectory {
        joint_names: vec!["mc".into()],
        points: vec![point(vec![mc], 2.0)],
        ..Default::default()
    };
    r.on_trajectory(&traj, 0.0).unwrap();
    run(&mut r, 2.5, f64::INFINITY, |_| {});
    let after = r.joint_state(r.time_s()).position;
    assert_eq!(
        [after[0], after[1], after[3]],
        [before[0], before[1], before[3]]
    );
    assert!(
        (after[2] - mc).abs() < 1e-12,
        "mc {} → {}",
        before[2],
        after[2]
    );
    let su = r.plant_state().su_m;
    assert!(
        (su[2] - (-0.9 - 0.1)).abs() < 1e-3,
        "the SU went down 0.1 m: {su:?}"
    );
    assert_eq!(r.state(), RobotState::Enabled);
}

#[test]
fn hostile_trajectories_are_rejected_or_clamped_never_a_panic() {
    let scene = Scene::prototype();
    let kind = PlantKind::Double;
    let mut r = SimRobot::new(scene, RobotOptions::new(kind, [0.6, 0.6, -0.9])).unwrap();
    r.on_enable(true, 0.0);
    let names = |n: &[&str]| n.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let traj = |n: &[&str], points| JointTrajectory {
        joint_names: names(n),
        points,
        ..Default::default()
    };
    let huge: Vec<_> = (0..1_000_000)
        .map(|i| point(vec![0.6], 1.0 + i as f64 * 1e-3))
        .collect();
    let mut with_vel = point(vec![0.6, 0.6], 1.0);
    with_vel.velocities = vec![0.0];
    let cases: Vec<(JointTrajectory, &str)> = vec![
        (traj(&["cu_x"], vec![point(vec![f64::NAN], 1.0)]), "finite"),
        (
            traj(&["cu_x"], vec![point(vec![f64::INFINITY], 1.0)]),
            "finite",
        ),
        (
            traj(
                &["cu_x"],
                vec![point(vec![0.7], 2.0), point(vec![0.8], 1.0)],
            ),
            "not after",
        ),
        (
            traj(
                &["cu_x"],
                vec![point(vec![0.7], 1.0), point(vec![0.8], 1.0)],
            ),
            "not after",
        ),
        (
            traj(&["cu_z"], vec![point(vec![0.7], 1.0)]),
            "unknown joint",
        ),
        (
            traj(&["mc", "mc"], vec![point(vec![1.0, 1.0], 1.0)]),
            "twice",
        ),
        (
            traj(&["cu_x", "cu_y"], vec![point(vec![0.7], 1.0)]),
            "1 positions for 2",
        ),
        (traj(&["cu_x", "cu_y"], vec![with_vel]), "velocities"),
        (traj(&["cu_x"], vec![]), "no points"),
        (traj(&[], vec![point(vec![], 1.0)]), "no joint names"),
        (traj(&["cu_x"], huge), "at most"),
    ];
    for (k, (t, why)) in cases.iter().enumerate() {
        let err = r
            .on_trajectory(t, 0.0)
            .expect_err(&format!("case {k} accepted"));
        assert!(err.text.contains(why), "case {k}: {err} (wanted {why})");
        assert_eq!(err.kind, RefusalKind::Malformed, "{err}");
    }
    assert_eq!(r.safety().rejected(), cases.len() as u64);
    assert_eq!(r.refused()[&RefusalKind::Malformed], cases.len() as u64);
    assert!(r.diagnostics(0.0).status[0]
        .values
        .iter()
        .any(|kv| kv.key == "last_reject" && kv.value.contains("at most")));
    assert_eq!(
        r.state(),
        RobotState::Enabled,
        "a rejection changes nothing"
    );
    // 1e308: beyond the room, refused with the joint and the limits.
    let far = traj(&["cu_x", "cu_y"], vec![point(vec![1e308, -1e308], 1.0)]);
    let err = r.on_trajectory(&far, 0.0).unwrap_err();
    assert_eq!(err.kind, RefusalKind::PositionLimit, "{err}");
    assert!(
        err.text.contains("joint `cu_x`") && err.text.contains("outside its limits"),
        "{err}"
    );
    let mut fast = point(vec![0.7], 2.0);
    fast.velocities = vec![1e300];
    fast.accelerations = vec![-1e300];
    let err = r
        .on_trajectory(&traj(&["cu_x"], vec![fast]), 0.0)
        .unwrap_err();
    assert!(
        matches!(
            err.kind,
            RefusalKind::PositionLimit | RefusalKind::SpeedLimit | RefusalKind::FinalVelocity
        ),
        "{err}"
    );
    assert_eq!(r.executor().clamps(), 0);
    let d = r.diagnostics(0.0);
    let get = |k: &str| {
        d.status[0]
            .values
            .iter()
            .find(|kv| kv.key == k)
            .map(|kv| kv.value.clone())
    };
    assert_eq!(
        get("refused_malformed").as_deref(),
        Some(cases.len().to_string().as_str())
    );
    assert_eq!(get("refused_position_limit").as_deref(), Some("1"));
    assert_eq!(get("saturations").as_deref(), Some("0"));
    let lim = acroboter::link::joint_set(r.scene(), kind);
    run(&mut r, 0.5, f64::INFINITY, |r| {
        let p = r.joint_state(r.time_s()).position;
        assert!(p[0] >= lim[0].min_m && p[0] <= lim[0].max_m);
        assert!(p.iter().all(|x| x.is_finite()));
    });
    const { assert!(MAX_TRAJECTORY_POINTS < 1_000_000) };
}

#[test]
fn a_heavier_su_and_noisy_sensors_are_options_and_deterministic() {
    let scene = Scene::prototype();
    let kind = PlantKind::Double;
    let plan = plan_for(&scene, kind);
    let traj = trajectory_from_plan(&scene, &plan, kind, 100.0);
    let mut heavy = scene.clone();
    heavy.su.mass_kg *= 1.5;
    let mut opts = RobotOptions::new(kind, su_at(&plan, 0.0));
    opts.plant_scene = Some(heavy);
    opts.noise = Some(SensorNoise {
        position_sd_m: 1e-3,
        seed: 7,
    });
    let go = |opts: &RobotOptions| {
        let mut r = SimRobot::new(scene.clone(), opts.clone()).unwrap();
        r.on_enable(true, 0.0);
        r.on_trajectory(&traj, 0.0).unwrap();
        run(&mut r, plan.path.duration_s(), f64::INFINITY, |_| {});
        let js = r.joint_state(r.time_s());
        let pose = r.su_pose(r.time_s());
        let err = dist(r.plant_state().su_m, su_at(&plan, r.time_s()));
        (js, pose, err)
    };
    let (a, pa, err) = go(&opts);
    let (b, pb, _) = go(&opts);
    // (Debug text: the stage's efforts are NaN, not measured.)
    assert_eq!(
        format!("{a:?} {pa:?}"),
        format!("{b:?} {pb:?}"),
        "the same seed, the same run"
    );
    opts.noise = Some(SensorNoise {
        position_sd_m: 1e-3,
        seed: 8,
    });
    let (c, _, _) = go(&opts);
    assert_ne!(a.position, c.position, "another seed, other noise");
    eprintln!(
        "double, SU 1.5× heavier: SU from the plan at the end {:.3} mm",
        err * 1e3
    );
    assert!(err.is_finite() && err < 0.05, "{err} m");
    assert_eq!(a.name, joint_names(kind));
    assert_eq!(a.effort.len(), 4);
    assert!(
        a.effort[2] > 0.0 && a.effort[3] > 0.0,
        "cable tensions {:?}",
        a.effort
    );
}

/// Inputs of the state table, as the robot receives them.
#[derive(Clone, Copy, Debug)]
enum Input {
    EnableTrue,
    EnableFalse,
    Stop,
    Reset,
    Trajectory,
    /// 0.3 s of clock without enable.
    Wait,
}

/// A double robot brought into `state` (enable held in all but Idle and
/// Tripped, where it went stale).
fn robot_in(state: RobotState) -> SimRobot {
    let mut r = SimRobot::new(
        Scene::prototype(),
        RobotOptions::new(PlantKind::Double, [0.6, 0.6, -0.9]),
    )
    .expect("robot builds");
    let t = 0.1;
    r.step(t);
    match state {
        RobotState::Idle => {}
        RobotState::Enabled => r.on_enable(true, t),
        RobotState::Moving => {
            r.on_enable(true, t);
            r.on_trajectory(&nudge(), t).expect("accepted");
        }
        RobotState::Stopped => {
            r.on_enable(true, t);
            r.on_stop(t);
        }
        RobotState::Tripped => {
            r.on_enable(true, t);
            r.step(0.3);
        }
        RobotState::Fault => r.on_fault("a test", t),
    }
    assert_eq!(r.state(), state);
    r
}

fn nudge() -> JointTrajectory {
    JointTrajectory {
        joint_names: vec!["cu_x".into()],
        points: vec![point(vec![0.65], 5.0)],
        ..Default::default()
    }
}

#[test]
fn every_input_in_every_state() {
    use Input::*;
    use RobotState::*;
    let table = [
        (Idle, [Enabled, Idle, Stopped, Idle, Idle, Idle]),
        (Enabled, [Enabled, Idle, Stopped, Enabled, Moving, Tripped]),
        (Moving, [Moving, Idle, Stopped, Moving, Moving, Tripped]),
        // Enable held: reset refused.
        (
            Stopped,
            [Stopped, Stopped, Stopped, Stopped, Stopped, Stopped],
        ),
        (Tripped, [Tripped, Idle, Stopped, Idle, Tripped, Tripped]),
        (Fault, [Fault, Fault, Fault, Fault, Fault, Fault]),
    ];
    let inputs = [EnableTrue, EnableFalse, Stop, Reset, Trajectory, Wait];
    for (from, want) in table {
        for (input, want) in inputs.iter().zip(want) {
            let mut r = robot_in(from);
            let t = r.time_s();
            let accepted = match input {
                EnableTrue => {
                    r.on_enable(true, t);
                    true
                }
                EnableFalse => {
                    r.on_enable(false, t);
                    true
                }
                Stop => {
                    r.on_stop(t);
                    true
                }
                Reset => r.on_reset(t).is_ok(),
                Trajectory => r.on_trajectory(&nudge(), t).is_ok(),
                Wait => {
                    r.step(0.3);
                    true
                }
            };
            assert_eq!(r.state(), want, "{from:?} × {input:?}");
            let moving_allowed = matches!(want, Moving);
            if matches!(input, Trajectory) {
                assert_eq!(accepted, moving_allowed, "{from:?} × trajectory");
            }
            let d = r.diagnostics(r.time_s());
            assert_eq!(d.status[0].values[0].value, want.name());
        }
    }
    // Stopped with enable released: reset clears it.
    let mut r = robot_in(Stopped);
    r.on_enable(false, r.time_s());
    r.on_reset(r.time_s()).unwrap();
    assert_eq!(r.state(), Idle);
}

#[test]
fn the_rapier_robot_holds_and_reports_its_six_joints() {
    let scene = Scene::prototype();
    let kind = PlantKind::Rapier;
    let plan = plan_for(&scene, kind);
    let mut r = robot_for(&scene, &plan, kind);
    let traj = trajectory_from_plan(&scene, &plan, kind, 100.0);
    assert_eq!(
        traj.joint_names,
        ["cu_x", "cu_y", "mc", "oc1", "oc2", "oc3"]
    );
    assert!(traj.points.iter().all(|p| p.positions.len() == 6));
    r.on_enable(true, 0.0);
    // The planner does not bound the orienting cables' acceleration; where
    // the plan breaks the robot's winch limit, the robot refuses it with the
    // reason and the same path 10 % slower (times × 1.1) is carried out.
    let mut end = plan.path.duration_s();
    if let Err(e) = r.on_trajectory(&traj, 0.0) {
        eprintln!("rapier: the plan as planned is refused: {e}");
        assert_eq!(e.kind, acroboter::link::RefusalKind::AccelLimit, "{e}");
        assert!(e.text.contains("joint `oc"), "{e}");
        let k = 1.1;
        let mut slow = traj.clone();
        for p in &mut slow.points {
            p.time_from_start = Duration::from_s(p.time_from_start.as_s() * k);
            p.velocities.iter_mut().for_each(|v| *v /= k);
            p.accelerations.iter_mut().for_each(|a| *a /= k * k);
        }
        r.on_trajectory(&slow, 0.0)
            .expect("the slower one is accepted");
        end *= k;
    }
    run(&mut r, end + 0.5, f64::INFINITY, |_| {});
    let err = dist(r.plant_state().su_m, su_at(&plan, plan.path.duration_s()));
    eprintln!(
        "rapier: move {end:.3} s, {} steps; SU {:?} from the plan's end {:?}: {:.3} mm",
        r.time_s() / r.step_s(),
        r.plant_state().su_m,
        su_at(&plan, plan.path.duration_s()),
        err * 1e3
    );
    assert_eq!(r.state(), RobotState::Enabled, "{:?}", r.diagnostics(0.0));
    assert_eq!(r.executor().clamps(), 0);
    let js = r.joint_state(r.time_s());
    assert_eq!(js.name.len(), 6);
    assert!(js.effort[2] > 0.0, "MC tension {:?}", js.effort);
    assert!(err < 0.05, "{err} m");
}

#[test]
fn stamps_are_ros_time_to_the_nanosecond_and_convert_back() {
    let mut r = SimRobot::new(
        Scene::prototype(),
        RobotOptions::new(PlantKind::Double, [0.6, 0.6, -0.9]),
    )
    .unwrap();
    let origin = 1_798_000_000_123_456_789_i64;
    r.set_ros_origin_ns(origin);
    let ns = |t: acroboter::link::Time| t.sec as i64 * 1_000_000_000 + t.nanosec as i64;
    assert_eq!(ns(r.ros_time(0.0)), origin);
    assert_eq!(ns(r.ros_time(0.01)) - ns(r.ros_time(0.0)), 10_000_000);
    assert_eq!(ns(r.joint_state(2.5).header.stamp), origin + 2_500_000_000);
    assert!((r.robot_time_of(r.ros_time(12.345)) - 12.345).abs() < 1e-9);
    // A trajectory stamped 1 s ahead in ROS time starts 1 s later on the robot.
    r.on_enable(true, 0.0);
    let mut t = JointTrajectory {
        joint_names: vec!["mc".into()],
        points: vec![point(vec![0.45], 1.0)],
        ..Default::default()
    };
    t.header.stamp = r.ros_time(1.0);
    let mc0 = r.joint_state(0.0).position[2];
    r.on_trajectory(&t, 0.0).unwrap();
    run(&mut r, 0.99, f64::INFINITY, |_| {});
    assert_eq!(
        r.joint_state(r.time_s()).position[2],
        mc0,
        "holds until its start"
    );
    run(&mut r, 2.0, f64::INFINITY, |_| {});
    assert!((r.joint_state(r.time_s()).position[2] - 0.45).abs() < 1e-12);
}
