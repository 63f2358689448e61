//! What a session records, and applying it again.
//!
//! How it works: every operator action (a move, the spring force, a gust, a
//! fan failing or coming back, the stabiliser switched) is applied at the
//! current whole step and logged as a [`SessionEvent`] at that step's time.
//! [`Session::replay_events`] runs a log (or a program's schedule) from the
//! current state, stepping to each event's step and applying it there, so a
//! replayed log gives the same history bit for bit.

use super::{Session, SessionError};
use crate::{FanArray, SimError};
use acroboter_inputs::{Duration, Model};
use serde::{Deserialize, Serialize};

/// What happened, on the session clock (applied at the step `t_s` falls on).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SessionEvent {
    /// When, on the session clock, s.
    pub t_s: f64,
    /// What.
    pub kind: EventKind,
}

/// The kinds of event a session records.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum EventKind {
    /// A move to `target_m` (world, m) began.
    Move {
        /// The move's name (may be empty).
        name: String,
        /// Where the SU comes to rest, world frame, m.
        target_m: [f64; 3],
        /// Its duration, given or automatic.
        duration: Duration,
        /// Whether it came from a keyboard jog.
        jog: bool,
        /// The plan model of this move; `None`: the session's.
        #[serde(default)]
        model: Option<Model>,
    },
    /// The steady external force on the SU became `force_n` (the spring pull), N.
    Force {
        /// The force, world frame, N.
        force_n: [f64; 3],
    },
    /// A gust: `force_n` for `duration_s`.
    Gust {
        /// The force, world frame, N.
        force_n: [f64; 3],
        /// How long it blows, s.
        duration_s: f64,
    },
    /// Fan `fan` (0-based) failed or came back.
    Fan {
        /// The fan, 0-based.
        fan: usize,
        /// Whether it failed (else it came back).
        failed: bool,
    },
    /// The stabiliser was switched.
    Stabilise {
        /// Whether it runs now.
        on: bool,
    },
}

/// What acted on the SU at one instant, from the session's events.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DisturbancesAt {
    /// The steady force (the spring pull), world frame, N.
    pub steady_n: [f64; 3],
    /// The gusts blowing then, summed, world frame, N.
    pub gust_n: [f64; 3],
    /// The fans failed then, 0-based, ascending.
    pub failed_fans: Vec<usize>,
}

impl Session {
    /// What acted on the SU at session time `t_s` (the present or a past
    /// instant the timeline shows), from the recorded events.
    pub fn disturbances_at(&self, t_s: f64) -> DisturbancesAt {
        let mut d = DisturbancesAt::default();
        let mut failed = vec![false; self.failed.len()];
        for e in self.events.iter().take_while(|e| e.t_s <= t_s) {
            match &e.kind {
                EventKind::Force { force_n } => d.steady_n = *force_n,
                EventKind::Gust {
                    force_n,
                    duration_s,
                } if t_s < e.t_s + duration_s => {
                    for k in 0..3 {
                        d.gust_n[k] += force_n[k];
                    }
                }
                EventKind::Fan { fan, failed: f } => {
                    if let Some(x) = failed.get_mut(*fan) {
                        *x = *f;
                    }
                }
                _ => {}
            }
        }
        d.failed_fans = (0..failed.len()).filter(|&i| failed[i]).collect();
        d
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
        self.stabiliser
            .set_fans(FanArray::from_scene(&self.scene, &self.failed_fans()));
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
        self.stabiliser.set_on(on);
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
}
