//! The whole platform in rapier3d: the plant the plan will meet in practice.
//!
//! Bodies: the CU winch point as a kinematic body following the commanded path
//! (the crawler's joints put it there, see [`crate::crawler`]); the CC as a
//! small dynamic sphere of mass `m_CC`; the SU as a dynamic plate (a cylinder of
//! the plate's radius and thickness, mass `m_SU`, a disc's inertia). Cables are
//! rope impulse joints, which pull only when stretched, so a cable paid out
//! faster than its load can follow goes slack as a real one does: the MC from
//! the CU to the CC and three orienting ropes from the CC to the SU's
//! attachment points. Each winch sets its rope's length limit to the commanded
//! length and drives the rope's LinX motor at the commanded rate, so the load
//! keeps the radial velocity the winch gives it (a limit alone loses it).
//! The fans push the SU at their positions along their tangents. The floor,
//! the walls and the scene's obstacles are fixed colliders; the SU's contacts
//! with them are reported.
//!
//! rapier works in f32: positions here are within 5 m of the origin, where f32
//! resolves about 0.5 µm; what limits the tracking is the ropes' constraint
//! solver (soft, iterated a few times a step), reported by the tests.

use crate::inputs::Scene;
use crate::planning::{Gait, Plan};
use crate::plant::{
    ActuatorCommand, CommandSource, ContactEvent, Interval, Plant, PlantState, SimError, SimOptions,
};
use rapier3d::prelude::*;

type V3 = rapier3d::math::Vector;

/// Time over which the MC tension's accelerations are differenced (the ropes'
/// constraint solver leaves step-to-step jitter in the velocities), s.
const TENSION_WINDOW_S: f64 = 0.05;

fn v3(a: [f64; 3]) -> V3 {
    V3::new(a[0] as f32, a[1] as f32, a[2] as f32)
}

