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
//! time-scalable figure by at least that factor).
//!
//! Between the two, the verdicts come from the points near the breaks: those
//! within a coarse stride of a coarse point broken at [`PROBE_RATIO`] times
//! shorter than the bracket's broken end (there every peak that binds at the
//! answer is over its limit by more than the coarse check can miss, so its
//! coarse neighbour is broken). A break at one of them is a break of the full
//! check; so the bisection runs on them, and the shortest duration it took as
//! clean is then checked in full. Clean, every verdict of the bisection
//! holds (the verdict being monotonic in the duration: each duration it took
//! as broken is at most one seen broken, each one it took as clean at least
//! one checked clean). Broken (a peak away from the points looked at binds),
//! the bisection is made again with every verdict between the ends checked in
//! full. The binding rule is the full check's at the longest duration taken
//! as broken. So it visits the same durations and returns the same duration
//! and rule as a bisection checking every one (`tests/planning/speed_guard.rs` compares
//! 128 moves and 400 random ones, 5000 with `--ignored`), with three or four
//! full checks instead of sixteen. The full check's points are checked in
//! parallel blocks (see [`crate::dense`]).
//!
//! The verdict is not always monotonic: the CU's speed is the SU's plus the
//! rate of its lead (a term in the SU's jerk, so in σ⁻³), and where the two
//! partly cancel a slower move can break the speed limit that a faster one
//! keeps (2 of the 5000 random moves, `double`: clean at 2.34–2.54 s, broken
//! at 2.59–2.97 s, clean from 3.03 s). Any bisection then finds an edge of a
//! clean stretch, not the shortest (this search and the plain one find
//! different edges there, as the code before it did); the duration returned is
//! checked in full and breaks no rule, and a plan made longer is checked again.

use crate::dense::{lone_point_bits, lone_steps, segment_scalable_bits};
use crate::inverse::ModelParams;
use crate::{Checker, PlanError, Segment, TrajectoryError};
use acroboter_inputs::{Model, Scene};

/// The coarse check looks at every this many check points (and the last).
pub const COARSE_STRIDE: usize = 8;
/// The coarse bracket's ends are at most this ratio apart.
pub const BRACKET_RATIO: f64 = 1.01;
/// Durations from this many times the bracket's clean end on are taken as clean.
pub const CLEAN_MARGIN: f64 = 1.05;
/// The points that may bind are found at a duration this many times shorter
/// than the bracket's broken end (see the module notes).
pub const PROBE_RATIO: f64 = 1.05;

/// The points `0..=steps` within [`COARSE_STRIDE`] of a coarse point (every
/// `COARSE_STRIDE`-th and the last) that `bits` finds broken, in order.
fn near_breaks(steps: usize, bits: impl Fn(usize) -> u32) -> Vec<usize> {
    let mut near: Vec<usize> = Vec::new();
    let coarse = (0..=steps)
        .step_by(COARSE_STRIDE)
        .chain((!steps.is_multiple_of(COARSE_STRIDE)).then_some(steps));
    for c in coarse {
        if bits(c) == 0 {
            continue;
        }
        let from = c
            .saturating_sub(COARSE_STRIDE)
            .max(near.last().map_or(0, |&l| l + 1));
        near.extend(from..=(c + COARSE_STRIDE).min(steps));
    }
    near
}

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
    let (t, rule, _) = probed(scene, model, (from, to), (k, paper_fit), PROBE_RATIO)?;
    Ok((t, rule))
}

