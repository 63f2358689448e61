//! How a session plans and simulates, and what it refuses.
//!
//! How it works: a [`SessionConfig`] names the plan model, the plant, the
//! stabiliser, the smoothness and the plan rate; [`SessionConfig::for_move`]
//! gives the configuration one move is planned with (its own model, where the
//! plant allows), and [`sim_options`] the plant's options it runs with.

use crate::{SimError, SimOptions};
use acroboter_inputs::{Budget, Integrator, Model, PlantKind, Scene};
use acroboter_planning::PlanError;
use serde::{Deserialize, Serialize};

/// Errors of a session (bad requests; infeasible moves are plans with violations).
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    /// The move could not be planned.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The plant refused its options.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A target or start that is no position.
    #[error("target {field} = {value}: {rule}")]
    Target {
        /// Which position.
        field: &'static str,
        /// The offending coordinate.
        value: f64,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// A target outside the room (the field, value and the room's bounds).
    #[error("{0}")]
    OutsideRoom(String),
    /// A plan model the rapier plant cannot follow.
    #[error("the rapier plant needs the spatial plan model (three orienting cables), not {model}")]
    RapierNeedsSpatial {
        /// The model asked for.
        model: Model,
    },
}

/// How a session plans and simulates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SessionConfig {
    /// The plan model of moves that name none.
    pub model: Model,
    /// The simulated plant.
    pub plant: PlantKind,
    /// Whether the fan stabiliser runs.
    pub stabilise: bool,
    /// Smoothness `k`; `None`: what the model needs.
    pub smoothness: Option<usize>,
    /// Plan sample rate, Hz; `None`: the scene's.
    pub rate_hz: Option<f64>,
    /// What the session may hold and do (plans, steps, history): not part
    /// of what a session is, so not written out.
    #[serde(skip)]
    pub budget: Budget,
}

impl Default for SessionConfig {
    fn default() -> Self {
        SessionConfig {
            model: Model::Spatial,
            plant: PlantKind::Rapier,
            stabilise: true,
            smoothness: None,
            rate_hz: None,
            budget: Budget::DEFAULT,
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

/// The simulation options a session with `config` runs with (for reports).
pub fn sim_options(scene: &Scene, config: &SessionConfig) -> SimOptions {
    let mut o = SimOptions::new(scene, config.plant);
    o.stabilise = config.stabilise;
    o.integrator = Integrator::Rk4;
    o.budget = config.budget;
    o
}
