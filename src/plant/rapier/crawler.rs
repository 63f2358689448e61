//! The crawler in the rapier world: the bar and the arm as kinematic bodies.
//!
//! How it works: the gait gives the crawler's joints for the winch point at
//! each instant (the anchor gripped, the bar's angle, the arm's angle and
//! extension); the bar's centre is half a spacing from the anchor along the
//! bar, the arm's centre half its extension from there. At the start they are
//! teleported there, afterwards set as the next kinematic pose of each step.

use super::{a3, v3, RapierPlant};
use crate::plant::ActuatorCommand;

impl RapierPlant {
    /// Put the bar and arm where the gait's joints are for the winch at `cmd`
    /// (teleported at the start, as the next kinematic pose afterwards).
    pub(super) fn place_crawler(&mut self, cmd: &ActuatorCommand, next: bool) {
        let j = self.gait.joints_at(
            cmd.t_s - self.gait_t0_s,
            [cmd.s[0], cmd.s[1]],
            [cmd.s_vel[0], cmd.s_vel[1]],
            [cmd.s_acc[0], cmd.s_acc[1]],
        );
        let d = self.gait.spacing_m;
        let a = [j.anchor.0 as f64 * d, j.anchor.1 as f64 * d];
        let (s1, c1) = j.q[0].sin_cos();
        let mid = [a[0] + 0.5 * d * c1, a[1] + 0.5 * d * s1];
        let arm_angle = j.q[0] + j.q[1];
        let arm_c = [
            mid[0] + 0.5 * j.q[2] * arm_angle.cos(),
            mid[1] + 0.5 * j.q[2] * arm_angle.sin(),
        ];
        let z = self.ceiling_z;
        for (h, centre, yaw) in [
            (self.bar, [mid[0], mid[1], z], j.q[0]),
            (self.arm, [arm_c[0], arm_c[1], z], arm_angle),
        ] {
            let rot = rapier3d::math::Rotation::from_rotation_z(yaw as f32);
            let body = &mut self.world.bodies[h];
            if next {
                body.set_next_kinematic_translation(v3(centre));
                body.set_next_kinematic_rotation(rot);
            } else {
                body.set_translation(v3(centre), true);
                body.set_rotation(rot, true);
            }
        }
    }

    /// The crawler's bodies now: the bar's centre (the bar's midpoint, where the
    /// arm turns), the arm's centre, and the winch body, world frame, m.
    pub fn crawler_pose(&self) -> ([f64; 3], [f64; 3], [f64; 3]) {
        (
            a3(self.world.bodies[self.bar].translation()),
            a3(self.world.bodies[self.arm].translation()),
            a3(self.world.bodies[self.cu].translation()),
        )
    }
}
