//! The plan: the SU's path, what the CU, winch and cables must do along it, and whether they can.
//!
//! [`plan`] turns a [`MovePath`] into a [`Path`] of segments (choosing automatic
//! durations by time scaling where asked), samples it at the plan rate and solves
//! the inverse model at every sample (the output), and checks every limit on
//! the continuous trajectory ([`check_path`], at a resolution the trajectory
//! sets: the verdict and the figures do not depend on the rate). [`evaluate_path`]
//! does the last two for any path, for example one replanned mid-move with
//! [`Path::replanned`].
//!
//! Automatic durations come from [`auto_duration`] (its own file). While
//! automatic durations may still be lengthened for the crawler's gait, a plan
//! is made without its output samples (the lengthening needs the verdict
//! only); the samples are made once, for the durations that stay. The output
//! samples and the verdict are independent, so they are made side by side.
//!
//! What a plan is lives here too: the request ([`PlanOptions`],
//! [`DurationOverride`]) and the result ([`Plan`] with its samples,
//! per-segment and per-join reports, figures and violations); its errors are
//! [`PlanError`] (`error.rs`), its figures [`PlanStats`] (from the dense check).

use crate::auto::make_segment;
use crate::inverse::{self, norm2, ModelParams, Sample};
use crate::{auto_duration, check_path, Verdict};
use crate::{lengthen_until_feasible, lengthened_s};
use crate::{Gait, Path, PlanError, PlanStats, Segment, SegmentKind, Violation, MAX_SMOOTHNESS};
use acroboter_inputs::Scene;
use acroboter_inputs::{Budget, Model};
use acroboter_inputs::{Duration, MovePath};
use rayon::prelude::*;
use serde::Serialize;

/// How segment durations are chosen, overriding the move file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DurationOverride {
    /// Every segment this long, s.
    Seconds(f64),
    /// Every segment automatic.
    Auto,
}

/// Options of a plan.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanOptions {
    /// The inverse model.
    pub model: Model,
    /// Smoothness `k`; `None`: the move file's, else what the model needs (4 single, 6 others).
    pub smoothness: Option<usize>,
    /// Sample rate, Hz; `None`: the scene's.
    pub rate_hz: Option<f64>,
    /// Use the paper's degree-6 least-squares segments instead of rest-to-rest polynomials.
    pub paper_fit: bool,
    /// Segment durations for every segment; `None`: the move file's.
    pub durations: Option<DurationOverride>,
    /// What the plan may hold (checked before its samples are allocated).
    pub budget: Budget,
}

impl PlanOptions {
    /// The defaults for `model`: smoothness, rate and durations from the files.
    pub fn new(model: Model) -> PlanOptions {
        PlanOptions {
            model,
            smoothness: None,
            rate_hz: None,
            paper_fit: false,
            durations: None,
            budget: Budget::DEFAULT,
        }
    }
}

/// One segment of the plan, as reported.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SegmentReport {
    /// Position in the path, from 0.
    pub index: usize,
    /// The waypoint's name.
    pub name: String,
    /// How the segment was made.
    pub kind: SegmentKind,
    /// Start of the SU, world frame, m.
    pub from_m: [f64; 3],
    /// End of the SU, world frame, m.
    pub to_m: [f64; 3],
    /// Start time, s.
    pub t0_s: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// Whether the duration was chosen automatically.
    pub auto: bool,
    /// For automatic durations: the rule that stops the segment from being shorter
    /// (`None` when the shortest allowed duration already satisfies every rule).
    pub limited_by: Option<String>,
    /// Rest at the end, s.
    pub dwell_s: f64,
}

/// What happens to the CU at a join between two segments (zero when the path is
/// smooth enough for the model).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JoinReport {
    /// Time of the join, s.
    pub t_s: f64,
    /// Jump of the CU's position across it, m.
    pub cu_position_jump_m: f64,
    /// Jump of the CU's velocity, m/s.
    pub cu_velocity_jump_mps: f64,
    /// Jump of the CU's acceleration, m/s².
    pub cu_accel_jump_mps2: f64,
}