fn a3(v: V3) -> [f64; 3] {
    [v.x as f64, v.y as f64, v.z as f64]
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The rapier3d platform as a [`Plant`].
pub struct RapierPlant {
    world: PhysicsWorld,
    /// The crawler's bar and arm, kinematic, following the gait's joints; the
    /// winch body `cu` sits under the arm's tip (no colliders: they carry no load).
    bar: RigidBodyHandle,
    arm: RigidBodyHandle,
    gait: Gait,
    /// Where the gait's time 0 is on the commands' clock, s.
    gait_t0_s: f64,
    ceiling_z: f64,
    cu: RigidBodyHandle,
    cc: RigidBodyHandle,
    su: RigidBodyHandle,
    su_collider: ColliderHandle,
    mc: ImpulseJointHandle,
    ocs: Vec<ImpulseJointHandle>,
    names: Vec<(ColliderHandle, String)>,
    contacts: Vec<ContactEvent>,
    attach: [[f64; 3]; 3],
    fan_local: Vec<([f64; 3], [f64; 3])>,
    factor: f32,
    m_su: f64,
    m_cc: f64,
    g: f64,
    dt: f64,
    /// Velocities of the SU and the CC over the last [`TENSION_WINDOW_S`], and
    /// the external force on the SU over the last step.
    past_v: Vec<[[f64; 3]; 2]>,
    window: usize,
    steps: usize,
    last_ext: [f64; 3],
    t_s: f64,
}

impl RapierPlant {
    /// The platform at rest where `cmd0` puts it. The plan must have three
    /// orienting cables (the `spatial` model).
    pub fn new(
        scene: &Scene,
        plan: &Plan,
        opts: &SimOptions,
        cmd0: &ActuatorCommand,
    ) -> Result<RapierPlant, SimError> {
        if plan.model.orienting_cables() != 3 {
            return Err(SimError::Option {
                field: "plan model (rapier needs `spatial`, the model with three orienting cables)",
                value: plan.model.orienting_cables() as f64,
                rule: "orienting cables must be 3",
            });
        }
        let s0 = plan.samples.first().expect("a plan has samples");
        let g = scene.gravity_mps2;
        let mut world = PhysicsWorld::new();
        world.gravity = V3::new(0.0, 0.0, -g as f32);
        world.integration_parameters.dt = opts.step_s as f32;
        world.integration_parameters.num_solver_iterations =
            scene.sim.rapier_solver_iterations as usize;

        let cu = world
            .bodies
            .insert(RigidBodyBuilder::kinematic_position_based().translation(v3(cmd0.s)));
        let bar = world
            .bodies
            .insert(RigidBodyBuilder::kinematic_position_based());
        let arm = world
            .bodies
            .insert(RigidBodyBuilder::kinematic_position_based());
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

        // Room and obstacles.
        let (lo, hi) = scene.room_bounds_m();
        let mut names = Vec::new();
        let w = 0.05;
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
        for (name, centre, half) in boxes {
            let hnd = world.colliders.insert(
                ColliderBuilder::cuboid(half[0] as f32, half[1] as f32, half[2] as f32)
                    .translation(v3(centre)),
            );
            names.push((hnd, name));
        }

        // Cables.
        let factor = scene.sim.rapier_winch_motor_factor as f32;
        let mut mc_joint = RopeJointBuilder::new(cmd0.l1[0] as f32)
            .contacts_enabled(false)
            .build();
        mc_joint.set_motor_velocity(0.0, factor);
        let mc = world.impulse_joints.insert(cu, cc, mc_joint, true);
        let attach = scene.attachments_in_su_m();
        let mut ocs = Vec::new();
        for (k, a) in attach.iter().enumerate() {
            let mut j = RopeJointBuilder::new(cmd0.oc_length_m[k] as f32)
                .local_anchor2(v3(*a))
                .contacts_enabled(false)
                .build();
            j.set_motor_velocity(0.0, factor);
            ocs.push(world.impulse_joints.insert(cc, su, j, true));
        }
        let n = scene.fans.count as usize;
        let fan_local = (0..n)
            .map(|i| {
                let a =
                    scene.fans.first_angle_rad + i as f64 * 2.0 * std::f64::consts::PI / n as f64;
                let r = scene.fans.radius_m;
                ([r * a.cos(), r * a.sin(), 0.0], [-a.sin(), a.cos(), 0.0])
            })
            .collect();
        let mut plant = RapierPlant {
            world,
            bar,
            arm,
            gait: plan.gait.clone(),
            gait_t0_s: 0.0,
            ceiling_z: scene.room.ceiling_offset_m,
            cu,
            cc,
            su,
            su_collider,
            mc,
            ocs,
            names,
            contacts: Vec::new(),
            attach,
            fan_local,
            factor,
            m_su: su_mass as f64,
            m_cc: m_cc as f64,
            g,
            dt: opts.step_s,
            past_v: vec![[[0.0; 3]; 2]; ((TENSION_WINDOW_S / opts.step_s).round() as usize).max(1)],
            window: ((TENSION_WINDOW_S / opts.step_s).round() as usize).max(1),
            steps: 0,
            last_ext: [0.0; 3],
            t_s: 0.0,
        };
        plant.place_crawler(cmd0, false);
        Ok(plant)
    }

    /// Put the bar and arm where the gait's joints are for the winch at `cmd`
    /// (teleported at the start, as the next kinematic pose afterwards).
    fn place_crawler(&mut self, cmd: &ActuatorCommand, next: bool) {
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

    fn record_contacts(&mut self) {
        let t = self.t_s;
        for pair in self.world.narrow_phase.contact_pairs_with(self.su_collider) {
            if !pair.has_any_active_contact() {
                continue;
            }
            let other = if pair.collider1 == self.su_collider {
                pair.collider2
            } else {
                pair.collider1
            };
            let name = self
                .names
                .iter()
                .find(|(h, _)| *h == other)
                .map_or("?".to_string(), |(_, n)| n.clone());
            match self.contacts.iter_mut().rev().find(|c| c.with == name) {
                Some(c) if t - c.interval.t1_s <= 1.5 * self.dt => c.interval.t1_s = t,
                _ => self.contacts.push(ContactEvent {
                    with: name,
                    interval: Interval { t0_s: t, t1_s: t },
                }),
            }
        }
    }
}

impl Plant for RapierPlant {
    fn state(&self, cmd: &ActuatorCommand, _thrust: &[f64; 6], _push_n: [f64; 3]) -> PlantState {
        let body = &self.world.bodies[self.su];
        let su_p = a3(body.translation());
        let su_v = a3(body.linvel());
        // The plate's x axis in the world, projected on the floor.
        let x_axis = *body.rotation() * V3::X;
        let yaw = (x_axis.y as f64).atan2(x_axis.x as f64);
        let cc_p = a3(self.world.bodies[self.cc].translation());
        let cc_v = a3(self.world.bodies[self.cc].linvel());
        let cu_p = a3(self.world.bodies[self.cu].translation());
        // The MC holds up the CC and the SU together:
        // T = |m_SU (a_SU − g) + m_CC (a_CC − g) − F_ext|.
        let mc_t = if self.steps >= self.window {
            let old = self.past_v[self.steps % self.window];
            let span = self.window as f64 * self.dt;
            let f: [f64; 3] = std::array::from_fn(|k| {
                let grav = if k == 2 { -self.g } else { 0.0 };
                self.m_su * ((su_v[k] - old[0][k]) / span - grav)
                    + self.m_cc * ((cc_v[k] - old[1][k]) / span - grav)
                    - self.last_ext[k]
            });
            (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt()
        } else {
            (self.m_su + self.m_cc) * self.g
        };
        let mut slack = dist(cu_p, cc_p) < cmd.l1[0] - 1e-3;
        let q = *body.rotation();
        for (k, a) in self.attach.iter().enumerate() {
            let p = a3(q * v3(*a));
            slack |= dist(cc_p, [su_p[0] + p[0], su_p[1] + p[1], su_p[2] + p[2]])
                < cmd.oc_length_m[k] - 1e-3;
        }
        PlantState {
            su_m: su_p,
            su_vel_mps: su_v,
            su_yaw_rad: yaw,
            su_attitude_xyzw: {
                let q = body.rotation();
                [q.x as f64, q.y as f64, q.z as f64, q.w as f64]
            },
            su_yaw_rate_radps: body.angvel().z as f64,
            cc_m: cc_p,
            mc_tension_n: mc_t,
            link_tension_n: f64::NAN,
            slack,
        }
    }

    fn step(
        &mut self,
        cmds: &dyn CommandSource,
        t: f64,
        dt: f64,
        thrust: &[f64; 6],
        push_n: [f64; 3],
    ) {
        let su_v = a3(self.world.bodies[self.su].linvel());
        let cc_v = a3(self.world.bodies[self.cc].linvel());
        self.past_v[self.steps % self.window] = [su_v, cc_v];
        // The actuators go to where the commands are at the end of the step.
        let next = cmds.at(t + dt);
        self.world.bodies[self.cu].set_next_kinematic_translation(v3(next.s));
        self.place_crawler(&next, true);
        let factor = self.factor;
        let mut set_rope = |h: ImpulseJointHandle, len: f64, rate: f64| {
            if let Some(j) = self.world.impulse_joints.get_mut(h, true) {
                j.data.set_limits(JointAxis::LinX, [0.0, len as f32]);
                j.data
                    .set_motor_velocity(JointAxis::LinX, rate as f32, factor);
            }
        };
        set_rope(self.mc, next.l1[0], next.l1[1]);
        for (k, &h) in self.ocs.clone().iter().enumerate() {
            set_rope(h, next.oc_length_m[k], next.oc_rate_mps[k]);
        }
        // Fans at their positions, and the push at the centre of mass.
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
        self.last_ext = ext;
        self.world.integration_parameters.dt = dt as f32;
        self.world.step();
        self.steps += 1;
        self.t_s = t + dt;
        self.record_contacts();
    }

    fn set_gait(&mut self, gait: &Gait, t0_s: f64) {
        self.gait = gait.clone();
        self.gait_t0_s = t0_s;
    }

    fn contact_count(&self) -> usize {
        self.contacts.len()
    }

    fn contacts(&self) -> Vec<ContactEvent> {
        self.contacts.clone()
    }
}
