//! The app driving a stock ros2_control robot: a joint_trajectory_controller
//! (Jazzy) and a joint_state_broadcaster, no acroboter robot process.
//!
//! How it works: a mapping file ([`Ros2ControlMap`], RON, e.g.
//! `assets/ros2_control/cartesian_stage.ron`) names the controller, the
//! controller's joint for each of the plant kind's joints (`cu_x`, `cu_y`,
//! `mc`, …) and each joint's limits. The app publishes
//! `trajectory_msgs/JointTrajectory` on `/<controller>/joint_trajectory` with
//! the controller's joint names, reads `sensor_msgs/JointState` from
//! `/joint_states` (mapped back to the plant's names; the SU is taken as
//! hanging at rest under the winch point, as [`crate::link::command_of_joints`]
//! wants it), and keeps publishing the operator's enable on
//! `/acroboter/enable` (50 Hz while held, one `false` on release) for a
//! watchdog node a lab may run beside the controller.
//!
//! A stock controller has no watchdog, no enable and no stop of its own: it
//! runs the last trajectory it accepted to its end. So the operator's rules
//! are carried out here, in the app:
//! - nothing is sent unless enable is held and no stop is latched;
//! - every trajectory is checked before it is sent as the Jazzy
//!   joint_trajectory_controller checks it on arrival ([`Ros2ControlMap::validate`]:
//!   joint count and names, points, sizes, strictly increasing times, a
//!   final velocity of zero, no efforts, a stamped trajectory that ends in
//!   the past), so a refusal is said here instead of logged on the robot;
//! - on release, STOP, Ctrl+C or link loss (no `/joint_states` for
//!   [`Ros2ControlMap::stale_after_s`]) the app sends a stop trajectory
//!   ([`Ros2ControlMap::stop_trajectory`]): one point at the measured
//!   position plus the braking distance, zero velocity, stamp zero (start
//!   now), its time from start long enough to decelerate every joint within
//!   its acceleration limit. The controller's cubic from the state it holds
//!   (position and velocity) to that point is then a constant deceleration.
//!   An empty trajectory would not do: Jazzy refuses it ("Empty trajectory
//!   received.") and carries on with the old one.
//!
//! What this cannot give without a robot-side watchdog: if the app itself
//! dies (killed, powered off) or its link is cut both ways, nothing reaches
//! the controller and the last trajectory runs to its end.

use super::client::{
    lock, session_metadata, Measured, Request, Ros2ControlStatus, Worker, EVENTS_KEPT,
};
use super::recording::{Recording, RecordingStatus};
use super::teleop::{deviation, percentile, StopFigures, TeleopError, TeleopOptions, TeleopReport};
use crate::inputs::PlantKind;
use crate::inputs::{MoveProgram, Scene};
use crate::link::{
    Bool, Duration, Header, JointState, JointTrajectory, JointTrajectoryPoint, LinkConfig,
    LinkError, Node, Publisher, Subscription, Time, BOOL, JOINT_STATE, JOINT_TRAJECTORY,
};
use crate::log::LogLevel;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicI64, Ordering};
use std::sync::mpsc;
use std::time::Instant;

/// The topic the joint_state_broadcaster publishes on unless the file says.
pub const DEFAULT_JOINT_STATES_TOPIC: &str = "/joint_states";
/// The topic the operator's enable goes on unless the file says.
pub const DEFAULT_ENABLE_TOPIC: &str = "/acroboter/enable";
/// No `/joint_states` this long (unless the file says) is a lost link, s.
pub const DEFAULT_STALE_AFTER_S: f64 = 0.05;
/// The shortest time from start of a stop trajectory, s (two 100 Hz
/// control cycles: a point at 0 s would ask for a jump).
pub const STOP_MIN_S: f64 = 0.02;
/// How far off the stop trajectory may be about when the controller takes
/// it, s: the controller joins the point from the state it holds on
/// arrival, and a point off by `v·δ` adds `6·v·δ/T²` to the deceleration
/// (the cubic's ends), so `T` is made long enough for that too.
pub const STOP_TIMING_ALLOWANCE_S: f64 = 0.01;
/// A joint slower than this is at rest, m/s.
pub const REST_SPEED_MPS: f64 = 1e-3;

