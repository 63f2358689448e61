//! The dense check: a plan's verdict comes from its continuous trajectory, at a
//! resolution the trajectory sets, never from the output samples' rate.
//!
//! How densely, and why: every segment is a polynomial in `τ = (t − t₀)/T` of
//! degree `m` (2k + 1 rest to rest or from a moving state, 6 for the paper's
//! fit, 0 for a dwell), and every checked figure is a smooth function of the
//! position and its first 2k derivatives, which are polynomials of lower degree
//! in the same `τ`. Such a function varies on a scale of about `1/m` in `τ`
//! whatever `T` is (a faster move has larger values, not a different shape), so
//! a segment is checked at `n = 64·m` equal steps in `τ` (at least 64), both ends
//! included, so the joins are seen from both sides: a peak shaped like
//! `cos(π m τ)` is then missed by at most `(π/64)²/8 ≈ 0.03 %` of its height.
//! The crawler's rotations are polynomials too (degree 7 in their own time) and
//! are checked the same way. A floor in time, a step of at most
//! [`CHECK_STEP_MAX_S`], covers what depends on time rather than on the segment
//! (a long segment, the crawler during a dwell). The total is bounded: when the
//! floor would need more than [`CHECK_POINTS_MAX`] points over the plan, the
//! step widens to fit (a plan of more than 11 h), so the check stays within
//! time; and it streams (each segment's points are solved and checked in
//! parallel blocks whose findings merge), so memory is the output samples' and
//! not the check's.
//!
//! The crawler's gait is planned on the CU path every [`GAIT_TRACK_S`] (the
//! search's own resolution), also whatever the output rate, then checked at the
//! dense points. Automatic durations ([`segment_scalable_violation`]) check a
//! lone segment at the same points as the plan does, so the two verdicts agree.

use crate::inverse::{self, norm2, ModelParams, Sample};
use crate::{Checker, CuPath, Gait, GaitCheck, GaitStart, Model, Path, Segment, Violation};
use acroboter_inputs::{Budget, BudgetError, Scene};
use rayon::prelude::*;
use serde::Serialize;

/// Extremes over a plan.
#[derive(Clone, Debug, PartialEq, Serialize, Default)]
pub struct PlanStats {
    /// The plan's duration, s.
    pub duration_s: f64,
    /// Number of samples.
    pub samples: usize,
    /// Largest swing of the SU's load line from the vertical, rad.
    pub max_swing_rad: f64,
    /// Largest swing of the main cable from the vertical, rad.
    pub max_mc_swing_rad: f64,
    /// Largest CU speed, m/s.
    pub max_cu_speed_mps: f64,
    /// Largest CU acceleration, m/s².
    pub max_cu_accel_mps2: f64,
    /// Largest winch rate (magnitude), m/s.
    pub max_winch_speed_mps: f64,
    /// Largest horizontal distance between the CU and the SU, m.
    pub max_cu_lead_m: f64,
    /// Shortest main cable, m.
    pub mc_length_min_m: f64,
    /// Longest main cable, m.
    pub mc_length_max_m: f64,
    /// Smallest main cable tension, N.
    pub mc_tension_min_n: f64,
    /// Largest main cable tension, N.
    pub mc_tension_max_n: f64,
    /// Smallest orienting-cable (or, in `double`, link) tension, N (`None` in `single`).
    pub cable_tension_min_n: Option<f64>,
    /// Smallest `z̈ + g` of the SU, m/s².
    pub min_tension_margin_mps2: f64,
}

/// Check steps per degree of a segment's polynomial (see the module notes).
pub const CHECK_STEPS_PER_DEGREE: usize = 64;
/// Longest step of the dense check, s.
pub const CHECK_STEP_MAX_S: f64 = 0.01;
/// Most points the time floor may add over a plan (the step widens beyond).
pub const CHECK_POINTS_MAX: f64 = 4e6;
/// Spacing of the CU path the gait is planned on, s (at most [`GAIT_TRACK_MAX`] points).
pub const GAIT_TRACK_S: f64 = 0.01;
/// Most points of the CU path the gait is planned on.
pub const GAIT_TRACK_MAX: f64 = 2e6;
/// Degree of the crawler bar's rotation polynomials (rest to rest, C³).
const ROTATION_DEGREE: usize = 7;
/// Points solved and checked per parallel block.
const BLOCK: usize = 512;

