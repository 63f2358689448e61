//! A session's steps: the plant advanced, read through the stabiliser, and
//! recorded.
//!
//! How it works: the active plan's commands are shifted onto the session
//! clock ([`Shifted`]); each step sums the steady force and the gusts acting
//! now, steps the plant, and reads it through the stabiliser (state, new
//! thrusts, the sample: the same reading as the `simulate` loop). The sample
//! goes to the history every `output_every` steps and into the running move's
//! figures; a cable going slack, the fans saturating and every new contact
//! raise a warning, merged into intervals ([`Session::warn`]). A state the
//! [`crate::Guard`] calls diverged raises a `divergence` warning and
//! stops the plant there.

use super::{Session, WarningKind};
use crate::{ActuatorCommand, CommandSource, PlanCommands, PlantState, SimSample};

/// Commands of a plan whose time 0 is at `t0_s` on the session clock.
pub(super) struct Shifted<'p> {
    inner: PlanCommands<'p>,
    t0_s: f64,
}

impl<'p> Shifted<'p> {
    /// `inner`'s commands with its time 0 at `t0_s`, s.
    pub(super) fn new(inner: PlanCommands<'p>, t0_s: f64) -> Shifted<'p> {
        Shifted { inner, t0_s }
    }
}

impl CommandSource for Shifted<'_> {
    fn at(&self, t_s: f64) -> ActuatorCommand {
        let mut c = self.inner.at(t_s - self.t0_s);
        c.t_s = t_s;
        c
    }
}

impl Session {
    /// Advance by `n` plant steps.
    pub fn run_steps(&mut self, n: u64) {
        if n == 0 {
            return;
        }
        let plan = self.active.plan.clone();
        let cmds = Shifted::new(
            PlanCommands::new(&self.scene, &plan, &self.opts),
            self.active.t0_s,
        );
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

    /// The external force on the SU at `t`: the steady one and the gusts
    /// blowing then, N (gusts over by `t` are dropped).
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
        if self.diverged.is_some() {
            // The run stopped where the plant diverged: the clock runs on (so a
            // replay reaches its end), the plant and the records do not.
            self.step_index += 1;
            return;
        }
        self.plant.step(cmds, t, dt, self.stabiliser.thrust(), push);
        self.step_index += 1;
        self.sense(cmds);
    }

    /// Read the plant's state at the current step: the stabiliser's thrusts, the
    /// latest sample, the history, warnings.
    fn sense(&mut self, cmds: &Shifted) {
        let t = self.time_s();
        let c = cmds.at(t);
        let push = self.push_now(t);
        let (st, sample) = self
            .stabiliser
            .sense(&self.scene, self.plant.as_ref(), &c, push);
        self.take_reading(st, sample, false);
    }

    /// Take the plant's reading `st` (as `sample`) at the current step: the
    /// latest sample, the history, warnings (`first`: the session's first
    /// reading, always kept in the history).
    pub(super) fn take_reading(&mut self, st: PlantState, sample: SimSample, first: bool) {
        let t = self.time_s();
        self.last = sample;
        if st.slack {
            self.warn(t, WarningKind::Slack, "a cable went slack".into());
        }
        self.slack_now = st.slack;
        self.observe(first);
        if let Some(d) = self.guard.check(t, &crate::GuardInput::of(&st)) {
            self.warn(
                t,
                WarningKind::Divergence,
                format!("the run stopped: {}", d.message),
            );
            self.diverged = Some(d);
        }
    }

    /// Record the latest state: history, the running move's figures, warnings.
    fn observe(&mut self, first: bool) {
        let s = self.last;
        let every = self.opts.output_every.max(1) as u64;
        if first || self.step_index.is_multiple_of(every) {
            if self.history.len() >= self.history_cap {
                self.history.pop_front();
            }
            self.history.push_back(s);
            // Plans superseded before the oldest sample kept are no longer needed.
            while self.plans.len() > 1 && self.plans[1].t0_s < self.history[0].t_s {
                self.plans.remove(0);
            }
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
        if s.fans_saturated {
            self.warn(
                s.t_s,
                WarningKind::FanSaturation,
                "the fans saturated".into(),
            );
        }
        self.note_new_contacts();
    }

    /// A `contact` warning for each contact the plant reports that is new
    /// (copied only when there are new ones: this runs every step).
    fn note_new_contacts(&mut self) {
        if self.plant.contact_count() > self.contacts_seen {
            let contacts = self.plant.contacts();
            for c in &contacts[self.contacts_seen..] {
                self.warn(
                    c.interval.t0_s,
                    WarningKind::Contact,
                    format!("the SU touched {}", c.with),
                );
            }
            self.contacts_seen = contacts.len();
        }
    }
}