/// One joint of the mapping: the controller's joint and its limits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MappedJoint {
    /// The controller's joint name (`stage_x_joint`).
    pub name: String,
    /// The plant's joint it drives (`cu_x`, `cu_y`, `mc`, `link`, `oc1` …).
    pub joint: String,
    /// Smallest position, m.
    pub min_m: f64,
    /// Largest position, m.
    pub max_m: f64,
    /// Largest speed, m/s.
    pub speed_max_mps: f64,
    /// Largest acceleration (a stop decelerates within it), m/s².
    pub accel_max_mps2: f64,
}

/// A ros2_control robot as the app drives it. See the module notes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ros2ControlMap {
    /// The joint_trajectory_controller's name: trajectories go on
    /// `/<controller>/joint_trajectory`.
    pub controller: String,
    /// The plant kind whose joints the robot has.
    pub plant: PlantKind,
    /// Where the joint states come from.
    #[serde(default = "default_joint_states")]
    pub joint_states_topic: String,
    /// Where the operator's enable goes.
    #[serde(default = "default_enable")]
    pub enable_topic: String,
    /// No joint states this long is a lost link (a stop trajectory is sent), s.
    #[serde(default = "default_stale")]
    pub stale_after_s: f64,
    /// Every joint of the plant kind, once.
    pub joints: Vec<MappedJoint>,
}

fn default_joint_states() -> String {
    DEFAULT_JOINT_STATES_TOPIC.into()
}
fn default_enable() -> String {
    DEFAULT_ENABLE_TOPIC.into()
}
fn default_stale() -> f64 {
    DEFAULT_STALE_AFTER_S
}

/// A mapping file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    /// The file could not be read.
    #[error("{file}: {error}")]
    Read {
        /// The file.
        file: String,
        /// Why.
        error: String,
    },
    /// The file is not a mapping.
    #[error("{file}:{line}:{col}: {message}")]
    Syntax {
        /// The file.
        file: String,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        col: usize,
        /// What RON said.
        message: String,
    },
    /// A value breaks a rule.
    #[error("{file}: {field} = {value}: {rule}")]
    Invalid {
        /// The file.
        file: String,
        /// The field (`joints[1].accel_max_mps2`).
        field: String,
        /// Its value.
        value: String,
        /// The rule.
        rule: String,
    },
}

/// A ROS name part: letters, digits, `_` and `/` (no empty part, not
/// starting with a digit).
fn ros_name_ok(s: &str) -> bool {
    !s.is_empty()
        && s.split('/').all(|p| {
            !p.is_empty()
                && !p.starts_with(|c: char| c.is_ascii_digit())
                && p.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        })
}