/// Steps at which a polynomial piece of `degree` lasting `duration_s` is checked,
/// with steps of at most `step_max_s`.
pub fn check_steps(degree: usize, duration_s: f64, step_max_s: f64) -> usize {
    let by_degree = CHECK_STEPS_PER_DEGREE * degree.max(1);
    let by_time = (duration_s / step_max_s).ceil();
    if by_time.is_finite() && by_time > by_degree as f64 {
        by_time as usize
    } else {
        by_degree
    }
}

/// The longest check step for a plan lasting `duration_s`: [`CHECK_STEP_MAX_S`],
/// widened so the floor adds at most [`CHECK_POINTS_MAX`] points.
pub fn check_step_s(duration_s: f64) -> f64 {
    CHECK_STEP_MAX_S.max(duration_s / CHECK_POINTS_MAX)
}

/// The check times of `[t0, t0 + duration]` in `steps` equal steps, both ends included.
fn piece_times(t0: f64, duration: f64, steps: usize) -> impl Iterator<Item = f64> {
    (0..=steps).map(move |i| {
        if i == steps {
            t0 + duration
        } else {
            t0 + duration * (i as f64 / steps as f64)
        }
    })
}

/// Check one segment alone at the plan's check points; returns the first
/// time-scalable rule broken (the search only needs to know whether one is).
/// The points are seen in blocks of [`SCALABLE_BLOCK`] in time order and the
/// check stops after the first block that breaks one; the rule is the first,
/// in rule order, that block breaks.
pub fn segment_scalable_violation(
    scene: &Scene,
    params: &ModelParams,
    model: Model,
    seg: &Segment,
) -> Option<String> {
    let checker = Checker::new(scene, model);
    checker.rule_of(segment_scalable_bits(&checker, params, model, seg, 1))
}

/// Check points per block of [`segment_scalable_violation`].
pub const SCALABLE_BLOCK: usize = 16;

/// The time-scalable rules (bits of their track indices) that the first
/// block of a lone segment's check points breaking any breaks (0: none),
/// looking at every `stride`-th point and the last only (stride 1: every
/// one, as [`segment_scalable_violation`]). A break seen with a stride is a
/// break of the full check: the points are the same, and so are their
/// figures. The blocks are checked in parallel (a stride: in turn).
pub(crate) fn segment_scalable_bits(
    checker: &Checker,
    params: &ModelParams,
    model: Model,
    seg: &Segment,
    stride: usize,
) -> u32 {
    let steps = lone_steps(seg);
    let point = |i: usize| lone_point_bits(checker, params, model, seg, steps, i);
    let block = |b: usize| -> Option<u32> {
        let (lo, hi) = (
            b * SCALABLE_BLOCK,
            ((b + 1) * SCALABLE_BLOCK).min(steps + 1),
        );
        let bits = (lo..hi)
            .filter(|&i| i % stride == 0 || i == steps)
            .fold(0, |bits, i| bits | point(i));
        (bits != 0).then_some(bits)
    };
    let blocks = (steps + 1).div_ceil(SCALABLE_BLOCK);
    let found = if stride > 1 {
        (0..blocks).find_map(block)
    } else {
        (0..blocks)
            .into_par_iter()
            .with_min_len(SCALABLE_BLOCKS_PER_TASK)
            .find_map_first(block)
    };
    found.unwrap_or(0)
}

/// The number of steps of a lone segment's check ([`segment_scalable_bits`]
/// looks at its points `0..=steps`).
pub(crate) fn lone_steps(seg: &Segment) -> usize {
    check_steps(seg.degree(), seg.duration_s, CHECK_STEP_MAX_S)
}

