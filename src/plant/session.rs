//! A live session: the plant running step by step while moves are planned and
//! switched in from wherever the SU is.
//!
//! The viewer and the rehearsal run the same [`Session`]: it owns the scene, a
//! plant ([`crate::plant::Plant`]: reference or rapier), the plan being carried out
//! (with its start on the session clock), the fans' stabiliser, the external
//! forces, the recorded history and a log of every [`SessionEvent`].
//!
//! How a move is made: [`Session::plan_move`] takes the desired SU motion at the
//! current step (position and derivatives up to the smoothness order, zero when
//! the SU rests) and plans one from-state segment to rest at the target, its
//! duration given or automatic (the rest-to-rest estimate, lengthened 20% at a
//! time while a time-scalable rule or the crawler's gait is broken). The plan's
//! time 0 is the switch step, so commands are continuous up to order `k` there.
//! [`Session::execute`] plans again at the step it acts on (a preview is only
//! for drawing) and switches. Every event is applied at a whole step, which is
//! what makes replaying the log ([`Session::replay_events`]) bit-identical.
//! A move may name its own plan model ([`EventKind::Move`]'s `model`); every
//! plan carried out is kept with its start ([`Session::plans`]), so what the
//! actuators were told can be exported afterwards (`crate::rehearse`).

use crate::inputs::Duration;
use crate::inputs::Model;
use crate::inputs::Scene;
use crate::planning::Violation;
use crate::planning::{evaluate_path, Plan, PlanError};
use crate::planning::{Path, Segment};
use crate::plant::{
    ActuatorCommand, CommandSource, FanArray, Integrator, PlanCommands, Plant, PlantKind,
    ReferencePlant, SimError, SimOptions, SimSample,
};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Errors of a session (bad requests; infeasible moves are plans with violations).
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    #[error(transparent)]
    Plan(#[from] PlanError),
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error("target {field} = {value}: {rule}")]
    Target {
        field: &'static str,
        value: f64,
        rule: &'static str,
    },
    #[error("the rapier plant needs the spatial plan model (three orienting cables), not {model}")]
    RapierNeedsSpatial { model: Model },
}

/// How a session plans and simulates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SessionConfig {
    pub model: Model,
    pub plant: PlantKind,
    pub stabilise: bool,
    /// Smoothness `k`; `None`: what the model needs.
    pub smoothness: Option<usize>,
    /// Plan sample rate, Hz; `None`: the scene's.
    pub rate_hz: Option<f64>,
}

impl Default for SessionConfig {
    fn default() -> Self {
        SessionConfig {
            model: Model::Spatial,
            plant: PlantKind::Rapier,
            stabilise: true,
            smoothness: None,
            rate_hz: None,
        }
    }
}

impl SessionConfig {
    /// The smoothness order moves are planned with.
    pub fn k(&self) -> usize {
        self.smoothness
            .unwrap_or_else(|| self.model.required_smoothness())
    }

    /// The configuration a move with plan model `model` is planned with
    /// (`None`: this one's model); the rapier plant takes only `spatial` plans.
    pub fn for_move(&self, model: Option<Model>) -> Result<SessionConfig, SessionError> {
        let model = model.unwrap_or(self.model);
        if self.plant == PlantKind::Rapier && model != Model::Spatial {
            return Err(SessionError::RapierNeedsSpatial { model });
        }
        Ok(SessionConfig {
            model,
            ..self.clone()
        })
    }
}

/// What happened, on the session clock (applied at the step `t_s` falls on).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SessionEvent {
    pub t_s: f64,
    pub kind: EventKind,
}

/// The kinds of event a session records.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum EventKind {
    /// A move to `target_m` (world, m) began.
    Move {
        name: String,
        target_m: [f64; 3],
        duration: Duration,
        /// Whether it came from a keyboard jog.
        jog: bool,
        /// The plan model of this move; `None`: the session's.
        #[serde(default)]
        model: Option<Model>,
    },
    /// The steady external force on the SU became `force_n` (the spring pull), N.
    Force { force_n: [f64; 3] },
    /// A gust: `force_n` for `duration_s`.
    Gust { force_n: [f64; 3], duration_s: f64 },
    /// Fan `fan` (0-based) failed or came back.
    Fan { fan: usize, failed: bool },
    /// The stabiliser was switched.
    Stabilise { on: bool },
}

