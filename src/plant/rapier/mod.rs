//! The whole platform in rapier3d: the plant the plan will meet in practice.
//!
//! Bodies ([`bodies`]): the CU winch point as a kinematic body following the
//! commanded path (the crawler's joints put it there, [`crawler`]); the CC as
//! a small dynamic sphere of mass `m_CC`; the SU as a dynamic plate (a
//! cylinder of the plate's radius and thickness, mass `m_SU`, a disc's
//! inertia). Cables ([`ropes`]) are rope impulse joints, which pull only when
//! stretched, so a cable paid out faster than its load can follow goes slack
//! as a real one does: the MC from the CU to the CC and three orienting ropes
//! from the CC to the SU's attachment points. Each winch sets its rope's
//! length limit to the commanded length and drives the rope's LinX motor at
//! the commanded rate, so the load keeps the radial velocity the winch gives
//! it (a limit alone loses it). The fans ([`fans`]) push the SU at their
//! positions along their tangents. The floor, the walls and the scene's
//! obstacles are fixed colliders; the SU's contacts with them are reported
//! ([`contacts`]).
//!
//! rapier works in f32: positions here are within 5 m of the origin, where f32
//! resolves about 0.5 µm; what limits the tracking is the ropes' constraint
//! solver (soft, iterated a few times a step), reported by the tests.

mod bodies;
mod contacts;
mod crawler;
mod fans;
mod ropes;

use crate::inputs::Scene;
use crate::planning::{Gait, Plan};
use crate::plant::{
    ActuatorCommand, CommandSource, ContactEvent, Plant, PlantState, SimError, SimOptions,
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
    /// Each fan's position and thrust direction on the plate, SU frame.
    fan_local: Vec<([f64; 3], [f64; 3])>,
    /// The winch motors' factor (the scene's `sim.rapier_winch_motor_factor`).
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
        // Every plan samples its start (and its end), however short.
        let s0 = plan.samples.first().expect("a plan has samples");
        let g = scene.gravity_mps2;
        let mut world = PhysicsWorld::new();
        world.gravity = V3::new(0.0, 0.0, -g as f32);
        world.integration_parameters.dt = opts.step_s as f32;
        world.integration_parameters.num_solver_iterations =
            scene.sim.rapier_solver_iterations as usize;
        let b = bodies::insert_bodies(&mut world, scene, opts, cmd0, s0);
        let names = bodies::insert_room(&mut world, scene);
        let r = ropes::insert_ropes(&mut world, scene, cmd0, &b);
        let window = ((TENSION_WINDOW_S / opts.step_s).round() as usize).max(1);
        let mut plant = RapierPlant {
            world,
            bar: b.bar,
            arm: b.arm,
            gait: plan.gait.clone(),
            gait_t0_s: 0.0,
            ceiling_z: scene.room.ceiling_offset_m,
            cu: b.cu,
            cc: b.cc,
            su: b.su,
            su_collider: b.su_collider,
            mc: r.mc,
            ocs: r.ocs,
            names,
            contacts: Vec::new(),
            attach: r.attach,
            fan_local: fans::fan_local(scene),
            factor: r.factor,
            m_su: b.m_su,
            m_cc: b.m_cc,
            g,
            dt: opts.step_s,
            past_v: vec![[[0.0; 3]; 2]; window],
            window,
            steps: 0,
            last_ext: [0.0; 3],
            t_s: 0.0,
        };
        plant.place_crawler(cmd0, false);
        Ok(plant)
    }

    /// The MC's tension, N, from the motion: the MC holds up the CC and the
    /// SU together, `T = |m_SU (a_SU − g) + m_CC (a_CC − g) − F_ext|`, with the
    /// accelerations differenced over the tension window (the weight until
    /// the window has filled).
    fn mc_tension_n(&self, su_v: [f64; 3], cc_v: [f64; 3]) -> f64 {
        if self.steps < self.window {
            return (self.m_su + self.m_cc) * self.g;
        }
        let old = self.past_v[self.steps % self.window];
        let span = self.window as f64 * self.dt;
        let f: [f64; 3] = std::array::from_fn(|k| {
            let grav = if k == 2 { -self.g } else { 0.0 };
            self.m_su * ((su_v[k] - old[0][k]) / span - grav)
                + self.m_cc * ((cc_v[k] - old[1][k]) / span - grav)
                - self.last_ext[k]
        });
        (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt()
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
        let q = body.rotation();
        PlantState {
            su_m: su_p,
            su_vel_mps: su_v,
            su_yaw_rad: yaw,
            su_attitude_xyzw: [q.x as f64, q.y as f64, q.z as f64, q.w as f64],
            su_yaw_rate_radps: body.angvel().z as f64,
            cc_m: cc_p,
            mc_tension_n: self.mc_tension_n(su_v, cc_v),
            link_tension_n: f64::NAN,
            slack: self.any_rope_slack(cmd),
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
        self.set_ropes(&next);
        self.last_ext = self.push_su(thrust, push_n);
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
