//! The robot-side safety rules, in one place: a state machine over the
//! enable (dead-man) signal, stop, reset, trajectories and the clock.
//!
//! How it works: [`Safety`] is in one [`RobotState`] and answers each input
//! with what the robot must do ([`Action`]) or, for a trajectory or a reset,
//! whether it may. The rules:
//!
//! - **The robot moves only while enable is held**: the last `enable` was
//!   `true` and is younger than the watchdog (default [`WATCHDOG_DEFAULT_MS`]).
//!   A `tick` that finds it older while `Enabled` or `Moving` trips the
//!   watchdog (`Tripped`, counted) and asks for a controlled stop.
//! - **Release stops once**: `enable(false)` while `Enabled` or `Moving` asks
//!   for one controlled stop and goes `Idle`; further `false`s do nothing (as
//!   teleop_twist_joy sends one zero on release).
//! - **Stop latches**: `stop` from any state but `Fault` asks for a controlled
//!   stop and goes `Stopped`; only `reset` leaves it.
//! - **Reset needs enable released**: `reset` clears `Stopped` or `Tripped` to
//!   `Idle` only while enable is not held, so a held dead-man can never
//!   re-arm the robot by itself; the operator releases, resets, presses again.
//!   A reset while held is refused with the reason. `Fault` is not cleared by
//!   reset (the plant is not trusted again: rebuild the robot).
//! - **Trips need a fresh press**: `Tripped` goes `Idle` on `enable(false)`
//!   or on `reset`; `enable(true)` alone does not clear it.
//! - **After a reset, only a fresh press arms**: a reset that clears
//!   `Stopped` or `Tripped` leaves the robot `Idle` and awaiting a release:
//!   `enable(true)` does not arm it (refused, counted) until enable has been
//!   released *after the reset*, by an `enable(false)` sample or by no
//!   `enable(true)` for a whole watchdog period. A client that keeps
//!   streaming `true` through a stop and a reset never arms the robot.
//! - **Trajectories are refused unless enabled**: accepted (and executed)
//!   only in `Enabled` and `Moving`, refused with the reason otherwise, and a
//!   refused trajectory is not kept for later (counted as rejected).
//! - `Moving` becomes `Enabled` when a `tick` finds the trajectory done.
//!
//! Counters: watchdog trips, rejected trajectories (refused here or rejected
//! by the executor: [`Safety::count_reject`]), and the last command's time.

/// The default watchdog on the enable signal, ms.
pub const WATCHDOG_DEFAULT_MS: f64 = 200.0;

/// The robot's state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RobotState {
    /// Not enabled: holding, refusing trajectories.
    Idle,
    /// Enabled and holding: a trajectory may start.
    Enabled,
    /// Enabled and carrying out a trajectory.
    Moving,
    /// Stopped by `stop`, latched until `reset`.
    Stopped,
    /// The watchdog tripped (enable went stale): stopped until released or reset.
    Tripped,
    /// A fault (the plant diverged): stopped for good.
    Fault,
}

impl RobotState {
    /// Every state.
    pub const ALL: [RobotState; 6] = [
        RobotState::Idle,
        RobotState::Enabled,
        RobotState::Moving,
        RobotState::Stopped,
        RobotState::Tripped,
        RobotState::Fault,
    ];

    /// The state in words (`idle`, `enabled`, …), as diagnostics report it.
    pub fn name(self) -> &'static str {
        match self {
            RobotState::Idle => "idle",
            RobotState::Enabled => "enabled",
            RobotState::Moving => "moving",
            RobotState::Stopped => "stopped",
            RobotState::Tripped => "tripped",
            RobotState::Fault => "fault",
        }
    }
}

/// What the robot must do after an input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    /// Nothing (go on with what it does).
    Nothing,
    /// Decelerate every joint to rest within its limit and hold.
    ControlledStop,
}