impl Ros2ControlMap {
    /// Read and check a mapping file.
    pub fn load(path: &Path) -> Result<Ros2ControlMap, MapError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| MapError::Read {
            file: file.clone(),
            error: e.to_string(),
        })?;
        Ros2ControlMap::from_ron_str(&text, &file)
    }

    /// Parse and check a mapping's text (`file` names it in errors).
    pub fn from_ron_str(text: &str, file: &str) -> Result<Ros2ControlMap, MapError> {
        let m: Ros2ControlMap = ron::from_str(text).map_err(|e| MapError::Syntax {
            file: file.into(),
            line: e.position.line,
            col: e.position.col,
            message: e.code.to_string(),
        })?;
        m.check(file)?;
        Ok(m)
    }

    fn check(&self, file: &str) -> Result<(), MapError> {
        let bad = |field: String, value: String, rule: &str| MapError::Invalid {
            file: file.into(),
            field,
            value,
            rule: rule.into(),
        };
        if !ros_name_ok(self.controller.trim_start_matches('/')) {
            return Err(bad(
                "controller".into(),
                format!("{:?}", self.controller),
                "must be a ROS name (letters, digits, `_`, parts joined by `/`)",
            ));
        }
        for (field, topic) in [
            ("joint_states_topic", &self.joint_states_topic),
            ("enable_topic", &self.enable_topic),
        ] {
            if !topic.starts_with('/') || !ros_name_ok(&topic[1..]) {
                return Err(bad(
                    field.into(),
                    format!("{topic:?}"),
                    "must be an absolute ROS topic name (`/joint_states`)",
                ));
            }
        }
        if !(self.stale_after_s > 0.0 && self.stale_after_s <= 0.1) {
            return Err(bad(
                "stale_after_s".into(),
                self.stale_after_s.to_string(),
                "must be in (0, 0.1] s: a lost link must give a stop trajectory within 100 ms",
            ));
        }
        let want = crate::link::joint_names(self.plant);
        for (i, j) in self.joints.iter().enumerate() {
            let f = |k: &str| format!("joints[{i}].{k}");
            if !ros_name_ok(&j.name) || j.name.contains('/') {
                return Err(bad(
                    f("name"),
                    format!("{:?}", j.name),
                    "must be a joint name (letters, digits, `_`)",
                ));
            }
            if !want.contains(&j.joint.as_str()) {
                return Err(bad(
                    f("joint"),
                    format!("{:?}", j.joint),
                    &format!(
                        "must be one of the {} plant's joints: {}",
                        self.plant,
                        want.join(", ")
                    ),
                ));
            }
            if self.joints[..i].iter().any(|o| o.name == j.name) {
                return Err(bad(f("name"), format!("{:?}", j.name), "is mapped twice"));
            }
            if self.joints[..i].iter().any(|o| o.joint == j.joint) {
                return Err(bad(f("joint"), format!("{:?}", j.joint), "is mapped twice"));
            }
            for (k, v) in [("min_m", j.min_m), ("max_m", j.max_m)] {
                if !v.is_finite() {
                    return Err(bad(
                        f(k),
                        v.to_string(),
                        "must be a finite number of metres",
                    ));
                }
            }
            if j.min_m >= j.max_m {
                return Err(bad(
                    f("max_m"),
                    j.max_m.to_string(),
                    &format!("must be above min_m ({})", j.min_m),
                ));
            }
            for (k, v) in [
                ("speed_max_mps", j.speed_max_mps),
                ("accel_max_mps2", j.accel_max_mps2),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(bad(f(k), v.to_string(), "must be a positive number"));
                }
            }
        }
        if let Some(missing) = want
            .iter()
            .find(|w| !self.joints.iter().any(|j| j.joint == **w))
        {
            return Err(bad(
                "joints".into(),
                format!("{} joint(s)", self.joints.len()),
                &format!("the {} plant's joint `{missing}` is not mapped", self.plant),
            ));
        }
        Ok(())
    }

    /// The controller's trajectory topic, `/<controller>/joint_trajectory`.
    pub fn trajectory_topic(&self) -> String {
        format!(
            "/{}/joint_trajectory",
            self.controller.trim_start_matches('/')
        )
    }

    /// The mapped joint driving the plant's joint `joint`.
    fn by_joint(&self, joint: &str) -> Option<&MappedJoint> {
        self.joints.iter().find(|j| j.joint == joint)
    }

    /// `traj` (the plant's joint names) as the controller takes it: names
    /// mapped, efforts dropped (the controller refuses them), checked as
    /// [`Ros2ControlMap::validate`] does at `now_ns` (ns since the Unix epoch).
    pub fn to_controller(
        &self,
        traj: &JointTrajectory,
        now_ns: i64,
    ) -> Result<JointTrajectory, String> {
        let mut out = traj.clone();
        out.joint_names = traj
            .joint_names
            .iter()
            .map(|n| {
                self.by_joint(n)
                    .map(|j| j.name.clone())
                    .ok_or_else(|| format!("joint `{n}` is not in the mapping"))
            })
            .collect::<Result<_, _>>()?;
        for p in &mut out.points {
            p.effort.clear();
        }
        self.validate(&out, now_ns)?;
        Ok(out)
    }

    /// Whether the Jazzy joint_trajectory_controller (default parameters:
    /// no partial goals, no integration, a zero final velocity) accepts
    /// `traj` (the controller's joint names) arriving at `now_ns`, with its
    /// reason when not; also every number finite and within the joints'
    /// position limits, which the controller does not check.
    pub fn validate(&self, traj: &JointTrajectory, now_ns: i64) -> Result<(), String> {
        let dof = self.joints.len();
        if traj.joint_names.len() != dof {
            return Err(format!(
                "joints on the trajectory ({}) don't match the controller's joints ({dof})",
                traj.joint_names.len()
            ));
        }
        let stamp_ns =
            traj.header.stamp.sec as i64 * 1_000_000_000 + traj.header.stamp.nanosec as i64;
        if stamp_ns != 0 {
            let end_ns = stamp_ns
                + traj
                    .points
                    .last()
                    .map_or(0, |p| (p.time_from_start.as_s() * 1e9).round() as i64);
            if end_ns < now_ns {
                return Err(format!(
                    "a trajectory with a non-zero start time ({:.3} s) that ends in the past ({:.3} s before now)",
                    stamp_ns as f64 * 1e-9,
                    (now_ns - end_ns) as f64 * 1e-9
                ));
            }
        }
        for (i, n) in traj.joint_names.iter().enumerate() {
            let Some(j) = self.joints.iter().find(|j| &j.name == n) else {
                return Err(format!("joint `{n}` doesn't match the controller's joints"));
            };
            if traj.joint_names[..i].contains(n) {
                return Err(format!("joint `{n}` appears twice"));
            }
            let _ = j;
        }
        if traj.points.is_empty() {
            return Err("empty trajectory".into());
        }
        if let Some(last) = traj.points.last() {
            for (i, v) in last.velocities.iter().enumerate() {
                if v.abs() > f32::EPSILON as f64 {
                    return Err(format!(
                        "the velocity of joint `{}` at the last point is not zero: {v} m/s",
                        traj.joint_names.get(i).map_or("?", |s| s.as_str())
                    ));
                }
            }
        }
        let mut previous_s = None;
        for (k, p) in traj.points.iter().enumerate() {
            let t = p.time_from_start.as_s();
            if let Some(prev) = previous_s {
                if t <= prev {
                    return Err(format!(
                        "the times of points {} and {k} are not strictly increasing ({prev} s, {t} s)",
                        k - 1
                    ));
                }
            }
            previous_s = Some(t);
            for (field, v, may_be_empty) in [
                ("positions", &p.positions, false),
                ("velocities", &p.velocities, true),
                ("accelerations", &p.accelerations, true),
            ] {
                if !(v.len() == dof || (may_be_empty && v.is_empty())) {
                    return Err(format!(
                        "joint_names has {dof} joints and point {k}'s {field} has {}",
                        v.len()
                    ));
                }
                if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                    return Err(format!("point {k}'s {field} has {x}"));
                }
            }
            if !p.effort.is_empty() {
                return Err("trajectories with efforts are not supported".into());
            }
            for (i, x) in p.positions.iter().enumerate() {
                let j = self
                    .joints
                    .iter()
                    .find(|j| j.name == traj.joint_names[i])
                    .ok_or("a joint is not mapped")?;
                if *x < j.min_m - 1e-9 || *x > j.max_m + 1e-9 {
                    return Err(format!(
                        "joint `{}` at point {k} is at {x:.4} m, outside {} … {} m",
                        j.name, j.min_m, j.max_m
                    ));
                }
            }
        }
        Ok(())
    }

    /// The plant's joints (wire order) from `js`: positions and, where the
    /// broadcaster gives them, velocities. None if a mapped joint is missing
    /// or not finite.
    pub fn plant_joints(&self, js: &JointState) -> Option<(Vec<f64>, Option<Vec<f64>>)> {
        let names = crate::link::joint_names(self.plant);
        let mut p = Vec::with_capacity(names.len());
        let mut v = Vec::with_capacity(names.len());
        for n in names {
            let j = self.by_joint(n)?;
            let i = js.name.iter().position(|x| *x == j.name)?;
            let x = *js.position.get(i)?;
            if !x.is_finite() {
                return None;
            }
            p.push(x);
            v.push(js.velocity.get(i).copied().filter(|v| v.is_finite()));
        }
        let v = v.into_iter().collect::<Option<Vec<f64>>>();
        Some((p, v))
    }

    /// The robot as measured from the plant's joints `p` (m) and `v` (m/s),
    /// wire order: the SU hangs at rest under the winch point.
    pub fn measured(&self, p: &[f64], v: &[f64]) -> Measured {
        let names = crate::link::joint_names(self.plant);
        let zero = vec![0.0; p.len()];
        let c = crate::link::command_of_joints(self.plant, 0.0, p, v, &zero);
        Measured {
            names: names.iter().map(|s| s.to_string()).collect(),
            position: p.to_vec(),
            velocity: v.to_vec(),
            effort: vec![f64::NAN; p.len()],
            su_m: Some(c.su_des),
            su_attitude_xyzw: [0.0, 0.0, 0.0, 1.0],
        }
    }

    /// The stop trajectory (controller names) from the plant's joints at
    /// `p` (m) moving at `v` (m/s), `lead_s` before the controller takes it:
    /// one point, zero velocity, stamp zero. Each joint's point is where it
    /// is when the stop arrives (`p + v·lead_s`) plus its braking distance
    /// `v·T/2`, within its position limits: from there the controller's
    /// cubic is a constant deceleration `v/T`. Its time from start `T` is the
    /// longest of [`STOP_MIN_S`] and, per joint, the shortest `T` with
    /// `|v|/T + 6·|v|·δ/T² ≤ a_max` (δ = [`STOP_TIMING_ALLOWANCE_S`]): the
    /// deceleration stays within the limit though the arrival is off by δ.
    /// Returns the trajectory and `T`.
    pub fn stop_trajectory(&self, p: &[f64], v: &[f64], lead_s: f64) -> (JointTrajectory, f64) {
        let names = crate::link::joint_names(self.plant);
        let lead_s = if lead_s.is_finite() {
            lead_s.clamp(0.0, 0.2)
        } else {
            0.0
        };
        let mut t = STOP_MIN_S;
        for (k, n) in names.iter().enumerate() {
            if let (Some(j), Some(vk)) = (self.by_joint(n), v.get(k)) {
                if vk.is_finite() {
                    let (v, a) = (vk.abs(), j.accel_max_mps2);
                    let d = STOP_TIMING_ALLOWANCE_S;
                    t = t.max((v + (v * v + 24.0 * a * v * d).sqrt()) / (2.0 * a));
                }
            }
        }
        let mut joint_names = Vec::new();
        let mut positions = Vec::new();
        for (k, n) in names.iter().enumerate() {
            let Some(j) = self.by_joint(n) else { continue };
            let (pk, vk) = (
                p.get(k).copied().unwrap_or(f64::NAN),
                v.get(k).copied().unwrap_or(0.0),
            );
            let vk = if vk.is_finite() { vk } else { 0.0 };
            let at = pk + vk * (lead_s + 0.5 * t);
            joint_names.push(j.name.clone());
            positions.push(at.clamp(j.min_m, j.max_m));
        }
        let n = positions.len();
        let traj = JointTrajectory {
            header: Header {
                stamp: Time::default(),
                frame_id: String::new(),
            },
            joint_names,
            points: vec![JointTrajectoryPoint {
                positions,
                velocities: vec![0.0; n],
                accelerations: Vec::new(),
                effort: Vec::new(),
                time_from_start: Duration::from_s(t),
            }],
        };
        (traj, t)
    }

    /// The plant's joints as a `JointState` with the plant's names (for the
    /// session's log).
    pub fn plant_joint_state(&self, stamp: Time, p: &[f64], v: &[f64]) -> JointState {
        JointState {
            header: Header {
                stamp,
                frame_id: String::new(),
            },
            name: crate::link::joint_names(self.plant)
                .iter()
                .map(|s| s.to_string())
                .collect(),
            position: p.to_vec(),
            velocity: v.to_vec(),
            effort: Vec::new(),
        }
    }
}

