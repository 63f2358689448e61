//! The rapier platform's cables and winches.
//!
//! How it works: each cable is a rope impulse joint (it pulls only when
//! stretched): the MC from the winch body to the CC, three orienting ropes
//! from the CC to the SU's attachment points. A winch sets its rope's length
//! limit to the commanded length and drives the rope's LinX motor at the
//! commanded rate. A rope counts as slack when its ends are more than 1 mm
//! closer than its commanded length.

use super::bodies::Bodies;
use super::{a3, dist, v3, RapierPlant};
use crate::inputs::Scene;
use crate::plant::ActuatorCommand;
use rapier3d::prelude::*;

/// How much shorter than commanded a rope's span may be before it counts as slack, m.
const SLACK_TOLERANCE_M: f64 = 1e-3;

/// The ropes [`insert_ropes`] made.
pub(super) struct Ropes {
    pub(super) mc: ImpulseJointHandle,
    pub(super) ocs: Vec<ImpulseJointHandle>,
    /// The orienting cables' attachment points on the SU, SU frame, m.
    pub(super) attach: [[f64; 3]; 3],
    /// The winch motors' factor.
    pub(super) factor: f32,
}

/// The MC and the orienting ropes at the lengths of `cmd0`, their motors at rest.
pub(super) fn insert_ropes(
    world: &mut PhysicsWorld,
    scene: &Scene,
    cmd0: &ActuatorCommand,
    b: &Bodies,
) -> Ropes {
    let factor = scene.sim.rapier_winch_motor_factor as f32;
    let mut mc_joint = RopeJointBuilder::new(cmd0.l1[0] as f32)
        .contacts_enabled(false)
        .build();
    mc_joint.set_motor_velocity(0.0, factor);
    let mc = world.impulse_joints.insert(b.cu, b.cc, mc_joint, true);
    let attach = scene.attachments_in_su_m();
    let mut ocs = Vec::new();
    for (k, a) in attach.iter().enumerate() {
        let mut j = RopeJointBuilder::new(cmd0.oc_length_m[k] as f32)
            .local_anchor2(v3(*a))
            .contacts_enabled(false)
            .build();
        j.set_motor_velocity(0.0, factor);
        ocs.push(world.impulse_joints.insert(b.cc, b.su, j, true));
    }
    Ropes {
        mc,
        ocs,
        attach,
        factor,
    }
}

impl RapierPlant {
    /// Every winch to the length and rate of `next`.
    pub(super) fn set_ropes(&mut self, next: &ActuatorCommand) {
        let factor = self.factor;
        let mut set_rope = |h: ImpulseJointHandle, len: f64, rate: f64| {
            if let Some(j) = self.world.impulse_joints.get_mut(h, true) {
                j.data.set_limits(JointAxis::LinX, [0.0, len as f32]);
                j.data
                    .set_motor_velocity(JointAxis::LinX, rate as f32, factor);
            }
        };
        set_rope(self.mc, next.l1[0], next.l1[1]);
        for (k, &h) in self.ocs.iter().enumerate() {
            set_rope(h, next.oc_length_m[k], next.oc_rate_mps[k]);
        }
    }

    /// Whether any rope's ends are closer than `cmd` has its length.
    pub(super) fn any_rope_slack(&self, cmd: &ActuatorCommand) -> bool {
        let body = &self.world.bodies[self.su];
        let su_p = a3(body.translation());
        let cc_p = a3(self.world.bodies[self.cc].translation());
        let cu_p = a3(self.world.bodies[self.cu].translation());
        let mut slack = dist(cu_p, cc_p) < cmd.l1[0] - SLACK_TOLERANCE_M;
        let q = *body.rotation();
        for (k, a) in self.attach.iter().enumerate() {
            let p = a3(q * v3(*a));
            slack |= dist(cc_p, [su_p[0] + p[0], su_p[1] + p[1], su_p[2] + p[2]])
                < cmd.oc_length_m[k] - SLACK_TOLERANCE_M;
        }
        slack
    }
}
