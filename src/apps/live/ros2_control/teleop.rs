//! `teleop` on a ros2_control robot (see the parent's notes).

use super::link::{received, Joints, Ros2Link};
use super::{interrupted, watch_ctrl_c, Ros2ControlMap, INTERRUPTED_AT_NS, REST_SPEED_MPS};
use crate::apps::live::recording::Recording;
use crate::apps::live::teleop::{check_at_start, deviation, distance_m, open_recording, verdict};
use crate::apps::live::{StopFigures, TeleopError, TeleopOptions, TeleopReport};
use crate::inputs::{MoveProgram, Scene};
use crate::link::{Bool, JointTrajectory, LinkConfig};
use crate::log::LogLevel;
use std::sync::atomic::Ordering;
use std::time::Instant;

/// `teleop` on a stock ros2_control robot (see [`crate::apps::live::teleop()`] and the
/// module notes): the program's moves sent as the controller's
/// trajectories while enable is held (published on the enable topic at 50
/// Hz), the measured joints compared with them; at the end, on an abort,
/// on Ctrl+C or when the joint states stop, enable is released and a stop
/// trajectory sent, and the robot watched until it rests.
pub fn teleop(
    scene: &Scene,
    program: &MoveProgram,
    plans: &[crate::plant::Active],
    config: LinkConfig,
    map: &Ros2ControlMap,
    opts: &TeleopOptions,
) -> Result<TeleopReport, TeleopError> {
    if opts.plant != map.plant {
        return Err(TeleopError::Rehearsal(format!(
            "the program is checked on the {} plant and the mapping drives a {} plant (give --plant {})",
            opts.plant, map.plant, map.plant
        )));
    }
    watch_ctrl_c();
    let link = Ros2Link::open(config, map)?;
    let waited = Instant::now();
    let mut last: Option<Joints> = None;
    let take = |last: &mut Option<Joints>, rec: &mut Option<Recording>| {
        for r in link.joint_states.take() {
            if let Some(j) = received(map, &r, last.as_ref()) {
                if let Some(rc) = rec {
                    rc.joint_states(&map.plant_joint_state(j.stamp, &j.p, &j.v));
                }
                *last = Some(j);
            }
        }
    };
    while last.is_none() {
        if waited.elapsed().as_secs_f64() > opts.connect_timeout_s {
            return Err(TeleopError::NoJointStates {
                topic: map.joint_states_topic.clone(),
                timeout_s: opts.connect_timeout_s,
                joints: map
                    .joints
                    .iter()
                    .map(|j| j.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        }
        if interrupted() {
            return Err(TeleopError::Rehearsal(
                "interrupted before anything was sent".into(),
            ));
        }
        take(&mut last, &mut None);
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    if let Some(j) = &last {
        check_at_start(
            map.measured(&j.p, &j.v).su_m.unwrap_or([f64::NAN; 3]),
            program,
        )?;
    }
    let mut rec = open_recording(scene, opts)?;
    // Every trajectory mapped and checked before anything moves.
    let mut trajs = Vec::new();
    for (i, a) in plans.iter().enumerate().skip(1) {
        let t = crate::link::trajectory_from_plan(scene, &a.plan, opts.plant, opts.rate_hz);
        let c = map
            .to_controller(&t, crate::link::unix_now_ns())
            .map_err(|e| {
                TeleopError::Rehearsal(format!("move {i}: the controller would refuse it: {e}"))
            })?;
        trajs.push((a.t0_s, t, c, &a.plan.path));
    }
    if let Some(r) = &mut rec {
        r.operator(
            LogLevel::Info,
            format!(
                "teleop of program `{}` on the ros2_control controller {}: {} moves checked; enable held",
                program.name,
                map.trajectory_topic(),
                trajs.len()
            ),
        );
    }
    let names = crate::link::joint_names(opts.plant);
    let started = Instant::now();
    let end_s = plans.last().map_or(0.0, |a| a.end_s()) + 0.5;
    let (mut sent, mut max_dev) = (0usize, 0.0f64);
    let mut aborted: Option<String> = None;
    let mut current: Option<(f64, &JointTrajectory)> = None;
    let mut next_enable_s = 0.0;
    // The cause of the stop trajectory and when it happened.
    let cause: (String, Instant) = loop {
        let now_s = started.elapsed().as_secs_f64();
        if interrupted() {
            let at_ns = INTERRUPTED_AT_NS.load(Ordering::SeqCst);
            let ago =
                std::time::Duration::from_nanos((crate::link::unix_now_ns() - at_ns).max(0) as u64);
            aborted = Some("interrupted (Ctrl+C): the operator let go".into());
            break (
                "Ctrl+C".into(),
                Instant::now().checked_sub(ago).unwrap_or_else(Instant::now),
            );
        }
        if now_s >= next_enable_s {
            let _ = link.enable.put(&Bool { data: true });
            next_enable_s = now_s + 0.02;
        }
        if let Some((t0, _, c, path)) = trajs.get(sent) {
            if now_s >= *t0 {
                link.trajectory.put(c)?;
                current = Some((now_s, &trajs[sent].1));
                sent += 1;
                if let Some(r) = &mut rec {
                    r.sent(&trajs[sent - 1].1, Some(path));
                }
            }
        }
        let before = last.as_ref().map(|j| j.at);
        take(&mut last, &mut rec);
        if let (Some((sent_s, traj)), Some(j)) = (current, &last) {
            if Some(j.at) != before {
                let js = map.plant_joint_state(j.stamp, &j.p, &j.v);
                if let Some(dev) = deviation(&js, traj, now_s - sent_s, names) {
                    max_dev = max_dev.max(dev);
                    if dev > opts.tolerance_m {
                        aborted = Some(format!(
                            "a measured joint is {dev:.3} m from the trajectory (tolerance {} m)",
                            opts.tolerance_m
                        ));
                        break ("deviation".into(), Instant::now());
                    }
                }
            }
        }
        if let Some(j) = &last {
            let stale_at = j.at + std::time::Duration::from_secs_f64(map.stale_after_s);
            if Instant::now() > stale_at {
                aborted = Some(format!(
                    "no joint states for {:.0} ms: the link is lost",
                    map.stale_after_s * 1e3
                ));
                break ("link lost".into(), stale_at);
            }
        }
        if now_s > end_s {
            break ("enable released at the end".into(), Instant::now());
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    };
    // Release and stop: the enable's `false`, then the stop trajectory.
    let _ = link.enable.put(&Bool { data: false });
    let Some(j) = last.clone() else {
        return Err(TeleopError::NoJointStates {
            topic: map.joint_states_topic.clone(),
            timeout_s: opts.connect_timeout_s,
            joints: String::new(),
        });
    };
    let (stop, braking_s) = map.stop_trajectory(&j.p, &j.v, j.lead_s());
    link.trajectory.put(&stop)?;
    let latency_ms = cause.1.elapsed().as_secs_f64() * 1e3;
    if let Some(r) = &mut rec {
        r.sent(&stop, None);
        r.operator(
            LogLevel::Warn,
            format!(
                "enable released; stop trajectory sent ({}), {latency_ms:.1} ms after",
                cause.0
            ),
        );
    }
    // Watched until every joint rests (or a second past its braking).
    let mut time_to_rest_ms = None;
    let watch_until = Instant::now() + std::time::Duration::from_secs_f64(braking_s + 1.0);
    while Instant::now() < watch_until {
        let before = last.as_ref().map(|j| j.at);
        take(&mut last, &mut rec);
        if let Some(k) = &last {
            if Some(k.at) != before
                && k.at > cause.1
                && k.v.iter().all(|v| v.abs() < REST_SPEED_MPS)
            {
                time_to_rest_ms = Some(k.at.duration_since(cause.1).as_secs_f64() * 1e3);
                break;
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let target = program.moves.last().map_or(program.start_m, |m| m.target_m);
    let final_error_m = last.as_ref().map_or(f64::NAN, |k| {
        distance_m(
            map.measured(&k.p, &k.v).su_m.unwrap_or([f64::NAN; 3]),
            target,
        )
    });
    let state = match &time_to_rest_ms {
        Some(_) => "at rest",
        None => "not seen at rest",
    }
    .to_string();
    let recording = rec.map(|r| {
        let mut m = std::collections::BTreeMap::new();
        m.insert("program".into(), program.name.clone());
        m.insert("interface".into(), "ros2_control".into());
        m.insert("controller".into(), map.trajectory_topic());
        m.insert("moves_sent".into(), sent.to_string());
        m.insert("max_deviation_m".into(), format!("{max_dev:.6}"));
        m.insert("stop_cause".into(), cause.0.clone());
        m.insert("stop_latency_ms".into(), format!("{latency_ms:.3}"));
        if let Some(t) = time_to_rest_ms {
            m.insert("time_to_rest_ms".into(), format!("{t:.1}"));
        }
        m.insert("verdict".into(), verdict(&aborted));
        r.finish(m)
    });
    Ok(TeleopReport {
        program: program.name.clone(),
        moves_sent: sent,
        max_deviation_m: max_dev,
        final_error_m,
        // A stock controller answers no ping.
        rtt_p50_s: f64::NAN,
        rtt_p99_s: f64::NAN,
        pings: 0,
        robot_state: state,
        aborted,
        recording,
        interface: "ros2_control".into(),
        stop: Some(StopFigures {
            why: cause.0,
            latency_ms,
            braking_s,
            speeds_mps: j.v.clone(),
            time_to_rest_ms,
        }),
    })
}
