//! The record of a run: samples, metrics, and the intervals during which a
//! cable was slack or the fans saturated.
//!
//! How it works: a driver reads the plant once a step and turns what it reads
//! into a [`SimSample`] ([`SimSample::of`], the one place a sample is made);
//! the [`Recorder`] folds every step's sample into the run's figures (error,
//! tensions, residual swing after the plan's end, settling time) and keeps
//! every `output_every`-th sample and the last; [`Recorder::finish`] gives
//! the [`SimRun`].

use crate::{dot, ActuatorCommand, Interval, PlantState, SimOptions};
use acroboter_inputs::Scene;
use acroboter_planning::Plan;
use serde::Serialize;

/// A plain snapshot of the simulated platform at one instant (no solver types;
/// world frame).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SimSample {
    /// The instant, s.
    pub t_s: f64,
    /// The SU's centre, m.
    pub su_m: [f64; 3],
    /// The SU's velocity, m/s.
    pub su_vel_mps: [f64; 3],
    /// Where the plan wants the SU, m.
    pub su_des_m: [f64; 3],
    /// Distance between the SU and where the plan wants it, m.
    pub err_m: f64,
    /// Cable connector, m (`double`, `rapier`; `None` for `single`, and
    /// until the plant is read).
    pub cc_m: Option<[f64; 3]>,
    /// The commanded winch point (x, y), m.
    pub cu_m: [f64; 2],
    /// The commanded main cable length, m.
    pub mc_length_m: f64,
    /// The main cable's tension, N.
    pub mc_tension_n: f64,
    /// CC–SU link tension, N (`double`; `None` for the other plants, and
    /// until the plant is read).
    pub link_tension_n: Option<f64>,
    /// The fans' thrusts, N (0 for fans the scene does not have).
    pub fan_thrust_n: [f64; 6],
    /// Whether the stabiliser clipped a fan at its limit.
    pub fans_saturated: bool,
    /// The SU's attitude as a unit quaternion (x, y, z, w), world from SU
    /// (the point-mass plants: level, at the scene's yaw).
    pub su_attitude_xyzw: [f64; 4],
}

impl SimSample {
    /// The sample of plant state `st` under the commands `c` (at `c.t_s`), with
    /// the fans giving `thrust` (N; `saturated` when one was clipped).
    pub(crate) fn of(
        st: &PlantState,
        c: &ActuatorCommand,
        thrust: [f64; 6],
        saturated: bool,
    ) -> SimSample {
        let e = [
            st.su_m[0] - c.su_des[0],
            st.su_m[1] - c.su_des[1],
            st.su_m[2] - c.su_des[2],
        ];
        SimSample {
            t_s: c.t_s,
            su_m: st.su_m,
            su_vel_mps: st.su_vel_mps,
            su_des_m: c.su_des,
            err_m: dot(e, e).sqrt(),
            cc_m: st.cc_m,
            cu_m: [c.s[0], c.s[1]],
            mc_length_m: c.l1[0],
            mc_tension_n: st.mc_tension_n,
            link_tension_n: st.link_tension_n,
            fan_thrust_n: thrust,
            fans_saturated: saturated,
            su_attitude_xyzw: st.su_attitude_xyzw,
        }
    }

    /// The swing angle: the SU's hanging line (from the CC, else the winch)
    /// against the vertical, rad.
    pub fn swing_rad(&self) -> f64 {
        let top = self.cc_m.unwrap_or([self.cu_m[0], self.cu_m[1], 0.0]);
        let h = ((self.su_m[0] - top[0]).powi(2) + (self.su_m[1] - top[1]).powi(2)).sqrt();
        h.atan2(top[2] - self.su_m[2])
    }
}

/// Figures of a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimMetrics {
    /// Largest distance between the SU and the plan, m.
    pub max_err_m: f64,
    /// RMS of that distance over every step, m.
    pub rms_err_m: f64,
    /// Largest horizontal distance from the final target after the plan ends, m.
    pub residual_swing_m: f64,
    /// The same as an angle of the cable from the vertical, degrees.
    pub residual_swing_deg: f64,
    /// Time after the plan's end until the error stays under `settle_tol_m`, s
    /// (the whole window when it never does).
    pub settle_s: f64,
    /// The error under which the SU counts as settled, m (the scene's).
    pub settle_tol_m: f64,
    /// Largest main cable tension, N.
    pub peak_mc_tension_n: f64,
    /// Largest link tension, N (`double` only).
    pub peak_link_tension_n: Option<f64>,
    /// Time during which a fan was clipped at its limit, s.
    pub fan_saturation_s: f64,
    /// Simulated time over wall time.
    pub real_time_factor: f64,
    /// Wall time of the run, s.
    pub wall_s: f64,
    /// Simulated time (the plan and the settle window), s.
    pub simulated_s: f64,
}

/// A finished run.
#[derive(Clone, Debug)]
pub struct SimRun {
    /// Every `output_every`-th step's sample, and the last.
    pub samples: Vec<SimSample>,
    /// The run's figures (over every step).
    pub metrics: SimMetrics,
    /// While a cable was (or would be) slack.
    pub slack: Vec<Interval>,
    /// While the fans saturated.
    pub saturation: Vec<Interval>,
    /// Where the run stopped because the plant diverged (see [`crate::Guard`]).
    pub divergence: Option<crate::Divergence>,
}

