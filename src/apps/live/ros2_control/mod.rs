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
//!
//! The parts: this file (the mapping, the stop trajectory, Ctrl+C), `jazzy`
//! (the controller's checks), `link` (the topics and the measured joints),
//! `client` (the window's link) and `teleop` (the headless run).

mod client;
mod jazzy;
mod link;
mod teleop;

pub(in crate::apps::live) use client::run_client;
pub use teleop::teleop;

use super::client::Measured;
use crate::inputs::PlantKind;
use crate::link::{Duration, Header, JointState, JointTrajectory, JointTrajectoryPoint, Time};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicI64, Ordering};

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

#[cfg(test)]
mod tests {
    use super::*;

    fn map() -> Ros2ControlMap {
        let text = include_str!("../../../../assets/ros2_control/cartesian_stage.ron");
        Ros2ControlMap::from_ron_str(text, "cartesian_stage.ron").unwrap_or_else(|e| panic!("{e}"))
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
        let text = include_str!("../../../../assets/ros2_control/cartesian_stage.ron");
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