/// A complete plan.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The inverse model.
    pub model: Model,
    /// Smoothness order `k` of the segments.
    pub smoothness: usize,
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// The SU's path.
    pub path: Path,
    /// The inverse model's answer at every sample time.
    pub samples: Vec<Sample>,
    /// Each segment, as reported.
    pub segments: Vec<SegmentReport>,
    /// What happens to the CU at each join.
    pub joins: Vec<JoinReport>,
    /// Every limit broken (the crawler's too).
    pub violations: Vec<Violation>,
    /// Extremes over the plan.
    pub stats: PlanStats,
    /// The crawler's gait along the CU path (its violations are in `violations` too).
    pub gait: Gait,
}

/// Jumps smaller than this are rounding, not discontinuities.
const JUMP_TOLERANCE: f64 = 1e-9;

impl Plan {
    /// Whether every limit holds.
    pub fn feasible(&self) -> bool {
        self.violations.is_empty()
    }

    /// Things that are not limits but that an operator should know: CU jumps at
    /// joins, where the path is less smooth than the model needs.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        for j in &self.joins {
            for (what, v, unit) in [
                ("position", j.cu_position_jump_m, "m"),
                ("velocity", j.cu_velocity_jump_mps, "m/s"),
                ("acceleration", j.cu_accel_jump_mps2, "m/s²"),
            ] {
                if v > JUMP_TOLERANCE {
                    w.push(format!(
                        "CU {what} jumps by {v:.6} {unit} at t = {:.3} s: the path (k = {}) is less smooth than the {} model needs (k = {})",
                        j.t_s,
                        self.smoothness,
                        self.model,
                        self.model.required_smoothness()
                    ));
                }
            }
        }
        w
    }
}

/// Sample times `i / rate` over `[t0, t1]`, with `t1` itself always included.
fn sample_times(t0: f64, t1: f64, rate_hz: f64) -> impl Iterator<Item = f64> {
    let n = ((t1 - t0) * rate_hz + 1e-9).floor() as usize;
    let last_on_grid = t0 + n as f64 / rate_hz;
    let extra = (t1 - last_on_grid) > 1e-9;
    (0..=n)
        .map(move |i| t0 + i as f64 / rate_hz)
        .chain(extra.then_some(t1))
}

/// Bytes a plan holds per sample: the sample and its time.
pub const PLAN_BYTES_PER_SAMPLE: usize = std::mem::size_of::<Sample>() + std::mem::size_of::<f64>();

/// What lowers a plan's sample count.
const PLAN_HINT: &str = "lower --rate or the duration";

/// The samples a plan of `duration_s` at `rate_hz` takes fit in `budget`
/// (checked before any is made): their count.
pub fn check_plan_samples(
    budget: &Budget,
    duration_s: f64,
    rate_hz: f64,
) -> Result<usize, PlanError> {
    let samples = duration_s * rate_hz + 2.0;
    Ok(budget.check("plan", samples, "samples", PLAN_BYTES_PER_SAMPLE, PLAN_HINT)?)
}

/// The scene's anchor grid fits in `budget` (the gait search and the
/// drawing hold every cell): checked before a plan or a session is made.
pub fn check_grid(budget: &Budget, scene: &Scene) -> Result<(), PlanError> {
    let g = &scene.grid;
    let cells = g.count_x as f64 * g.count_y as f64;
    // Presence, two edges each, and the drawn anchor.
    budget.check(
        "anchor grid",
        cells,
        "cells",
        GRID_BYTES_PER_CELL,
        "lower grid.count_x or grid.count_y",
    )?;
    Ok(())
}

/// What a plan or a drawing holds per anchor-grid cell, bytes (presence, its
/// two edges, the drawn anchor).
pub const GRID_BYTES_PER_CELL: usize = 256;

/// Solve and check every sample of `path`, within `budget`.
pub fn evaluate_path(
    scene: &Scene,
    path: Path,
    model: Model,
    smoothness: usize,
    rate_hz: f64,
    budget: &Budget,
) -> Result<Plan, PlanError> {
    evaluate_path_reusing(scene, path, model, smoothness, rate_hz, budget, Vec::new())
}

/// [`evaluate_path`] writing into `buffer` (cleared first): pass the previous plan's
/// `samples` back when replanning every frame, so its memory is reused instead of
/// being allocated (and faulted in) again.
pub fn evaluate_path_reusing(
    scene: &Scene,
    path: Path,
    model: Model,
    smoothness: usize,
    rate_hz: f64,
    budget: &Budget,
    buffer: Vec<Sample>,
) -> Result<Plan, PlanError> {
    evaluate_path_with(
        scene,
        path,
        (model, smoothness, rate_hz),
        budget,
        Some(buffer),
        None,
    )
}

