#![doc = include_str!("../README.md")]
//!
//! The link layer (the fourth of eight): what goes between the app and a robot, and a simulated robot
//! that speaks it.
//!
//! How it works: `messages` holds the ROS 2 messages the link carries
//! (`sensor_msgs/JointState`, `trajectory_msgs/JointTrajectory`,
//! `std_msgs/Bool` and `Empty`, `geometry_msgs/PoseStamped`,
//! `diagnostic_msgs/DiagnosticArray`) as plain serde structs in the field
//! order of their definitions, so their CDR is the ROS 2 wire format.
//! `joints` names the joints a robot is driven by (a Cartesian stage for the
//! CU and the winches) and turns a plan into a joint trajectory;
//! `executor` carries trajectories out on the robot's clock; `safety` is
//! the robot-side state machine (enable watchdog, latched stop, reset); and
//! `robot` puts them around a plant as a simulated robot. The wire:
//! `cdr` (the payloads), `type_hash` (RIHS01 hashes from the definitions),
//! `keys` (rmw_zenoh's keys, liveliness tokens, attachments), `node` (a
//! ROS 2 node on a Zenoh session) and `secure` (its TLS with mutual
//! authentication and the access control on who may command the robot). Nothing here
//! draws or knows an app; the viewer and the headless commands both use it.
//!
//! Dependencies inside the layer run one way: messages, then joints, then the
//! executor and the safety rules, then the robot.

mod cdr;
mod executor;
mod joints;
mod keys;
mod messages;
mod node;
mod robot;
mod safety;
mod secure;
mod type_hash;

pub use cdr::{decode, encode, CdrError, CDR_LE_HEADER, MAX_PAYLOAD_BYTES};
pub use executor::{Refusal, RefusalKind, TrajectoryExecutor, START_TOLERANCE_M};
pub use joints::{
    command_of_joints, joint_names, joint_set, joints_of_command, trajectory_from_plan, JointSpec,
    MAX_TRAJECTORY_POINTS,
};
pub use keys::{
    fully_qualified, gid_of, mangle, topic_key, unix_now_ns, Attachment, Entity, Token,
};
pub use messages::{
    Bool, DiagnosticArray, DiagnosticStatus, Duration, Empty, Header, HeaderEq, JointState,
    JointTrajectory, JointTrajectoryPoint, KeyValue, Point, Pose, PoseStamped, Quaternion,
    StringMsg, Time,
};
pub use node::{
    arrivals, check_endpoint, check_namespace, LinkConfig, LinkError, Node, Publisher, Received,
    Router, Subscription, Watch, DEFAULT_NAMESPACE, RMW_ZENOH_CONNECT, RMW_ZENOH_LISTEN,
    ROUTER_LISTEN,
};
pub use robot::{Command, Report, RobotOptions, SensorNoise, SimRobot};
pub use safety::{Action, RobotState, Safety, WATCHDOG_DEFAULT_MS};
pub use secure::{
    access_control, check_endpoint_mode, check_secure, secure_entries, tls_warning, BadOption,
    Secure, TlsFiles, COMMAND_TOPICS, OPEN_TOPICS,
};
pub use type_hash::{
    type_hash, MessageType, BOOL, DEFINITIONS, DIAGNOSTIC_ARRAY, EMPTY, HEADER, JOINT_STATE,
    JOINT_TRAJECTORY, MESSAGE_TYPES, POSE_STAMPED, STRING,
};
