//! The window's link to a ros2_control robot: the client's thread (see
//! [`crate::apps::live::RobotClient`] and the parent's notes).

use super::link::{received, Braking, Joints, Ros2Link};
use super::{interrupted, watch_ctrl_c, Ros2ControlMap, REST_SPEED_MPS};
use crate::apps::live::client::{
    lock, push_event, Heard, Request, Ros2ControlStatus, SessionLog, Worker,
};
use crate::link::{Bool, LinkConfig};
use crate::log::LogLevel;
use std::sync::atomic::Ordering;
use std::sync::mpsc;
use std::time::Instant;

/// The link to a ros2_control robot for the window (the client's thread).
pub(in crate::apps::live) fn run_client(
    w: Worker,
    config: LinkConfig,
    map: &Ros2ControlMap,
    requests: mpsc::Receiver<Request>,
) {
    watch_ctrl_c();
    let link = match Ros2Link::open(config, map) {
        Ok(l) => l,
        Err(e) => {
            lock(&w.status).error = Some(e.to_string());
            return;
        }
    };
    let mut rs = Ros2ControlStatus {
        trajectory_topic: map.trajectory_topic(),
        joint_states_topic: map.joint_states_topic.clone(),
        enable_topic: map.enable_topic.clone(),
        ..Ros2ControlStatus::default()
    };
    let mut next_enable = Instant::now();
    let mut was_held = false;
    let mut last: Option<Joints> = None;
    let mut loss_stopped = false;
    let mut commanded = false;
    let mut braking: Option<Braking> = None;
    let mut sent = 0u64;
    let mut own_events: Vec<String> = Vec::new();
    let mut log = SessionLog::default();
    let mut tap: Option<mpsc::Sender<Heard>> = None;
    loop {
        let leaving = w.quit.load(Ordering::SeqCst) || interrupted();
        let now = Instant::now();
        for r in link.joint_states.take() {
            if let Some(j) = received(map, &r, last.as_ref()) {
                if log.rec().is_some() || tap.is_some() {
                    let js = map.plant_joint_state(j.stamp, &j.p, &j.v);
                    if let Some(rc) = log.rec() {
                        rc.joint_states(&js);
                    }
                    if let Some(t) = &tap {
                        let _ = t.send(Heard::JointState(js));
                    }
                }
                last = Some(j);
            }
        }
        let age_s = last
            .as_ref()
            .map_or(f64::INFINITY, |j| j.at.elapsed().as_secs_f64());
        let held = !leaving && w.hold.load(Ordering::SeqCst) && !w.latched.load(Ordering::SeqCst);
        // Why a stop trajectory goes now, if one does.
        let mut stop_why: Option<&str> = None;
        if held && now >= next_enable {
            let _ = link.enable.put(&Bool { data: true });
            next_enable = now + std::time::Duration::from_millis(20);
        }
        if was_held && !held {
            let _ = link.enable.put(&Bool { data: false });
            stop_why = Some("enable released");
            log.operator(LogLevel::Info, "enable released");
        } else if !was_held && held {
            log.operator(LogLevel::Info, "enable held");
        }
        was_held = held;
        for r in requests.try_iter() {
            match r {
                Request::Stop => {
                    stop_why = Some("STOP");
                    log.operator(LogLevel::Warn, "stop (latched until reset)");
                }
                Request::Reset => {
                    own_events.push(
                        "reset: the stop is cleared here (a stock controller has none to reset)"
                            .into(),
                    );
                    log.operator(LogLevel::Info, "reset");
                }
                Request::Trajectory(t, su_path) => {
                    // Checked against the controller's rules by `send`; the
                    // rules of the moment again here (enable may have gone).
                    if held && age_s <= map.stale_after_s && link.trajectory.put(t.as_ref()).is_ok()
                    {
                        sent += 1;
                        commanded = true;
                        braking = None;
                        if let Some(r) = log.rec() {
                            r.sent(&t, su_path.as_deref());
                        }
                    } else {
                        own_events.push("a trajectory was dropped: enable or the joint states went before it could go".into());
                    }
                }
                Request::Record(r) => log.apply(r, &w.status),
                Request::Tap(to) => tap = Some(to),
            }
        }
        // The link lost (joint states stale) while the robot may move.
        if age_s > map.stale_after_s && last.is_some() && (held || commanded) && !loss_stopped {
            stop_why.get_or_insert("the joint states stopped (link lost)");
            loss_stopped = true;
        }
        if age_s <= map.stale_after_s {
            loss_stopped = false;
        }
        // Leaving (the window closed, Ctrl+C): a stop trajectory whatever
        // was sent, as the last word to the controller.
        if leaving {
            stop_why = Some(if interrupted() {
                "Ctrl+C"
            } else {
                "the app is closing"
            });
        }
        if let Some(why) = stop_why {
            match &last {
                Some(j) => {
                    let (t, dur) = map.stop_trajectory(&j.p, &j.v, j.lead_s());
                    let ok = link.trajectory.put(&t).is_ok();
                    let after_s = now.elapsed().as_secs_f64();
                    rs.stops_sent += u64::from(ok);
                    rs.last_stop = Some((why.to_string(), after_s, dur));
                    rs.last_time_to_rest_s = None;
                    own_events.push(format!(
                        "stop trajectory sent ({why}): {:.1} ms after, braking over {dur:.3} s",
                        after_s * 1e3
                    ));
                    if let Some(r) = log.rec() {
                        r.sent(&t, None);
                    }
                    log.operator(LogLevel::Warn, &format!("stop trajectory sent: {why}"));
                    commanded = false;
                    braking = Some(Braking {
                        cause_at: now,
                        until: now + std::time::Duration::from_secs_f64(dur + 1.0),
                    });
                }
                None => own_events.push(format!(
                    "{why}: no joint states yet, so no stop trajectory could be made"
                )),
            }
        }
        if let (Some(b), Some(j)) = (&braking, &last) {
            if j.at > b.cause_at && j.v.iter().all(|v| v.abs() < REST_SPEED_MPS) {
                let s = j.at.duration_since(b.cause_at).as_secs_f64();
                rs.last_time_to_rest_s = Some(s);
                own_events.push(format!("at rest {:.0} ms after the stop's cause", s * 1e3));
                braking = None;
            } else if now > b.until {
                own_events.push("not at rest 1 s after the stop trajectory's end".into());
                braking = None;
            }
        }
        {
            let mut st = lock(&w.status);
            for e in own_events.drain(..) {
                if let Some(r) = log.rec() {
                    r.robot_event(&e);
                }
                push_event(&mut st, e);
            }
            st.recording = log.status();
            st.enable_held = held;
            st.stop_latched = w.latched.load(Ordering::SeqCst);
            st.trajectories_sent = sent;
            st.state_age_s = age_s;
            st.measured = last.as_ref().map(|j| map.measured(&j.p, &j.v));
            // What the robot does, as far as its joints say: it reports no
            // state of its own.
            let moving = last
                .as_ref()
                .is_some_and(|j| j.v.iter().any(|v| v.abs() >= REST_SPEED_MPS));
            st.robot_state = last.as_ref().map(|_| {
                if moving {
                    "moving"
                } else if held {
                    "enabled"
                } else {
                    "idle"
                }
                .to_string()
            });
            // Present while its joint states come (a stock robot has no
            // liveliness of the acroboter robot's node).
            let alive = age_s < 2.0;
            st.state = crate::apps::live::derive_state(
                alive,
                st.state_age_s,
                st.stop_latched,
                &st.robot_state,
            );
            st.ros2_control = Some(rs.clone());
        }
        if leaving {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    log.close(&w.status);
    if interrupted() {
        eprintln!("interrupted: stop trajectory sent, enable released");
        std::process::exit(130);
    }
}
