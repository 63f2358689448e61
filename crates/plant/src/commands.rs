//! The plan as actuator commands.
//!
//! How it works: [`PlanCommands`] solves the plan's inverse model at the asked
//! instant (clamped to the plan, at rest after its end) and maps it onto the
//! plant's cables: a plan without a CC driving the `double` plant holds the
//! link at the scene's CC elevation and pays the rest out on the MC; a plan
//! with a CC driving the `single` plant joins both into one cable from the CU
//! to the SU. The last two commands are kept, since a plant step asks for its
//! end and the next step for the same instant as its start; after the plan's
//! end every command is the one at rest but for its time, solved once.

use crate::{dot, ActuatorCommand, CommandSource, SimOptions};
use acroboter_inputs::{PlantKind, Scene};
use acroboter_planning::{solve, ModelParams, Plan};

/// What the plant is told to do at time `t`: the plan solved there.
pub struct PlanCommands<'p> {
    solver: CommandSolver<'p>,
    /// The last two commands computed (a plant step asks for its end, and the
    /// next step for the same instant as its start).
    memo: std::cell::RefCell<[Option<ActuatorCommand>; 2]>,
    /// The command at rest after the plan's end (the same at every such
    /// instant but for its time): solved once.
    at_rest: std::cell::OnceCell<ActuatorCommand>,
}

/// [`PlanCommands`]' solving part, which keeps nothing between instants (so
/// another thread can work commands out ahead with it: [`super::ahead`]).
pub(crate) struct CommandSolver<'p> {
    plan: &'p Plan,
    params: ModelParams,
    end_s: f64,
    bias_m: f64,
    /// For a plan without a CC (`single`) driving the double plant: the link is
    /// held at `h` and the MC pays out the rest.
    split_h_m: Option<f64>,
    /// For a plan with a CC driving the single plant: one cable from the CU to the SU.
    join_cables: bool,
}

impl<'p> PlanCommands<'p> {
    /// Commands that carry out `plan` on the plant of `opts`.
    pub fn new(scene: &Scene, plan: &'p Plan, opts: &SimOptions) -> PlanCommands<'p> {
        PlanCommands {
            solver: CommandSolver {
                plan,
                params: ModelParams::from_scene(scene),
                end_s: plan.path.duration_s(),
                bias_m: opts.cable_length_bias_m,
                split_h_m: (opts.plant == PlantKind::Double && !plan.model.has_cc())
                    .then_some(scene.cc.elevation_m),
                join_cables: opts.plant == PlantKind::Single && plan.model.has_cc(),
            },
            memo: std::cell::RefCell::new([None, None]),
            at_rest: std::cell::OnceCell::new(),
        }
    }

    /// The solving part, for working commands out ahead.
    pub(crate) fn solver(&self) -> &CommandSolver<'p> {
        &self.solver
    }
}

impl CommandSource for PlanCommands<'_> {
    fn at(&self, t_s: f64) -> ActuatorCommand {
        let mut memo = self.memo.borrow_mut();
        if let Some(c) = memo.iter().flatten().find(|c| c.t_s == t_s) {
            return *c;
        }
        let c = if t_s >= self.solver.end_s {
            ActuatorCommand {
                t_s,
                ..*self.at_rest.get_or_init(|| self.solver.compute(t_s))
            }
        } else {
            self.solver.compute(t_s)
        };
        memo[1] = memo[0];
        memo[0] = Some(c);
        c
    }
}

impl CommandSolver<'_> {
    /// The plan's end, s: from there on every command is the one at rest.
    pub(crate) fn end_s(&self) -> f64 {
        self.end_s
    }

    /// The command at `t_query` (before the plan's end, what
    /// [`PlanCommands::at`] answers there).
    pub(crate) fn compute(&self, t_query: f64) -> ActuatorCommand {
        let t = t_query.clamp(0.0, self.end_s);
        let mut d = self
            .plan
            .path
            .eval_upto(t, self.plan.model.required_smoothness());
        if t >= self.end_s {
            for axis in d.iter_mut() {
                for v in axis.iter_mut().skip(1) {
                    *v = 0.0;
                }
            }
        }
        let s = solve(self.plan.model, &self.params, t, &d);
        let (l1, l2) = match self.split_h_m {
            _ if self.join_cables => {
                // The distance CU–SU and its derivatives, from the two paths.
                let w = [s.cu_m[0] - d[0][0], s.cu_m[1] - d[1][0], -d[2][0]];
                let wd = [
                    s.cu_vel_mps[0] - d[0][1],
                    s.cu_vel_mps[1] - d[1][1],
                    -d[2][1],
                ];
                let wdd = [
                    s.cu_acc_mps2[0] - d[0][2],
                    s.cu_acc_mps2[1] - d[1][2],
                    -d[2][2],
                ];
                let l = dot(w, w).sqrt();
                let lr = dot(w, wd) / l;
                let la = (dot(wd, wd) + dot(w, wdd) - lr * lr) / l;
                ([l + self.bias_m, lr, la], None)
            }
            Some(h) => (
                [
                    s.mc_length_m - h + self.bias_m,
                    s.mc_rate_mps,
                    s.mc_acc_mps2,
                ],
                Some([h, 0.0, 0.0]),
            ),
            None => (
                [s.mc_length_m + self.bias_m, s.mc_rate_mps, s.mc_acc_mps2],
                Some([s.link_length_m, s.link_rate_mps, s.link_acc_mps2]),
            ),
        };
        let after = |v: f64| if t_query >= self.end_s { 0.0 } else { v };
        ActuatorCommand {
            t_s: t_query,
            s: [s.cu_m[0], s.cu_m[1], 0.0],
            s_vel: [s.cu_vel_mps[0], s.cu_vel_mps[1], 0.0],
            s_acc: [s.cu_acc_mps2[0], s.cu_acc_mps2[1], 0.0],
            l1,
            l2,
            oc_length_m: s.oc_length_m.map(|l| l + self.bias_m),
            oc_rate_mps: s.oc_rate_mps.map(after),
            su_des: s.su_m,
            su_des_vel: [d[0][1], d[1][1]],
        }
    }
}