/// A condition an operator should know of, with when it began.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Warning {
    pub t_s: f64,
    /// `feasibility`, `slack`, `fan_saturation`, `contact`.
    pub kind: &'static str,
    pub text: String,
}

/// One executed move and how the plant followed it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MoveRecord {
    pub index: usize,
    pub name: String,
    pub t0_s: f64,
    pub duration_s: f64,
    pub target_m: [f64; 3],
    pub jog: bool,
    /// The model the move was planned with.
    pub model: Model,
    pub violations: Vec<Violation>,
    /// While the move ran (until the next one began): the largest and RMS
    /// distance between the SU and the plan, m.
    pub max_err_m: f64,
    pub rms_err_m: f64,
    /// Largest horizontal distance from the target after the move's end, m.
    pub residual_swing_m: f64,
    #[serde(skip)]
    sum_sq: f64,
    #[serde(skip)]
    n: usize,
}

/// The plan being carried out and where its time 0 is on the session clock.
#[derive(Clone)]
pub struct Active {
    pub plan: Arc<Plan>,
    pub t0_s: f64,
}

impl Active {
    /// Plan time at session time `t_s`.
    pub fn plan_time_s(&self, t_s: f64) -> f64 {
        t_s - self.t0_s
    }
    /// Session time at which the plan ends.
    pub fn end_s(&self) -> f64 {
        self.t0_s + self.plan.path.duration_s()
    }
}

/// Commands of a plan whose time 0 is at `t0_s` on the session clock.
struct Shifted<'p> {
    inner: PlanCommands<'p>,
    t0_s: f64,
}

impl CommandSource for Shifted<'_> {
    fn at(&self, t_s: f64) -> ActuatorCommand {
        let mut c = self.inner.at(t_s - self.t0_s);
        c.t_s = t_s;
        c
    }
}

/// Most samples the history keeps (at 100 Hz: 1 h 23 min); older ones are dropped.
pub const HISTORY_CAP: usize = 500_000;

/// Most plans [`Session::plans`] keeps; older ones are dropped.
pub const PLANS_CAP: usize = 1000;

/// A running session. See the module notes.
pub struct Session {
    scene: Scene,
    config: SessionConfig,
    opts: SimOptions,
    plant: Box<dyn Plant>,
    fans: FanArray,
    failed: Vec<bool>,
    active: Active,
    /// Every plan carried out, oldest first (the first holds the SU at its start).
    plans: Vec<Active>,
    step_index: u64,
    thrust: [f64; 6],
    saturated: bool,
    force_n: [f64; 3],
    gusts: Vec<(f64, f64, [f64; 3])>,
    last: SimSample,
    history: std::collections::VecDeque<SimSample>,
    moves: Vec<MoveRecord>,
    events: Vec<SessionEvent>,
    warnings: Vec<Warning>,
    plans_made: u64,
    slack_now: bool,
    contacts_seen: usize,
    start_m: [f64; 3],
}

fn finite3(field: &'static str, p: [f64; 3]) -> Result<(), SessionError> {
    for v in p {
        if !v.is_finite() {
            return Err(SessionError::Target {
                field,
                value: v,
                rule: "must be a finite position in metres",
            });
        }
    }
    Ok(())
}

