//! The reference plants, `single` and `double`: the exact pendulum equations
//! integrated in f64, as a [`Plant`].
//!
//! How it works: the plan is a feedforward; what the SU does depends on the
//! dynamics. The state is the cables' angles and their rates in minimal
//! coordinates (no constraint drift, see [`dynamics`]):
//! - [`PlantKind::Single`]: the SU a point mass on a cable of prescribed length
//!   `l(t)` from the moving CU point `S(t)`, `r = S + l u(α, β)`;
//!   `l cos²β α̈ = (g + F/m − S̈ − l̈u − 2l̇u̇ − l h)·u_α`, `l β̈ = (…)·u_β`,
//!   with `h` the velocity-product terms of `ü`.
//! - [`PlantKind::Double`]: CU → MC of length `l₁(t)` → CC point mass →
//!   link of length `l₂(t)` → SU point mass, four angles, a 4×4 mass matrix
//!   from the same projection.
//!
//! Cable tensions follow from the motion; a negative tension means the real
//! cable would be slack there: the reference plant keeps it taut and reports
//! it. Integration ([`integrate`]) is fixed-step RK4 or adaptive
//! Dormand–Prince 5(4). The fans' thrusts act as their net horizontal force.

mod dynamics;
mod integrate;

use crate::{dot, ActuatorCommand, CommandSource, FanArray, Plant, PlantState, SimOptions};
use acroboter_inputs::{Integrator, PlantKind, Scene};
use dynamics::{angles_of, Dyn, Reference, State};
use integrate::{dopri5, rk4};

/// The reference plants (`single`, `double`) as a [`Plant`].
pub struct ReferencePlant {
    dynamics: Dyn,
    /// The scene's SU yaw (the point masses do not turn), rad.
    yaw_rad: f64,
    fans: FanArray,
    x: State,
    integrator: Integrator,
    h_adapt: f64,
    /// The last state derivative [`Plant::state`] worked out, with what it
    /// was worked out from: the next step starts from the same state, and
    /// its first stage is the same derivative when the command and the force
    /// are the same too (bit for bit), so it is not worked out twice.
    last_deriv: std::cell::Cell<Option<DerivAt>>,
}

/// A state derivative and its inputs: the state, the force on the SU (N)
/// and the command's fields [`Dyn::deriv`] reads (the winch point's
/// acceleration, the cables' lengths, rates and accelerations).
#[derive(Clone, Copy)]
struct DerivAt {
    x: State,
    f_su: [f64; 3],
    s_acc: [f64; 3],
    l1: [f64; 3],
    l2: Option<[f64; 3]>,
    dx: State,
}

impl DerivAt {
    /// Whether this is the derivative at `x` with `f_su` under `cmd`: every
    /// input [`Dyn::deriv`] reads the same bit for bit (NaN fields too; an
    /// absent link in both).
    fn is_for(&self, x: &State, f_su: &[f64; 3], cmd: &ActuatorCommand) -> bool {
        fn same(a: &[f64], b: &[f64]) -> bool {
            a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits())
        }
        same(&self.x, x)
            && same(&self.f_su, f_su)
            && same(&self.s_acc, &cmd.s_acc)
            && same(&self.l1, &cmd.l1)
            && match (&self.l2, &cmd.l2) {
                (Some(a), Some(b)) => same(a, b),
                (a, b) => a.is_none() && b.is_none(),
            }
    }
}

impl ReferencePlant {
    /// At rest where `cmd0` starts, the cables hanging straight.
    pub fn new(scene: &Scene, opts: &SimOptions, cmd0: &ActuatorCommand) -> ReferencePlant {
        let kind = if opts.plant == PlantKind::Single {
            Reference::Single
        } else {
            Reference::Double
        };
        let mut x: State = [0.0; 8];
        if kind == Reference::Single {
            let v = [
                cmd0.su_des[0] - cmd0.s[0],
                cmd0.su_des[1] - cmd0.s[1],
                cmd0.su_des[2] - cmd0.s[2],
            ];
            let n = dot(v, v).sqrt();
            let (a, b) = angles_of([v[0] / n, v[1] / n, v[2] / n]);
            x[0] = a;
            x[1] = b;
        }
        ReferencePlant {
            yaw_rad: scene.su.yaw_rad,
            dynamics: Dyn {
                kind,
                m_su: opts.plant_su_mass_kg.unwrap_or(scene.su.mass_kg),
                m_cc: scene.cc.mass_kg,
                g: [0.0, 0.0, -scene.gravity_mps2],
            },
            fans: FanArray::from_scene(scene, &opts.failed_fans),
            x,
            integrator: opts.integrator,
            h_adapt: opts.step_s,
            last_deriv: std::cell::Cell::new(None),
        }
    }

    fn force(&self, thrust: &[f64; 6], push_n: [f64; 3]) -> [f64; 3] {
        let (f, _) = self.fans.wrench(thrust);
        [push_n[0] + f[0], push_n[1] + f[1], push_n[2]]
    }
}

impl Plant for ReferencePlant {
    fn state(&self, cmd: &ActuatorCommand, thrust: &[f64; 6], push_n: [f64; 3]) -> PlantState {
        let f_su = self.force(thrust, push_n);
        let (dx, out) = self.dynamics.deriv_and_output(cmd, &self.x, f_su);
        self.last_deriv.set(Some(DerivAt {
            x: self.x,
            f_su,
            s_acc: cmd.s_acc,
            l1: cmd.l1,
            l2: cmd.l2,
            dx,
        }));
        PlantState {
            su_m: out.su,
            su_vel_mps: out.su_vel,
            su_yaw_rad: self.yaw_rad,
            su_yaw_rate_radps: 0.0,
            su_attitude_xyzw: [
                0.0,
                0.0,
                (0.5 * self.yaw_rad).sin(),
                (0.5 * self.yaw_rad).cos(),
            ],
            cc_m: out.cc,
            mc_tension_n: out.mc_tension,
            link_tension_n: out.link_tension,
            slack: out.mc_tension < 0.0 || out.link_tension.is_some_and(|t| t < 0.0),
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
        let f_su = self.force(thrust, push_n);
        let dynamics = &self.dynamics;
        self.x = match self.integrator {
            Integrator::Rk4 => {
                let (c0, c_mid, c_end) = (cmds.at(t), cmds.at(t + 0.5 * dt), cmds.at(t + dt));
                let k1 = self
                    .last_deriv
                    .get()
                    .filter(|d| d.is_for(&self.x, &f_su, &c0))
                    .map(|d| d.dx);
                let f = |tt: f64, xx: &State| {
                    let c = if tt <= t {
                        &c0
                    } else if tt < t + dt {
                        &c_mid
                    } else {
                        &c_end
                    };
                    dynamics.deriv(c, xx, f_su)
                };
                rk4(&f, t, &self.x, dt, k1)
            }
            Integrator::Dopri5 => {
                let f = |tt: f64, xx: &State| dynamics.deriv(&cmds.at(tt), xx, f_su);
                dopri5(&f, t, &self.x, dt, &mut self.h_adapt, 1e-10)
            }
        };
    }
}

/// Total energy of a point mass at `r` with velocity `v`, J (for drift checks).
pub fn point_mass_energy_j(m: f64, g: f64, r: [f64; 3], v: [f64; 3]) -> f64 {
    0.5 * m * dot(v, v) + m * g * r[2]
}
