//! Replay of a recorded log in the viewer (`view --log FILE.mcap`).
//!
//! How it works: [`LogReplay::open`] reads the log ([`crate::log::Log`],
//! recovering what comes before a break) and turns it into samples on the
//! log's clock (0 at its first message): the actual SU (`/measured/su_pose`,
//! else `/sim/su_pose`) with the plan's SU (`/planned/su_pose`, the nearest
//! message in time) as its desired position, and the winch point, the main
//! cable's length and tension from the actual joint states (the tensions
//! from `/tensions` where the joint states carry no efforts). What is missing is
//! named, never fatal: without the plan there is no ghost, without joint
//! states the winch stays where the session has it, without any actual pose
//! the plan is shown as the robot; a log with neither pose is refused. The
//! viewer then draws the sample at its cursor as the robot and the plan as
//! its ghost, the plots show the log up to the cursor, and the timeline
//! becomes the log's: play, pause, the speed slider, scrubbing.

use crate::link::{JointState, PoseStamped};
use crate::log::Log;
use crate::plant::SimSample;
use std::collections::VecDeque;
use std::path::Path;

/// The channels the replay reads, in order of preference for each role.
pub const ACTUAL_POSE_TOPICS: [&str; 2] = ["/measured/su_pose", "/sim/su_pose"];
/// The plan's SU.
pub const PLANNED_POSE_TOPIC: &str = "/planned/su_pose";
/// The actual joints.
pub const ACTUAL_JOINT_TOPICS: [&str; 2] = ["/measured/joint_states", "/sim/joint_states"];
/// The cables' tensions.
pub const TENSIONS_TOPIC: &str = "/tensions";

/// A log being replayed. See the module notes.
#[derive(Clone, Debug)]
pub struct LogReplay {
    /// The file.
    pub path: String,
    /// The samples, on the log's clock (s from its first message), in order.
    pub samples: VecDeque<SimSample>,
    /// The last sample's time, s.
    pub duration_s: f64,
    /// The cursor, s.
    pub cursor_s: f64,
    /// Playing (else paused at the cursor).
    pub playing: bool,
    /// Which channel gave the actual SU.
    pub actual_topic: String,
    /// Whether the plan's SU is in the log (the ghost).
    pub has_plan: bool,
    /// The channels looked for and not found.
    pub missing: Vec<String>,
    /// Where the file broke and what was kept, if it did.
    pub broken: Option<String>,
}

fn pose_of(p: &PoseStamped) -> ([f64; 3], [f64; 4]) {
    let (q, o) = (p.pose.position, p.pose.orientation);
    ([q.x, q.y, q.z], [o.x, o.y, o.z, o.w])
}

/// The message of `v` (time ordered) nearest `t_ns`.
fn nearest<T>(v: &[(u64, T)], t_ns: u64) -> Option<&T> {
    let i = v.partition_point(|(t, _)| *t < t_ns);
    let after = v.get(i);
    let before = i.checked_sub(1).and_then(|k| v.get(k));
    match (before, after) {
        (Some(b), Some(a)) => Some(if t_ns - b.0 <= a.0 - t_ns { &b.1 } else { &a.1 }),
        (Some(b), None) => Some(&b.1),
        (None, Some(a)) => Some(&a.1),
        (None, None) => None,
    }
}

/// The effort of joint `name` in `js` (NaN without it).
fn effort(js: &JointState, name: &str) -> f64 {
    js.name
        .iter()
        .position(|n| n == name)
        .and_then(|i| js.effort.get(i).copied())
        .unwrap_or(f64::NAN)
}

/// A logged value as known or not (a JointState writes NaN for an unknown
/// effort, as ROS has it).
fn known(v: f64) -> Option<f64> {
    (!v.is_nan()).then_some(v)
}

fn joint(js: &JointState, name: &str) -> (f64, f64) {
    match js.name.iter().position(|n| n == name) {
        Some(i) => (
            js.position.get(i).copied().unwrap_or(f64::NAN),
            js.effort.get(i).copied().unwrap_or(f64::NAN),
        ),
        None => (f64::NAN, f64::NAN),
    }
}

