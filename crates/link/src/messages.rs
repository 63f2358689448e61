//! The ROS 2 messages of the link, field for field as their `.msg`
//! definitions (Jazzy) declare them, so that serde's order is the CDR order.
//!
//! How it works: each struct mirrors one message type; nested types are
//! structs too (`Header`, `Time`, `Duration`). [`Time`] converts from and to
//! seconds. `std_msgs/msg/Empty` carries the one byte that DDS gives an empty
//! structure (`structure_needs_at_least_one_member`), as rmw implementations do.

use serde::{Deserialize, Serialize};

/// `builtin_interfaces/msg/Time`: seconds and nanoseconds since the epoch of
/// the clock in use (the robot's or the session's).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds within the second, 0 … 999 999 999.
    pub nanosec: u32,
}

impl Time {
    /// The time `t_s` seconds after the clock's epoch (clamped to what `sec` holds).
    pub fn from_s(t_s: f64) -> Time {
        let t = if t_s.is_finite() {
            t_s.clamp(i32::MIN as f64, i32::MAX as f64)
        } else {
            0.0
        };
        let sec = t.floor();
        let nanosec = (((t - sec) * 1e9).round() as u32).min(999_999_999);
        Time {
            sec: sec as i32,
            nanosec,
        }
    }

    /// The time `t_ns` nanoseconds after the clock's epoch (clamped to what
    /// `sec` holds), exactly.
    pub fn from_ns(t_ns: u64) -> Time {
        let sec = (t_ns / 1_000_000_000).min(i32::MAX as u64);
        Time {
            sec: sec as i32,
            nanosec: (t_ns % 1_000_000_000) as u32,
        }
    }

    /// Seconds since the clock's epoch.
    pub fn as_s(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }

    /// Whether this is the zero stamp (for a trajectory: start now).
    pub fn is_zero(&self) -> bool {
        self.sec == 0 && self.nanosec == 0
    }
}

/// `builtin_interfaces/msg/Duration`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Duration {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds within the second.
    pub nanosec: u32,
}

impl Duration {
    /// A duration of `s` seconds (≥ 0).
    pub fn from_s(s: f64) -> Duration {
        let t = Time::from_s(s.max(0.0));
        Duration {
            sec: t.sec,
            nanosec: t.nanosec,
        }
    }

    /// The duration in seconds.
    pub fn as_s(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
}

/// `std_msgs/msg/Header`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// When the data was taken (or, for a trajectory, when it starts).
    pub stamp: Time,
    /// The frame the data is in (`world`).
    pub frame_id: String,
}

/// `sensor_msgs/msg/JointState`: robot → app.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointState {
    /// Stamp and frame.
    pub header: Header,
    /// Joint names ([`crate`]'s joint set of the plant).
    pub name: Vec<String>,
    /// Positions, m or rad.
    pub position: Vec<f64>,
    /// Velocities, m/s or rad/s.
    pub velocity: Vec<f64>,
    /// Efforts: cable tensions, N.
    pub effort: Vec<f64>,
}

/// `trajectory_msgs/msg/JointTrajectoryPoint`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectoryPoint {
    /// Positions, one per joint.
    pub positions: Vec<f64>,
    /// Velocities, one per joint (or none).
    pub velocities: Vec<f64>,
    /// Accelerations, one per joint (or none).
    pub accelerations: Vec<f64>,
    /// Efforts (unused by this link; empty).
    pub effort: Vec<f64>,
    /// When the point is reached, after the trajectory's start.
    pub time_from_start: Duration,
}

/// `trajectory_msgs/msg/JointTrajectory`: app → robot.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectory {
    /// Its start (`stamp`; zero: now) and frame.
    pub header: Header,
    /// The joints it moves (a subset of the robot's moves only those).
    pub joint_names: Vec<String>,
    /// The points, in time order.
    pub points: Vec<JointTrajectoryPoint>,
}

/// `std_msgs/msg/Bool` (the enable signal).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Bool {
    /// The value.
    pub data: bool,
}

/// `std_msgs/msg/Empty` (stop, reset): one byte on the wire, as DDS gives an
/// empty structure.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Empty {
    /// Always 0.
    pub structure_needs_at_least_one_member: u8,
}

/// `std_msgs/msg/String` (events: grips, releases, faults, in words).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StringMsg {
    /// The text.
    pub data: String,
}

/// `geometry_msgs/msg/Point`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// m.
    pub x: f64,
    /// m.
    pub y: f64,
    /// m.
    pub z: f64,
}

/// `geometry_msgs/msg/Quaternion`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Quaternion {
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

/// `geometry_msgs/msg/Pose`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position, m.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

/// `geometry_msgs/msg/PoseStamped`: the SU's pose, robot → app.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Stamp and frame (`world`).
    pub header: Header,
    /// The SU's centre of mass and attitude, world frame.
    pub pose: Pose,
}

/// `diagnostic_msgs/msg/KeyValue`.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct KeyValue {
    /// The key.
    pub key: String,
    /// The value, as text.
    pub value: String,
}

/// `diagnostic_msgs/msg/DiagnosticStatus`.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    /// 0 OK, 1 WARN, 2 ERROR, 3 STALE.
    pub level: u8,
    /// What is reported on (`acroboter robot`).
    pub name: String,
    /// In words (the robot state: `idle`, `enabled`, …).
    pub message: String,
    /// The hardware's id.
    pub hardware_id: String,
    /// The figures (`state`, `command_age_s`, `watchdog_trips`, `clamps`, …).
    pub values: Vec<KeyValue>,
}

/// `diagnostic_msgs/msg/DiagnosticArray`: robot → app.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct DiagnosticArray {
    /// Stamp.
    pub header: HeaderEq,
    /// One status per part.
    pub status: Vec<DiagnosticStatus>,
}

impl DiagnosticArray {
    /// The value of `key` in the first status (the robot's, as `acroboter
    /// robot` sends it: `state`, `watchdog_trips`, `clamps`, …), if given.
    pub fn value(&self, key: &str) -> Option<&str> {
        self.status
            .first()
            .and_then(|s| s.values.iter().find(|kv| kv.key == key))
            .map(|kv| kv.value.as_str())
    }
}

/// [`Header`] for messages that compare exactly (no floats inside).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct HeaderEq {
    /// Stamp.
    pub stamp: Time,
    /// Frame.
    pub frame_id: String,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_convert_both_ways() {
        for t in [0.0, 0.5, 1.25, 12345.678901234, 1e-9] {
            let back = Time::from_s(t).as_s();
            assert!((back - t).abs() < 1e-9, "{t} → {back}");
        }
        assert!(Time::default().is_zero());
        assert_eq!(Time::from_s(f64::NAN), Time::default());
        assert_eq!(Duration::from_s(-1.0), Duration::default());
    }
}