/// The time-scalable rules (bits of their track indices) that point `i` of
/// the `steps` of a lone segment's check breaks: the time of `piece_times`
/// and the figures [`segment_scalable_bits`] sees there.
#[inline]
pub(crate) fn lone_point_bits(
    checker: &Checker,
    params: &ModelParams,
    model: Model,
    seg: &Segment,
    steps: usize,
    i: usize,
) -> u32 {
    let t = if i == steps {
        seg.t0_s + seg.duration_s
    } else {
        seg.t0_s + seg.duration_s * (i as f64 / steps as f64)
    };
    let order = model.required_smoothness();
    checker.scalable_broken(&inverse::solve(model, params, t, &seg.eval_upto(t, order)))
}

/// Blocks of [`segment_scalable_bits`] per parallel task.
const SCALABLE_BLOCKS_PER_TASK: usize = 8;

/// A plan's verdict from the dense check.
pub struct Verdict {
    /// Every rule broken: the cables' and the SU's, then the crawler's.
    pub violations: Vec<Violation>,
    /// Extremes over the plan (`samples` left 0: the caller's output count).
    pub stats: PlanStats,
    /// The crawler's gait (its violations are in `violations` too).
    pub gait: Gait,
}

/// The CU path the gait is planned on: `(t, p, v, a)` per point.
struct CuTrack(Vec<[f64; 7]>);

impl CuPath for CuTrack {
    fn len(&self) -> usize {
        self.0.len()
    }
    fn t_s(&self, i: usize) -> f64 {
        self.0[i][0]
    }
    fn p(&self, i: usize) -> [f64; 2] {
        [self.0[i][1], self.0[i][2]]
    }
    fn v(&self, i: usize) -> [f64; 2] {
        [self.0[i][3], self.0[i][4]]
    }
    fn a(&self, i: usize) -> [f64; 2] {
        [self.0[i][5], self.0[i][6]]
    }
}

