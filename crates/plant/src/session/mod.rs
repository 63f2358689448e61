//! A live session: the plant running step by step while moves are planned and
//! switched in from wherever the SU is.
//!
//! The viewer and the rehearsal run the same [`Session`]: it owns the scene, a
//! plant ([`crate::Plant`]: reference or rapier, from
//! [`crate::new_plant`]), the plan being carried out (with its start on
//! the session clock), the fans' stabiliser, the external forces, the recorded
//! history and a log of every [`SessionEvent`].
//!
//! How a move is made ([`moves`]): [`Session::plan_move`] takes the desired SU
//! motion at the current step (position and derivatives up to the smoothness
//! order, zero when the SU rests) and plans one from-state segment to rest at
//! the target, its duration given or automatic (the rest-to-rest estimate,
//! lengthened by [`acroboter_planning::lengthen_until_feasible`] while a
//! time-scalable rule or the crawler's gait is broken). The plan's time 0 is
//! the switch step, so commands are continuous up to order `k` there.
//! [`Session::execute`] plans again at the step it acts on (a preview is only
//! for drawing) and switches. Every event ([`events`]) is applied at a whole
//! step, which is what makes replaying the log ([`Session::replay_events`])
//! bit-identical. A move may name its own plan model ([`EventKind::Move`]'s
//! `model`); every plan carried out is kept with its start
//! ([`Session::plans`]), so what the actuators were told can be exported
//! afterwards (the app's rehearsal). The steps themselves ([`stepping`])
//! read the plant through the stabiliser once a step, record the history and
//! raise warnings; [`schedule`] lays move programs out on the session clock.

mod config;
mod events;
mod moves;
mod schedule;
mod stepping;

pub use config::{sim_options, SessionConfig, SessionError};
pub use events::{DisturbancesAt, EventKind, SessionEvent};
pub use moves::{plan_from, MoveRecord, PlanRequest};
pub use schedule::{MoveCheck, ProgramSchedule, Schedule, ScheduleError};

use crate::{new_plant, CommandSource, FanArray, PlanCommands, Plant, Stabiliser};
use crate::{SimOptions, SimSample};
use acroboter_inputs::Scene;
use acroboter_planning::{evaluate_path, Path, Plan, Segment};
use serde::Serialize;
use std::sync::Arc;
use stepping::Shifted;

/// A condition an operator should know of, as an interval: repeats of the
/// same condition within [`WARNING_MERGE_S`] of each other are one warning.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Warning {
    /// When it began on the session clock, s.
    pub t_s: f64,
    /// When it last held, s.
    pub t_end_s: f64,
    /// How many separate times it began within the interval.
    pub count: usize,
    /// What kind of condition it is.
    pub kind: WarningKind,
    /// What happened, for the operator (without the times: see [`Warning::summary`]).
    pub text: String,
}

/// What kind of condition a [`Warning`] is; written `feasibility`,
/// `crawler`, `slack`, `fan_saturation`, `contact` or `divergence`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WarningKind {
    /// A plan carried out breaks a limit (`feasibility`).
    Feasibility,
    /// The crawler cannot carry on from where it is (`crawler`).
    Crawler,
    /// A cable went slack (`slack`).
    Slack,
    /// The fans saturated (`fan_saturation`).
    FanSaturation,
    /// The SU touched something (`contact`).
    Contact,
    /// The run stopped (`divergence`).
    Divergence,
}

impl WarningKind {
    /// The name in reports and files (`fan_saturation`, …).
    pub const fn as_str(self) -> &'static str {
        match self {
            WarningKind::Feasibility => "feasibility",
            WarningKind::Crawler => "crawler",
            WarningKind::Slack => "slack",
            WarningKind::FanSaturation => "fan_saturation",
            WarningKind::Contact => "contact",
            WarningKind::Divergence => "divergence",
        }
    }
}

impl std::fmt::Display for WarningKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.as_str())
    }
}

/// Repeats of one warning closer than this are merged into one interval, s.
pub const WARNING_MERGE_S: f64 = 1.0;

impl Warning {
    /// The warning with its interval and count, for people.
    pub fn summary(&self) -> String {
        let span = if self.t_end_s > self.t_s {
            format!("t = {:.2}…{:.2} s", self.t_s, self.t_end_s)
        } else {
            format!("t = {:.2} s", self.t_s)
        };
        if self.count > 1 {
            format!("{} ({span}, {}×)", self.text, self.count)
        } else {
            format!("{} ({span})", self.text)
        }
    }
}

