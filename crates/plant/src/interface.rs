//! The plant interface: what every simulated platform is told and what it
//! tells back.
//!
//! How it works: a driver (the [`simulate`](crate::simulate) loop or a
//! live [`Session`](crate::Session)) asks a [`CommandSource`] for the
//! [`ActuatorCommand`] at each instant, reads the [`Plant`]'s [`PlantState`]
//! there, and steps the plant on to the next instant. The plants (the
//! reference pendulums, the rapier platform) implement the trait and own no
//! driver: this file depends on nothing else of the layer.

/// What the actuators are told at one instant, from the plan: where the winch
/// point is and how it moves (the crawler's joints put it there: see
/// [`acroboter_planning::Gait`]), the cable lengths with their rates and
/// accelerations, and, for the record, where the plan wants the SU.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorCommand {
    /// The instant on the commands' clock, s.
    pub t_s: f64,
    /// Winch point (z = 0), world frame, m.
    pub s: [f64; 3],
    /// The winch point's velocity, world frame, m/s.
    pub s_vel: [f64; 3],
    /// The winch point's acceleration, world frame, m/s².
    pub s_acc: [f64; 3],
    /// Main cable: length m, rate m/s, acceleration m/s².
    pub l1: [f64; 3],
    /// CC to SU link: length, rate, acceleration (the `double` plant; `None`
    /// where the commands have no link: the `single` plant's, whose SU hangs
    /// at the main cable's end).
    pub l2: Option<[f64; 3]>,
    /// Orienting cables' lengths, m (the `rapier` plant).
    pub oc_length_m: [f64; 3],
    /// Orienting cables' rates, m/s (the `rapier` plant; 0 after the plan's end).
    pub oc_rate_mps: [f64; 3],
    /// The plan's SU position, world frame, m.
    pub su_des: [f64; 3],
    /// The plan's horizontal SU velocity, world frame, m/s.
    pub su_des_vel: [f64; 2],
}

/// Where a plant's actuator commands come from.
pub trait CommandSource {
    /// The commands at `t_s` on this source's clock.
    fn at(&self, t_s: f64) -> ActuatorCommand;
}

/// A stretch of time during which something held (a slack cable, saturated fans).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Interval {
    /// When it began, s.
    pub t0_s: f64,
    /// When it was last seen, s.
    pub t1_s: f64,
}

impl Interval {
    /// Stretch the interval to `t` when `t` follows its end by at most 1.5
    /// steps of `dt` (so one step's gap still counts as the same stretch);
    /// whether it did.
    pub(crate) fn extend_to(&mut self, t: f64, dt: f64) -> bool {
        if t - self.t1_s <= 1.5 * dt {
            self.t1_s = t;
            true
        } else {
            false
        }
    }
}

/// A contact of the SU with the room or an obstacle.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ContactEvent {
    /// What the SU touched: `floor`, `wall x−` … or the obstacle's name.
    pub with: String,
    /// While it touched.
    pub interval: Interval,
}

/// A plant's state at one instant, as plain data (world frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantState {
    /// The SU's centre, m.
    pub su_m: [f64; 3],
    /// The SU's velocity, m/s.
    pub su_vel_mps: [f64; 3],
    /// SU yaw, rad (the scene's yaw for the point-mass plants).
    pub su_yaw_rad: f64,
    /// SU yaw rate, rad/s (0 for the point-mass plants).
    pub su_yaw_rate_radps: f64,
    /// The SU's attitude, unit quaternion (x, y, z, w), world from SU.
    pub su_attitude_xyzw: [f64; 4],
    /// The CC, m (`double`, `rapier`; `None` for `single`, which has none).
    pub cc_m: Option<[f64; 3]>,
    /// The main cable's tension, N.
    pub mc_tension_n: f64,
    /// The CC–SU link's tension, N (`double`; `None` for the plants without a
    /// tension-carrying link).
    pub link_tension_n: Option<f64>,
    /// Whether a cable is (or, for a reference plant, would be) slack.
    pub slack: bool,
}

/// A simulated platform: told the actuators' commands, it advances the physics.
pub trait Plant {
    /// The state now; `cmd` holds the commands at this instant, `thrust` the
    /// fans' thrusts (N) and `push_n` the external force on the SU acting now.
    fn state(&self, cmd: &ActuatorCommand, thrust: &[f64; 6], push_n: [f64; 3]) -> PlantState;
    /// Advance from `t` by `dt` (s): the winch point and the winches follow
    /// `cmds` over the step, the fans give `thrust` and `push_n` pushes the SU.
    fn step(
        &mut self,
        cmds: &dyn CommandSource,
        t: f64,
        dt: f64,
        thrust: &[f64; 6],
        push_n: [f64; 3],
    );
    /// The SU's contacts with the room and obstacles so far.
    fn contacts(&self) -> Vec<ContactEvent> {
        Vec::new()
    }
    /// How many contacts [`Plant::contacts`] would list (without copying them).
    fn contact_count(&self) -> usize {
        self.contacts().len()
    }
    /// Follow `gait` from now on; its time 0 is `t0_s` on the commands' clock
    /// (a session switches plans mid-run). Plants without a crawler (the
    /// reference pendulums, driven at the winch point) ignore it.
    fn set_gait(&mut self, _gait: &acroboter_planning::Gait, _t0_s: f64) {}
}

/// `a · b` of two three-vectors (summed x, y, z in this order).
pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