/// [`auto_duration`] with the points near the breaks found `probe_ratio`
/// times shorter than the bracket's broken end; also whether the bisection
/// was made again in full (the probe missed the binding peak).
fn probed(
    scene: &Scene,
    model: Model,
    (from, to): ([f64; 3], [f64; 3]),
    (k, paper_fit): (usize, bool),
    probe_ratio: f64,
) -> Result<(f64, Option<String>, bool), PlanError> {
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
        return Ok((t_min, None, false));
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
            return Ok((t_max, Some(rule), false));
        }
    }
    // The points that may bind: those about the coarse points broken at a
    // duration PROBE_RATIO shorter than the bracket's broken end.
    let probe = make_segment(
        paper_fit,
        0.0,
        (broken_to / probe_ratio).max(t_min),
        from,
        to,
        k,
    )?;
    let probe_steps = lone_steps(&probe);
    let near = near_breaks(probe_steps, |i| {
        lone_point_bits(&checker, &params, model, &probe, probe_steps, i)
    });
    // Broken for certain (a break seen at a point of the full check is
    // its break); clean as far as the points near the breaks go, or in
    // full where the points are not those of the probe.
    let broken_near = |t: f64| -> Result<bool, TrajectoryError> {
        let seg = make_segment(paper_fit, 0.0, t, from, to, k)?;
        if lone_steps(&seg) != probe_steps {
            return Ok(segment_scalable_bits(&checker, &params, model, &seg, 1) != 0);
        }
        Ok(near
            .iter()
            .any(|&i| lone_point_bits(&checker, &params, model, &seg, probe_steps, i) != 0))
    };
    // The bisection, every verdict taken from the bracket or the points near
    // the breaks; then the shortest duration it took as clean is checked in
    // full. Should that break (a point away from those looked at binds), the
    // bisection is made again with every verdict in doubt checked in full,
    // as the bisection before the probe was.
    let mut in_full = false;
    let (lo, hi) = loop {
        let (mut lo, mut hi) = (t_min, t_max);
        while hi - lo > 1e-3 {
            let mid = 0.5 * (lo + hi);
            let broken = if mid <= broken_to {
                true
            } else if mid >= clean_from {
                false
            } else if in_full {
                bits(mid, 1)? != 0
            } else {
                broken_near(mid)?
            };
            if broken {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        if in_full || hi >= clean_from || check(hi)?.is_none() {
            break (lo, hi);
        }
        in_full = true;
    };
    // Rounded up to the millisecond; lengthened by 1% steps should the check
    // not be monotonic in the duration there.
    let mut t = (hi * 1000.0).ceil() / 1000.0;
    let mut binding = None;
    for _ in 0..100 {
        match check(t)? {
            None => break,
            Some(rule) => {
                binding = Some(rule);
                t = ((t * 1.01) * 1000.0).ceil() / 1000.0;
            }
        }
    }
    // The rule that binds: the one broken at the longest duration taken as broken.
    if binding.is_none() {
        binding = if lo == t_min { at_min } else { check(lo)? };
    }
    Ok((t.min(t_max), binding, in_full))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A probe that finds the wrong points (at a duration where nothing, or
    /// other peaks, break) makes the bisection again in full: the same duration
    /// and rule as the probe that finds the binding peak.
    #[test]
    fn a_probe_that_misses_the_binding_peak_gives_the_same_answer() {
        let scene = Scene::prototype();
        let moves = [
            ([0.0, 0.0, -0.82], [0.3, 0.0, -0.82]),
            ([0.6, 0.6, -0.82], [0.9, 0.6, -0.85]),
            ([0.3, 0.3, -0.9], [3.3, 3.9, -1.2]),
            ([1.0, 1.0, -0.5], [1.0, 1.0, -1.6]),
        ];
        let (mut again, mut first_time) = (0, 0);
        for model in [Model::Single, Model::Double, Model::Planar, Model::Spatial] {
            for (k, fit) in [(4, false), (6, false), (4, true)] {
                for &m in &moves {
                    let (t, rule, in_full) =
                        probed(&scene, model, m, (k, fit), PROBE_RATIO).unwrap();
                    first_time += usize::from(!in_full);
                    // 0.01: a probe at 100 times the bracket's broken end, where nothing breaks.
                    for ratio in [0.01, 0.9, 1.0, 3.0] {
                        let (t2, rule2, full2) = probed(&scene, model, m, (k, fit), ratio).unwrap();
                        assert_eq!(
                            (t2, &rule2),
                            (t, &rule),
                            "{model:?} k {k} fit {fit} {m:?} probe {ratio}"
                        );
                        again += usize::from(full2);
                    }
                }
            }
        }
        assert!(
            again >= 20,
            "the bisection made again in full {again} times"
        );
        assert_eq!(first_time, 48, "the probe found the binding peak");
    }
}