/// [`evaluate_path`] for a crawler that takes over where `gait_start` says (see
/// `Gait::plan_from`). Without `with_samples`, the verdict only (the output
/// samples and the joins left empty, `stats.samples` 0): for a plan that may
/// yet be made again with other durations; [`add_samples`] adds them.
pub fn evaluate_path_from(
    scene: &Scene,
    path: Path,
    (model, smoothness, rate_hz): (Model, usize, f64),
    budget: &Budget,
    gait_start: Option<&crate::GaitStart>,
    with_samples: bool,
) -> Result<Plan, PlanError> {
    evaluate_path_with(
        scene,
        path,
        (model, smoothness, rate_hz),
        budget,
        with_samples.then(Vec::new),
        gait_start,
    )
}

/// The output samples (in `buffer`'s memory) and the joins of a plan made by
/// [`evaluate_path_from`] without samples: then it is the plan
/// [`evaluate_path_from`] makes with them.
pub fn add_samples(scene: &Scene, plan: &mut Plan, buffer: Vec<Sample>) {
    let (samples, joins) = sample_path(scene, &plan.path, plan.model, plan.rate_hz, buffer);
    plan.stats.samples = samples.len();
    plan.samples = samples;
    plan.joins = joins;
}

/// The plan of `path`: with `buffer`, its output samples (made beside the
/// verdict) and joins; without, the verdict only.
fn evaluate_path_with(
    scene: &Scene,
    path: Path,
    (model, smoothness, rate_hz): (Model, usize, f64),
    budget: &Budget,
    buffer: Option<Vec<Sample>>,
    gait_start: Option<&crate::GaitStart>,
) -> Result<Plan, PlanError> {
    let duration = path.duration_s();
    check_grid(budget, scene)?;
    check_plan_samples(budget, duration, rate_hz)?;
    let verdict = || check_path(scene, &path, model, gait_start, budget);
    let ((samples, joins), verdict) = match buffer {
        Some(buffer) => rayon::join(
            || sample_path(scene, &path, model, rate_hz, buffer),
            verdict,
        ),
        None => ((Vec::new(), Vec::new()), verdict()),
    };
    let Verdict {
        violations,
        mut stats,
        gait,
    } = verdict?;
    stats.samples = samples.len();
    Ok(Plan {
        model,
        smoothness,
        rate_hz,
        path,
        samples,
        segments: Vec::new(),
        joins,
        violations,
        stats,
        gait,
    })
}

/// The output samples of `path` at `rate_hz` (in `buffer`'s memory) and its joins.
fn sample_path(
    scene: &Scene,
    path: &Path,
    model: Model,
    rate_hz: f64,
    buffer: Vec<Sample>,
) -> (Vec<Sample>, Vec<JoinReport>) {
    let params = ModelParams::from_scene(scene);
    let duration = path.duration_s();
    let mut samples = buffer;
    // The orders the model reads (DESIGN.md, "Smoothness").
    let order = model.required_smoothness();
    let times: Vec<f64> = sample_times(0.0, duration, rate_hz).collect();
    // Samples are independent: solve them in parallel, in blocks large enough to
    // amortise the hand-off. They are the output; the verdict is the dense check's.
    const BLOCK: usize = 1024;
    times
        .par_iter()
        .with_min_len(BLOCK)
        .map(|&t| {
            let seg = &path.segments[path.segment_index_before(t)];
            inverse::solve(model, &params, t, &seg.eval_upto(t, order))
        })
        .collect_into_vec(&mut samples);
    // Joins: the start (from rest), every join between segments, the end (to rest).
    let rest = |d: crate::Derivs| {
        let mut r = [[0.0; crate::NDERIV]; 3];
        for a in 0..3 {
            r[a][0] = d[a][0];
        }
        r
    };
    let mut boundaries = Vec::new();
    if let (Some(first), Some(last)) = (path.segments.first(), path.segments.last()) {
        let d0 = first.eval(first.t0_s);
        boundaries.push((first.t0_s, rest(d0), d0));
        for j in 0..path.segments.len() - 1 {
            let (before, after) = path.eval_at_join(j);
            boundaries.push((path.segments[j + 1].t0_s, before, after));
        }
        let d1 = last.eval(last.t1_s());
        boundaries.push((last.t1_s(), d1, rest(d1)));
    }
    let joins = boundaries
        .into_iter()
        .map(|(t, before, after)| {
            let a = inverse::solve(model, &params, t, &before);
            let b = inverse::solve(model, &params, t, &after);
            let jump = |p: [f64; 2], q: [f64; 2]| norm2(p[0] - q[0], p[1] - q[1]);
            JoinReport {
                t_s: t,
                cu_position_jump_m: jump(a.cu_m, b.cu_m),
                cu_velocity_jump_mps: jump(a.cu_vel_mps, b.cu_vel_mps),
                cu_accel_jump_mps2: jump(a.cu_acc_mps2, b.cu_acc_mps2),
            }
        })
        .collect();
    (samples, joins)
}