/// The plan being carried out and where its time 0 is on the session clock.
#[derive(Clone)]
pub struct Active {
    /// The plan.
    pub plan: Arc<Plan>,
    /// Its time 0 on the session clock, s.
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

/// Most samples the history keeps by default (at 100 Hz: 20 min, 29 MB);
/// older ones are dropped, and with them the plans superseded before the
/// oldest sample kept ([`Session::set_history_cap`] changes it).
pub const HISTORY_CAP: usize = 120_000;

/// Most plans [`Session::plans`] keeps; older ones are dropped.
pub const PLANS_CAP: usize = 1000;

/// A running session. See the module notes.
pub struct Session {
    scene: Scene,
    config: SessionConfig,
    opts: SimOptions,
    plant: Box<dyn Plant>,
    stabiliser: Stabiliser,
    failed: Vec<bool>,
    active: Active,
    /// Every plan carried out, oldest first (the first holds the SU at its start).
    plans: Vec<Active>,
    step_index: u64,
    /// The steady external force on the SU, N.
    force_n: [f64; 3],
    /// Gusts: start s, end s, force N.
    gusts: Vec<(f64, f64, [f64; 3])>,
    last: SimSample,
    history: std::collections::VecDeque<SimSample>,
    history_cap: usize,
    /// Plans carried out since the start (those dropped included).
    plans_carried: u64,
    moves: Vec<MoveRecord>,
    events: Vec<SessionEvent>,
    warnings: Vec<Warning>,
    plans_made: u64,
    slack_now: bool,
    contacts_seen: usize,
    start_m: [f64; 3],
    guard: crate::Guard,
    /// Set when the plant diverged: the plant is not stepped again (the clock
    /// runs on, nothing more is recorded) until the session is rebuilt.
    diverged: Option<crate::Divergence>,
    /// Unique within the process (see [`Session::id`]).
    id: u64,
}

impl Session {
    /// A number unique to this `Session` within the process: a viewer that
    /// replaces its `Session` (a restart, a new program) can tell.
    pub fn id(&self) -> u64 {
        self.id
    }

