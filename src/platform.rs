//! The whole platform in rapier3d: the plant the plan will meet in practice.
//!
//! Bodies: the CU winch point as a kinematic body following the plan's CU path
//! (the crawler's joints put it there, see [`crate::crawler`]); the CC as a
//! small dynamic sphere of mass `m_CC`; the SU as a dynamic plate (a cylinder of
//! the plate's radius and thickness, mass `m_SU`, a disc's inertia). Cables are
//! rope impulse joints, which pull only when stretched, so a cable paid out
//! faster than its load can follow goes slack as a real one does: the MC from
//! the CU to the CC and three orienting ropes from the CC to the SU's
//! attachment points. Each winch sets its rope's length limit to the planned
//! length and drives the rope's LinX motor at the planned rate, so the load
//! keeps the radial velocity the winch gives it (a limit alone loses it).
//! The fans push the SU at their positions along their tangents. The floor,
//! the walls and the scene's obstacles are fixed colliders; the SU's contacts
//! with them are reported.
//!
//! rapier works in f32: positions here are within 5 m of the origin, where f32
//! resolves about 0.5 µm; what limits the tracking is the ropes' constraint
//! solver (soft, iterated a few times a step), reported by the tests.

use crate::inverse::{self, ModelParams};
use crate::plan::Plan;
use crate::scene::Scene;
use crate::sim::{
    desired_velocity, disturbance_at, stabiliser_force, FanArray, Interval, Recorder, SimError,
    SimOptions, SimRun, SimSample,
};
use rapier3d::prelude::*;

type V3 = rapier3d::math::Vector;

/// Steps over which the MC tension's accelerations are differenced.
const TENSION_WINDOW: usize = 50;

fn v3(a: [f64; 3]) -> V3 {
    V3::new(a[0] as f32, a[1] as f32, a[2] as f32)
}

fn a3(v: V3) -> [f64; 3] {
    [v.x as f64, v.y as f64, v.z as f64]
}

/// A contact of the SU with the room or an obstacle.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ContactEvent {
    pub with: String,
    pub interval: Interval,
}

/// Simulate the plan (made with the `spatial` model: three orienting cables) on
/// the rapier3d platform.
pub fn simulate(scene: &Scene, plan: &Plan, opts: &SimOptions) -> Result<SimRun, SimError> {
    let (run, _) = simulate_with_contacts(scene, plan, opts)?;
    Ok(run)
}

