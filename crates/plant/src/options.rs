//! What a run changes from the plan's world: the plant, its step, the
//! disturbances and faults, and the errors of a bad request.
//!
//! How it works: [`SimOptions::new`] takes the scene's defaults; the command
//! line and the session change fields; [`check_options`] refuses what no plant
//! can run before anything is built. A [`Disturbance`] is a constant force on
//! the SU over an interval; [`disturbance_at`] sums those acting at an instant.

use acroboter_inputs::{Integrator, PlantKind, Scene};
use serde::Serialize;

/// Errors in a simulation request.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SimError {
    /// A `--disturb` text that does not parse.
    #[error("--disturb \"{text}\": {message} (expected e.g. \"t=1.0,dur=0.1,fx=5,fy=0\")")]
    Disturbance {
        /// The text as given.
        text: String,
        /// What is wrong with it.
        message: String,
    },
    /// A failed fan the scene does not have.
    #[error("--fail-fan {index}: the scene has fans 1 … {count}")]
    Fan {
        /// The fan, 1-based.
        index: usize,
        /// The scene's fans.
        count: usize,
    },
    /// An option outside its range.
    #[error("{field} = {value}: {rule}")]
    Option {
        /// The option's name.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// More steps or recorded samples than the run's budget allows.
    #[error(transparent)]
    Budget(#[from] acroboter_inputs::BudgetError),
}

/// A force on the SU over a time interval (world frame).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Disturbance {
    /// When the force starts, s.
    pub t_s: f64,
    /// How long it acts, s.
    pub duration_s: f64,
    /// The force, world frame, N.
    pub force_n: [f64; 3],
}

impl Disturbance {
    /// Parse `"t=1.0,dur=0.1,fx=5,fy=0,fz=0"` (missing force components are 0).
    pub fn parse(text: &str) -> Result<Disturbance, SimError> {
        let err = |message: String| SimError::Disturbance {
            text: text.to_string(),
            message,
        };
        let mut d = Disturbance {
            t_s: f64::NAN,
            duration_s: f64::NAN,
            force_n: [0.0; 3],
        };
        for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| err(format!("`{part}` is not key=value")))?;
            let v: f64 = v
                .trim()
                .parse()
                .map_err(|_| err(format!("`{}` of {k} is not a number", v.trim())))?;
            let key = match k.trim() {
                "t" => "time_s",
                "dur" => "move.duration_s",
                _ => "force_n.#",
            };
            if let Some(r) = acroboter_inputs::range_of(key).filter(|r| !r.holds(v)) {
                return Err(err(format!(
                    "{} = {}: {}",
                    k.trim(),
                    acroboter_inputs::fmt_num(v),
                    r.rule()
                )));
            }
            match k.trim() {
                "t" => d.t_s = v,
                "dur" => d.duration_s = v,
                "fx" => d.force_n[0] = v,
                "fy" => d.force_n[1] = v,
                "fz" => d.force_n[2] = v,
                other => return Err(err(format!("unknown key `{other}` (t, dur, fx, fy, fz)"))),
            }
        }
        if d.t_s.is_nan() || d.t_s < 0.0 {
            return Err(err("t (start, s) must be given and ≥ 0".into()));
        }
        if d.duration_s.is_nan() || d.duration_s <= 0.0 {
            return Err(err("dur (s) must be given and > 0".into()));
        }
        Ok(d)
    }

    /// The force at `t`, N (zero outside the interval).
    pub(crate) fn force_at(&self, t: f64) -> [f64; 3] {
        if t >= self.t_s && t < self.t_s + self.duration_s {
            self.force_n
        } else {
            [0.0; 3]
        }
    }
}

/// What the run changes from the plan's world.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimOptions {
    /// The simulated plant.
    pub plant: PlantKind,
    /// The reference plants' integrator (the rapier plant steps its own solver).
    pub integrator: Integrator,
    /// Plant step, s (the scene's `sim.step_s` by default).
    pub step_s: f64,
    /// Simulated time after the plan ends, to see the residual swing, s.
    pub settle_window_s: f64,
    /// Whether the fan stabiliser runs.
    pub stabilise: bool,
    /// Forces on the SU over intervals.
    pub disturbances: Vec<Disturbance>,
    /// Fans that produce no thrust (0-based).
    pub failed_fans: Vec<usize>,
    /// The plant's SU mass, when it differs from the planner's, kg.
    pub plant_su_mass_kg: Option<f64>,
    /// Added to every cable length the winches realise, m.
    pub cable_length_bias_m: f64,
    /// Keep a sample every this many steps (default: every 10 ms of the scene's step).
    pub output_every: usize,
    /// What the run may take: plant steps and recorded samples (not written out).
    #[serde(skip)]
    pub budget: acroboter_inputs::Budget,
}

impl SimOptions {
    /// The scene's defaults on `plant`: RK4, open loop, no disturbance or fault.
    pub fn new(scene: &Scene, plant: PlantKind) -> SimOptions {
        SimOptions {
            plant,
            integrator: Integrator::Rk4,
            step_s: scene.sim.step_s,
            settle_window_s: scene.sim.settle_window_s,
            stabilise: false,
            disturbances: Vec::new(),
            failed_fans: Vec::new(),
            plant_su_mass_kg: None,
            cable_length_bias_m: 0.0,
            output_every: ((0.01 / scene.sim.step_s).round() as usize).max(1),
            budget: acroboter_inputs::Budget::DEFAULT,
        }
    }
}

/// Check the options that every plant shares.
pub(crate) fn check_options(scene: &Scene, opts: &SimOptions) -> Result<(), SimError> {
    if !(opts.step_s.is_finite() && opts.step_s > 0.0 && opts.step_s <= 0.1) {
        return Err(SimError::Option {
            field: "step_s",
            value: opts.step_s,
            rule: "must be a number of seconds in (0, 0.1]",
        });
    }
    if !(opts.settle_window_s.is_finite() && opts.settle_window_s >= 0.0) {
        return Err(SimError::Option {
            field: "settle_window_s",
            value: opts.settle_window_s,
            rule: "must be a number of seconds ≥ 0",
        });
    }
    let n_fans = scene.fans.count as usize;
    for &i in &opts.failed_fans {
        if i >= n_fans {
            return Err(SimError::Fan {
                index: i + 1,
                count: n_fans,
            });
        }
    }
    Ok(())
}

/// The sum of the disturbances acting at `t`, N.
pub(crate) fn disturbance_at(opts: &SimOptions, t: f64) -> [f64; 3] {
    opts.disturbances.iter().fold([0.0; 3], |a, d| {
        let f = d.force_at(t);
        [a[0] + f[0], a[1] + f[1], a[2] + f[2]]
    })
}