    /// A session with the SU at rest at `start_m`.
    pub fn new(
        scene: Scene,
        start_m: [f64; 3],
        config: SessionConfig,
    ) -> Result<Session, SessionError> {
        finite3("start_m", start_m)?;
        config.for_move(None)?;
        let rest = rest_plan(&scene, &config, start_m)?;
        let mut opts = sim_options(&scene, &config);
        opts.settle_window_s = 0.0;
        let plant = new_plant(
            &scene,
            &rest,
            &opts,
            &PlanCommands::new(&scene, &rest, &opts).at(0.0),
        )?;
        let n_fans = scene.fans.count as usize;
        let mut stabiliser = Stabiliser::new(FanArray::from_scene(&scene, &[]), config.stabilise);
        // The plant's reading at rest (time 0, no push): the first sample.
        let (st0, first) = {
            let cmds = Shifted::new(PlanCommands::new(&scene, &rest, &opts), 0.0);
            stabiliser.sense(&scene, plant.as_ref(), &cmds.at(0.0), [0.0; 3])
        };
        static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        let mut s = Session {
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            stabiliser,
            failed: vec![false; n_fans],
            opts,
            plant,
            active: Active {
                plan: Arc::new(rest),
                t0_s: 0.0,
            },
            plans: Vec::new(),
            step_index: 0,
            force_n: [0.0; 3],
            gusts: Vec::new(),
            last: first,
            history: Default::default(),
            history_cap: HISTORY_CAP,
            plans_carried: 0,
            moves: Vec::new(),
            events: Vec::new(),
            warnings: Vec::new(),
            plans_made: 0,
            slack_now: false,
            contacts_seen: 0,
            start_m,
            guard: crate::Guard::new(&scene),
            diverged: None,
            scene,
            config,
        };
        s.plans.push(s.active.clone());
        s.plans_carried = 1;
        s.take_reading(st0, first, true);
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
    pub fn set_scene(&mut self, scene: Scene) -> Result<(), acroboter_inputs::LoadError> {
        scene.validate("scene")?;
        self.stabiliser
            .set_fans(FanArray::from_scene(&scene, &self.failed_fans()));
        self.scene = scene;
        Ok(())
    }

    /// The scene moves are planned and stabilised with.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }
    /// How the session plans and simulates.
    pub fn config(&self) -> &SessionConfig {
        &self.config
    }
    /// The plan being carried out.
    pub fn active(&self) -> &Active {
        &self.active
    }
    /// The plans carried out that are still kept, oldest first, each with its
    /// start on the session clock: the rest hold the session starts with, then
    /// one per move (the latest is [`Session::active`]). A plan superseded
    /// before the oldest history sample is dropped (and at most [`PLANS_CAP`]
    /// are kept), so every sample of the history has its plan here.
    /// The plan in force at `t` is the last one whose `t0_s ≤ t`.
    pub fn plans(&self) -> &[Active] {
        &self.plans
    }
    /// How many plans were carried out since the start (the rest hold
    /// included, dropped ones too): the last of [`Session::plans`] is number
    /// `plans_carried() − 1`, counting from 0.
    pub fn plans_carried(&self) -> u64 {
        self.plans_carried
    }
    /// Keep at most `n` history samples (at least 1; default [`HISTORY_CAP`]).
    pub fn set_history_cap(&mut self, n: usize) {
        self.history_cap = n.max(1);
        while self.history.len() > self.history_cap {
            self.history.pop_front();
        }
    }
    /// Hand the recorded history over (the session keeps recording into an
    /// empty one): a caller that streams the run out takes it after each
    /// stretch, so the session holds only what came since.
    pub fn take_history(&mut self) -> std::collections::VecDeque<SimSample> {
        std::mem::take(&mut self.history)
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
    /// Call `f` for each of `samples` (history samples whose plans are still
    /// in [`Session::plans`]) with the commands of the plan in force then and
    /// that plan; a plan's commands are built once for its run of samples.
    pub fn for_each_with_commands<'s>(
        &self,
        samples: impl IntoIterator<Item = &'s SimSample>,
        mut f: impl FnMut(&'s SimSample, &PlanCommands, &Active),
    ) {
        let opts = SimOptions::new(&self.scene, self.config.plant);
        let mut current: Option<(usize, PlanCommands)> = None;
        for s in samples {
            let k = self.plan_index_at(s.t_s);
            let cmds = match &current {
                Some((i, c)) if *i == k => c,
                _ => {
                    &current
                        .insert((
                            k,
                            PlanCommands::new(&self.scene, &self.plans[k].plan, &opts),
                        ))
                        .1
                }
            };
            f(s, cmds, &self.plans[k]);
        }
    }
    /// The plan that was being carried out at session time `t_s`.
    pub fn active_at(&self, t_s: f64) -> &Active {
        &self.plans[self.plan_index_at(t_s)]
    }
    /// The session clock, s (a whole number of plant steps).
    pub fn time_s(&self) -> f64 {
        self.step_index as f64 * self.opts.step_s
    }
    /// The plant step, s.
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
    /// Every executed move, oldest first, with how the plant followed it.
    pub fn moves(&self) -> &[MoveRecord] {
        &self.moves
    }
    /// Every event recorded, oldest first.
    pub fn events(&self) -> &[SessionEvent] {
        &self.events
    }
    /// Every warning raised, oldest first.
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }

    /// Raise `text` of `kind` at `t`: a condition that still holds (it held
    /// a step ago) extends its interval; one that begins again within
    /// [`WARNING_MERGE_S`] of its last end counts once more; else a new warning.
    pub(super) fn warn(&mut self, t: f64, kind: WarningKind, text: String) {
        let step = self.opts.step_s;
        let last = self
            .warnings
            .iter_mut()
            .rev()
            .find(|w| w.kind == kind && w.text == text);
        match last {
            Some(w) if t - w.t_end_s <= 1.5 * step => w.t_end_s = w.t_end_s.max(t),
            Some(w) if t - w.t_end_s <= WARNING_MERGE_S => {
                w.t_end_s = t;
                w.count += 1;
            }
            _ => self.warnings.push(Warning {
                t_s: t,
                t_end_s: t,
                count: 1,
                kind,
                text,
            }),
        }
    }

    /// Where the plant diverged, if it did (the run stopped there; see
    /// [`crate::Guard`]).
    pub fn divergence(&self) -> Option<&crate::Divergence> {
        self.diverged.as_ref()
    }
    /// How many moves were planned (previews included).
    pub fn plans_made(&self) -> u64 {
        self.plans_made
    }
    /// Whether the active move is still running.
    pub fn moving(&self) -> bool {
        self.time_s() < self.active.end_s()
    }
    /// The failed fans, 0-based.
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
}

/// A position must be finite: `field` names it in the error.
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

/// A plan that holds the SU at rest at `at`.
fn rest_plan(scene: &Scene, config: &SessionConfig, at: [f64; 3]) -> Result<Plan, SessionError> {
    let mut path = Path::new();
    path.push(Segment::dwell(0.0, 0.1, at));
    let rate = config.rate_hz.unwrap_or(scene.planner.rate_hz);
    Ok(evaluate_path(
        scene,
        path,
        config.model,
        config.k(),
        rate,
        &config.budget,
    )?)
}
