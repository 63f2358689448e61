//! The whole platform in rapier3d: the plant the plan will meet in practice.
//!
//! Bodies: the CU winch point as a kinematic body following the commanded path
//! (the crawler's joints put it there, see [`acroboter_planning::Gait`]); the CC as a
//! small dynamic sphere of mass `m_CC`; the SU as a dynamic plate (a cylinder of
//! the plate's radius and thickness, mass `m_SU`, a disc's inertia). The fans
//! push the SU at their positions along their tangents. The floor, the walls and
//! the scene's obstacles are fixed colliders; the SU's contacts are reported.
//!
//! Cables. The solver must see each pay-out as a velocity: a rope whose length
//! limit is moved once a step to the commanded length holds the load at zero
//! radial velocity through the step, and a motor driving the same row at the
//! winch's rate fights the limit (the SU was 0.8–20 mm off the plan, and falsely
//! slack, depending on the solver iterations).
//! - The MC is a rope, of a length fixed through the step, from a kinematic
//!   *drum* body to the CC. The drum starts the step at the winch exit and
//!   moves along the cable line to where the rope must end at the step's end:
//!   its velocity, which the solver sees in every substep, is the exit's plus
//!   the pay-out. The rope pulls only when stretched: the MC goes slack for
//!   real when the load cannot follow the winch.
//! - Each orienting cable, CC to an attachment point on the SU, is a rope joint
//!   whose linear motor holds the distance's rate at the planned rate plus a
//!   part of the length error per step (a winch servo; both ends are dynamic,
//!   so no kinematic body can carry the rate). It pulls and pushes alike; a
//!   negative tension, estimated from the SU's momentum, is reported as slack.
//!
//! rapier works in f32. Its origin follows the CC (`RapierPlant::recentre`):
//! at 3 m from the origin f32 steps by 0.24 µm, as far as a body moving at 8
//! mm/s goes in one of 32 substeps of 1 ms. The MC rope is slightly soft
//! (`MC_ROPE_HZ`): a rigid rope whose stretch under the load is below f32's
//! resolution of its length goes slack and taut at random from substep to
//! substep at 0.03 ms substeps, which shakes the light CC and the swing.

use crate::{
    ActuatorCommand, CommandSource, ContactEvent, Interval, Plant, PlantState, SimError, SimOptions,
};
use acroboter_inputs::Scene;
use acroboter_planning::{Gait, Plan};
use rapier3d::prelude::*;

type V3 = rapier3d::math::Vector;

/// The step of the second-order backward difference that gives the cables'
/// forces from the bodies' momenta (over twice this span), s.
const TENSION_WINDOW_S: f64 = 0.05;

/// How far the CC may get from rapier's origin before the origin moves to it, m.
const RECENTRE_M: f64 = 0.05;

/// The MC rope's softness: natural frequency, Hz, and damping ratio (its
/// stretch under the load is then a few µm, well above f32's resolution of its
/// length, and its bounce is damped).
const MC_ROPE_HZ: f32 = 3000.0;
const MC_ROPE_ZETA: f32 = 10.0;

/// The orienting-cable servos' velocity gain (a rigid velocity constraint).
const OC_SERVO_DAMPING: f32 = 1e7;

/// A rope limit that is never reached (the servo holds the length), m.
const FAR_M: f32 = 1e3;

fn v3(a: [f64; 3]) -> V3 {
    V3::new(a[0] as f32, a[1] as f32, a[2] as f32)
}