/// The safety state machine (see the module notes).
#[derive(Clone, Debug)]
pub struct Safety {
    state: RobotState,
    watchdog_s: f64,
    /// When enable was last `true` (None: never, or released since).
    enable_true_s: Option<f64>,
    last_command_s: Option<f64>,
    watchdog_trips: u64,
    rejected: u64,
    last_reason: String,
    /// When the last reset that cleared a stop or a trip came, while the
    /// release it needs has not (None: no release awaited).
    awaiting_release_since_s: Option<f64>,
    refused_presses: u64,
}

impl Safety {
    /// `Idle`, with a watchdog of `watchdog_ms` (not a positive number: the default).
    pub fn new(watchdog_ms: f64) -> Safety {
        let ms = if watchdog_ms.is_finite() && watchdog_ms > 0.0 {
            watchdog_ms
        } else {
            WATCHDOG_DEFAULT_MS
        };
        Safety {
            state: RobotState::Idle,
            watchdog_s: ms * 1e-3,
            enable_true_s: None,
            last_command_s: None,
            watchdog_trips: 0,
            rejected: 0,
            last_reason: String::new(),
            awaiting_release_since_s: None,
            refused_presses: 0,
        }
    }

    /// The state now.
    pub fn state(&self) -> RobotState {
        self.state
    }
    /// The watchdog, s.
    pub fn watchdog_s(&self) -> f64 {
        self.watchdog_s
    }
    /// Watchdog trips since the start.
    pub fn watchdog_trips(&self) -> u64 {
        self.watchdog_trips
    }
    /// Trajectories refused or rejected since the start.
    pub fn rejected(&self) -> u64 {
        self.rejected
    }
    /// Whether the robot waits for enable to be released after a reset
    /// before an `enable(true)` may arm it.
    pub fn awaiting_release(&self) -> bool {
        self.awaiting_release_since_s.is_some()
    }
    /// `enable(true)` samples that did not arm the robot because it awaited
    /// a release after a reset, since the start.
    pub fn refused_presses(&self) -> u64 {
        self.refused_presses
    }
    /// The last refusal or rejection, in words (empty: none yet).
    pub fn last_reason(&self) -> &str {
        &self.last_reason
    }
    /// How long ago (at `t_s`) the last input of any kind came, s (∞: none yet).
    pub fn command_age_s(&self, t_s: f64) -> f64 {
        self.last_command_s.map_or(f64::INFINITY, |c| t_s - c)
    }
    /// How long ago (at `t_s`) enable was last `true`, s (∞: never or released).
    pub fn enable_age_s(&self, t_s: f64) -> f64 {
        self.enable_true_s.map_or(f64::INFINITY, |e| t_s - e)
    }
    /// Whether enable is held at `t_s`: last `true` and younger than the watchdog.
    pub fn enable_held(&self, t_s: f64) -> bool {
        self.enable_age_s(t_s) <= self.watchdog_s
    }

    /// Count a trajectory rejected elsewhere (by the executor) with its reason.
    pub fn count_reject(&mut self, reason: &str) {
        self.rejected += 1;
        self.last_reason = reason.to_string();
    }

    /// Put the machine in `state` (a fault found by the robot, or a test).
    pub fn force(&mut self, state: RobotState) {
        self.state = state;
    }

    /// The enable signal `on` at `t_s`.
    pub fn enable(&mut self, on: bool, t_s: f64) -> Action {
        self.last_command_s = Some(t_s);
        use RobotState::*;
        if on {
            self.enable_true_s = Some(t_s);
            if self.state == Idle {
                if self.awaiting_release_since_s.is_some() {
                    self.refused_presses += 1;
                } else {
                    self.state = Enabled;
                }
            }
            return Action::Nothing;
        }
        self.enable_true_s = None;
        self.awaiting_release_since_s = None;
        match self.state {
            Enabled | Moving => {
                self.state = Idle;
                Action::ControlledStop
            }
            Tripped => {
                self.state = Idle;
                Action::Nothing
            }
            _ => Action::Nothing,
        }
    }