/// Ctrl+C seen (the handler is installed by [`watch_ctrl_c`]).
static INTERRUPTED: AtomicBool = AtomicBool::new(false);
/// When Ctrl+C was seen, ns since the Unix epoch.
static INTERRUPTED_AT_NS: AtomicI64 = AtomicI64::new(0);

/// Catch Ctrl+C for this process (once): it sets a flag the ros2_control
/// loops read, so they send the stop trajectory before the process ends.
pub fn watch_ctrl_c() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = ctrlc::set_handler(|| {
            INTERRUPTED_AT_NS.store(crate::link::unix_now_ns(), Ordering::SeqCst);
            INTERRUPTED.store(true, Ordering::SeqCst);
        });
    });
}

/// Whether Ctrl+C was pressed (see [`watch_ctrl_c`]).
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// Velocities from two joint samples `dt_s` apart, where the broadcaster
/// gives none.
pub fn differenced(prev: &[f64], now: &[f64], dt_s: f64) -> Vec<f64> {
    prev.iter()
        .zip(now)
        .map(|(a, b)| if dt_s > 1e-4 { (b - a) / dt_s } else { 0.0 })
        .collect()
}

/// The client's topics on a ros2_control robot.
struct Ros2Link {
    joint_states: Subscription<JointState>,
    trajectory: Publisher,
    enable: Publisher,
    // Last: the node outlives its publishers and subscriptions.
    _node: Node,
}