impl Session {
    /// A session with the SU at rest at `start_m`.
    pub fn new(
        scene: Scene,
        start_m: [f64; 3],
        config: SessionConfig,
    ) -> Result<Session, SessionError> {
        finite3("start_m", start_m)?;
        if config.plant == PlantKind::Rapier && config.model != Model::Spatial {
            return Err(SessionError::RapierNeedsSpatial {
                model: config.model,
            });
        }
        let rest = rest_plan(&scene, &config, start_m)?;
        let mut opts = SimOptions::new(&scene, config.plant);
        opts.stabilise = config.stabilise;
        opts.settle_window_s = 0.0;
        let cmds = PlanCommands::new(&scene, &rest, &opts);
        let c0 = cmds.at(0.0);
        let plant: Box<dyn Plant> = match config.plant {
            PlantKind::Single | PlantKind::Double => {
                Box::new(ReferencePlant::new(&scene, &opts, &c0))
            }
            PlantKind::Rapier => {
                Box::new(crate::plant::RapierPlant::new(&scene, &rest, &opts, &c0)?)
            }
        };
        let n_fans = scene.fans.count as usize;
        let mut s = Session {
            fans: FanArray::from_scene(&scene, &[]),
            failed: vec![false; n_fans],
            opts,
            plant,
            active: Active {
                plan: Arc::new(rest),
                t0_s: 0.0,
            },
            plans: Vec::new(),
            step_index: 0,
            thrust: [0.0; 6],
            saturated: false,
            force_n: [0.0; 3],
            gusts: Vec::new(),
            last: blank_sample(start_m),
            history: Default::default(),
            moves: Vec::new(),
            events: Vec::new(),
            warnings: Vec::new(),
            plans_made: 0,
            slack_now: false,
            contacts_seen: 0,
            start_m,
            scene,
            config,
        };
        s.plans.push(s.active.clone());
        let plan = s.active.plan.clone();
        let cmds = Shifted {
            inner: PlanCommands::new(&s.scene, &plan, &s.opts),
            t0_s: 0.0,
        };
        s.sense(&cmds, true);
        Ok(s)
    }

    /// The same session restarted at its start, with `scene` and `config`
    /// (history, moves, events and warnings cleared).
    pub fn restarted(&self, scene: Scene, config: SessionConfig) -> Result<Session, SessionError> {
        Session::new(scene, self.start_m, config)
    }

    /// Plan and stabilise with `scene` from now on (the plant keeps the physical
    /// parameters it was built with: a changed mass is then a model error the
    /// stabiliser meets, as on the real robot). The scene must be valid.
    pub fn set_scene(&mut self, scene: Scene) -> Result<(), crate::inputs::SceneError> {
        scene.validate("scene")?;
        self.fans = FanArray::from_scene(&scene, &self.failed_fans());
        self.scene = scene;
        Ok(())
    }

