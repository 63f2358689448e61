//! Moves in a session: planned from the plan in force, switched in at a step,
//! and followed up.
//!
//! How it works: [`plan_from`] reads the desired SU motion of the plan in
//! force at the switch time (position and derivatives, zero after its end),
//! plans one from-state segment to rest at the target, and lets the crawler
//! carry on from where the previous gait has it. An automatic duration starts
//! at the rest-to-rest estimate and is lengthened
//! ([`acroboter_planning::lengthen_until_feasible`]) while a time-scalable rule
//! or the gait is broken. [`Session::execute_with`] plans at the current step,
//! logs the move, warns of broken limits and of a crawler that must regrip,
//! and switches the plant's commands and gait to the new plan.

use super::{finite3, Active, EventKind, Session, SessionConfig, SessionError, SessionEvent};
use super::{WarningKind, PLANS_CAP};
use acroboter_inputs::{Duration, Model, Scene};
use acroboter_planning::{lengthen_until_feasible, lengthened_s, GaitStart, Violation};
use acroboter_planning::{Derivs, Path, Plan, PlanError, Segment};
use serde::Serialize;
use std::sync::Arc;

/// One executed move and how the plant followed it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MoveRecord {
    /// The move's place among the session's moves, 0-based.
    pub index: usize,
    /// Its name (may be empty).
    pub name: String,
    /// When it began on the session clock, s.
    pub t0_s: f64,
    /// Its planned duration, s.
    pub duration_s: f64,
    /// Where the SU comes to rest, world frame, m.
    pub target_m: [f64; 3],
    /// Whether it came from a keyboard jog.
    pub jog: bool,
    /// The model the move was planned with.
    pub model: Model,
    /// The limits its plan breaks.
    pub violations: Vec<Violation>,
    /// While the move ran (until the next one began): the largest distance
    /// between the SU and the plan, m.
    pub max_err_m: f64,
    /// The RMS of that distance, m.
    pub rms_err_m: f64,
    /// Largest horizontal distance from the target after the move's end, m.
    pub residual_swing_m: f64,
    /// The sum of the squared errors so far, m² (for the RMS).
    #[serde(skip)]
    pub(super) sum_sq: f64,
    /// The steps seen so far.
    #[serde(skip)]
    pub(super) n: usize,
}

/// A move's target: finite and inside the scene's room.
pub(super) fn target_in_room(scene: &Scene, target_m: [f64; 3]) -> Result<(), SessionError> {
    finite3("target_m", target_m)?;
    scene.check_in_room("target_m", target_m).map_err(|b| {
        SessionError::OutsideRoom(format!("target `{}` = {}: {}", b.field, b.value, b.rule))
    })
}

/// What planning a move needs, taken off a session so the plan can be made
/// elsewhere (the viewer's preview thread): the same inputs
/// [`Session::plan_move`] plans from, so [`PlanRequest::plan`] gives the
/// same plan.
#[derive(Clone)]
pub struct PlanRequest {
    /// The scene.
    pub scene: Scene,
    /// The configuration of the move (its model).
    pub config: SessionConfig,
    /// The plan in force.
    pub active: Active,
    /// The session time the move starts at, s.
    pub t_s: f64,
    /// Where the SU comes to rest, world frame, m.
    pub target_m: [f64; 3],
    /// Given or automatic.
    pub duration: Duration,
}

impl PlanRequest {
    /// Plan the move.
    pub fn plan(&self) -> Result<Plan, SessionError> {
        plan_from(
            &self.scene,
            &self.config,
            &self.active,
            self.t_s,
            self.target_m,
            self.duration,
        )
    }
}

impl Session {
    /// What [`Session::plan_move`] would plan from (the target checked as it
    /// checks it; counted as a plan made), to plan on another thread.
    pub fn plan_request(
        &mut self,
        target_m: [f64; 3],
        duration: Duration,
    ) -> Result<PlanRequest, SessionError> {
        target_in_room(&self.scene, target_m)?;
        let config = self.config.for_move(None)?;
        self.plans_made += 1;
        Ok(PlanRequest {
            scene: self.scene.clone(),
            config,
            active: self.active.clone(),
            t_s: self.time_s(),
            target_m,
            duration,
        })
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
        target_in_room(&self.scene, target_m)?;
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
        let label = if name.is_empty() { "move" } else { name };
        self.warn_of_violations(label, &plan, t);
        self.warn_of_regrip(label, &plan, t);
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
        self.plans_carried += 1;
        Ok(plan)
    }

