//! Argument groups several commands share (`#[command(flatten)]`) and the
//! value parsers that check a flag's value before any work starts.

use crate::inputs::{Kind, MovePath, Scene};
use crate::planning::DurationOverride;
use anyhow::{Context, Result};
use clap::builder::TypedValueParser;
use clap::Args;
use std::path::PathBuf;

/// A clap parser for one of the library's closed sets of names.
pub fn kind<T: Kind>() -> impl TypedValueParser<Value = T> {
    let values = T::all()
        .iter()
        .map(|k| clap::builder::PossibleValue::new(k.name()).help(k.help().trim_end_matches('.')));
    clap::builder::PossibleValuesParser::new(values).try_map(|s| s.parse::<T>())
}

/// A finite number.
pub fn finite(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err("must be a finite number".into()),
    }
}

/// A finite number > 0.
pub fn positive(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err("must be a finite number > 0".into()),
    }
}

/// Where the scene comes from, and its overrides.
#[derive(Args, Clone, Debug)]
pub struct SceneSource {
    /// Scene file (RON); the embedded prototype scene when absent.
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// Override a scene field by its dotted name, e.g. `su.mass_kg=3.0` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

impl SceneSource {
    /// The scene file (or the prototype) with every `--set` applied and checked.
    pub fn load(&self) -> Result<Scene> {
        let mut scene = match &self.scene {
            Some(p) => Scene::load(p)?,
            None => Scene::prototype(),
        };
        for kv in &self.set {
            let (k, v) = kv.split_once('=').with_context(|| {
                format!("--set {kv}: expected KEY=VALUE, e.g. --set su.mass_kg=3.0")
            })?;
            scene.set(k.trim(), v.trim())?;
        }
        Ok(scene)
    }
}

/// Where the move comes from.
#[derive(Args, Clone, Debug)]
pub struct MoveSource {
    /// Waypoints "x,y,z;x,y,z;…" (m, world frame); the first is the start, at rest.
    #[arg(long, conflicts_with = "path", required_unless_present = "path")]
    pub waypoints: Option<String>,
    /// Move file (RON), e.g. assets/moves/paper_rectangle.ron.
    #[arg(long, value_name = "FILE")]
    pub path: Option<PathBuf>,
}

impl MoveSource {
    /// The move, from the file or the waypoint list.
    pub fn load(&self) -> Result<MovePath> {
        Ok(match (&self.path, &self.waypoints) {
            (Some(p), _) => MovePath::load(p)?,
            (None, Some(w)) => MovePath::from_waypoint_list(w)?,
            (None, None) => anyhow::bail!("give --waypoints or --path"),
        })
    }
}

/// How long the segments take, overriding the move file.
#[derive(Args, Clone, Debug)]
pub struct DurationArgs {
    /// Every segment this long, s (overrides the move file).
    #[arg(long, value_name = "S", conflicts_with = "auto_duration")]
    pub segment_duration: Option<f64>,
    /// Every segment as short as the scene's limits allow (the default for --waypoints).
    #[arg(long)]
    pub auto_duration: bool,
}

impl DurationArgs {
    /// The override these flags ask for, if any.
    pub fn overrides(&self) -> Option<DurationOverride> {
        match (self.segment_duration, self.auto_duration) {
            (Some(s), _) => Some(DurationOverride::Seconds(s)),
            (None, true) => Some(DurationOverride::Auto),
            (None, false) => None,
        }
    }
}

/// The run's budget: how much memory (and, in proportion, how many plant
/// steps and frames) one run may take.
#[derive(Args, Clone, Debug)]
pub struct BudgetArgs {
    /// Memory one run may hold, MiB (default 1024 = 1 GiB; the caps on plant
    /// steps, 2e7, and frames, 1e5, scale with it). Work over it is refused
    /// before it starts.
    #[arg(long, value_name = "MB", value_parser = positive, allow_negative_numbers = true)]
    pub budget_mb: Option<f64>,
}

impl BudgetArgs {
    /// The budget these flags ask for.
    pub fn budget(&self) -> crate::inputs::Budget {
        self.budget_mb
            .and_then(|mb| crate::inputs::Budget::from_mb(mb).ok())
            .unwrap_or_default()
    }
}
