//! Argument groups several commands share (`#[command(flatten)]`) and the
//! value parsers that check a flag's value before any work starts.

use crate::inputs::{Kind, Model, MovePath, Scene};
use crate::planning::{DurationOverride, PlanOptions};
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

/// A number within the range of `key` in the one table of ranges
/// ([`crate::inputs::RANGES`]): clap's value parser for a flag.
pub fn ranged(key: &'static str) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync {
    move |text: &str| {
        let range = crate::inputs::range_of(key).ok_or_else(|| format!("no range for {key}"))?;
        match text.trim().parse::<f64>() {
            Ok(v) if range.holds(v) => Ok(v),
            _ => Err(range.rule()),
        }
    }
}

/// A whole number within the range of `key` (frames, drag steps).
pub fn ranged_count(
    key: &'static str,
) -> impl Fn(&str) -> Result<usize, String> + Clone + Send + Sync {
    move |text: &str| {
        let range = crate::inputs::range_of(key).ok_or_else(|| format!("no range for {key}"))?;
        match text.trim().parse::<usize>() {
            Ok(n) if range.holds(n as f64) => Ok(n),
            _ => Err(format!("must be a whole number {range} ({})", range.why)),
        }
    }
}

/// A smoothness order `k`, 1 … [`crate::inputs::MAX_SMOOTHNESS`].
pub fn smoothness(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(k) if (1..=crate::inputs::MAX_SMOOTHNESS).contains(&k) => Ok(k),
        _ => Err(format!(
            "must be a whole number from 1 to {} (the path's degree is 2k + 1)",
            crate::inputs::MAX_SMOOTHNESS
        )),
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

/// What a planning command (`plan`, `simulate`) reads: the scene, the move,
/// the duration overrides and the memory budget.
#[derive(Args, Debug)]
pub struct PlanInputs {
    #[command(flatten)]
    pub(super) source: SceneSource,
    #[command(flatten)]
    pub(super) moves: MoveSource,
    #[command(flatten)]
    pub(super) durations: DurationArgs,
    #[command(flatten)]
    pub(super) budget: BudgetArgs,
}

impl PlanInputs {
    /// The scene, the move, and the plan options for `model` with these
    /// flags' durations and budget.
    pub fn load(&self, model: Model) -> Result<(Scene, MovePath, PlanOptions)> {
        let scene = self.source.load()?;
        let moves = self.moves.load()?;
        let mut opts = PlanOptions::new(model);
        opts.durations = self.durations.overrides();
        opts.budget = self.budget.budget();
        Ok((scene, moves, opts))
    }
}

/// Where the move comes from.
#[derive(Args, Clone, Debug)]
pub struct MoveSource {
    /// Waypoints "x,y,z;x,y,z;…" (m, world frame); the first is the start, at rest.
    #[arg(
        long,
        conflicts_with = "path",
        required_unless_present = "path",
        allow_hyphen_values = true
    )]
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
    #[arg(long, value_name = "S", conflicts_with = "auto_duration",
          value_parser = ranged("move.duration_s"), allow_negative_numbers = true)]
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
    #[arg(long, value_name = "MB", value_parser = ranged("flag.budget_mb"), allow_negative_numbers = true)]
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