impl Ros2Link {
    /// The node in the root namespace (the controller's topics are
    /// absolute), its topics as `map` names them.
    fn open(config: LinkConfig, map: &Ros2ControlMap) -> Result<Ros2Link, LinkError> {
        let node = Node::open(LinkConfig {
            namespace: "/".into(),
            ..config
        })?;
        Ok(Ros2Link {
            joint_states: node.subscribe(&map.joint_states_topic, JOINT_STATE, 256)?,
            trajectory: node.publisher(&map.trajectory_topic(), JOINT_TRAJECTORY)?,
            enable: node.publisher(&map.enable_topic, BOOL)?,
            _node: node,
        })
    }
}

/// The newest measured joints: when received, the stamp, the time from
/// the stamp to the receipt (where the stamp is on this clock), positions,
/// velocities.
#[derive(Clone)]
struct Joints {
    at: Instant,
    stamp: Time,
    one_way_s: f64,
    p: Vec<f64>,
    v: Vec<f64>,
}

impl Joints {
    /// How long before a stop sent now reaches the controller these
    /// joints were measured, s: their age here and the way back (as long as
    /// the way here).
    fn lead_s(&self) -> f64 {
        self.at.elapsed().as_secs_f64() + 2.0 * self.one_way_s
    }
}

/// The joints of a received joint state (see [`joints_of`]).
fn received(
    map: &Ros2ControlMap,
    r: &crate::link::Received<JointState>,
    prev: Option<&Joints>,
) -> Option<Joints> {
    let now = Instant::now();
    let ago_ns = (crate::link::unix_now_ns() - r.received_ns).max(0) as u64;
    let at = now
        .checked_sub(std::time::Duration::from_nanos(ago_ns))
        .unwrap_or(now);
    let stamp_ns =
        r.msg.header.stamp.sec as i64 * 1_000_000_000 + r.msg.header.stamp.nanosec as i64;
    let one_way_s = (r.received_ns - stamp_ns) as f64 * 1e-9;
    let mut j = joints_of(map, &r.msg, at, prev)?;
    // A stamp on another clock (or none) says nothing of the way.
    j.one_way_s = if (0.0..0.05).contains(&one_way_s) {
        one_way_s
    } else {
        0.0
    };
    Some(j)
}

