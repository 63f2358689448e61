//! Layer 4, link: what goes between the app and a robot, and a simulated robot
//! that speaks it.
//!
//! How it works: [`messages`] holds the ROS 2 messages the link carries
//! (`sensor_msgs/JointState`, `trajectory_msgs/JointTrajectory`,
//! `std_msgs/Bool` and `Empty`, `geometry_msgs/PoseStamped`,
//! `diagnostic_msgs/DiagnosticArray`) as plain serde structs in the field
//! order of their definitions, so their CDR is the ROS 2 wire format. Nothing
//! here draws or knows an app; the viewer and the headless commands both use it.

mod cdr;
mod keys;
mod messages;
mod node;
mod type_hash;

pub use cdr::*;
pub use keys::*;
pub use messages::*;
pub use node::*;
pub use type_hash::*;