impl LogReplay {
    /// Read `path` into samples shaped like `template` (a sample of the
    /// session, for the fields a log does not carry).
    pub fn open(path: &Path, template: &SimSample) -> Result<LogReplay, String> {
        let log = Log::open_recovering(path).map_err(|e| e.to_string())?;
        let name = path.display().to_string();
        let mut missing = Vec::new();
        let read_pose = |topic: &str| -> Result<Vec<(u64, PoseStamped)>, String> {
            log.read::<PoseStamped>(topic).map_err(|e| e.to_string())
        };
        let has = |topic: &str| log.channel(topic).is_some_and(|c| c.count > 0);
        let actual_topic = ACTUAL_POSE_TOPICS.iter().copied().find(|t| has(t));
        if actual_topic.is_none() {
            missing.push(ACTUAL_POSE_TOPICS.join(" or "));
        }
        let planned = if has(PLANNED_POSE_TOPIC) {
            read_pose(PLANNED_POSE_TOPIC)?
        } else {
            missing.push(PLANNED_POSE_TOPIC.into());
            Vec::new()
        };
        let (actual_topic, actual) = match actual_topic {
            Some(t) => (t.to_string(), read_pose(t)?),
            None if !planned.is_empty() => (PLANNED_POSE_TOPIC.to_string(), planned.clone()),
            None => {
                return Err(format!(
                    "{name}: no SU pose to replay: none of {}, {PLANNED_POSE_TOPIC} has a message",
                    ACTUAL_POSE_TOPICS.join(", ")
                ))
            }
        };
        let joints_topic = ACTUAL_JOINT_TOPICS.iter().copied().find(|t| has(t));
        let joints: Vec<(u64, JointState)> = match joints_topic {
            Some(t) => log.read::<JointState>(t).map_err(|e| e.to_string())?,
            None => {
                missing.push(ACTUAL_JOINT_TOPICS.join(" or "));
                Vec::new()
            }
        };
        // The cables' tensions: /tensions (efforts named mc, link), where
        // the joint states carry no efforts.
        let tensions: Vec<(u64, JointState)> = if has(TENSIONS_TOPIC) {
            log.read::<JointState>(TENSIONS_TOPIC)
                .map_err(|e| e.to_string())?
        } else {
            Vec::new()
        };
        let t0_ns = actual.first().map_or(0, |(t, _)| *t);
        let mut samples = VecDeque::with_capacity(actual.len());
        for (t_ns, p) in &actual {
            let mut s = *template;
            s.t_s = (t_ns - t0_ns) as f64 * 1e-9;
            (s.su_m, s.su_attitude_xyzw) = pose_of(p);
            s.su_des_m = nearest(&planned, *t_ns).map_or([f64::NAN; 3], |q| pose_of(q).0);
            s.err_m = (0..3)
                .map(|k| (s.su_m[k] - s.su_des_m[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            s.cc_m = None;
            s.su_vel_mps = [f64::NAN; 3];
            s.fan_thrust_n = [0.0; 6];
            if let Some(js) = nearest(&joints, *t_ns) {
                let (x, _) = joint(js, "cu_x");
                let (y, _) = joint(js, "cu_y");
                if x.is_finite() && y.is_finite() {
                    s.cu_m = [x, y];
                }
                let (mc, tension) = joint(js, "mc");
                s.mc_length_m = mc;
                s.mc_tension_n = tension;
                s.link_tension_n = known(joint(js, "link").1);
            }
            if let Some(ts) = nearest(&tensions, *t_ns) {
                if !s.mc_tension_n.is_finite() {
                    s.mc_tension_n = effort(ts, "mc");
                }
                if !s.link_tension_n.is_some_and(f64::is_finite) {
                    s.link_tension_n = known(effort(ts, "link"));
                }
            }
            samples.push_back(s);
        }
        let broken = log.broken().map(|b| {
            format!(
                "the file breaks at byte {}: {}; {} message(s) before it are shown",
                b.offset, b.rule, b.recovered
            )
        });
        Ok(LogReplay {
            path: name,
            duration_s: samples.back().map_or(0.0, |s| s.t_s),
            samples,
            cursor_s: 0.0,
            playing: true,
            actual_topic,
            has_plan: !planned.is_empty(),
            missing,
            broken,
        })
    }

    /// The sample at the cursor (the last one at or before it).
    pub fn at_cursor(&self) -> Option<&SimSample> {
        let i = self
            .samples
            .partition_point(|s| s.t_s <= self.cursor_s + 1e-9);
        self.samples.get(i.saturating_sub(1))
    }

    /// Advance the cursor by `dt_s` of log time while playing; stop at the end.
    pub fn advance(&mut self, dt_s: f64) {
        if !self.playing || !dt_s.is_finite() {
            return;
        }
        self.cursor_s = (self.cursor_s + dt_s.max(0.0)).min(self.duration_s);
        if self.cursor_s >= self.duration_s {
            self.playing = false;
        }
    }
}
