//! Move programs on a session's clock: a [`MoveProgram`] (an input file)
//! laid out as the [`SessionEvent`]s a [`Session`] records, and a recorded
//! session turned back into a program.
//!
//! A program and a live session's log are the same thing and replay through
//! [`Session::replay_events`] alike. A move without `at_s` starts when the
//! previous one has ended plus its dwell; a session plans each move from the
//! *plan* in force (never from the plant's state), so that end is known before
//! anything is simulated: the schedule plans the moves exactly as the session
//! will (same [`plan_from`], same step) and snaps every start up to a whole
//! plant step. [`MoveProgram::from_session`] goes the other way: every recorded
//! move gets its `at_s`, so the program replays the recorded session step for
//! step, bit-identically.

use super::{plan_from, Active, EventKind, Session, SessionConfig, SessionError, SessionEvent};
use acroboter_inputs::{
    bad, LoadError, MoveProgram, PlantKind, ProgramDisturbance, ProgramMove, DEFAULT_SETTLE_S,
};
use std::sync::Arc;

/// The time of the whole step of `session` at or nearest to `t`, s.
fn snap(session: &Session, t: f64) -> f64 {
    session.step_of(t) as f64 * session.step_s()
}

/// A program error: `field` = `value` breaks `rule`.
fn rule(
    field: impl Into<String>,
    value: impl std::fmt::Display,
    rule: impl Into<String>,
) -> ScheduleError {
    ScheduleError::Program(LoadError::from(bad(field, value, rule)))
}

/// A run of `session` to `end_s` (so far, `moves` moves in) fits in the
/// budget's plant steps.
fn check_run_steps(session: &Session, end_s: f64, moves: usize) -> Result<(), ScheduleError> {
    session
        .config()
        .budget
        .check_steps(
            &format!("program ({moves} moves, {end_s:.1} s)"),
            end_s / session.step_s(),
            "shorten the program",
        )
        .map_err(|e| ScheduleError::Session(SessionError::Plan(e.into())))?;
    Ok(())
}