    /// `stop` at `t_s`: latched until reset (a fault stays a fault).
    pub fn stop(&mut self, t_s: f64) -> Action {
        self.last_command_s = Some(t_s);
        match self.state {
            RobotState::Fault => Action::Nothing,
            RobotState::Stopped => Action::Nothing,
            _ => {
                self.state = RobotState::Stopped;
                Action::ControlledStop
            }
        }
    }

    /// `reset` at `t_s`: clears `Stopped` and `Tripped` to `Idle` while enable
    /// is not held; otherwise why not.
    pub fn reset(&mut self, t_s: f64) -> Result<(), String> {
        self.last_command_s = Some(t_s);
        match self.state {
            RobotState::Stopped | RobotState::Tripped if self.enable_held(t_s) => {
                Err("reset refused: release enable first".into())
            }
            RobotState::Stopped | RobotState::Tripped => {
                self.state = RobotState::Idle;
                self.awaiting_release_since_s = Some(t_s);
                Ok(())
            }
            RobotState::Fault => {
                Err("reset refused: a fault is not cleared (rebuild the robot)".into())
            }
            _ => Ok(()),
        }
    }

    /// A trajectory arriving at `t_s`: whether it may be carried out (then the
    /// robot goes `Moving`); refused with the reason otherwise (counted).
    pub fn trajectory(&mut self, t_s: f64) -> Result<(), String> {
        self.last_command_s = Some(t_s);
        let why = match self.state {
            RobotState::Enabled | RobotState::Moving if self.enable_held(t_s) => {
                self.state = RobotState::Moving;
                return Ok(());
            }
            RobotState::Enabled | RobotState::Moving | RobotState::Idle => "not enabled",
            RobotState::Stopped => "stopped (reset first)",
            RobotState::Tripped => "tripped by the watchdog (release enable)",
            RobotState::Fault => "in fault",
        };
        let reason = format!("trajectory refused: the robot is {why}");
        self.count_reject(&reason);
        Err(reason)
    }

