//! The fans on the rapier SU plate.
//!
//! How it works: fan `i` sits at radius R on the plate at the angle
//! `first_angle + 2πi/n` (SU frame) and pushes along the tangent there; each
//! step its thrust is turned into the world by the plate's rotation and
//! applied at its world position, the external push at the centre of mass.

use super::{v3, RapierPlant};
use crate::inputs::Scene;

/// Each fan's position and thrust direction on the plate, SU frame.
pub(super) fn fan_local(scene: &Scene) -> Vec<([f64; 3], [f64; 3])> {
    let n = scene.fans.count as usize;
    (0..n)
        .map(|i| {
            let a = scene.fans.first_angle_rad + i as f64 * 2.0 * std::f64::consts::PI / n as f64;
            let r = scene.fans.radius_m;
            ([r * a.cos(), r * a.sin(), 0.0], [-a.sin(), a.cos(), 0.0])
        })
        .collect()
}

impl RapierPlant {
    /// Apply the fans' `thrust` (N) at their positions and `push_n` at the
    /// centre of mass for the next step; the net external force, N, world.
    pub(super) fn push_su(&mut self, thrust: &[f64; 6], push_n: [f64; 3]) -> [f64; 3] {
        let body = &mut self.world.bodies[self.su];
        let rot = *body.rotation();
        let pos = body.translation();
        body.reset_forces(true);
        let mut ext = push_n;
        for (k, (p, d)) in self.fan_local.iter().enumerate().take(6) {
            if thrust[k] == 0.0 {
                continue;
            }
            let f = rot * v3([d[0] * thrust[k], d[1] * thrust[k], 0.0]);
            body.add_force_at_point(f, pos + rot * v3(*p), true);
            ext = [
                ext[0] + f.x as f64,
                ext[1] + f.y as f64,
                ext[2] + f.z as f64,
            ];
        }
        if push_n != [0.0; 3] {
            body.add_force(v3(push_n), true);
        }
        ext
    }
}