/// Joints of `js` with velocities (differenced from `prev` where the
/// broadcaster gives none).
fn joints_of(
    map: &Ros2ControlMap,
    js: &JointState,
    at: Instant,
    prev: Option<&Joints>,
) -> Option<Joints> {
    let (p, v) = map.plant_joints(js)?;
    let v = match (v, prev) {
        (Some(v), _) => v,
        (None, Some(q)) => differenced(&q.p, &p, at.duration_since(q.at).as_secs_f64()),
        (None, None) => vec![0.0; p.len()],
    };
    Some(Joints {
        at,
        stamp: js.header.stamp,
        one_way_s: 0.0,
        p,
        v,
    })
}

/// A stop trajectory being watched until the robot rests.
struct Braking {
    cause_at: Instant,
    until: Instant,
}

/// The link to a ros2_control robot for the window (the client's thread).
pub(super) fn run_client(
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
    let mut rec: Option<Recording> = None;
    let mut rec_error: Option<RecordingStatus> = None;
    loop {
        let leaving = w.quit.load(Ordering::SeqCst) || interrupted();
        let now = Instant::now();
        for r in link.joint_states.take() {
            if let Some(j) = received(map, &r, last.as_ref()) {
                if let Some(rc) = &mut rec {
                    rc.joint_states(&map.plant_joint_state(j.stamp, &j.p, &j.v));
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
            if let Some(r) = &mut rec {
                r.operator(LogLevel::Info, "enable released".into());
            }
        } else if !was_held && held {
            if let Some(r) = &mut rec {
                r.operator(LogLevel::Info, "enable held".into());
            }
        }
        was_held = held;
        for r in requests.try_iter() {
            match r {
                Request::Stop => {
                    stop_why = Some("STOP");
                    if let Some(r) = &mut rec {
                        r.operator(LogLevel::Warn, "stop (latched until reset)".into());
                    }
                }
                Request::Reset => {
                    own_events.push(
                        "reset: the stop is cleared here (a stock controller has none to reset)"
                            .into(),
                    );
                    if let Some(r) = &mut rec {
                        r.operator(LogLevel::Info, "reset".into());
                    }
                }
                Request::Trajectory(t, su_path) => {
                    // Checked against the controller's rules by `send`; the
                    // rules of the moment again here (enable may have gone).
                    if held && age_s <= map.stale_after_s && link.trajectory.put(t.as_ref()).is_ok()
                    {
                        sent += 1;
                        commanded = true;
                        braking = None;
                        if let Some(r) = &mut rec {
                            r.sent(&t, su_path.as_deref());
                        }
                    } else {
                        own_events.push("a trajectory was dropped: enable or the joint states went before it could go".into());
                    }
                }
                Request::Record(to) => {
                    if let Some(r) = rec.take() {
                        rec_error = Some(r.finish(session_metadata(&lock(&w.status))));
                    }
                    if let Some((path, scene)) = to {
                        match Recording::create(&path, scene.as_deref()) {
                            Ok(r) => rec = Some(r),
                            Err(e) => {
                                rec_error = Some(RecordingStatus {
                                    path,
                                    error: Some(e.to_string()),
                                    ..RecordingStatus::default()
                                })
                            }
                        }
                    }
                }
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
                    if let Some(r) = &mut rec {
                        r.sent(&t, None);
                        r.operator(LogLevel::Warn, format!("stop trajectory sent: {why}"));
                    }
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
                if st.events.len() >= EVENTS_KEPT {
                    st.events.pop_front();
                }
                if let Some(r) = &mut rec {
                    r.robot_event(&e);
                }
                st.events.push_back(e);
            }
            st.recording = rec
                .as_ref()
                .map(|r| r.status().clone())
                .or(rec_error.clone());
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
            st.state = super::derive_state(alive, st.state_age_s, st.stop_latched, &st.robot_state);
            st.ros2_control = Some(rs.clone());
        }
        if leaving {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    if let Some(r) = rec.take() {
        let done = r.finish(session_metadata(&lock(&w.status)));
        lock(&w.status).recording = Some(done);
    }
    if interrupted() {
        eprintln!("interrupted: stop trajectory sent, enable released");
        std::process::exit(130);
    }
}

/// `teleop` on a stock ros2_control robot (see [`super::teleop`] and the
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
        let at = map.measured(&j.p, &j.v).su_m.unwrap_or([f64::NAN; 3]);
        let d = (0..3)
            .map(|k| (at[k] - program.start_m[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        if d.is_nan() || d > 0.03 {
            return Err(TeleopError::NotAtStart {
                at_m: at,
                distance_m: d,
            });
        }
    }
    let mut rec = match &opts.record {
        Some(path) => Some(
            Recording::create(path, Some(scene)).map_err(|e| TeleopError::Record(e.to_string()))?,
        ),
        None => None,
    };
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
        let su = map.measured(&k.p, &k.v).su_m.unwrap_or([f64::NAN; 3]);
        (0..3)
            .map(|i| (su[i] - target[i]).powi(2))
            .sum::<f64>()
            .sqrt()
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
        m.insert(
            "verdict".into(),
            match &aborted {
                None => "passed".into(),
                Some(why) => format!("stopped: {why}"),
            },
        );
        r.finish(m)
    });
    Ok(TeleopReport {
        program: program.name.clone(),
        moves_sent: sent,
        max_deviation_m: max_dev,
        final_error_m,
        rtt_p50_s: percentile(&mut [], 0.5),
        rtt_p99_s: percentile(&mut [], 0.99),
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

#[cfg(test)]
mod tests {
    use super::*;

    fn map() -> Ros2ControlMap {
        let text = include_str!("../../../assets/ros2_control/cartesian_stage.ron");
        Ros2ControlMap::from_ron_str(text, "cartesian_stage.ron").unwrap_or_else(|e| panic!("{e}"))
    }

    fn traj(points: &[(f64, [f64; 3], [f64; 3])]) -> JointTrajectory {
        JointTrajectory {
            header: Header::default(),
            joint_names: ["stage_x_joint", "stage_y_joint", "winch_joint"]
                .map(String::from)
                .to_vec(),
            points: points
                .iter()
                .map(|(t, p, v)| JointTrajectoryPoint {
                    positions: p.to_vec(),
                    velocities: v.to_vec(),
                    accelerations: Vec::new(),
                    effort: Vec::new(),
                    time_from_start: Duration::from_s(*t),
                })
                .collect(),
        }
    }

    #[test]
    fn the_example_maps_every_joint_of_its_plant() {
        let m = map();
        assert_eq!(m.plant, PlantKind::Single);
        assert_eq!(
            m.trajectory_topic(),
            "/joint_trajectory_controller/joint_trajectory"
        );
        for n in crate::link::joint_names(m.plant) {
            assert!(m.by_joint(n).is_some(), "{n}");
        }
    }

    #[test]
    fn a_bad_mapping_names_the_field_the_value_and_the_rule() {
        let text = include_str!("../../../assets/ros2_control/cartesian_stage.ron");
        let cases = [
            (
                "accel_max_mps2: 3.0",
                "accel_max_mps2: -1.0",
                "accel_max_mps2 = -1",
            ),
            ("joint: \"mc\"", "joint: \"cu_x\"", "is mapped twice"),
            (
                "stale_after_s: 0.05",
                "stale_after_s: 0.5",
                "stale_after_s = 0.5",
            ),
            (
                "controller: \"joint_trajectory_controller\"",
                "controller: \"bad name\"",
                "controller",
            ),
        ];
        for (from, to, want) in cases {
            assert!(text.contains(from), "{from}");
            let e = Ros2ControlMap::from_ron_str(&text.replacen(from, to, 1), "f.ron")
                .expect_err(to)
                .to_string();
            assert!(e.contains(want), "{to}: {e}");
        }
    }

    #[test]
    fn the_checks_follow_the_jazzy_controller() {
        let m = map();
        let ok = traj(&[
            (0.5, [1.0, 1.0, 1.0], [0.1, 0.0, 0.0]),
            (1.0, [1.1, 1.0, 1.0], [0.0; 3]),
        ]);
        assert_eq!(m.validate(&ok, 0), Ok(()));
        let mut t = ok.clone();
        t.points.clear();
        assert!(m.validate(&t, 0).unwrap_err().contains("empty"));
        let mut t = ok.clone();
        t.points[1].velocities[0] = 1.0;
        assert!(m.validate(&t, 0).unwrap_err().contains("not zero"));
        let mut t = ok.clone();
        t.points[1].time_from_start = Duration::from_s(0.5);
        assert!(m
            .validate(&t, 0)
            .unwrap_err()
            .contains("strictly increasing"));
        let mut t = ok.clone();
        t.joint_names.pop();
        assert!(m.validate(&t, 0).unwrap_err().contains("don't match"));
        let mut t = ok.clone();
        t.joint_names[2] = "other".into();
        assert!(m.validate(&t, 0).unwrap_err().contains("`other`"));
        let mut t = ok.clone();
        t.points[0].effort = vec![0.0; 3];
        assert!(m.validate(&t, 0).unwrap_err().contains("efforts"));
        let now_ns = 1_800_000_000_000_000_000i64;
        let mut t = ok.clone();
        t.header.stamp = Time::from_ns((now_ns - 2_000_000_000) as u64);
        assert!(m
            .validate(&t, now_ns)
            .unwrap_err()
            .contains("ends in the past"));
        t.header.stamp = Time::from_ns((now_ns - 500_000_000) as u64);
        assert_eq!(m.validate(&t, now_ns), Ok(()));
    }

    #[test]
    fn a_stop_trajectory_brakes_every_joint_within_its_limit() {
        let m = map();
        let (p, v) = ([1.0, 2.0, 1.0], [0.6, -0.3, 0.2]);
        let (t, dur) = m.stop_trajectory(&p, &v, 0.01);
        assert_eq!(m.validate(&t, 0), Ok(()));
        let pt = &t.points[0];
        assert!((pt.time_from_start.as_s() - dur).abs() < 1e-9);
        for (k, n) in crate::link::joint_names(m.plant).iter().enumerate() {
            let j = m.by_joint(n).unwrap();
            // Constant deceleration v/T over T, ending at p + v·lead + v·T/2,
            // within the limit though the arrival is off by the allowance.
            let d = STOP_TIMING_ALLOWANCE_S;
            let worst = v[k].abs() / dur + 6.0 * v[k].abs() * d / (dur * dur);
            assert!(worst <= j.accel_max_mps2 + 1e-9, "{n}: {worst}");
            let want = p[k] + v[k] * (0.01 + dur / 2.0);
            assert!((pt.positions[k] - want).abs() < 1e-9, "{n}");
        }
        // From every joint's top speed, at rest well within 0.5 s.
        let top: Vec<f64> = crate::link::joint_names(m.plant)
            .iter()
            .map(|n| m.by_joint(n).unwrap().speed_max_mps)
            .collect();
        let (_, dur) = m.stop_trajectory(&p, &top, 0.0);
        assert!(dur < 0.4, "{dur}");
        let (rest, dur) = m.stop_trajectory(&p, &[0.0; 3], 0.0);
        assert_eq!(dur, STOP_MIN_S);
        assert_eq!(rest.points[0].positions, p.to_vec());
    }
}
