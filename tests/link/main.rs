//! The robot link: the robot process, the wire against independent ROS 2 peers, TLS, the ros2_control interface.

#[path = "../common/mod.rs"]
mod common;
#[path = "../secure_pki/mod.rs"]
mod secure_pki;

mod link_process;
mod link_robot;
mod link_tls;
mod link_wire;
mod ros2_control;