fn a3(v: V3) -> [f64; 3] {
    [v.x as f64, v.y as f64, v.z as f64]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = sub(a, b);
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

/// The unit vector from `a` towards `b` (−z when they coincide).
fn unit(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    let d = dist(a, b);
    if d < 1e-12 {
        return [0.0, 0.0, -1.0];
    }
    let v = sub(b, a);
    [v[0] / d, v[1] / d, v[2] / d]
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
    /// The MC's drum: a kinematic body on the cable line, the MC rope's far end.
    drum: RigidBodyHandle,
    cc: RigidBodyHandle,
    su: RigidBodyHandle,
    su_collider: ColliderHandle,
    /// The fixed body carrying the room's and the obstacles' colliders.
    room: RigidBodyHandle,
    mc: ImpulseJointHandle,
    ocs: [ImpulseJointHandle; 3],
    names: Vec<(ColliderHandle, String)>,
    contacts: Vec<ContactEvent>,
    attach: [[f64; 3]; 3],
    fan_local: Vec<([f64; 3], [f64; 3])>,
    /// Where rapier's origin is in the world, m.
    origin: [f64; 3],
    /// The part of an orienting cable's length error its servo takes out per step.
    oc_servo_gain: f64,
    m_su: f64,
    m_cc: f64,
    g: f64,
    dt: f64,
    /// The CC's positions one and two steps ago (to aim the drum), m.
    prev_cc: [[f64; 3]; 2],
    /// The momenta of the SU and CC together and of the SU alone, less the
    /// impulses of gravity and of the external forces so far, at each of the
    /// last steps (a ring, `history[steps % len]` is the newest); N·s.
    history: Vec<[[f64; 3]; 2]>,
    window: usize,
    /// The impulse of the fans and pushes on the SU so far, N·s.
    ext_impulse: [f64; 3],
    /// Simulated time so far (for gravity's impulse), s.
    elapsed_s: f64,
    steps: usize,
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

        let origin = s0.cc_m;
        let loc = |p: [f64; 3]| v3(sub(p, origin));
        let cu = world
            .bodies
            .insert(RigidBodyBuilder::kinematic_position_based().translation(loc(cmd0.s)));
        let drum = world
            .bodies
            .insert(RigidBodyBuilder::kinematic_position_based().translation(loc(cmd0.s)));
        let bar = world
            .bodies
            .insert(RigidBodyBuilder::kinematic_position_based());
        let arm = world
            .bodies
            .insert(RigidBodyBuilder::kinematic_position_based());
        let room = world
            .bodies
            .insert(RigidBodyBuilder::fixed().translation(loc([0.0; 3])));
        let r_cc = 0.02f32;
        let m_cc = scene.cc.mass_kg as f32;
        let cc = world.bodies.insert(
            RigidBodyBuilder::dynamic()
                .translation(loc(s0.cc_m))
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
                .translation(loc(s0.su_m))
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

        // Room and obstacles, on the fixed body `room` (world coordinates).
        let (lo, hi) = scene.room_bounds_m();
        let mut names = Vec::new();
        let w = 0.05;
        let c: [f64; 3] = std::array::from_fn(|k| (lo[k] + hi[k]) / 2.0);
        let h: [f64; 3] = std::array::from_fn(|k| (hi[k] - lo[k]) / 2.0);
        let sides = [
            ("floor", 2, false),
            ("wall x−", 0, false),
            ("wall x+", 0, true),
            ("wall y−", 1, false),
            ("wall y+", 1, true),
        ];
        let mut boxes: Vec<(String, [f64; 3], [f64; 3])> = sides
            .iter()
            .map(|&(name, axis, high)| {
                let (mut centre, mut half) = (c, h);
                centre[axis] = if high { hi[axis] + w } else { lo[axis] - w };
                half[axis] = w;
                (name.to_string(), centre, half)
            })
            .collect();
        for o in &scene.obstacles {
            let centre = std::array::from_fn(|k| (o.min_m[k] + o.max_m[k]) / 2.0);
            let half = std::array::from_fn(|k| (o.max_m[k] - o.min_m[k]) / 2.0);
            boxes.push((o.name.clone(), centre, half));
        }
        for (name, centre, half) in boxes {
            let hnd = world.colliders.insert_with_parent(
                ColliderBuilder::cuboid(half[0] as f32, half[1] as f32, half[2] as f32)
                    .translation(v3(centre)),
                room,
                &mut world.bodies,
            );
            names.push((hnd, name));
        }

        // Cables. The MC: a rope from the drum (placed at the winch exit for
        // now; every step puts it on the cable line) to the CC.
        let mut mc_joint = RopeJointBuilder::new(cmd0.l1[0] as f32)
            .contacts_enabled(false)
            .build();
        mc_joint.data.softness = SpringCoefficients::new(MC_ROPE_HZ, MC_ROPE_ZETA);
        let mc = world.impulse_joints.insert(drum, cc, mc_joint, true);
        // The orienting cables: servoed ropes from the CC to the attachments.
        let attach = scene.attachments_in_su_m();
        let ocs = std::array::from_fn(|k| {
            let mut j = RopeJointBuilder::new(FAR_M)
                .local_anchor2(v3(attach[k]))
                .contacts_enabled(false)
                .build();
            j.set_motor(cmd0.oc_length_m[k] as f32, 0.0, 0.0, OC_SERVO_DAMPING);
            world.impulse_joints.insert(cc, su, j, true)
        });
        let n = scene.fans.count as usize;
        let fan_local = (0..n)
            .map(|i| {
                let a =
                    scene.fans.first_angle_rad + i as f64 * 2.0 * std::f64::consts::PI / n as f64;
                let r = scene.fans.radius_m;
                ([r * a.cos(), r * a.sin(), 0.0], [-a.sin(), a.cos(), 0.0])
            })
            .collect();
        let window = ((TENSION_WINDOW_S / opts.step_s).round() as usize).max(1);
        let mut plant = RapierPlant {
            world,
            bar,
            arm,
            gait: plan.gait.clone(),
            gait_t0_s: 0.0,
            ceiling_z: scene.room.ceiling_offset_m,
            cu,
            drum,
            cc,
            su,
            su_collider,
            room,
            mc,
            ocs,
            names,
            contacts: Vec::new(),
            attach,
            fan_local,
            origin,
            oc_servo_gain: scene.sim.rapier_winch_motor_factor,
            m_su: su_mass as f64,
            m_cc: m_cc as f64,
            g,
            dt: opts.step_s,
            prev_cc: [s0.cc_m; 2],
            history: vec![[[0.0; 3]; 2]; 2 * window + 1],
            window,
            ext_impulse: [0.0; 3],
            elapsed_s: 0.0,
            steps: 0,
            t_s: 0.0,
        };
        plant.place_crawler(cmd0, false);
        Ok(plant)
    }

    /// A world point in rapier's frame.
    fn local(&self, p: [f64; 3]) -> V3 {
        v3(sub(p, self.origin))
    }

    /// A point of rapier's frame in the world.
    fn world_of(&self, v: V3) -> [f64; 3] {
        let p = a3(v);
        [
            p[0] + self.origin[0],
            p[1] + self.origin[1],
            p[2] + self.origin[2],
        ]
    }

    /// Moves rapier's origin to the CC once the CC is more than [`RECENTRE_M`]
    /// from it: every body moves by the same amount, which changes nothing
    /// physical, and keeps the bodies where f32 resolves their small moves.
    fn recentre(&mut self) {
        let c = self.world.bodies[self.cc].translation();
        if c.length() <= RECENTRE_M as f32 {
            return;
        }
        for h in [
            self.cu, self.drum, self.bar, self.arm, self.cc, self.su, self.room,
        ] {
            let body = &mut self.world.bodies[h];
            let p = body.translation() - c;
            body.set_translation(p, true);
        }
        let d = a3(c);
        self.origin = [
            self.origin[0] + d[0],
            self.origin[1] + d[1],
            self.origin[2] + d[2],
        ];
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
            let p = self.local(centre);
            let body = &mut self.world.bodies[h];
            if next {
                body.set_next_kinematic_translation(p);
                body.set_next_kinematic_rotation(rot);
            } else {
                body.set_translation(p, true);
                body.set_rotation(rot, true);
            }
        }
    }

    /// The crawler's bodies now: the bar's centre (the bar's midpoint, where the
    /// arm turns), the arm's centre, and the winch body, world frame, m.
    pub fn crawler_pose(&self) -> ([f64; 3], [f64; 3], [f64; 3]) {
        (
            self.world_of(self.world.bodies[self.bar].translation()),
            self.world_of(self.world.bodies[self.arm].translation()),
            self.world_of(self.world.bodies[self.cu].translation()),
        )
    }

    /// The SU's attachment points in the world, m.
    fn attachments_world(&self) -> [[f64; 3]; 3] {
        let body = &self.world.bodies[self.su];
        let q = *body.rotation();
        let p = self.world_of(body.translation());
        std::array::from_fn(|k| {
            let r = a3(q * v3(self.attach[k]));
            [p[0] + r[0], p[1] + r[1], p[2] + r[2]]
        })
    }

    /// The momenta of the SU and the CC together and of the SU alone, less the
    /// impulses of gravity and of the external forces so far (the MC's and the
    /// orienting cables' impulses so far, up to a constant), N·s.
    fn momenta(&self) -> [[f64; 3]; 2] {
        let su_v = a3(self.world.bodies[self.su].linvel());
        let cc_v = a3(self.world.bodies[self.cc].linvel());
        let t = self.elapsed_s;
        let grav = |m: f64| [0.0, 0.0, -m * self.g * t];
        let (gt, gs) = (grav(self.m_su + self.m_cc), grav(self.m_su));
        let e = self.ext_impulse;
        [
            std::array::from_fn(|k| self.m_su * su_v[k] + self.m_cc * cc_v[k] - gt[k] - e[k]),
            std::array::from_fn(|k| self.m_su * su_v[k] - gs[k] - e[k]),
        ]
    }

    /// The MC's pull on the CC and the orienting cables' pull on the SU now,
    /// from the momenta's rates (second-order backward differences), N; `None`
    /// over the first steps.
    fn cable_forces(&self) -> Option<[[f64; 3]; 2]> {
        let now = self.momenta();
        let len = self.history.len();
        let w = self.window;
        if self.steps < 2 * w {
            return None;
        }
        // history[(steps - i) % len] holds the momenta i steps ago (i ≥ 1 is
        // written by step(); the newest entry is steps − 1).
        let ago = |i: usize| self.history[(self.steps + len - i) % len];
        let h = w as f64 * self.dt;
        let (a, b) = (ago(w), ago(2 * w));
        Some(std::array::from_fn(|j| {
            std::array::from_fn(|k| (1.5 * now[j][k] - 2.0 * a[j][k] + 0.5 * b[j][k]) / h)
        }))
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

/// Tensions `T` with `Σ Tᵢ uᵢ = f` for three directions `u`, N (`None` when
/// the directions are degenerate: no such tensions).
fn tensions_along(u: [[f64; 3]; 3], f: [f64; 3]) -> Option<[f64; 3]> {
    let m = nalgebra::Matrix3::from_fn(|r, c| u[c][r]);
    m.try_inverse().map(|inv| {
        let t = inv * nalgebra::Vector3::new(f[0], f[1], f[2]);
        [t[0], t[1], t[2]]
    })
}

impl Plant for RapierPlant {
    fn state(&self, cmd: &ActuatorCommand, _thrust: &[f64; 6], _push_n: [f64; 3]) -> PlantState {
        let body = &self.world.bodies[self.su];
        let su_p = self.world_of(body.translation());
        let su_v = a3(body.linvel());
        // The plate's x axis in the world, projected on the floor.
        let x_axis = *body.rotation() * V3::X;
        let yaw = (x_axis.y as f64).atan2(x_axis.x as f64);
        let cc_p = self.world_of(self.world.bodies[self.cc].translation());
        let attach = self.attachments_world();
        let forces = self.cable_forces();
        let mc_t = match forces {
            Some([f, _]) => (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt(),
            None => (self.m_su + self.m_cc) * self.g,
        };
        // A cable is slack when it is shorter than commanded (the MC), or when
        // its tension from the SU's momentum is negative (an orienting cable).
        let mut slack = dist(cmd.s, cc_p) < cmd.l1[0] - 1e-3;
        for (k, a) in attach.iter().enumerate() {
            slack |= dist(cc_p, *a) < cmd.oc_length_m[k] - 1e-3;
        }
        if let Some([_, f_oc]) = forces {
            let u = std::array::from_fn(|k| unit(attach[k], cc_p));
            slack |= tensions_along(u, f_oc).is_some_and(|t| t.iter().any(|t| *t < 0.0));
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
            cc_m: Some(cc_p),
            mc_tension_n: mc_t,
            // The CC hangs rigidly under the MC: the model has no link tension.
            link_tension_n: None,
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
        let len = self.history.len();
        self.history[self.steps % len] = self.momenta();
        self.recentre();
        // The actuators go to where the commands are at the end of the step.
        let now = cmds.at(t);
        let next = cmds.at(t + dt);
        let s_next = self.local(next.s);
        self.world.bodies[self.cu].set_next_kinematic_translation(s_next);
        self.place_crawler(&next, true);

        // The MC's drum. The rope's length L is rebased every step to the
        // commanded length l, so that the drum starts the step at the winch exit
        // S (a slack MC keeps its slack: the CC is then nearer than L); at the
        // step's end it is l' − L beyond the next exit S' on the line from S' to
        // where the CC is heading, so that the rope ends where a cable of the
        // next length l' does. Its velocity is then the exit's plus the pay-out
        // along the cable, and the rope swings about S as the cable does.
        let cc_p = self.world_of(self.world.bodies[self.cc].translation());
        let [p1, p2] = self.prev_cc;
        let cc_next: [f64; 3] = if self.steps >= 2 {
            std::array::from_fn(|i| cc_p[i] + (cc_p[i] - p1[i]) + (cc_p[i] - 2.0 * p1[i] + p2[i]))
        } else {
            cc_p
        };
        self.prev_cc = [cc_p, p1];
        let u = unit(next.s, cc_next);
        let out = next.l1[0] - now.l1[0];
        let d0 = self.local(now.s);
        let d1 = self.local([
            next.s[0] + out * u[0],
            next.s[1] + out * u[1],
            next.s[2] + out * u[2],
        ]);
        let drum = &mut self.world.bodies[self.drum];
        drum.set_translation(d0, true);
        drum.set_next_kinematic_translation(d1);
        let rope = now.l1[0] as f32;
        if let Some(j) = self.world.impulse_joints.get_mut(self.mc, false) {
            j.data.set_limits(JointAxis::LinX, [0.0, rope]);
        }

        // The orienting cables' servos: the planned rate over the step plus the
        // part of the length error the servo takes out per step.
        let attach = self.attachments_world();
        for k in 0..3 {
            let error = now.oc_length_m[k] - dist(cc_p, attach[k]);
            let rate = (next.oc_length_m[k] - now.oc_length_m[k] + self.oc_servo_gain * error) / dt;
            if let Some(j) = self.world.impulse_joints.get_mut(self.ocs[k], true) {
                j.data.set_motor(
                    JointAxis::LinX,
                    next.oc_length_m[k] as f32,
                    rate as f32,
                    0.0,
                    OC_SERVO_DAMPING,
                );
            }
        }

        // Fans at their positions, and the push at the centre of mass.
        let body = &mut self.world.bodies[self.su];
        let rot = *body.rotation();
        let pos = body.translation();
        // rapier keeps user forces and torques until they are cleared, and
        // `reset_forces` clears only the force: without `reset_torques` every
        // step's fan moment added to the last ones (a yaw gain then integrated
        // the yaw error and destabilised the plate).
        body.reset_forces(true);
        body.reset_torques(true);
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
        self.world.integration_parameters.dt = dt as f32;
        self.world.step();
        self.ext_impulse = std::array::from_fn(|k| self.ext_impulse[k] + ext[k] * dt);
        self.elapsed_s += dt;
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
