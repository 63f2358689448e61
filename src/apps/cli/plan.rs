//! `acroboter plan`: plan a move, write its CSV and summary, print the figures.

use super::args::{kind, ranged, smoothness, PlanInputs};
use super::EXIT_INFEASIBLE;
use crate::inputs::{Model, Staged};
use crate::planning::{self, Plan};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// `acroboter plan`'s arguments.
#[derive(Args, Debug)]
pub struct PlanArgs {
    #[command(flatten)]
    inputs: PlanInputs,
    /// Inverse model.
    #[arg(long, value_parser = kind::<Model>(), default_value_t = Model::Spatial)]
    model: Model,
    /// Smoothness order k (polynomial degree 2k+1); default: the move file's, else 4 for
    /// single and 6 for the others.
    #[arg(long, value_name = "K", value_parser = smoothness)]
    smoothness: Option<usize>,
    /// Sample rate, Hz (default: the scene's planner.rate_hz).
    #[arg(long, value_name = "HZ", value_parser = ranged("planner.rate_hz"), allow_negative_numbers = true)]
    rate: Option<f64>,
    /// Use the paper's 6th-order least-squares segments (not C⁴ at the joins).
    #[arg(long)]
    paper_fit: bool,
    /// Write the samples as CSV.
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// Write the summary as JSON.
    #[arg(long, value_name = "FILE.json")]
    summary: Option<PathBuf>,
    /// Exit 0 even when the move breaks a limit.
    #[arg(long)]
    allow_infeasible: bool,
    /// Print nothing on success.
    #[arg(long, short)]
    quiet: bool,
}

/// Plan, write, print; [`EXIT_INFEASIBLE`] when a limit breaks.
pub fn run(a: PlanArgs) -> Result<ExitCode> {
    let (scene, moves, mut opts) = a.inputs.load(a.model)?;
    opts.smoothness = a.smoothness;
    opts.rate_hz = a.rate;
    opts.paper_fit = a.paper_fit;
    let started = std::time::Instant::now();
    let plan = planning::plan(&scene, &moves, &opts)?;
    let plan_time_s = started.elapsed().as_secs_f64();

    let mut outputs = Staged::new();
    if let Some(out) = &a.out {
        outputs.file(out, |f| planning::write_csv(&plan, f))?;
    }
    if let Some(path) = &a.summary {
        let context = serde_json::json!({
            "scene": scene.name,
            "move": moves.name,
            "paper_fit": a.paper_fit,
            "overrides": a.inputs.source.set,
            "plan_time_s": plan_time_s,
        });
        outputs.json(path, &planning::summary_json(&plan, context))?;
    }
    outputs.commit()?;
    if !a.quiet || !plan.feasible() {
        say!("{}", summary_text(&plan, &scene.name, plan_time_s));
    }
    if !plan.feasible() && !a.allow_infeasible {
        return Ok(ExitCode::from(EXIT_INFEASIBLE));
    }
    Ok(ExitCode::SUCCESS)
}

/// The terminal summary of a plan: segments, figures, warnings, the verdict.
pub fn summary_text(plan: &Plan, scene_name: &str, plan_time_s: f64) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let st = &plan.stats;
    let _ = writeln!(
        s,
        "plan: model {}, k = {}, {}, {:.3} s, {} at {} Hz ({:.1} ms to plan)",
        plan.model,
        plan.smoothness,
        crate::inputs::counted(plan.segments.len() as u64, "segment"),
        st.duration_s,
        crate::inputs::counted(st.samples as u64, "sample"),
        plan.rate_hz,
        plan_time_s * 1e3
    );
    for seg in &plan.segments {
        let how = match (&seg.auto, &seg.limited_by) {
            (true, Some(r)) => format!(" (auto, limited by {r})"),
            (true, None) => " (auto, shortest allowed)".to_string(),
            _ => String::new(),
        };
        let _ = writeln!(
            s,
            "  segment {} {}: {:?} → {:?} m, {:.3} s{how}",
            seg.index + 1,
            seg.name,
            seg.from_m,
            seg.to_m,
            seg.duration_s
        );
    }
    let _ = writeln!(
        s,
        "  max swing {:.3}°, CU speed ≤ {:.4} m/s, CU accel ≤ {:.4} m/s², winch ≤ {:.4} m/s, MC {:.4}–{:.4} m, MC tension {:.2}–{:.2} N",
        st.max_swing_rad.to_degrees(),
        st.max_cu_speed_mps,
        st.max_cu_accel_mps2,
        st.max_winch_speed_mps,
        st.mc_length_min_m,
        st.mc_length_max_m,
        st.mc_tension_min_n,
        st.mc_tension_max_n
    );
    for w in plan.warnings() {
        let _ = writeln!(s, "  warning: {w}");
    }
    if plan.feasible() {
        let _ = writeln!(s, "  feasible: every limit of scene `{scene_name}` holds");
    } else {
        let _ = writeln!(s, "  INFEASIBLE: {} rule(s) broken", plan.violations.len());
        for v in &plan.violations {
            let _ = writeln!(s, "  - {v}");
        }
    }
    s
}
