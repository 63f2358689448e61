//! The rapier platform's bodies and the room.
//!
//! How it works: the winch point, the crawler's bar and arm are kinematic
//! bodies (placed, never pushed); the CC and the SU are dynamic, with the
//! masses and inertias of the scene put in by hand (their colliders have no
//! density). The room's floor and walls are thin fixed boxes just outside its
//! bounds, each obstacle a fixed box; every fixed collider keeps its name for
//! the contact reports.

use super::{v3, V3};
use crate::inputs::Scene;
use crate::planning::Sample;
use crate::plant::{ActuatorCommand, SimOptions};
use rapier3d::prelude::*;

/// The bodies [`insert_bodies`] made, with the masses it gave them, kg.
pub(super) struct Bodies {
    pub(super) cu: RigidBodyHandle,
    pub(super) bar: RigidBodyHandle,
    pub(super) arm: RigidBodyHandle,
    pub(super) cc: RigidBodyHandle,
    pub(super) su: RigidBodyHandle,
    pub(super) su_collider: ColliderHandle,
    pub(super) m_su: f64,
    pub(super) m_cc: f64,
}

/// Radius of the CC's sphere, m.
const CC_RADIUS_M: f32 = 0.02;

/// Half thickness of the room's floor and walls, m.
const WALL_HALF_M: f64 = 0.05;

/// The winch point at `cmd0`, the crawler, the CC and the SU where the plan's
/// first sample `s0` has them.
pub(super) fn insert_bodies(
    world: &mut PhysicsWorld,
    scene: &Scene,
    opts: &SimOptions,
    cmd0: &ActuatorCommand,
    s0: &Sample,
) -> Bodies {
    let cu = world
        .bodies
        .insert(RigidBodyBuilder::kinematic_position_based().translation(v3(cmd0.s)));
    let bar = world
        .bodies
        .insert(RigidBodyBuilder::kinematic_position_based());
    let arm = world
        .bodies
        .insert(RigidBodyBuilder::kinematic_position_based());
    let r_cc = CC_RADIUS_M;
    let m_cc = scene.cc.mass_kg as f32;
    let cc = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(v3(s0.cc_m))
            .additional_mass_properties(MassProperties::new(
                V3::ZERO,
                m_cc,
                V3::splat(0.4 * m_cc * r_cc * r_cc),
            ))
            .can_sleep(false),
    );
    let su_mass = opts.plant_su_mass_kg.unwrap_or(scene.su.mass_kg) as f32;
    let (rad, thick) = (
        scene.su.plate_radius_m as f32,
        scene.su.plate_thickness_m as f32,
    );
    let i_xy = su_mass * (3.0 * rad * rad + thick * thick) / 12.0;
    let i_z = 0.5 * su_mass * rad * rad;
    let su = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(v3(s0.su_m))
            .rotation(V3::new(0.0, 0.0, scene.su.yaw_rad as f32))
            .additional_mass_properties(MassProperties::new(
                V3::ZERO,
                su_mass,
                V3::new(i_xy, i_xy, i_z),
            ))
            .can_sleep(false),
    );
    // The plate's collider: rapier's cylinders stand along y; turn it to z.
    let su_collider = world.colliders.insert_with_parent(
        ColliderBuilder::cylinder(0.5 * thick, rad)
            .rotation(V3::new(std::f32::consts::FRAC_PI_2, 0.0, 0.0))
            .density(0.0),
        su,
        &mut world.bodies,
    );
    world.colliders.insert_with_parent(
        ColliderBuilder::ball(r_cc).density(0.0).sensor(true),
        cc,
        &mut world.bodies,
    );
    Bodies {
        cu,
        bar,
        arm,
        cc,
        su,
        su_collider,
        m_su: su_mass as f64,
        m_cc: m_cc as f64,
    }
}

/// The floor, the walls and the obstacles as fixed boxes, with their names.
pub(super) fn insert_room(
    world: &mut PhysicsWorld,
    scene: &Scene,
) -> Vec<(ColliderHandle, String)> {
    let (lo, hi) = scene.room_bounds_m();
    let w = WALL_HALF_M;
    let c = [
        (lo[0] + hi[0]) / 2.0,
        (lo[1] + hi[1]) / 2.0,
        (lo[2] + hi[2]) / 2.0,
    ];
    let h = [
        (hi[0] - lo[0]) / 2.0,
        (hi[1] - lo[1]) / 2.0,
        (hi[2] - lo[2]) / 2.0,
    ];
    let mut boxes = vec![
        (
            "floor".to_string(),
            [c[0], c[1], lo[2] - w],
            [h[0], h[1], w],
        ),
        (
            "wall x−".to_string(),
            [lo[0] - w, c[1], c[2]],
            [w, h[1], h[2]],
        ),
        (
            "wall x+".to_string(),
            [hi[0] + w, c[1], c[2]],
            [w, h[1], h[2]],
        ),
        (
            "wall y−".to_string(),
            [c[0], lo[1] - w, c[2]],
            [h[0], w, h[2]],
        ),
        (
            "wall y+".to_string(),
            [c[0], hi[1] + w, c[2]],
            [h[0], w, h[2]],
        ),
    ];
    for o in &scene.obstacles {
        let centre = std::array::from_fn(|k| (o.min_m[k] + o.max_m[k]) / 2.0);
        let half = std::array::from_fn(|k| (o.max_m[k] - o.min_m[k]) / 2.0);
        boxes.push((o.name.clone(), centre, half));
    }
    boxes
        .into_iter()
        .map(|(name, centre, half)| {
            let hnd = world.colliders.insert(
                ColliderBuilder::cuboid(half[0] as f32, half[1] as f32, half[2] as f32)
                    .translation(v3(centre)),
            );
            (hnd, name)
        })
        .collect()
}
