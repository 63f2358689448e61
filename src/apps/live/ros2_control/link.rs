//! The app's topics on a ros2_control robot and the joints it measures.

use super::{differenced, Ros2ControlMap};
use crate::link::{
    JointState, LinkConfig, LinkError, Node, Publisher, Subscription, Time, BOOL, JOINT_STATE,
    JOINT_TRAJECTORY,
};
use std::time::Instant;

/// The client's topics on a ros2_control robot.
pub(super) struct Ros2Link {
    pub(super) joint_states: Subscription<JointState>,
    pub(super) trajectory: Publisher,
    pub(super) enable: Publisher,
    // Last: the node outlives its publishers and subscriptions.
    pub(super) _node: Node,
}

impl Ros2Link {
    /// The node in the root namespace (the controller's topics are
    /// absolute), its topics as `map` names them.
    pub(super) fn open(config: LinkConfig, map: &Ros2ControlMap) -> Result<Ros2Link, LinkError> {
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
pub(super) struct Joints {
    pub(super) at: Instant,
    pub(super) stamp: Time,
    pub(super) one_way_s: f64,
    pub(super) p: Vec<f64>,
    pub(super) v: Vec<f64>,
}

impl Joints {
    /// How long before a stop sent now reaches the controller these
    /// joints were measured, s: their age here and the way back (as long as
    /// the way here).
    pub(super) fn lead_s(&self) -> f64 {
        self.at.elapsed().as_secs_f64() + 2.0 * self.one_way_s
    }
}

/// The joints of a received joint state (see [`joints_of`]).
pub(super) fn received(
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
pub(super) fn joints_of(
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
pub(super) struct Braking {
    pub(super) cause_at: Instant,
    pub(super) until: Instant,
}