/// The smoothness a plan uses: the option, else the move file's, else the model's need.
pub fn effective_smoothness(moves: &MovePath, opts: &PlanOptions) -> usize {
    opts.smoothness
        .or(moves.smoothness.map(|k| k as usize))
        .unwrap_or_else(|| opts.model.required_smoothness())
}

/// Plan a move: segments, samples, inverse model, feasibility.
pub fn plan(scene: &Scene, moves: &MovePath, opts: &PlanOptions) -> Result<Plan, PlanError> {
    plan_reusing(scene, moves, opts, Vec::new())
}

/// [`plan`] reusing `buffer`'s memory for the samples (see [`evaluate_path_reusing`]).
pub fn plan_reusing(
    scene: &Scene,
    moves: &MovePath,
    opts: &PlanOptions,
    buffer: Vec<Sample>,
) -> Result<Plan, PlanError> {
    let k = effective_smoothness(moves, opts);
    if k == 0 || k > MAX_SMOOTHNESS {
        return Err(PlanError::Smoothness { k });
    }
    let rate_hz = opts.rate_hz.unwrap_or(scene.planner.rate_hz);
    if !acroboter_inputs::range_of("planner.rate_hz").is_some_and(|r| r.holds(rate_hz)) {
        return Err(PlanError::Rate { rate_hz });
    }
    if let Some(DurationOverride::Seconds(s)) = opts.durations {
        if !acroboter_inputs::range_of("move.duration_s").is_some_and(|r| r.holds(s)) {
            return Err(PlanError::SegmentDuration { duration_s: s });
        }
    }
    moves
        .check_in_scene(scene)
        .map_err(|e| PlanError::Input(e.to_string()))?;
    check_grid(&opts.budget, scene)?;
    let duration_of = |wp: &acroboter_inputs::Waypoint| match opts.durations {
        Some(DurationOverride::Seconds(s)) => Duration::Seconds(s),
        Some(DurationOverride::Auto) => Duration::Auto,
        None => wp.duration,
    };
    // The shortest the move can be (automatic segments at their minimum):
    // over the budget already, it is refused before any search.
    let shortest = |wp: &acroboter_inputs::Waypoint| {
        wp.dwell_s
            + match duration_of(wp) {
                Duration::Seconds(s) => s,
                Duration::Auto => scene.planner.auto_duration_min_s,
            }
    };
    let mut rest_s: f64 = moves.waypoints.iter().map(shortest).sum();
    check_plan_samples(&opts.budget, rest_s, rate_hz)?;
    // Durations first: given, or the shortest the scene's limits allow (each
    // automatic one on its own, so they are searched in parallel; taken in
    // order below, so an error is the one the first failing segment gives).
    let froms: Vec<[f64; 3]> = std::iter::once(moves.start)
        .chain(moves.waypoints.iter().map(|w| w.position_m))
        .collect();
    let auto_of = |i: usize, wp: &acroboter_inputs::Waypoint| {
        auto_duration(
            scene,
            opts.model,
            froms[i],
            wp.position_m,
            k,
            opts.paper_fit,
        )
    };
    let mut autos: Vec<_> = moves
        .waypoints
        .par_iter()
        .enumerate()
        .map(|(i, wp)| matches!(duration_of(wp), Duration::Auto).then(|| auto_of(i, wp)))
        .collect();
    let mut durations: Vec<(f64, bool, Option<String>)> = Vec::new();
    let mut done_s = 0.0;
    for (i, wp) in moves.waypoints.iter().enumerate() {
        rest_s -= shortest(wp);
        durations.push(match duration_of(wp) {
            Duration::Seconds(s) => (s, false, None),
            Duration::Auto => {
                let (s, rule) = autos[i].take().unwrap_or_else(|| auto_of(i, wp))?;
                (s, true, rule)
            }
        });
        done_s += durations.last().map_or(0.0, |d| d.0) + wp.dwell_s;
        check_plan_samples(&opts.budget, done_s + rest_s.max(0.0), rate_hz)?;
    }
    // The crawler may not keep up with the fastest move the cables allow: lengthen
    // the automatic segments during which the gait breaks a limit. Until none
    // is, a plan is its verdict only (the lengthening reads nothing else).
    let t_max = scene.planner.auto_duration_max_s;
    let any_auto = durations.iter().any(|d| d.1);
    let mut first_buffer = Some(buffer);
    let mut plan = lengthen_until_feasible(
        &mut durations,
        |durations, previous: Option<Plan>| {
            let buffer = match previous {
                Some(p) => p.samples,
                None => first_buffer.take().unwrap_or_default(),
            };
            let total: f64 = durations.iter().map(|d| d.0).sum::<f64>()
                + moves.waypoints.iter().map(|w| w.dwell_s).sum::<f64>();
            check_plan_samples(&opts.budget, total, rate_hz)?;
            let (path, reports) = build_path(moves, opts, k, durations)?;
            let mut plan = if any_auto {
                let mut p = evaluate_path_from(
                    scene,
                    path,
                    (opts.model, k, rate_hz),
                    &opts.budget,
                    None,
                    false,
                )?;
                p.samples = buffer;
                p
            } else {
                evaluate_path_reusing(scene, path, opts.model, k, rate_hz, &opts.budget, buffer)?
            };
            plan.segments = reports;
            Ok::<Plan, PlanError>(plan)
        },
        |durations, plan| lengthen_for_gait(durations, plan, t_max),
    )?;
    if any_auto {
        let buffer = std::mem::take(&mut plan.samples);
        add_samples(scene, &mut plan, buffer);
    }
    Ok(plan)
}