    /// The clock at `t_s`, with whether the trajectory is `done`: the watchdog
    /// and the end of a move.
    pub fn tick(&mut self, t_s: f64, done: bool) -> Action {
        if let Some(since) = self.awaiting_release_since_s {
            // Released by silence: no enable(true) for a watchdog period after the reset.
            let quiet_from = self.enable_true_s.map_or(since, |e| e.max(since));
            if t_s - quiet_from > self.watchdog_s {
                self.awaiting_release_since_s = None;
            }
        }
        match self.state {
            RobotState::Enabled | RobotState::Moving if !self.enable_held(t_s) => {
                self.state = RobotState::Tripped;
                self.watchdog_trips += 1;
                Action::ControlledStop
            }
            RobotState::Moving if done => {
                self.state = RobotState::Enabled;
                Action::Nothing
            }
            _ => Action::Nothing,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use RobotState::*;

    /// A machine in `state` at t = 1 s, enable held when the state needs it.
    fn machine(state: RobotState, held: bool) -> Safety {
        let mut s = Safety::new(200.0);
        if held {
            s.enable(true, 1.0);
        }
        s.force(state);
        s
    }

    #[derive(Clone, Copy, Debug)]
    enum Input {
        EnableTrue,
        EnableFalse,
        Stop,
        Reset,
        Trajectory,
        TickFresh,
        TickStale,
        TickDone,
    }

    impl Input {
        const ALL: [Input; 8] = [
            Input::EnableTrue,
            Input::EnableFalse,
            Input::Stop,
            Input::Reset,
            Input::Trajectory,
            Input::TickFresh,
            Input::TickStale,
            Input::TickDone,
        ];
    }

    /// Apply `i` at t = 1.1 s (1.5 s for the stale tick): the new state, the
    /// action, whether a trajectory or reset was accepted.
    fn apply(s: &mut Safety, i: Input) -> (RobotState, Action, bool) {
        let (a, ok) = match i {
            Input::EnableTrue => (s.enable(true, 1.1), true),
            Input::EnableFalse => (s.enable(false, 1.1), true),
            Input::Stop => (s.stop(1.1), true),
            Input::Reset => (Action::Nothing, s.reset(1.1).is_ok()),
            Input::Trajectory => (Action::Nothing, s.trajectory(1.1).is_ok()),
            Input::TickFresh => (s.tick(1.1, false), true),
            Input::TickStale => (s.tick(1.5, false), true),
            Input::TickDone => (s.tick(1.1, true), true),
        };
        (s.state(), a, ok)
    }

    #[test]
    fn every_input_in_every_state() {
        use Action::{ControlledStop as CS, Nothing as N};
        use Input::*;
        // (state, enable held, input) → (state, action, accepted)
        let table: Vec<(RobotState, bool, Input, RobotState, Action, bool)> = vec![
            (Idle, false, EnableTrue, Enabled, N, true),
            (Idle, false, EnableFalse, Idle, N, true),
            (Idle, false, Stop, Stopped, CS, true),
            (Idle, false, Reset, Idle, N, true),
            (Idle, false, Trajectory, Idle, N, false),
            (Idle, false, TickFresh, Idle, N, true),
            (Idle, false, TickStale, Idle, N, true),
            (Idle, false, TickDone, Idle, N, true),
            (Enabled, true, EnableTrue, Enabled, N, true),
            (Enabled, true, EnableFalse, Idle, CS, true),
            (Enabled, true, Stop, Stopped, CS, true),
            (Enabled, true, Reset, Enabled, N, true),
            (Enabled, true, Trajectory, Moving, N, true),
            (Enabled, true, TickFresh, Enabled, N, true),
            (Enabled, true, TickStale, Tripped, CS, true),
            (Enabled, true, TickDone, Enabled, N, true),
            (Moving, true, EnableTrue, Moving, N, true),
            (Moving, true, EnableFalse, Idle, CS, true),
            (Moving, true, Stop, Stopped, CS, true),
            (Moving, true, Reset, Moving, N, true),
            (Moving, true, Trajectory, Moving, N, true),
            (Moving, true, TickFresh, Moving, N, true),
            (Moving, true, TickStale, Tripped, CS, true),
            (Moving, true, TickDone, Enabled, N, true),
            (Stopped, true, EnableTrue, Stopped, N, true),
            (Stopped, true, EnableFalse, Stopped, N, true),
            (Stopped, true, Stop, Stopped, N, true),
            (Stopped, true, Reset, Stopped, N, false),
            (Stopped, false, Reset, Idle, N, true),
            (Stopped, true, Trajectory, Stopped, N, false),
            (Stopped, true, TickFresh, Stopped, N, true),
            (Stopped, true, TickStale, Stopped, N, true),
            (Stopped, true, TickDone, Stopped, N, true),
            (Tripped, false, EnableTrue, Tripped, N, true),
            (Tripped, false, EnableFalse, Idle, N, true),
            (Tripped, false, Stop, Stopped, CS, true),
            (Tripped, false, Reset, Idle, N, true),
            (Tripped, true, Reset, Tripped, N, false),
            (Tripped, false, Trajectory, Tripped, N, false),
            (Tripped, false, TickFresh, Tripped, N, true),
            (Tripped, false, TickStale, Tripped, N, true),
            (Tripped, false, TickDone, Tripped, N, true),
            (Fault, true, EnableTrue, Fault, N, true),
            (Fault, true, EnableFalse, Fault, N, true),
            (Fault, true, Stop, Fault, N, true),
            (Fault, false, Reset, Fault, N, false),
            (Fault, true, Trajectory, Fault, N, false),
            (Fault, true, TickFresh, Fault, N, true),
            (Fault, true, TickStale, Fault, N, true),
            (Fault, true, TickDone, Fault, N, true),
        ];
        for st in RobotState::ALL {
            for i in Input::ALL {
                assert!(
                    table
                        .iter()
                        .any(|r| r.0 == st
                            && std::mem::discriminant(&r.2) == std::mem::discriminant(&i)),
                    "{st:?} × {i:?} is not in the table"
                );
            }
        }
        for (st, held, input, want_st, want_a, want_ok) in table {
            let mut s = machine(st, held);
            let got = apply(&mut s, input);
            assert_eq!(
                got,
                (want_st, want_a, want_ok),
                "{st:?} (held {held}) × {input:?}"
            );
        }
    }

    #[test]
    fn every_input_while_awaiting_a_release_after_a_reset() {
        use Action::{ControlledStop as CS, Nothing as N};
        use Input::*;
        // Idle after a reset at 1.0 s that cleared a stop:
        // input → (state, action, accepted, still awaiting a release)
        let table = [
            (EnableTrue, Idle, N, true, true),
            (EnableFalse, Idle, N, true, false),
            (Stop, Stopped, CS, true, true),
            (Reset, Idle, N, true, true),
            (Trajectory, Idle, N, false, true),
            (TickFresh, Idle, N, true, true),
            (TickStale, Idle, N, true, false),
            (TickDone, Idle, N, true, true),
        ];
        for (input, st, a, ok, awaiting) in table {
            let mut s = Safety::new(200.0);
            s.force(Stopped);
            s.reset(1.0).unwrap();
            assert!(s.awaiting_release());
            assert_eq!(apply(&mut s, input), (st, a, ok), "awaiting × {input:?}");
            assert_eq!(s.awaiting_release(), awaiting, "awaiting × {input:?}");
        }
    }

    #[test]
    fn enable_streamed_through_a_stop_and_a_reset_never_arms() {
        let mut s = Safety::new(200.0);
        s.enable(true, 0.0);
        assert_eq!(s.stop(0.05), Action::ControlledStop);
        // The client stops streaming (stale), resets, streams true again.
        assert!(s.reset(0.3).is_ok());
        let mut t = 0.31;
        while t < 2.0 {
            s.enable(true, t);
            s.tick(t + 0.001, true);
            assert_eq!(s.state(), Idle, "armed at {t} s with no release");
            t += 0.02;
        }
        assert!(s.refused_presses() > 80);
        // A release (false) then a press arms it.
        s.enable(false, 2.0);
        s.enable(true, 2.01);
        assert_eq!(s.state(), Enabled);
        // After a trip and a reset, a watchdog period of silence is a release too.
        s.tick(2.3, false);
        assert_eq!(s.state(), Tripped);
        s.reset(2.3).unwrap();
        s.enable(true, 2.35);
        assert_eq!(s.state(), Idle);
        s.tick(2.5, false);
        assert!(s.awaiting_release(), "true at 2.35 s: not quiet yet");
        s.tick(2.56, false);
        assert!(!s.awaiting_release());
        s.enable(true, 2.8);
        assert_eq!(s.state(), Enabled);
    }

    #[test]
    fn release_stops_once_and_counters_count() {
        let mut s = Safety::new(200.0);
        s.enable(true, 0.0);
        assert_eq!(s.enable(false, 0.1), Action::ControlledStop);
        assert_eq!(s.enable(false, 0.12), Action::Nothing);
        assert!(s.trajectory(0.13).is_err());
        assert_eq!(s.rejected(), 1);
        s.enable(true, 0.2);
        assert_eq!(s.tick(0.45, false), Action::ControlledStop);
        assert_eq!(s.watchdog_trips(), 1);
        assert!((s.command_age_s(0.45) - 0.25).abs() < 1e-12);
        assert_eq!(Safety::new(f64::NAN).watchdog_s(), 0.2);
    }
}