/// Collects the samples and the metrics of a run, plant by plant alike.
pub(crate) struct Recorder {
    opts: SimOptions,
    /// The plan's end, s.
    end_s: f64,
    /// The plan's final SU position, m.
    target: [f64; 3],
    samples: Vec<SimSample>,
    /// Sum of the squared errors, m², over `n` steps.
    sum2: f64,
    n: usize,
    max_err: f64,
    /// Largest MC tension, N.
    peak_t: f64,
    /// Largest link tension, N (`None` while no link has been seen).
    peak_link: Option<f64>,
    slack: Vec<Interval>,
    saturation: Vec<Interval>,
    /// Time with a fan clipped, s.
    sat_time: f64,
    /// Largest horizontal distance from `target` after the plan's end, m.
    residual: f64,
    /// The last time the error was over `settle_tol`, s.
    last_over: Option<f64>,
    settle_tol: f64,
    /// When the run began (for the wall time).
    started: std::time::Instant,
    /// The steps recorded so far.
    step: usize,
}

impl Recorder {
    /// An empty record of `plan` run with `opts` (the settling tolerance from `scene`).
    pub(crate) fn new(scene: &Scene, plan: &Plan, opts: &SimOptions) -> Recorder {
        let end_s = plan.path.duration_s();
        let d = plan.path.eval(end_s);
        Recorder {
            opts: opts.clone(),
            end_s,
            target: [d[0][0], d[1][0], d[2][0]],
            samples: Vec::new(),
            sum2: 0.0,
            n: 0,
            max_err: 0.0,
            peak_t: 0.0,
            peak_link: None,
            slack: Vec::new(),
            saturation: Vec::new(),
            sat_time: 0.0,
            residual: 0.0,
            last_over: None,
            settle_tol: scene.sim.settle_tol_m,
            started: std::time::Instant::now(),
            step: 0,
        }
    }

    /// Steps of the whole run (the plan and the settle window), when they
    /// and the samples kept fit in the run's budget.
    pub(crate) fn steps(&self) -> Result<usize, crate::SimError> {
        let b = &self.opts.budget;
        let steps = ((self.end_s + self.opts.settle_window_s) / self.opts.step_s).ceil();
        let hint = "shorten --duration or lengthen --step";
        let n = b.check_steps("simulate", steps, hint)?;
        let kept = steps / self.opts.output_every.max(1) as f64 + 2.0;
        b.check(
            "simulate",
            kept,
            "recorded samples",
            std::mem::size_of::<SimSample>(),
            "lower --rate or shorten --duration",
        )?;
        Ok(n)
    }

    /// Record one step's sample; `slack` says whether a cable is slack now,
    /// `last` whether this is the run's last step (always kept).
    pub(crate) fn record(&mut self, s: SimSample, slack: bool, last: bool) {
        let dt = self.opts.step_s;
        let t = s.t_s;
        self.max_err = self.max_err.max(s.err_m);
        self.sum2 += s.err_m * s.err_m;
        self.n += 1;
        self.peak_t = self.peak_t.max(s.mc_tension_n);
        if let Some(t) = s.link_tension_n.filter(|t| t.is_finite()) {
            self.peak_link = Some(self.peak_link.unwrap_or(0.0).max(t));
        }
        track_interval(&mut self.slack, slack, t, dt);
        track_interval(&mut self.saturation, s.fans_saturated, t, dt);
        if s.fans_saturated {
            self.sat_time += dt;
        }
        if t >= self.end_s {
            let r = ((s.su_m[0] - self.target[0]).powi(2) + (s.su_m[1] - self.target[1]).powi(2))
                .sqrt();
            self.residual = self.residual.max(r);
        }
        if s.err_m > self.settle_tol {
            self.last_over = Some(t);
        }
        if self.step.is_multiple_of(self.opts.output_every.max(1)) || last {
            self.samples.push(s);
        }
        self.step += 1;
    }

    /// The run, with `hang_m` the final cable length (for the swing angle).
    pub(crate) fn finish(self, hang_m: f64) -> SimRun {
        let wall_s = self.started.elapsed().as_secs_f64();
        let total = self.end_s + self.opts.settle_window_s;
        let settle_s = match self.last_over {
            None => 0.0,
            Some(t) if t < self.end_s => 0.0,
            Some(t) => (t + self.opts.step_s - self.end_s).min(self.opts.settle_window_s),
        };
        SimRun {
            samples: self.samples,
            metrics: SimMetrics {
                max_err_m: self.max_err,
                rms_err_m: (self.sum2 / self.n.max(1) as f64).sqrt(),
                residual_swing_m: self.residual,
                residual_swing_deg: (self.residual / hang_m.max(1e-9)).atan().to_degrees(),
                settle_s,
                settle_tol_m: self.settle_tol,
                peak_mc_tension_n: self.peak_t,
                peak_link_tension_n: self.peak_link,
                fan_saturation_s: self.sat_time,
                real_time_factor: total / wall_s.max(1e-12),
                wall_s,
                simulated_s: total,
            },
            slack: self.slack,
            saturation: self.saturation,
            divergence: None,
        }
    }
}

/// Stretch the last interval of `list` to `t` when `on` and it ended a step
/// before, or start a new one.
fn track_interval(list: &mut Vec<Interval>, on: bool, t: f64, dt: f64) {
    if !on {
        return;
    }
    if !list.last_mut().is_some_and(|iv| iv.extend_to(t, dt)) {
        list.push(Interval { t0_s: t, t1_s: t });
    }
}
