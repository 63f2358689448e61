//! Automatic duration: the shortest duration of a rest-to-rest segment that
//! breaks no time-scalable rule.
//!
//! A rest-to-rest segment starts and ends at rest, so its feasibility does not
//! depend on its neighbours, and slowing it down by a factor σ scales every
//! derivative of order n by σ⁻ⁿ. The shortest duration in
//! `[auto_duration_min_s, auto_duration_max_s]` at which no time-scalable rule
//! (speeds, accelerations, tensions, swing) is broken is found by bisection to
//! 1 ms with the dense check of the lone segment, the same points the plan's
//! check sees there (so the verdicts agree).
//!
//! How it is made fast: the bisection's verdicts far from the answer follow
//! from a bracket. A coarse check (every [`COARSE_STRIDE`]-th of the same
//! points, with the same figures, so a break it sees is a break of the full
//! check) brackets the answer by a geometric bisection to [`BRACKET_RATIO`];
//! the bisection then takes every duration at or below the bracket's broken end
//! as broken and every one from [`CLEAN_MARGIN`] times its clean end on as
//! clean (the verdict is monotonic in the duration there: the coarse check
//! misses a peak by at most about 2 %, and a duration longer by σ lowers every
//! time-scalable figure by at least that factor), and checks the others in
//! full. So it visits the same durations and returns the same duration and
//! rule as a bisection checking every one, with a few full checks instead of
//! sixteen. The full check's points are checked in parallel blocks (see
//! [`crate::planning::dense`]).

use crate::inputs::{Model, Scene};
use crate::planning::dense::segment_scalable_bits;
use crate::planning::inverse::ModelParams;
use crate::planning::{Checker, PlanError, Segment, TrajectoryError};

/// The coarse check looks at every this many check points (and the last).
pub const COARSE_STRIDE: usize = 8;
/// The coarse bracket's ends are at most this ratio apart.
pub const BRACKET_RATIO: f64 = 1.01;
/// Durations from this many times the bracket's clean end on are taken as clean.
pub const CLEAN_MARGIN: f64 = 1.05;

/// A rest-to-rest segment of smoothness `k`, or the paper's fit.
pub(crate) fn make_segment(
    paper_fit: bool,
    t0: f64,
    duration: f64,
    from: [f64; 3],
    to: [f64; 3],
    k: usize,
) -> Result<Segment, TrajectoryError> {
    if paper_fit {
        Ok(Segment::paper_fit(t0, duration, from, to))
    } else {
        Segment::rest_to_rest(t0, duration, from, to, k)
    }
}

/// The shortest duration of the segment `from → to` that breaks no time-scalable rule.
/// Returns the duration and the rule that binds (if any). The verdict is the
/// plan's dense check of the segment (whatever the output rate), whose points
/// are bounded by the segment's degree and a 10 ms floor, not by a budget.
pub fn auto_duration(
    scene: &Scene,
    model: Model,
    from: [f64; 3],
    to: [f64; 3],
    k: usize,
    paper_fit: bool,
) -> Result<(f64, Option<String>), PlanError> {
    let params = ModelParams::from_scene(scene);
    let checker = Checker::new(scene, model);
    let (t_min, t_max) = (
        scene.planner.auto_duration_min_s,
        scene.planner.auto_duration_max_s,
    );
    let bits = |t: f64, stride: usize| -> Result<u32, TrajectoryError> {
        let seg = make_segment(paper_fit, 0.0, t, from, to, k)?;
        Ok(segment_scalable_bits(
            &checker, &params, model, &seg, stride,
        ))
    };
    let check =
        |t: f64| -> Result<Option<String>, TrajectoryError> { Ok(checker.rule_of(bits(t, 1)?)) };
    let at_min = check(t_min)?;
    if at_min.is_none() {
        return Ok((t_min, None));
    }
    // The bracket: broken at `broken_to` (seen by the coarse check), clean
    // for the coarse check at `coarse_clean` (t_max: not looked at).
    let (mut broken_to, mut coarse_clean) = (t_min, t_max);
    while coarse_clean / broken_to > BRACKET_RATIO {
        let mid = (broken_to * coarse_clean).sqrt();
        if bits(mid, COARSE_STRIDE)? != 0 {
            broken_to = mid;
        } else {
            coarse_clean = mid;
        }
    }
    let clean_from = coarse_clean * CLEAN_MARGIN;
    if clean_from >= t_max {
        if let Some(rule) = check(t_max)? {
            // Even the slowest allowed move breaks a rule: report it, keep the slowest.
            return Ok((t_max, Some(rule)));
        }
    }
    let (mut lo, mut hi) = (t_min, t_max);
    let mut binding = at_min;
    // Whether `binding` is not yet the rule at `lo` (taken as broken unchecked).
    let mut binding_at_lo_unknown = false;
    while hi - lo > 1e-3 {
        let mid = 0.5 * (lo + hi);
        let verdict = if mid <= broken_to {
            Err(true)
        } else if mid >= clean_from {
            Err(false)
        } else {
            Ok(check(mid)?)
        };
        match verdict {
            Ok(Some(rule)) => {
                lo = mid;
                binding = Some(rule);
                binding_at_lo_unknown = false;
            }
            Err(true) => {
                lo = mid;
                binding_at_lo_unknown = true;
            }
            Ok(None) | Err(false) => hi = mid,
        }
    }
    // Rounded up to the millisecond; lengthened by 1% steps should the check
    // not be monotonic in the duration there.
    let mut t = (hi * 1000.0).ceil() / 1000.0;
    for _ in 0..100 {
        match check(t)? {
            None => break,
            Some(rule) => {
                binding = Some(rule);
                binding_at_lo_unknown = false;
                t = ((t * 1.01) * 1000.0).ceil() / 1000.0;
            }
        }
    }
    if binding_at_lo_unknown {
        binding = check(lo)?;
    }
    Ok((t.min(t_max), binding))
}
