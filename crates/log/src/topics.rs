//! The channels a run's log has: topic, message type, what it carries.

/// One channel of a log.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Topic {
    /// The topic (`/sim/su_pose`).
    pub name: &'static str,
    /// Its ROS 2 message type (`geometry_msgs/msg/PoseStamped`).
    pub type_name: &'static str,
    /// What it carries, its units and frames.
    pub content: &'static str,
    /// Which logs have it.
    pub in_logs: InLogs,
}

/// Which logs have a channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InLogs {
    /// Runs on a simulated plant (`rehearse`, `simulate --mcap`, the viewer's session).
    Simulated,
    /// Live sessions with a robot (`teleop`, `view --robot`).
    Live,
    /// Both.
    Both,
}

impl InLogs {
    /// Whether a simulated run's log has it.
    pub fn simulated(self) -> bool {
        self != InLogs::Live
    }

    /// Whether a live session's log has it.
    pub fn live(self) -> bool {
        self != InLogs::Simulated
    }
}

/// The plan's joints at each logged instant.
pub const PLANNED_JOINT_STATES: Topic = Topic {
    name: "/planned/joint_states",
    type_name: "sensor_msgs/msg/JointState",
    content: "the joints the plan in force commands (cu_x, cu_y: the CU stage, world frame, m; mc, link, oc1…oc3: cable lengths, m), velocities m/s; no efforts",
    in_logs: InLogs::Both,
};
/// The simulated plant's joints.
pub const SIM_JOINT_STATES: Topic = Topic {
    name: "/sim/joint_states",
    type_name: "sensor_msgs/msg/JointState",
    content: "the joints as the simulated plant carried them out (m, m/s); no efforts (the cables' tensions are on /tensions)",
    in_logs: InLogs::Simulated,
};
/// A robot's measured joints (written by a live session's recorder).
pub const MEASURED_JOINT_STATES: Topic = Topic {
    name: "/measured/joint_states",
    type_name: "sensor_msgs/msg/JointState",
    content: "the robot's joint_states as it sent them (m, m/s; efforts as the robot sent them, N)",
    in_logs: InLogs::Live,
};
/// Where the plan wants the SU.
pub const PLANNED_SU_POSE: Topic = Topic {
    name: "/planned/su_pose",
    type_name: "geometry_msgs/msg/PoseStamped",
    content: "where the plan wants the SU's centre, world frame, m; orientation level (identity)",
    in_logs: InLogs::Both,
};
/// Where the simulated SU is.
pub const SIM_SU_POSE: Topic = Topic {
    name: "/sim/su_pose",
    type_name: "geometry_msgs/msg/PoseStamped",
    content: "the simulated SU's centre, world frame, m, and its attitude (world from SU)",
    in_logs: InLogs::Simulated,
};
/// A robot's measured SU (written by a live session's recorder).
pub const MEASURED_SU_POSE: Topic = Topic {
    name: "/measured/su_pose",
    type_name: "geometry_msgs/msg/PoseStamped",
    content:
        "the SU's centre as the robot measured it, world frame, m, and its attitude (world from SU)",
    in_logs: InLogs::Live,
};
/// The frames.
pub const TF: Topic = Topic {
    name: "/tf",
    type_name: "tf2_msgs/msg/TFMessage",
    content: "world → cu (the winch point, z = 0), world → cc (the cable connector; plants that have one), world → su (the SU's centre and attitude), world → su_planned (where the plan wants the SU, level), m",
    in_logs: InLogs::Both,
};
/// The cables' tensions.
pub const TENSIONS: Topic = Topic {
    name: "/tensions",
    type_name: "sensor_msgs/msg/JointState",
    content: "efforts = cable tensions, N: mc (main cable), link (CC–SU link, double plant); no positions",
    in_logs: InLogs::Both,
};
/// The fans' thrusts.
pub const FANS: Topic = Topic {
    name: "/fans",
    type_name: "sensor_msgs/msg/JointState",
    content: "efforts = fan thrusts, N: fan1 … fan6 (what the stabiliser commanded; 0 for fans the scene lacks)",
    in_logs: InLogs::Simulated,
};
/// Events.
pub const EVENTS: Topic = Topic {
    name: "/events",
    type_name: "rcl_interfaces/msg/Log",
    content: "moves started and ended (INFO, name move), disturbances (INFO/WARN, disturbance), warnings as intervals (WARN, warning.KIND), faults (ERROR, fault)",
    in_logs: InLogs::Both,
};
/// The simulation's clock.
pub const CLOCK: Topic = Topic {
    name: "/clock",
    type_name: "rosgraph_msgs/msg/Clock",
    content: "the simulation's time at each logged instant (s from the run's start; the log time and every stamp of a simulated log are on it)",
    in_logs: InLogs::Simulated,
};
/// Each trajectory a live session sent.
pub const SENT_TRAJECTORY: Topic = Topic {
    name: "/sent/joint_trajectory",
    type_name: "trajectory_msgs/msg/JointTrajectory",
    content: "live sessions: each trajectory as sent to the robot, at its send time (its joints, m, m/s, m/s²; time_from_start after its stamp)",
    in_logs: InLogs::Live,
};
/// A robot's diagnostics.
pub const DIAGNOSTICS: Topic = Topic {
    name: "/diagnostics",
    type_name: "diagnostic_msgs/msg/DiagnosticArray",
    content: "live sessions: the robot's diagnostics as it sent them (its state, watchdog trips, limit clamps, cycle times)",
    in_logs: InLogs::Live,
};
/// The scene.
pub const SCENE: Topic = Topic {
    name: "/scene",
    type_name: "visualization_msgs/msg/MarkerArray",
    content: "once, at the start: the room (ns room, a translucent box), the anchors (ns anchors, spheres; ns anchor_names, their grid indices i,j as text), the obstacles (ns obstacles, boxes; ns obstacle_names, their names as text above them), world frame, m",
    in_logs: InLogs::Both,
};

/// Every channel a log may have, in the order of the README's table.
pub const TOPICS: &[Topic] = &[
    PLANNED_JOINT_STATES,
    SIM_JOINT_STATES,
    MEASURED_JOINT_STATES,
    PLANNED_SU_POSE,
    SIM_SU_POSE,
    MEASURED_SU_POSE,
    TF,
    TENSIONS,
    FANS,
    EVENTS,
    CLOCK,
    SENT_TRAJECTORY,
    DIAGNOSTICS,
    SCENE,
];

/// Rate of the joint states, poses, frames, tensions and fans, Hz of the
/// run's clock.
pub const STATE_RATE_HZ: f64 = 100.0;