/// Lengthen (up to `t_max`, s) the automatic durations of the segments during
/// which `plan`'s gait breaks a limit, marking them limited by the gait;
/// whether any was.
fn lengthen_for_gait(
    durations: &mut [(f64, bool, Option<String>)],
    plan: &Plan,
    t_max: f64,
) -> bool {
    let gait_trouble: Vec<(f64, f64)> = plan
        .gait
        .violations
        .iter()
        .map(|v| (v.first_t_s, v.last_t_s))
        .collect();
    let mut lengthened = false;
    for (seg, d) in plan.segments.iter().zip(durations.iter_mut()) {
        let (t0, t1) = (seg.t0_s, seg.t0_s + seg.duration_s + seg.dwell_s);
        if d.1 && d.0 < t_max && gait_trouble.iter().any(|&(a, b)| a <= t1 && b >= t0) {
            d.0 = lengthened_s(d.0, t_max);
            d.2 = Some("crawler gait".into());
            lengthened = true;
        }
    }
    lengthened
}

/// The path and its segment reports for the given `(duration, auto, limited_by)`s.
fn build_path(
    moves: &MovePath,
    opts: &PlanOptions,
    k: usize,
    durations: &[(f64, bool, Option<String>)],
) -> Result<(Path, Vec<SegmentReport>), PlanError> {
    let mut path = Path::new();
    let mut reports = Vec::new();
    let mut from = moves.start;
    let mut t0 = 0.0;
    for (index, (wp, (dur_s, auto, limited_by))) in
        moves.waypoints.iter().zip(durations).enumerate()
    {
        path.push(make_segment(
            opts.paper_fit,
            t0,
            *dur_s,
            from,
            wp.position_m,
            k,
        )?);
        reports.push(SegmentReport {
            index,
            name: wp.name.clone(),
            kind: if opts.paper_fit {
                SegmentKind::PaperFit
            } else {
                SegmentKind::RestToRest
            },
            from_m: from,
            to_m: wp.position_m,
            t0_s: t0,
            duration_s: *dur_s,
            auto: *auto,
            limited_by: limited_by.clone(),
            dwell_s: wp.dwell_s,
        });
        t0 += dur_s;
        if wp.dwell_s > 0.0 {
            path.push(Segment::dwell(t0, wp.dwell_s, wp.position_m));
            t0 += wp.dwell_s;
        }
        from = wp.position_m;
    }
    Ok((path, reports))
}