    pub fn scene(&self) -> &Scene {
        &self.scene
    }
    pub fn config(&self) -> &SessionConfig {
        &self.config
    }
    pub fn active(&self) -> &Active {
        &self.active
    }
    /// Every plan carried out, oldest first, each with its start on the session
    /// clock: the rest hold the session starts with, then one per move (the
    /// latest is [`Session::active`]; at most [`PLANS_CAP`], older ones dropped).
    /// The plan in force at `t` is the last one whose `t0_s ≤ t`.
    pub fn plans(&self) -> &[Active] {
        &self.plans
    }
    /// Record a history sample every `steps` plant steps (default: every 10 ms);
    /// what is simulated does not change.
    pub fn set_history_every(&mut self, steps: usize) {
        self.opts.output_every = steps.max(1);
    }
    /// The index in [`Session::plans`] of the plan in force at session time `t_s`.
    pub fn plan_index_at(&self, t_s: f64) -> usize {
        self.plans
            .partition_point(|a| a.t0_s <= t_s)
            .saturating_sub(1)
    }
    /// The plan that was being carried out at session time `t_s`.
    pub fn active_at(&self, t_s: f64) -> &Active {
        &self.plans[self.plan_index_at(t_s)]
    }
    /// The session clock, s (a whole number of plant steps).
    pub fn time_s(&self) -> f64 {
        self.step_index as f64 * self.opts.step_s
    }
    pub fn step_s(&self) -> f64 {
        self.opts.step_s
    }
    /// The latest state.
    pub fn state(&self) -> &SimSample {
        &self.last
    }
    /// Samples every `output_every` steps (10 ms by default), oldest first.
    pub fn history(&self) -> &std::collections::VecDeque<SimSample> {
        &self.history
    }
    pub fn moves(&self) -> &[MoveRecord] {
        &self.moves
    }
    pub fn events(&self) -> &[SessionEvent] {
        &self.events
    }
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }
    pub fn plans_made(&self) -> u64 {
        self.plans_made
    }
    /// Whether the active move is still running.
    pub fn moving(&self) -> bool {
        self.time_s() < self.active.end_s()
    }
    pub fn failed_fans(&self) -> Vec<usize> {
        (0..self.failed.len()).filter(|&i| self.failed[i]).collect()
    }
    /// The steady external force now (the spring pull), N.
    pub fn force_n(&self) -> [f64; 3] {
        self.force_n
    }
    /// Where the SU starts.
    pub fn start_m(&self) -> [f64; 3] {
        self.start_m
    }
    /// Where the active plan ends: the target of the latest move.
    pub fn target_m(&self) -> [f64; 3] {
        self.active
            .plan
            .path
            .segments
            .last()
            .map_or(self.start_m, |s| s.end_m)
    }

    /// Plan a move from the current step to rest at `target_m` (not carried out).
    pub fn plan_move(
        &mut self,
        target_m: [f64; 3],
        duration: Duration,
    ) -> Result<Plan, SessionError> {
        self.plan_move_with(target_m, duration, None)
    }

    /// [`Session::plan_move`] with plan model `model` (`None`: the session's).
    pub fn plan_move_with(
        &mut self,
        target_m: [f64; 3],
        duration: Duration,
        model: Option<Model>,
    ) -> Result<Plan, SessionError> {
        finite3("target_m", target_m)?;
        let config = self.config.for_move(model)?;
        self.plans_made += 1;
        plan_from(
            &self.scene,
            &config,
            &self.active,
            self.time_s(),
            target_m,
            duration,
        )
    }

    /// Plan a move from the current step and carry it out; returns the plan
    /// (infeasible plans are carried out too: their violations are in the move's
    /// record and the warnings).
    pub fn execute(
        &mut self,
        name: &str,
        target_m: [f64; 3],
        duration: Duration,
        jog: bool,
    ) -> Result<Arc<Plan>, SessionError> {
        self.execute_with(name, target_m, duration, jog, None)
    }

    /// [`Session::execute`] with plan model `model` (`None`: the session's).
    pub fn execute_with(
        &mut self,
        name: &str,
        target_m: [f64; 3],
        duration: Duration,
        jog: bool,
        model: Option<Model>,
    ) -> Result<Arc<Plan>, SessionError> {
        let plan = Arc::new(self.plan_move_with(target_m, duration, model)?);
        let t = self.time_s();
        self.events.push(SessionEvent {
            t_s: t,
            kind: EventKind::Move {
                name: name.to_string(),
                target_m,
                duration,
                jog,
                model,
            },
        });
        for v in &plan.violations {
            self.warnings.push(Warning {
                t_s: t + v.first_t_s,
                kind: "feasibility",
                text: format!(
                    "{}: {} {:.4} {} against the limit {:.4} ({}), t = {:.2}…{:.2} s",
                    if name.is_empty() { "move" } else { name },
                    v.what,
                    v.worst_value,
                    v.unit,
                    v.limit,
                    v.bound,
                    t + v.first_t_s,
                    t + v.last_t_s
                ),
            });
        }
        // The crawler should carry on from where it is; say so when it cannot.
        let tau = self.active.plan_time_s(t);
        let old_gait = &self.active.plan.gait;
        if let Some(from) = crate::planning::GaitStart::of(old_gait, tau) {
            if !from.continued_by(&plan.gait, tau, old_gait) {
                self.warnings.push(Warning {
                    t_s: t,
                    kind: "crawler",
                    text: format!(
                        "{}: the crawler cannot carry on from anchor {:?} (the winch would leave the arm's reach); the new gait starts from anchor {:?}, a regrip the robot must make at t = {t:.2} s",
                        if name.is_empty() { "move" } else { name },
                        from.anchor,
                        plan.gait.phases.first().map(|p| p.anchor).unwrap_or(from.anchor)
                    ),
                });
            }
        }
        self.moves.push(MoveRecord {
            index: self.moves.len(),
            name: name.to_string(),
            t0_s: t,
            duration_s: plan.path.duration_s(),
            target_m,
            jog,
            model: plan.model,
            violations: plan.violations.clone(),
            max_err_m: 0.0,
            rms_err_m: 0.0,
            residual_swing_m: 0.0,
            sum_sq: 0.0,
            n: 0,
        });
        self.plant.set_gait(&plan.gait, t);
        self.active = Active {
            plan: plan.clone(),
            t0_s: t,
        };
        if self.plans.len() >= PLANS_CAP {
            self.plans.remove(0);
        }
        self.plans.push(self.active.clone());
        Ok(plan)
    }

    /// Set the steady external force on the SU (the spring pull), N; recorded.
    pub fn set_force(&mut self, force_n: [f64; 3]) {
        if force_n == self.force_n {
            return;
        }
        let force_n = force_n.map(|f| if f.is_finite() { f } else { 0.0 });
        self.events.push(SessionEvent {
            t_s: self.time_s(),
            kind: EventKind::Force { force_n },
        });
        self.force_n = force_n;
    }

    /// A gust of `force_n` for `duration_s` from now; recorded.
    pub fn gust(&mut self, force_n: [f64; 3], duration_s: f64) {
        let t = self.time_s();
        self.events.push(SessionEvent {
            t_s: t,
            kind: EventKind::Gust {
                force_n,
                duration_s,
            },
        });
        self.gusts.push((t, t + duration_s.max(0.0), force_n));
    }

    /// Fail fan `fan` (0-based) or bring it back; recorded.
    pub fn set_fan_failed(&mut self, fan: usize, failed: bool) -> Result<(), SessionError> {
        if fan >= self.failed.len() {
            return Err(SimError::Fan {
                index: fan + 1,
                count: self.failed.len(),
            }
            .into());
        }
        if self.failed[fan] == failed {
            return Ok(());
        }
        self.failed[fan] = failed;
        self.fans = FanArray::from_scene(&self.scene, &self.failed_fans());
        self.events.push(SessionEvent {
            t_s: self.time_s(),
            kind: EventKind::Fan { fan, failed },
        });
        Ok(())
    }

    /// Switch the stabiliser; recorded.
    pub fn set_stabilise(&mut self, on: bool) {
        if self.config.stabilise == on {
            return;
        }
        self.config.stabilise = on;
        self.opts.stabilise = on;
        if !on {
            self.thrust = [0.0; 6];
            self.saturated = false;
        }
        self.events.push(SessionEvent {
            t_s: self.time_s(),
            kind: EventKind::Stabilise { on },
        });
    }

    /// Apply one recorded event now (as it was applied when recorded).
    pub fn apply(&mut self, kind: &EventKind) -> Result<(), SessionError> {
        match kind {
            EventKind::Move {
                name,
                target_m,
                duration,
                jog,
                model,
            } => self
                .execute_with(name, *target_m, *duration, *jog, *model)
                .map(|_| ()),
            EventKind::Force { force_n } => {
                self.set_force(*force_n);
                Ok(())
            }
            EventKind::Gust {
                force_n,
                duration_s,
            } => {
                self.gust(*force_n, *duration_s);
                Ok(())
            }
            EventKind::Fan { fan, failed } => self.set_fan_failed(*fan, *failed),
            EventKind::Stabilise { on } => {
                self.set_stabilise(*on);
                Ok(())
            }
        }
    }

    /// The step an event at `t_s` acts on.
    pub fn step_of(&self, t_s: f64) -> u64 {
        (t_s / self.opts.step_s).round().max(0.0) as u64
    }

    /// Run `events` (sorted by time) from the current state until `until_s`,
    /// applying each at its step.
    pub fn replay_events(
        &mut self,
        events: &[SessionEvent],
        until_s: f64,
    ) -> Result<(), SessionError> {
        let mut sorted: Vec<&SessionEvent> = events.iter().collect();
        sorted.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        for e in sorted {
            let target = self.step_of(e.t_s);
            if target > self.step_index {
                self.run_steps(target - self.step_index);
            }
            self.apply(&e.kind)?;
        }
        let end = self.step_of(until_s);
        if end > self.step_index {
            self.run_steps(end - self.step_index);
        }
        Ok(())
    }

    /// Advance by `n` plant steps.
    pub fn run_steps(&mut self, n: u64) {
        if n == 0 {
            return;
        }
        let plan = self.active.plan.clone();
        let cmds = Shifted {
            inner: PlanCommands::new(&self.scene, &plan, &self.opts),
            t0_s: self.active.t0_s,
        };
        for _ in 0..n {
            self.step_with(&cmds);
        }
    }

    /// Advance by `dt_s` (rounded to whole steps); returns the steps taken.
    pub fn advance(&mut self, dt_s: f64) -> u64 {
        let n = (dt_s / self.opts.step_s).round().max(0.0) as u64;
        self.run_steps(n);
        n
    }

    fn push_now(&mut self, t: f64) -> [f64; 3] {
        self.gusts.retain(|g| g.1 > t);
        let mut f = self.force_n;
        for g in &self.gusts {
            if t >= g.0 && t < g.1 {
                for k in 0..3 {
                    f[k] += g.2[k];
                }
            }
        }
        f
    }

    fn step_with(&mut self, cmds: &Shifted) {
        let t = self.time_s();
        let dt = self.opts.step_s;
        let push = self.push_now(t);
        self.plant.step(cmds, t, dt, &self.thrust, push);
        self.step_index += 1;
        self.sense(cmds, false);
    }

    /// Read the plant's state at the current step: the stabiliser's thrusts, the
    /// latest sample, the history, warnings.
    fn sense(&mut self, cmds: &Shifted, first: bool) {
        let t = self.time_s();
        let c = cmds.at(t);
        let push = self.push_now(t);
        let st = self.plant.state(&c, &self.thrust, push);
        if self.config.stabilise {
            // The allocation gives failed fans no thrust.
            (self.thrust, self.saturated) =
                crate::plant::stabiliser_thrust(&self.scene, &self.fans, &st, &c);
        }
        let e = [
            st.su_m[0] - c.su_des[0],
            st.su_m[1] - c.su_des[1],
            st.su_m[2] - c.su_des[2],
        ];
        self.last = SimSample {
            t_s: t,
            su_m: st.su_m,
            su_vel_mps: st.su_vel_mps,
            su_des_m: c.su_des,
            err_m: (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt(),
            cc_m: st.cc_m,
            cu_m: [c.s[0], c.s[1]],
            mc_length_m: c.l1[0],
            mc_tension_n: st.mc_tension_n,
            link_tension_n: st.link_tension_n,
            fan_thrust_n: self.thrust,
            fans_saturated: self.saturated,
            su_attitude_xyzw: st.su_attitude_xyzw,
        };
        if st.slack && !self.slack_now {
            self.warnings.push(Warning {
                t_s: t,
                kind: "slack",
                text: format!("a cable went slack at t = {t:.2} s"),
            });
        }
        self.slack_now = st.slack;
        self.observe(first);
    }

    /// Record the latest state: history, the running move's figures, warnings.
    fn observe(&mut self, first: bool) {
        let s = self.last;
        let every = self.opts.output_every.max(1) as u64;
        if first || self.step_index.is_multiple_of(every) {
            if self.history.len() >= HISTORY_CAP {
                self.history.pop_front();
            }
            self.history.push_back(s);
        }
        let end = self.active.end_s();
        if let Some(m) = self.moves.last_mut() {
            m.max_err_m = m.max_err_m.max(s.err_m);
            m.sum_sq += s.err_m * s.err_m;
            m.n += 1;
            m.rms_err_m = (m.sum_sq / m.n as f64).sqrt();
            if s.t_s >= end {
                let r = ((s.su_m[0] - m.target_m[0]).powi(2) + (s.su_m[1] - m.target_m[1]).powi(2))
                    .sqrt();
                m.residual_swing_m = m.residual_swing_m.max(r);
            }
        }
        if s.fans_saturated
            && !self
                .warnings
                .last()
                .is_some_and(|w| w.kind == "fan_saturation" && s.t_s - w.t_s < 1.0)
        {
            self.warnings.push(Warning {
                t_s: s.t_s,
                kind: "fan_saturation",
                text: format!("the fans saturated at t = {:.2} s", s.t_s),
            });
        }
        // Copy the contacts only when there are new ones (this runs every step).
        if self.plant.contact_count() > self.contacts_seen {
            let contacts = self.plant.contacts();
            for c in &contacts[self.contacts_seen..] {
                self.warnings.push(Warning {
                    t_s: c.interval.t0_s,
                    kind: "contact",
                    text: format!("the SU touched {} at t = {:.2} s", c.with, c.interval.t0_s),
                });
            }
            self.contacts_seen = contacts.len();
        }
    }
}

