//! The fan stabiliser: a PD law on the SU's horizontal error from the plan,
//! allocated to the fans.
//!
//! How it works: [`stabiliser_force`] wants `−kd ė` and `−kp e` of the
//! horizontal error; [`stabiliser_thrust`] adds the yaw moment (P and D on the
//! yaw error) and lets the [`FanArray`] allocate them over the working fans in
//! that order (damping first), each scaled down as a whole to what the fans'
//! limits leave and projected onto what the working fans give without side
//! effects ([`FanArray::allocate_staged`]). So with fans failed the
//! stabiliser degrades to damping what it still can: the force it gives is
//! never against the law's, never more of it, and never comes with a moment
//! the law did not ask for. A [`Stabiliser`] is what a driver
//! holds: the fans, whether it runs, and the thrusts it commands now;
//! [`Stabiliser::sense`] is the one reading of a plant a step, for the
//! `simulate` loop and a session alike.

use crate::{ActuatorCommand, FanArray, Plant, PlantState, SimSample};
use acroboter_inputs::Scene;

/// The stabiliser's wanted horizontal force (N, world) for the SU at `su`
/// moving at `su_vel` when the plan wants `su_des` moving at `v_des`, as its
/// damping part `−kd ė` and its stiffness part `−kp e`.
fn stabiliser_force(
    scene: &Scene,
    su: [f64; 3],
    su_vel: [f64; 3],
    su_des: [f64; 3],
    v_des: [f64; 2],
) -> ([f64; 2], [f64; 2]) {
    let g = &scene.sim;
    (
        [
            -g.kd_ns_per_m * (su_vel[0] - v_des[0]),
            -g.kd_ns_per_m * (su_vel[1] - v_des[1]),
        ],
        [
            -g.kp_n_per_m * (su[0] - su_des[0]),
            -g.kp_n_per_m * (su[1] - su_des[1]),
        ],
    )
}

/// `v` turned by `a` (rad) about z.
fn turn(v: [f64; 2], a: f64) -> [f64; 2] {
    let (s, c) = a.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

/// The fans' thrusts (and whether the limits cut them) that hold the SU in
/// state `st` on the plan's motion in `c`: the PD force on the position and
/// the damping (and any P gain) on the yaw, allocated over the working fans,
/// damping first, then stiffness, then yaw (see [`FanArray::allocate_staged`]).
/// The fans turn with the SU: the wanted force is put into the fans' frame by
/// the SU's yaw error, so a yawed plate still pushes where it should.
fn stabiliser_thrust(
    scene: &Scene,
    fans: &FanArray,
    st: &PlantState,
    c: &ActuatorCommand,
) -> ([f64; 6], bool) {
    let (damp, stiff) = stabiliser_force(scene, st.su_m, st.su_vel_mps, c.su_des, c.su_des_vel);
    let yaw_err = acroboter_planning::wrap_angle(st.su_yaw_rad - scene.su.yaw_rad);
    let moment = -scene.sim.kp_yaw_nm_per_rad * yaw_err
        - scene.sim.kd_yaw_nms_per_rad * st.su_yaw_rate_radps;
    fans.allocate_staged(&[turn(damp, -yaw_err), turn(stiff, -yaw_err)], moment)
}

/// The stabiliser a driver runs: the fans it allocates over, whether it runs,
/// and the thrusts it commands until the next reading.
pub struct Stabiliser {
    fans: FanArray,
    on: bool,
    thrust: [f64; 6],
    saturated: bool,
}

impl Stabiliser {
    /// A stabiliser over `fans`, running when `on`, commanding no thrust yet.
    pub fn new(fans: FanArray, on: bool) -> Stabiliser {
        Stabiliser {
            fans,
            on,
            thrust: [0.0; 6],
            saturated: false,
        }
    }

    /// Allocate over `fans` from the next reading on (a fan failed or came back).
    pub fn set_fans(&mut self, fans: FanArray) {
        self.fans = fans;
    }

    /// Run or stop; a stopped stabiliser commands no thrust.
    pub fn set_on(&mut self, on: bool) {
        self.on = on;
        if !on {
            self.thrust = [0.0; 6];
            self.saturated = false;
        }
    }

    /// The thrusts commanded now, N.
    pub fn thrust(&self) -> &[f64; 6] {
        &self.thrust
    }

    /// Read `plant` at the instant of `c` with `push_n` (N) on the SU: its
    /// state under the thrusts commanded so far, then (when running) the new
    /// thrusts for that state, and the sample of both.
    pub fn sense(
        &mut self,
        scene: &Scene,
        plant: &dyn Plant,
        c: &ActuatorCommand,
        push_n: [f64; 3],
    ) -> (PlantState, SimSample) {
        let st = plant.state(c, &self.thrust, push_n);
        if self.on {
            // The allocation gives failed fans no thrust.
            (self.thrust, self.saturated) = stabiliser_thrust(scene, &self.fans, &st, c);
        }
        (st, SimSample::of(&st, c, self.thrust, self.saturated))
    }
}