    /// A `feasibility` warning for every limit `plan`, starting at `t`, breaks.
    fn warn_of_violations(&mut self, label: &str, plan: &Plan, t: f64) {
        for v in &plan.violations {
            let text = format!(
                "{}: {} {:.4} {} against the limit {:.4} ({})",
                label, v.what, v.worst_value, v.unit, v.limit, v.bound
            );
            self.warn(t + v.first_t_s, WarningKind::Feasibility, text);
            if let Some(w) = self.warnings.last_mut() {
                w.t_end_s = w.t_end_s.max(t + v.last_t_s);
            }
        }
    }

    /// The crawler should carry on from where it is at `t`; a `crawler`
    /// warning when `plan`'s gait cannot.
    fn warn_of_regrip(&mut self, label: &str, plan: &Plan, t: f64) {
        let tau = self.active.plan_time_s(t);
        let old_gait = &self.active.plan.gait;
        if let Some(from) = GaitStart::of(old_gait, tau) {
            if !from.continued_by(&plan.gait, tau, old_gait) {
                self.warn(
                    t,
                    WarningKind::Crawler,
                    format!(
                        "{}: the crawler cannot carry on from anchor {:?} (the winch would leave the arm's reach); the new gait starts from anchor {:?}, a regrip the robot must make",
                        label,
                        from.anchor,
                        plan.gait.phases.first().map(|p| p.anchor).unwrap_or(from.anchor)
                    ),
                );
            }
        }
    }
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
    if k == 0 || k > acroboter_planning::MAX_SMOOTHNESS {
        return Err(PlanError::Smoothness { k }.into());
    }
    let rate_hz = config.rate_hz.unwrap_or(scene.planner.rate_hz);
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(PlanError::Rate { rate_hz }.into());
    }
    let (state, tau) = desired_state_at(active, t_s);
    let from = [state[0][0], state[1][0], state[2][0]];
    // The crawler carries on from where the previous gait has it: on its node,
    // or finishing the rotation it is in.
    let gait_start = GaitStart::of(&active.plan.gait, tau);
    let t_max = scene.planner.auto_duration_max_s;
    let (mut dur, auto) = first_duration(scene, config, from, target_m, duration)?;
    // An automatic duration may yet be lengthened: the first plan is made
    // whole (its samples beside its verdict: it is most often the last), one
    // made again is its verdict only, and its samples are made at the end.
    let mut sampled = false;
    let mut plan = lengthen_until_feasible(
        &mut dur,
        |&dur, replaced| {
            let mut path = Path::new();
            path.push(Segment::from_state(0.0, dur, &state, target_m, k)?);
            let how = (config.model, k, rate_hz);
            let (budget, start) = (&config.budget, gait_start.as_ref());
            sampled = !(auto && replaced.is_some());
            acroboter_planning::evaluate_path_from(scene, path, how, budget, start, sampled)
        },
        |dur, plan| {
            let slower_helps =
                plan.violations.iter().any(|v| v.time_scalable) || !plan.gait.violations.is_empty();
            if !auto || !slower_helps || *dur >= t_max {
                return false;
            }
            *dur = lengthened_s(*dur, t_max);
            true
        },
    )?;
    if !sampled {
        acroboter_planning::add_samples(scene, &mut plan, Vec::new());
    }
    Ok(plan)
}

/// The desired SU motion of `active` at session time `t_s` (position and
/// derivatives, at rest after the plan's end) and the plan time it is at.
fn desired_state_at(active: &Active, t_s: f64) -> (Derivs, f64) {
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
    (state, tau)
}

/// The duration a move `from → target_m` is first planned with, s, and
/// whether it is automatic (the rest-to-rest estimate, checked densely).
fn first_duration(
    scene: &Scene,
    config: &SessionConfig,
    from: [f64; 3],
    target_m: [f64; 3],
    duration: Duration,
) -> Result<(f64, bool), SessionError> {
    Ok(match duration {
        Duration::Seconds(s) => {
            if !(s.is_finite() && s > 0.0) {
                return Err(PlanError::SegmentDuration { duration_s: s }.into());
            }
            (s, false)
        }
        Duration::Auto => {
            let (s, _) = acroboter_planning::auto_duration(
                scene,
                config.model,
                from,
                target_m,
                config.k(),
                false,
            )?;
            (s, true)
        }
    })
}