fn blank_sample(at: [f64; 3]) -> SimSample {
    SimSample {
        t_s: 0.0,
        su_m: at,
        su_vel_mps: [0.0; 3],
        su_des_m: at,
        err_m: 0.0,
        cc_m: [f64::NAN; 3],
        cu_m: [at[0], at[1]],
        mc_length_m: f64::NAN,
        mc_tension_n: f64::NAN,
        link_tension_n: f64::NAN,
        fan_thrust_n: [0.0; 6],
        fans_saturated: false,
        su_attitude_xyzw: [0.0, 0.0, 0.0, 1.0],
    }
}

/// A plan that holds the SU at rest at `at`.
fn rest_plan(scene: &Scene, config: &SessionConfig, at: [f64; 3]) -> Result<Plan, SessionError> {
    let mut path = Path::new();
    path.push(Segment::dwell(0.0, 0.1, at));
    let rate = config.rate_hz.unwrap_or(scene.planner.rate_hz);
    Ok(evaluate_path(scene, path, config.model, config.k(), rate))
}

/// Plan a move from the desired motion of `active` at session time `t_s` to rest
/// at `target_m`; the plan's time 0 is `t_s`.
pub fn plan_from(
    scene: &Scene,
    config: &SessionConfig,
    active: &Active,
    t_s: f64,
    target_m: [f64; 3],
    duration: Duration,
) -> Result<Plan, SessionError> {
    let k = config.k();
    if k == 0 || k > crate::planning::MAX_SMOOTHNESS {
        return Err(PlanError::Smoothness { k }.into());
    }
    let rate_hz = config.rate_hz.unwrap_or(scene.planner.rate_hz);
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(PlanError::Rate { rate_hz }.into());
    }
    let end = active.plan.path.duration_s();
    let tau = active.plan_time_s(t_s).clamp(0.0, end);
    let mut state = active.plan.path.eval(tau);
    if tau >= end {
        for axis in state.iter_mut() {
            for v in axis.iter_mut().skip(1) {
                *v = 0.0;
            }
        }
    }
    let from = [state[0][0], state[1][0], state[2][0]];
    // The crawler carries on from where the previous gait has it: on its node,
    // or finishing the rotation it is in.
    let gait_start = crate::planning::GaitStart::of(&active.plan.gait, tau);
    let t_max = scene.planner.auto_duration_max_s;
    let (mut dur, auto) = match duration {
        Duration::Seconds(s) => {
            if !(s.is_finite() && s > 0.0) {
                return Err(PlanError::SegmentDuration { duration_s: s }.into());
            }
            (s, false)
        }
        Duration::Auto => {
            let coarse = rate_hz.min(100.0);
            let (s, _) = crate::planning::auto_duration(
                scene,
                config.model,
                from,
                target_m,
                k,
                false,
                coarse,
            )
            .map_err(PlanError::from)?;
            (s, true)
        }
    };
    for attempt in 0.. {
        let mut path = Path::new();
        path.push(Segment::from_state(0.0, dur, &state, target_m, k).map_err(PlanError::from)?);
        let plan = crate::planning::evaluate_path_from(
            scene,
            path,
            config.model,
            k,
            rate_hz,
            gait_start.as_ref(),
        );
        let slower_helps =
            plan.violations.iter().any(|v| v.time_scalable) || !plan.gait.violations.is_empty();
        if !auto || !slower_helps || dur >= t_max || attempt >= 12 {
            return Ok(plan);
        }
        dur = ((dur * 1.2 * 1000.0).ceil() / 1000.0).min(t_max);
    }
    unreachable!("the loop returns by its 13th attempt")
}

/// The simulation options a session with `config` runs with (for reports).
pub fn sim_options(scene: &Scene, config: &SessionConfig) -> SimOptions {
    let mut o = SimOptions::new(scene, config.plant);
    o.stabilise = config.stabilise;
    o.integrator = Integrator::Rk4;
    o
}