/// [`simulate`], also returning the SU's contacts.
pub fn simulate_with_contacts(
    scene: &Scene,
    plan: &Plan,
    opts: &SimOptions,
) -> Result<(SimRun, Vec<ContactEvent>), SimError> {
    if plan.model.orienting_cables() != 3 {
        return Err(SimError::Option {
            field: "plan model (rapier needs `spatial`, the model with three orienting cables)",
            value: plan.model.orienting_cables() as f64,
            rule: "orienting cables must be 3",
        });
    }
    let params = ModelParams::from_scene(scene);
    let end_s = plan.path.duration_s();
    let sample_at = |t: f64| {
        let t = t.clamp(0.0, end_s);
        let mut d = plan.path.eval(t);
        if t >= end_s {
            for axis in d.iter_mut() {
                for v in axis.iter_mut().skip(1) {
                    *v = 0.0;
                }
            }
        }
        inverse::solve(plan.model, &params, t, &d)
    };
    let bias = opts.cable_length_bias_m;
    let g = scene.gravity_mps2;
    let dt = opts.step_s;

    let mut world = PhysicsWorld::new();
    world.gravity = V3::new(0.0, 0.0, -g as f32);
    world.integration_parameters.dt = dt as f32;
    world.integration_parameters.num_solver_iterations =
        scene.sim.rapier_solver_iterations as usize;

    let s0 = sample_at(0.0);
    let cu = world.bodies.insert(
        RigidBodyBuilder::kinematic_position_based().translation(V3::new(
            s0.cu_m[0] as f32,
            s0.cu_m[1] as f32,
            0.0,
        )),
    );
    let r_cc = 0.02f32;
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
    let yaw0 = scene.su.yaw_rad as f32;
    let su = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(v3(s0.su_m))
            .rotation(V3::new(0.0, 0.0, yaw0))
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

    // Room and obstacles.
    let (lo, hi) = scene.room_bounds_m();
    let mut names: Vec<(ColliderHandle, String)> = Vec::new();
    let wall = 0.05f32;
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
    let slabs = [
        (
            "floor",
            [c[0], c[1], lo[2] - wall as f64],
            [h[0], h[1], wall as f64],
        ),
        (
            "wall x−",
            [lo[0] - wall as f64, c[1], c[2]],
            [wall as f64, h[1], h[2]],
        ),
        (
            "wall x+",
            [hi[0] + wall as f64, c[1], c[2]],
            [wall as f64, h[1], h[2]],
        ),
        (
            "wall y−",
            [c[0], lo[1] - wall as f64, c[2]],
            [h[0], wall as f64, h[2]],
        ),
        (
            "wall y+",
            [c[0], hi[1] + wall as f64, c[2]],
            [h[0], wall as f64, h[2]],
        ),
    ];
    for (name, centre, half) in slabs {
        let hnd = world.colliders.insert(
            ColliderBuilder::cuboid(half[0] as f32, half[1] as f32, half[2] as f32)
                .translation(v3(centre)),
        );
        names.push((hnd, name.to_string()));
    }
    for o in &scene.obstacles {
        let centre = [
            (o.min_m[0] + o.max_m[0]) / 2.0,
            (o.min_m[1] + o.max_m[1]) / 2.0,
            (o.min_m[2] + o.max_m[2]) / 2.0,
        ];
        let half = [
            (o.max_m[0] - o.min_m[0]) / 2.0,
            (o.max_m[1] - o.min_m[1]) / 2.0,
            (o.max_m[2] - o.min_m[2]) / 2.0,
        ];
        let hnd = world.colliders.insert(
            ColliderBuilder::cuboid(half[0] as f32, half[1] as f32, half[2] as f32)
                .translation(v3(centre)),
        );
        names.push((hnd, o.name.clone()));
    }

    // Cables.
    let factor = scene.sim.rapier_winch_motor_factor as f32;
    let mut mc_joint = RopeJointBuilder::new((s0.mc_length_m + bias) as f32)
        .contacts_enabled(false)
        .build();
    mc_joint.set_motor_velocity(0.0, factor);
    let mc = world.impulse_joints.insert(cu, cc, mc_joint, true);
    let attach = scene.attachments_in_su_m();
    let mut ocs = Vec::new();
    for (k, a) in attach.iter().enumerate() {
        let mut j = RopeJointBuilder::new((s0.oc_length_m[k] + bias) as f32)
            .local_anchor2(v3(*a))
            .contacts_enabled(false)
            .build();
        j.set_motor_velocity(0.0, factor);
        ocs.push(world.impulse_joints.insert(cc, su, j, true));
    }

    let fans = FanArray::from_scene(scene, &opts.failed_fans);
    let fan_local: Vec<([f64; 3], [f64; 3])> = (0..scene.fans.count as usize)
        .map(|i| {
            let a = scene.fans.first_angle_rad
                + i as f64 * 2.0 * std::f64::consts::PI / scene.fans.count as f64;
            let r = scene.fans.radius_m;
            ([r * a.cos(), r * a.sin(), 0.0], [-a.sin(), a.cos(), 0.0])
        })
        .collect();

    let mut rec = Recorder::new(scene, plan, opts);
    let steps = rec.steps();
    let mut thrust = [0.0; 6];
    let mut saturated = false;
    let mut contacts: Vec<ContactEvent> = Vec::new();
    let mut past_v = [[[0.0; 3]; 2]; TENSION_WINDOW];
    let mut prev_ext = [0.0; 3];
    for i in 0..=steps {
        let t = i as f64 * dt;
        let s = sample_at(t);
        let body = &world.bodies[su];
        let su_p = a3(body.translation());
        let su_v = a3(body.linvel());
        let (yaw, yaw_rate) = {
            // The plate's x axis in the world, projected on the floor.
            let x_axis = *body.rotation() * V3::X;
            (
                (x_axis.y as f64).atan2(x_axis.x as f64),
                body.angvel().z as f64,
            )
        };
        let cc_p = a3(world.bodies[cc].translation());
        let cu_p = a3(world.bodies[cu].translation());
        // The MC's tension is what holds up the CC and the SU together:
        // T = |m_SU (a_SU − g) + m_CC (a_CC − g) − F_ext| (accelerations from the
        // last step's change of velocity; the fans and pushes act on the SU).
        let cc_v = a3(world.bodies[cc].linvel());
        // (velocities differenced over the last TENSION_WINDOW steps: the ropes'
        // constraint solver leaves step-to-step jitter in the velocities)
        let slot = i % TENSION_WINDOW;
        let mc_t = if i >= TENSION_WINDOW {
            let span = TENSION_WINDOW as f64 * dt;
            let mut f = [0.0; 3];
            for k in 0..3 {
                let grav = if k == 2 { -g } else { 0.0 };
                let a_su = (su_v[k] - past_v[slot][0][k]) / span;
                let a_cc = (cc_v[k] - past_v[slot][1][k]) / span;
                f[k] = su_mass as f64 * (a_su - grav) + m_cc as f64 * (a_cc - grav) - prev_ext[k];
            }
            (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt()
        } else {
            (su_mass as f64 + m_cc as f64) * g
        };
        past_v[slot] = [su_v, cc_v];
        let dist = |a: [f64; 3], b: [f64; 3]| {
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        };
        let mut slack = dist(cu_p, cc_p) < s.mc_length_m + bias - 1e-3;
        let q = world.bodies[su].rotation();
        for (k, a) in attach.iter().enumerate() {
            let p = a3(q * v3(*a));
            let p = [su_p[0] + p[0], su_p[1] + p[1], su_p[2] + p[2]];
            slack |= dist(cc_p, p) < s.oc_length_m[k] + bias - 1e-3;
        }
        if opts.stabilise {
            let want = stabiliser_force(scene, su_p, su_v, s.su_m, desired_velocity(plan, t));
            let yaw_err = crate::crawler::wrap_angle(yaw - scene.su.yaw_rad);
            let moment =
                -scene.sim.kp_yaw_nm_per_rad * yaw_err - scene.sim.kd_yaw_nms_per_rad * yaw_rate;
            (thrust, saturated) = fans.allocate(want, moment);
        }
        // Contacts of the plate.
        for pair in world.narrow_phase.contact_pairs_with(su_collider) {
            if !pair.has_any_active_contact() {
                continue;
            }
            let other = if pair.collider1 == su_collider {
                pair.collider2
            } else {
                pair.collider1
            };
            let name = names
                .iter()
                .find(|(h, _)| *h == other)
                .map_or("?".to_string(), |(_, n)| n.clone());
            match contacts.iter_mut().rev().find(|c| c.with == name) {
                Some(c) if t - c.interval.t1_s <= 1.5 * dt => c.interval.t1_s = t,
                _ => contacts.push(ContactEvent {
                    with: name,
                    interval: Interval { t0_s: t, t1_s: t },
                }),
            }
        }
        rec.record(
            SimSample {
                t_s: t,
                su_m: su_p,
                su_vel_mps: su_v,
                su_des_m: s.su_m,
                err_m: 0.0,
                cc_m: cc_p,
                cu_m: [cu_p[0], cu_p[1]],
                mc_length_m: s.mc_length_m + bias,
                mc_tension_n: mc_t,
                link_tension_n: f64::NAN,
                fan_thrust_n: thrust,
                fans_saturated: saturated,
            },
            slack,
            i == steps,
        );
        if i == steps {
            break;
        }
        // Drive the actuators to where the plan is at the end of the step.
        let next = sample_at(t + dt);
        world.bodies[cu].set_next_kinematic_translation(V3::new(
            next.cu_m[0] as f32,
            next.cu_m[1] as f32,
            0.0,
        ));
        let after_end = t + dt > end_s;
        let set_rope = |world: &mut PhysicsWorld, h: ImpulseJointHandle, len: f64, rate: f64| {
            if let Some(j) = world.impulse_joints.get_mut(h, true) {
                j.data.set_limits(JointAxis::LinX, [0.0, len as f32]);
                j.data.set_motor_velocity(
                    JointAxis::LinX,
                    if after_end { 0.0 } else { rate as f32 },
                    factor,
                );
            }
        };
        set_rope(&mut world, mc, next.mc_length_m + bias, next.mc_rate_mps);
        for (k, &h) in ocs.iter().enumerate() {
            set_rope(
                &mut world,
                h,
                next.oc_length_m[k] + bias,
                next.oc_rate_mps[k],
            );
        }
        // Fans and disturbances.
        let rot = *world.bodies[su].rotation();
        let pos = world.bodies[su].translation();
        let body = &mut world.bodies[su];
        body.reset_forces(true);
        for (k, (p, d)) in fan_local.iter().enumerate().take(6) {
            if thrust[k] == 0.0 {
                continue;
            }
            let f = rot * v3([d[0] * thrust[k], d[1] * thrust[k], 0.0]);
            body.add_force_at_point(f, pos + rot * v3(*p), true);
        }
        let fd = disturbance_at(opts, t);
        if fd != [0.0; 3] {
            body.add_force(v3(fd), true);
        }
        let (fan_f, _) = fans.wrench(&thrust);
        prev_ext = [fd[0] + fan_f[0], fd[1] + fan_f[1], fd[2]];
        world.step();
    }
    let end = sample_at(end_s);
    let hang = end.mc_length_m + end.link_length_m;
    Ok((rec.finish(hang), contacts))
}