/// Errors laying a program out on a session.
#[derive(Debug, thiserror::Error)]
pub enum ScheduleError {
    /// The program breaks a rule (checked on the file, or found only here).
    #[error(transparent)]
    Program(#[from] LoadError),
    /// The session refused a move or its configuration.
    #[error(transparent)]
    Session(#[from] SessionError),
}

/// A program laid out on the session clock.
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule {
    /// The events, sorted by time (ties keep the program's order, disturbances first).
    pub events: Vec<SessionEvent>,
    /// Each move's start, s (whole plant steps).
    pub starts_s: Vec<f64>,
    /// Where the run ends, s.
    pub end_s: f64,
}

/// What [`MoveProgram::plan_each_move`] found of one move.
#[derive(Clone, Debug, PartialEq)]
pub struct MoveCheck {
    /// When it would start on the session clock, s.
    pub start_s: f64,
    /// Its plan's duration, s (None: it could not be planned).
    pub duration_s: Option<f64>,
    /// The first rule its plan breaks, or why it could not be planned (None: feasible).
    pub problem: Option<String>,
}

impl MoveCheck {
    /// Whether the move can be carried out as planned.
    pub fn feasible(&self) -> bool {
        self.problem.is_none()
    }
}

/// A move program laid out on a session's clock.
pub trait ProgramSchedule: Sized {
    /// The session configuration the program runs with on `plant` (`None`: the
    /// program's, else rapier).
    fn session_config(&self, plant: Option<PlantKind>) -> SessionConfig;

    /// A fresh session at the program's start on `plant` (see [`MoveProgram::session_config`]).
    fn start_session(
        &self,
        scene: acroboter_inputs::Scene,
        plant: Option<PlantKind>,
    ) -> Result<Session, ScheduleError>;

    /// [`MoveProgram::start_session`] with the session's `budget`.
    fn start_session_within(
        &self,
        scene: acroboter_inputs::Scene,
        plant: Option<PlantKind>,
        budget: acroboter_inputs::Budget,
    ) -> Result<Session, ScheduleError>;

    /// The program's events on the clock of `session` (see [`MoveProgram::schedule`]).
    fn to_events(&self, session: &Session) -> Result<Vec<SessionEvent>, ScheduleError>;

    /// Lay the program out on the clock of `session` (normally a fresh one from
    /// [`MoveProgram::start_session`]): every move's start and the run's end.
    /// Moves without `at_s` are planned here exactly as `session` will plan them,
    /// to know when they end; nothing is simulated and `session` is not changed.
    fn schedule(&self, session: &Session) -> Result<Schedule, ScheduleError>;

    /// Plan every move as a replay on `session` would (each from the plan
    /// before it, at its start) and say of each whether it can be carried out:
    /// its plan's duration, or the first rule it breaks, or why it could not
    /// be planned. A move after one that fails is planned from the failed
    /// one's start, as the session would hold there. Nothing is simulated.
    fn plan_each_move(&self, session: &Session) -> Vec<MoveCheck>;

    /// Schedule the program on `session` and run it there to its end.
    fn replay_into(&self, session: &mut Session) -> Result<Schedule, ScheduleError>;

    /// The program a recorded session replays as: its start, configuration and
    /// every event with its time (moves get `at_s`; the run ends where the
    /// session is now). Replayed on a fresh session with the same scene, it gives
    /// the same history, bit for bit.
    fn from_session(session: &Session) -> MoveProgram;
}

impl ProgramSchedule for MoveProgram {
    /// The session configuration the program runs with on `plant` (`None`: the
    /// program's, else rapier).
    fn session_config(&self, plant: Option<PlantKind>) -> SessionConfig {
        SessionConfig {
            model: self.model,
            plant: plant.or(self.plant).unwrap_or(PlantKind::Rapier),
            stabilise: self.stabilise,
            smoothness: self.smoothness,
            rate_hz: self.rate_hz,
            budget: acroboter_inputs::Budget::DEFAULT,
        }
    }

    /// A fresh session at the program's start on `plant` (see [`MoveProgram::session_config`]).
    fn start_session(
        &self,
        scene: acroboter_inputs::Scene,
        plant: Option<PlantKind>,
    ) -> Result<Session, ScheduleError> {
        self.start_session_within(scene, plant, acroboter_inputs::Budget::DEFAULT)
    }

    /// [`MoveProgram::start_session`] with the session's `budget`.
    fn start_session_within(
        &self,
        scene: acroboter_inputs::Scene,
        plant: Option<PlantKind>,
        budget: acroboter_inputs::Budget,
    ) -> Result<Session, ScheduleError> {
        self.validate(plant)?;
        self.check_in_scene(&scene)?;
        let mut config = self.session_config(plant);
        config.budget = budget;
        Ok(Session::new(scene, self.start_m, config)?)
    }

    /// The program's events on the clock of `session` (see [`MoveProgram::schedule`]).
    fn to_events(&self, session: &Session) -> Result<Vec<SessionEvent>, ScheduleError> {
        Ok(self.schedule(session)?.events)
    }

    /// Lay the program out on the clock of `session` (normally a fresh one from
    /// [`MoveProgram::start_session`]): every move's start and the run's end.
    /// Moves without `at_s` are planned here exactly as `session` will plan them,
    /// to know when they end; nothing is simulated and `session` is not changed.
    fn schedule(&self, session: &Session) -> Result<Schedule, ScheduleError> {
        // The shortest the program can be (every move at least its given or
        // shortest automatic duration, and its dwell): over the budget of
        // plant steps already, it is refused before any move is planned.
        let min_auto = session.scene().planner.auto_duration_min_s;
        let shortest: f64 = self
            .moves
            .iter()
            .map(|m| {
                m.dwell_s
                    + match m.duration {
                        acroboter_inputs::Duration::Seconds(s) => s,
                        acroboter_inputs::Duration::Auto => min_auto,
                    }
            })
            .sum();
        check_run_steps(session, shortest, self.moves.len())?;
        let (moves, starts, end) = schedule_moves(self, session)?;
        let (mut events, end) = schedule_disturbances(self, session, end)?;
        events.extend(moves);
        // Stable: ties keep disturbances first, each list in the program's order.
        events.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        let end_s = match self.end_s {
            Some(e) => snap(session, e),
            None => snap(session, end + self.settle_s),
        };
        if let Some(e) = self.end_s {
            if let Some((i, s)) = starts.iter().enumerate().find(|(_, &s)| s >= end_s) {
                return Err(rule(
                    "end_s",
                    format!("Some({e})"),
                    format!(
                        "the run would end before moves[{i}] starts at {s:.3} s: every move must start before end_s"
                    ),
                ));
            }
        }
        check_run_steps(session, end_s, self.moves.len())?;
        Ok(Schedule {
            events,
            starts_s: starts,
            end_s,
        })
    }

    /// Plan every move as a replay on `session` would (each from the plan
    /// before it, at its start) and say of each whether it can be carried out:
    /// its plan's duration, or the first rule it breaks, or why it could not
    /// be planned. A move after one that fails is planned from the failed
    /// one's start, as the session would hold there. Nothing is simulated.
    fn plan_each_move(&self, session: &Session) -> Vec<MoveCheck> {
        let step = session.step_s();
        let mut active: Active = session.active().clone();
        let mut next_free = session.time_s();
        let mut out = Vec::with_capacity(self.moves.len());
        for m in &self.moves {
            let t = match m.at_s {
                Some(t) => snap(session, t),
                None => (next_free / step - 1e-9).ceil().max(0.0) as u64 as f64 * step,
            };
            let planned = super::moves::target_in_room(session.scene(), m.target_m)
                .and_then(|()| session.config().for_move(m.model))
                .and_then(|c| plan_from(session.scene(), &c, &active, t, m.target_m, m.duration));
            match planned {
                Ok(plan) => {
                    let duration_s = plan.path.duration_s();
                    out.push(MoveCheck {
                        start_s: t,
                        duration_s: Some(duration_s),
                        problem: plan.violations.first().map(|v| v.to_string()),
                    });
                    next_free = t + duration_s + m.dwell_s;
                    active = Active {
                        plan: Arc::new(plan),
                        t0_s: t,
                    };
                }
                Err(e) => {
                    out.push(MoveCheck {
                        start_s: t,
                        duration_s: None,
                        problem: Some(e.to_string()),
                    });
                    next_free = t + m.dwell_s;
                }
            }
        }
        out
    }

    /// Schedule the program on `session` and run it there to its end.
    fn replay_into(&self, session: &mut Session) -> Result<Schedule, ScheduleError> {
        let schedule = self.schedule(session)?;
        session.replay_events(&schedule.events, schedule.end_s)?;
        Ok(schedule)
    }

    /// The program a recorded session replays as: its start, configuration and
    /// every event with its time (moves get `at_s`; the run ends where the
    /// session is now). Replayed on a fresh session with the same scene, it gives
    /// the same history, bit for bit.
    fn from_session(session: &Session) -> MoveProgram {
        let config = session.config();
        // `set_stabilise` records only changes, so the first one tells the start.
        let stabilise = session
            .events()
            .iter()
            .find_map(|e| match e.kind {
                EventKind::Stabilise { on } => Some(!on),
                _ => None,
            })
            .unwrap_or(config.stabilise);
        let mut moves = Vec::new();
        let mut disturbances = Vec::new();
        for e in session.events() {
            let at_s = e.t_s;
            match &e.kind {
                EventKind::Move {
                    name,
                    target_m,
                    duration,
                    jog,
                    model,
                } => moves.push(ProgramMove {
                    name: name.clone(),
                    target_m: *target_m,
                    duration: *duration,
                    dwell_s: 0.0,
                    model: *model,
                    at_s: Some(at_s),
                    jog: *jog,
                    tolerances: None,
                }),
                EventKind::Gust {
                    force_n,
                    duration_s,
                } => disturbances.push(ProgramDisturbance::Gust {
                    at_s,
                    duration_s: *duration_s,
                    force_n: *force_n,
                }),
                EventKind::Force { force_n } => disturbances.push(ProgramDisturbance::Force {
                    at_s,
                    force_n: *force_n,
                }),
                EventKind::Fan { fan, failed } => disturbances.push(ProgramDisturbance::Fan {
                    at_s,
                    fan: fan + 1,
                    failed: *failed,
                }),
                EventKind::Stabilise { on } => {
                    disturbances.push(ProgramDisturbance::Stabilise { at_s, on: *on })
                }
            }
        }
        MoveProgram {
            source: Default::default(),
            name: "recorded session".into(),
            notes: format!(
                "recorded from a live session on scene `{}`, {} moves, to t = {} s",
                session.scene().name,
                moves.len(),
                session.time_s()
            ),
            start_m: session.start_m(),
            model: config.model,
            plant: Some(config.plant),
            stabilise,
            smoothness: config.smoothness,
            rate_hz: config.rate_hz,
            moves,
            disturbances,
            tolerances: None,
            end_s: Some(session.time_s()),
            settle_s: DEFAULT_SETTLE_S,
        }
    }
}

/// The moves' events and starts on the clock of `session`, and the latest
/// end (plus dwell) of the moves that had to be planned, s.
fn schedule_moves(
    program: &MoveProgram,
    session: &Session,
) -> Result<(Vec<SessionEvent>, Vec<f64>, f64), ScheduleError> {
    let step = session.step_s();
    // Up to which move the durations are needed: the last one that is
    // followed by a move without `at_s`, or the last of all without `end_s`.
    let need_plans = match program.moves.iter().rposition(|m| m.at_s.is_none()) {
        _ if program.end_s.is_none() => program.moves.len(),
        Some(i) => i,
        None => 0,
    };
    let mut active: Active = session.active().clone();
    let mut next_free = session.time_s();
    let mut prev: Option<(usize, f64)> = None;
    let mut moves = Vec::with_capacity(program.moves.len());
    let mut starts = Vec::with_capacity(program.moves.len());
    let mut end = session.time_s();
    for (i, m) in program.moves.iter().enumerate() {
        let t = match m.at_s {
            Some(t) => snap(session, t),
            // The first whole step at or after the previous end plus dwell.
            None => (next_free / step - 1e-9).ceil().max(0.0) as u64 as f64 * step,
        };
        if let Some((j, tj)) = prev {
            if t < tj {
                return Err(rule(
                    format!("moves[{i}].at_s"),
                    format!("{:?}", m.at_s),
                    format!(
                        "is before the start of moves[{j}] (`{}`) at {tj} s: the previous move's end plus its dwell",
                        program.moves[j].name
                    ),
                ));
            }
        }
        prev = Some((i, t));
        starts.push(t);
        if i < need_plans {
            let config = session.config().for_move(m.model)?;
            let plan = plan_from(session.scene(), &config, &active, t, m.target_m, m.duration)?;
            next_free = t + plan.path.duration_s() + m.dwell_s;
            end = end.max(next_free);
            // Known to run past the budget: refused now, not after every move is planned.
            check_run_steps(session, end, i)?;
            active = Active {
                plan: Arc::new(plan),
                t0_s: t,
            };
        }
        moves.push(SessionEvent {
            t_s: t,
            kind: EventKind::Move {
                name: m.name.clone(),
                target_m: m.target_m,
                duration: m.duration,
                jog: m.jog,
                model: m.model,
            },
        });
    }
    Ok((moves, starts, end))
}

/// The disturbances' events on the clock of `session` (room left for the
/// moves), and `end` pushed past each of them and every gust's end, s.
fn schedule_disturbances(
    program: &MoveProgram,
    session: &Session,
    mut end: f64,
) -> Result<(Vec<SessionEvent>, f64), ScheduleError> {
    let fans = session.scene().fans.count as usize;
    let mut events = Vec::with_capacity(program.moves.len() + program.disturbances.len());
    for (i, d) in program.disturbances.iter().enumerate() {
        let t = snap(session, d.at_s());
        let kind = match d {
            ProgramDisturbance::Gust {
                duration_s,
                force_n,
                ..
            } => {
                end = end.max(t + duration_s);
                EventKind::Gust {
                    force_n: *force_n,
                    duration_s: *duration_s,
                }
            }
            ProgramDisturbance::Force { force_n, .. } => EventKind::Force { force_n: *force_n },
            ProgramDisturbance::Fan { fan, failed, .. } => {
                if *fan == 0 || *fan > fans {
                    return Err(rule(
                        format!("disturbances[{i}].fan"),
                        fan,
                        format!("the scene has fans 1 … {fans}"),
                    ));
                }
                EventKind::Fan {
                    fan: fan - 1,
                    failed: *failed,
                }
            }
            ProgramDisturbance::Stabilise { on, .. } => EventKind::Stabilise { on: *on },
        };
        end = end.max(t);
        events.push(SessionEvent { t_s: t, kind });
    }
    Ok((events, end))
}