/// Check `path` densely: every limit of `scene` for `model`, the crawler's gait
/// (taking over where `gait_start` says) and the extremes. The gait's search
/// tables must fit in `budget`.
pub fn check_path(
    scene: &Scene,
    path: &Path,
    model: Model,
    gait_start: Option<&GaitStart>,
    budget: &Budget,
) -> Result<Verdict, BudgetError> {
    let params = ModelParams::from_scene(scene);
    let order = model.required_smoothness();
    let duration = path.duration_s();
    let solve = |seg: &Segment, t: f64| inverse::solve(model, &params, t, &seg.eval_upto(t, order));
    // Where only the CU is read (the gait's track and points): the same values.
    let solve_cu =
        |seg: &Segment, t: f64| inverse::solve_cu(model, &params, &seg.eval_upto(t, order));
    // The gait, planned on the CU path every GAIT_TRACK_S.
    let dt = GAIT_TRACK_S.max(duration / GAIT_TRACK_MAX);
    let n = (duration / dt + 1e-9).floor() as usize;
    let mut times: Vec<f64> = (0..=n).map(|i| i as f64 * dt).collect();
    if duration - n as f64 * dt > 1e-9 || times.is_empty() {
        times.push(duration);
    }
    let track = CuTrack(
        times
            .par_iter()
            .with_min_len(BLOCK)
            .map(|&t| {
                let [p, v, a] = solve_cu(&path.segments[path.segment_index_before(t)], t);
                [t, p[0], p[1], v[0], v[1], a[0], a[1]]
            })
            .collect(),
    );
    drop(times);
    let (mut gait, follows) = Gait::phases_from(scene, &track, gait_start, budget)?;
    drop(track);
    let step_max = check_step_s(duration);
    // Every segment's points (true: the cables' too) and the rotations' (the gait's only).
    let mut checker = Checker::new(scene, model);
    let mut extremes = Extremes::new();
    let mut joints = follows.then(|| GaitCheck::new(scene, &gait));
    let n_seg = path.segments.len();
    let mut points: Vec<(f64, bool)> = Vec::new();
    for (j, seg) in path.segments.iter().enumerate() {
        points.clear();
        let steps = check_steps(seg.degree(), seg.duration_s, step_max);
        points.extend(piece_times(seg.t0_s, seg.duration_s, steps).map(|t| (t, true)));
        if follows {
            let (t0, t1) = (seg.t0_s, seg.t1_s());
            let last = j + 1 == n_seg;
            let first_phase = gait.phases.partition_point(|p| p.t1_s < t0);
            for ph in gait.phases[first_phase..].iter() {
                if ph.t0_s > t1 {
                    break;
                }
                if !ph.is_rotation() {
                    continue;
                }
                let d = ph.t1_s - ph.t0_s;
                let steps = check_steps(ROTATION_DEGREE, d, step_max);
                points.extend(
                    piece_times(ph.t0_s, d, steps)
                        .filter(|&t| t >= t0 && (t < t1 || last))
                        .map(|t| (t, false)),
                );
            }
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        let gait_ref = &gait;
        let found = points
            .par_chunks(BLOCK)
            .map(|block| {
                let mut c = Checker::new(scene, model);
                let mut x = Extremes::new();
                let mut g = follows.then(|| GaitCheck::new(scene, gait_ref));
                for &(t, cables) in block {
                    let [p, v, a] = if cables {
                        let s = solve(seg, t);
                        c.see(&s);
                        x.see(&s, model);
                        [s.cu_m, s.cu_vel_mps, s.cu_acc_mps2]
                    } else {
                        solve_cu(seg, t)
                    };
                    if let Some(g) = &mut g {
                        g.see(t, p, v, a);
                    }
                }
                (c, x, g)
            })
            .reduce_with(|mut a, b| {
                merge((&mut a.0, &mut a.1, &mut a.2), b);
                a
            });
        if let Some(b) = found {
            merge((&mut checker, &mut extremes, &mut joints), b);
        }
    }
    let mut violations = checker.violations();
    let gait_violations = joints.map(|g| g.violations()).unwrap_or_default();
    gait.violations.extend(gait_violations);
    violations.extend(gait.violations.iter().cloned());
    Ok(Verdict {
        violations,
        stats: extremes.finish(model, duration),
        gait,
    })
}

/// Fold the findings of a later stretch `b` into `a`'s.
fn merge<'g>(
    a: (&mut Checker, &mut Extremes, &mut Option<GaitCheck<'g>>),
    b: (Checker, Extremes, Option<GaitCheck<'g>>),
) {
    a.0.merge_later(b.0);
    a.1.merge(&b.1);
    if let (Some(x), Some(y)) = (a.2.as_mut(), b.2) {
        x.merge_later(y);
    }
}

/// Extremes over the checked points (see [`PlanStats`]).
#[derive(Clone, Debug)]
struct Extremes {
    st: PlanStats,
    cable_min: f64,
    tan_swing: f64,
    tan_mc_swing: f64,
}

impl Extremes {
    fn new() -> Extremes {
        Extremes {
            st: PlanStats {
                mc_length_min_m: f64::INFINITY,
                mc_length_max_m: f64::NEG_INFINITY,
                mc_tension_min_n: f64::INFINITY,
                mc_tension_max_n: f64::NEG_INFINITY,
                min_tension_margin_mps2: f64::INFINITY,
                ..Default::default()
            },
            cable_min: f64::INFINITY,
            tan_swing: 0.0,
            tan_mc_swing: 0.0,
        }
    }

    #[inline]
    fn see(&mut self, s: &Sample, model: Model) {
        let st = &mut self.st;
        // Largest swing by its tangent; atan only where the load line is not below
        // horizontal-up (w ≤ 0), and once at the end.
        let a = s.su_acc_mps2;
        if s.tension_margin_mps2 > 0.0 {
            self.tan_swing = self
                .tan_swing
                .max(norm2(a[0], a[1]) / s.tension_margin_mps2);
        } else {
            st.max_swing_rad = st.max_swing_rad.max(s.swing_rad());
        }
        let f = s.mc_force_on_cu_n;
        if f[2] < 0.0 {
            self.tan_mc_swing = self.tan_mc_swing.max(norm2(f[0], f[1]) / -f[2]);
        } else {
            st.max_mc_swing_rad = st.max_mc_swing_rad.max(s.mc_swing_rad());
        }
        st.max_cu_speed_mps = st
            .max_cu_speed_mps
            .max(norm2(s.cu_vel_mps[0], s.cu_vel_mps[1]));
        st.max_cu_accel_mps2 = st
            .max_cu_accel_mps2
            .max(norm2(s.cu_acc_mps2[0], s.cu_acc_mps2[1]));
        st.max_winch_speed_mps = st.max_winch_speed_mps.max(s.mc_rate_mps.abs());
        st.max_cu_lead_m = st
            .max_cu_lead_m
            .max(norm2(s.cu_m[0] - s.su_m[0], s.cu_m[1] - s.su_m[1]));
        st.mc_length_min_m = st.mc_length_min_m.min(s.mc_length_m);
        st.mc_length_max_m = st.mc_length_max_m.max(s.mc_length_m);
        st.mc_tension_min_n = st.mc_tension_min_n.min(s.mc_tension_n);
        st.mc_tension_max_n = st.mc_tension_max_n.max(s.mc_tension_n);
        st.min_tension_margin_mps2 = st.min_tension_margin_mps2.min(s.tension_margin_mps2);
        match model {
            Model::Single => {}
            Model::Double => {
                if let Some(l) = s.link_tension_n {
                    self.cable_min = self.cable_min.min(l);
                }
            }
            _ => {
                for k in 0..model.orienting_cables() {
                    self.cable_min = self.cable_min.min(s.oc_tension_n[k]);
                }
            }
        }
    }

    fn merge(&mut self, o: &Extremes) {
        let (a, b) = (&mut self.st, &o.st);
        a.max_swing_rad = a.max_swing_rad.max(b.max_swing_rad);
        a.max_mc_swing_rad = a.max_mc_swing_rad.max(b.max_mc_swing_rad);
        a.max_cu_speed_mps = a.max_cu_speed_mps.max(b.max_cu_speed_mps);
        a.max_cu_accel_mps2 = a.max_cu_accel_mps2.max(b.max_cu_accel_mps2);
        a.max_winch_speed_mps = a.max_winch_speed_mps.max(b.max_winch_speed_mps);
        a.max_cu_lead_m = a.max_cu_lead_m.max(b.max_cu_lead_m);
        a.mc_length_min_m = a.mc_length_min_m.min(b.mc_length_min_m);
        a.mc_length_max_m = a.mc_length_max_m.max(b.mc_length_max_m);
        a.mc_tension_min_n = a.mc_tension_min_n.min(b.mc_tension_min_n);
        a.mc_tension_max_n = a.mc_tension_max_n.max(b.mc_tension_max_n);
        a.min_tension_margin_mps2 = a.min_tension_margin_mps2.min(b.min_tension_margin_mps2);
        self.cable_min = self.cable_min.min(o.cable_min);
        self.tan_swing = self.tan_swing.max(o.tan_swing);
        self.tan_mc_swing = self.tan_mc_swing.max(o.tan_mc_swing);
    }

    /// The figures, every one finite (±`f64::MAX` where it overflowed: the
    /// rule that bounds it is broken and says so).
    fn finish(self, model: Model, duration_s: f64) -> PlanStats {
        let mut st = self.st;
        st.duration_s = duration_s;
        st.max_swing_rad = st.max_swing_rad.max(self.tan_swing.atan());
        st.max_mc_swing_rad = st.max_mc_swing_rad.max(self.tan_mc_swing.atan());
        st.cable_tension_min_n = (model != Model::Single).then_some(finite(self.cable_min));
        for v in [
            &mut st.max_swing_rad,
            &mut st.max_mc_swing_rad,
            &mut st.max_cu_speed_mps,
            &mut st.max_cu_accel_mps2,
            &mut st.max_winch_speed_mps,
            &mut st.max_cu_lead_m,
            &mut st.mc_length_min_m,
            &mut st.mc_length_max_m,
            &mut st.mc_tension_min_n,
            &mut st.mc_tension_max_n,
            &mut st.min_tension_margin_mps2,
        ] {
            *v = finite(*v);
        }
        st
    }
}

/// `v` clamped to the finite numbers (NaN: 0, as if nothing were seen).
fn finite(v: f64) -> f64 {
    if v.is_nan() {
        0.0
    } else {
        v.clamp(-f64::MAX, f64::MAX)
    }
}
