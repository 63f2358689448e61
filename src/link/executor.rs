//! The robot's trajectory executor: joint trajectories carried out on the
//! robot's clock, as the plant's [`CommandSource`].
//!
//! How it works: each joint has a [`Track`], knots (time on the robot clock,
//! position, velocity, acceleration) joined by quintic Hermite polynomials
//! (cubic where the trajectory gave no accelerations; velocities missing are
//! taken as zero), holding at rest after its last knot.
//!
//! A trajectory ([`TrajectoryExecutor::accept`]) is taken as ros2_control's
//! joint_trajectory_controller (Jazzy) takes one, and only if the motion the
//! executor will carry out keeps every limit; otherwise it is refused with a
//! [`Refusal`] (its kind and the reason in words) and nothing changes:
//!
//! 1. **Well formed**: joint names known and not repeated, at most
//!    [`MAX_TRAJECTORY_POINTS`] points, lengths consistent, every number
//!    finite, `time_from_start` valid and strictly increasing.
//! 2. **Not in the past**: its start is the given start (a non-zero
//!    `header.stamp`, converted by the caller to the robot clock) or now;
//!    point `k` is due at start + `time_from_start`. Points already due are
//!    skipped; a trajectory whose last point is due before now is refused.
//! 3. **Joined from the current state**: each named joint's track becomes a
//!    knot at the splice (the later of start and now) holding the commanded
//!    position, velocity and acceleration there, then the points still to
//!    come. A point due at the splice itself stands for the current state and
//!    is dropped when its position is within [`START_TOLERANCE_M`] of the
//!    commanded one; farther, it would be a jump, and is refused.
//! 4. **Ends at rest**: a non-zero velocity at the last point is refused (as
//!    the controller's `allow_nonzero_velocity_at_trajectory_end: false`),
//!    unless [`TrajectoryExecutor::set_allow_nonzero_final_velocity`] allows
//!    it; then a braking knot is added after the last point, the shortest
//!    (from |v| / a_max, lengthened by 25 % steps) whose polynomial keeps the
//!    limits, and the joint comes to rest there.
//! 5. **Limits on the motion**: every polynomial of every track as it will
//!    be executed (the join from the current state included) is checked
//!    against the joint's position range, speed and acceleration limits:
//!    bounded by its Bernstein coefficients, and where that bound reaches a
//!    limit sampled at 32 points and refined about its largest values, so
//!    its extremes are found, not its knots only. The first excess is refused
//!    with the joint, the time (from the trajectory's start), the value and
//!    the limit. Trajectories are never scaled in time: what is accepted is
//!    carried out as sent.
//!
//! Joints the trajectory does not name keep their track. A controlled stop
//! ([`TrajectoryExecutor::controlled_stop`]) replaces every track by one that
//! decelerates from the commanded state to rest at the acceleration limit
//! (the stage along its velocity) and holds there.
//!
//! **The last line**: the robot steps the executor ([`TrajectoryExecutor::step`])
//! once per plant step. A step whose track would break a joint's speed limit,
//! or change its speed by more than the acceleration limit times the step,
//! is saturated instead: the joint follows a constant acceleration within
//! the limit towards its track (a braking curve, √(2 a e) on the position
//! error e) and rejoins it within 0.1 µm; each saturated joint-step is
//! counted ([`TrajectoryExecutor::saturations`]). What the plant is told
//! ([`CommandSource::at`]) is the commanded state: the tracks, or those
//! saturated steps, positions kept within the limits.

use crate::inputs::PlantKind;
use crate::link::{command_of_joints, JointSpec, JointTrajectory, MAX_TRAJECTORY_POINTS};
use crate::plant::{ActuatorCommand, CommandSource};

/// How far a point due at the splice may lie from the commanded position
/// (it stands for the current state), m.
pub const START_TOLERANCE_M: f64 = 1e-3;

/// Relative slack on every limit (rounding only).
const LIMIT_SLACK: f64 = 1e-9;

/// Why a trajectory was refused: its kind (as the diagnostics count them).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RefusalKind {
    /// Not well formed (names, lengths, numbers, times).
    Malformed,
    /// Every point is due before now.
    InThePast,
    /// A point due at the start lies away from the commanded position.
    Jump,
    /// It ends moving.
    FinalVelocity,
    /// The motion leaves a joint's position range.
    PositionLimit,
    /// The motion exceeds a joint's speed limit.
    SpeedLimit,
    /// The motion exceeds a joint's acceleration limit.
    AccelLimit,
    /// The robot is not enabled (idle, or enable not held).
    NotEnabled,
    /// The robot is stopped (latched until reset).
    Stopped,
    /// The watchdog tripped.
    Tripped,
    /// The robot is in fault.
    Fault,
}

impl RefusalKind {
    /// Every kind.
    pub const ALL: [RefusalKind; 11] = [
        RefusalKind::Malformed,
        RefusalKind::InThePast,
        RefusalKind::Jump,
        RefusalKind::FinalVelocity,
        RefusalKind::PositionLimit,
        RefusalKind::SpeedLimit,
        RefusalKind::AccelLimit,
        RefusalKind::NotEnabled,
        RefusalKind::Stopped,
        RefusalKind::Tripped,
        RefusalKind::Fault,
    ];

    /// The kind in words, as the diagnostics' keys end (`refused_<name>`).
    pub fn name(self) -> &'static str {
        match self {
            RefusalKind::Malformed => "malformed",
            RefusalKind::InThePast => "in_the_past",
            RefusalKind::Jump => "jump",
            RefusalKind::FinalVelocity => "final_velocity",
            RefusalKind::PositionLimit => "position_limit",
            RefusalKind::SpeedLimit => "speed_limit",
            RefusalKind::AccelLimit => "accel_limit",
            RefusalKind::NotEnabled => "not_enabled",
            RefusalKind::Stopped => "stopped",
            RefusalKind::Tripped => "tripped",
            RefusalKind::Fault => "fault",
        }
    }
}

/// A trajectory refused: its kind and the reason in words.
#[derive(Clone, Debug, PartialEq)]
pub struct Refusal {
    /// The kind.
    pub kind: RefusalKind,
    /// The reason (joint, time, value, limit where they apply).
    pub text: String,
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

fn refuse(kind: RefusalKind, text: String) -> Refusal {
    Refusal { kind, text }
}

fn malformed(text: impl Into<String>) -> Refusal {
    refuse(RefusalKind::Malformed, text.into())
}
/// One joint's knots, joined by Hermite polynomials.
#[derive(Clone, Debug, PartialEq)]
struct Track {
    /// (t s, position, velocity, acceleration), t strictly increasing.
    knots: Vec<[f64; 4]>,
    /// Whether accelerations are given (quintic) or not (cubic).
    quintic: bool,
}

impl Track {
    fn hold(p: f64) -> Track {
        Track {
            knots: vec![[0.0, p, 0.0, 0.0]],
            quintic: false,
        }
    }

    fn end_s(&self) -> f64 {
        self.knots.last().map_or(0.0, |k| k[0])
    }

    /// Position, velocity, acceleration at `t`.
    fn eval(&self, t: f64) -> [f64; 3] {
        let k = &self.knots;
        let Some(last) = k.last() else {
            return [0.0; 3];
        };
        if t >= last[0] {
            return [last[1], 0.0, 0.0];
        }
        if t <= k[0][0] {
            return [k[0][1], k[0][2], k[0][3]];
        }
        let i = k.partition_point(|q| q[0] <= t).saturating_sub(1);
        let (a, b) = (k[i], k[i + 1]);
        hermite(a, b, t, self.quintic)
    }
}

/// The Hermite polynomial from knot `a` to knot `b` at `t` (quintic with
/// accelerations, cubic without): position, velocity, acceleration.
fn hermite(a: [f64; 4], b: [f64; 4], t: f64, quintic: bool) -> [f64; 3] {
    let h = b[0] - a[0];
    let s = ((t - a[0]) / h).clamp(0.0, 1.0);
    let (p0, v0, p1, v1) = (a[1], a[2] * h, b[1], b[2] * h);
    if quintic {
        let (a0, a1) = (a[3] * h * h, b[3] * h * h);
        // p(s) = c0 + c1 s + … + c5 s⁵ matching p, p', p'' at both ends.
        let d = p1 - p0;
        let c = [
            p0,
            v0,
            0.5 * a0,
            10.0 * d - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1,
            -15.0 * d + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1,
            6.0 * d - 3.0 * (v0 + v1) - 0.5 * a0 + 0.5 * a1,
        ];
        let p = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
        let dp = c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5])));
        let ddp = 2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5]));
        [p, dp / h, ddp / (h * h)]
    } else {
        let d = p1 - p0;
        let c = [p0, v0, 3.0 * d - 2.0 * v0 - v1, -2.0 * d + v0 + v1];
        let p = c[0] + s * (c[1] + s * (c[2] + s * c[3]));
        let dp = c[1] + s * (2.0 * c[2] + s * 3.0 * c[3]);
        let ddp = 2.0 * c[2] + s * 6.0 * c[3];
        [p, dp / h, ddp / (h * h)]
    }
}

/// The largest values of one polynomial piece: position range, largest |speed|
/// and |acceleration| with the instants they occur at.
#[derive(Clone, Copy, Debug)]
struct Extremes {
    p_min: (f64, f64),
    p_max: (f64, f64),
    v_abs: (f64, f64),
    a_abs: (f64, f64),
}

/// The extremes of the Hermite piece from knot `a` to knot `b`: sampled at
/// 32 intervals, then each largest value that comes above its entry in
/// `refine_above` (largest position, negated smallest position, |speed|,
/// |acceleration|: the values near a limit) refined by a golden-section
/// search over the two intervals about its sample.
fn extremes(a: [f64; 4], b: [f64; 4], quintic: bool, refine_above: [f64; 4]) -> Extremes {
    const N: usize = 32;
    let h = b[0] - a[0];
    let at = |s: f64| hermite(a, b, a[0] + s * h, quintic);
    let samples: Vec<[f64; 3]> = (0..=N).map(|k| at(k as f64 / N as f64)).collect();
    // The sample index maximising `f`, refined about it: (value, s).
    let best = |f: &dyn Fn(&[f64; 3]) -> f64, above: f64| -> (f64, f64) {
        let (k, top) = samples
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |acc, (k, x)| {
                if f(x) > acc.1 {
                    (k, f(x))
                } else {
                    acc
                }
            });
        if top <= above {
            return (top, a[0] + k as f64 / N as f64 * h);
        }
        let (mut lo, mut hi) = (
            k.saturating_sub(1) as f64 / N as f64,
            ((k + 1).min(N)) as f64 / N as f64,
        );
        let g = |s: f64| f(&at(s));
        let r = 0.5 * (5f64.sqrt() - 1.0);
        let (mut x1, mut x2) = (hi - r * (hi - lo), lo + r * (hi - lo));
        let (mut f1, mut f2) = (g(x1), g(x2));
        for _ in 0..24 {
            if f1 < f2 {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + r * (hi - lo);
                f2 = g(x2);
            } else {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - r * (hi - lo);
                f1 = g(x1);
            }
        }
        let (v, s) = [(f1, x1), (f2, x2), (f(&samples[k]), k as f64 / N as f64)]
            .into_iter()
            .fold(
                (f64::NEG_INFINITY, 0.0),
                |m, c| if c.0 > m.0 { c } else { m },
            );
        (v, a[0] + s * h)
    };
    let p_max = best(&|x| x[0], refine_above[0]);
    let p_min = best(&|x| -x[0], refine_above[1]);
    Extremes {
        p_min: (-p_min.0, p_min.1),
        p_max,
        v_abs: best(&|x| x[1].abs(), refine_above[2]),
        a_abs: best(&|x| x[2].abs(), refine_above[3]),
    }
}

/// The Hermite piece from knot `a` to knot `b` as a polynomial in s = (t -
/// t_a) / h, power basis (degree 5; a cubic's top two are zero).
fn poly(a: [f64; 4], b: [f64; 4], quintic: bool) -> [f64; 6] {
    let h = b[0] - a[0];
    let (p0, v0, p1, v1) = (a[1], a[2] * h, b[1], b[2] * h);
    let d = p1 - p0;
    if quintic {
        let (a0, a1) = (a[3] * h * h, b[3] * h * h);
        [
            p0,
            v0,
            0.5 * a0,
            10.0 * d - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1,
            -15.0 * d + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1,
            6.0 * d - 3.0 * (v0 + v1) - 0.5 * a0 + 0.5 * a1,
        ]
    } else {
        [
            p0,
            v0,
            3.0 * d - 2.0 * v0 - v1,
            -2.0 * d + v0 + v1,
            0.0,
            0.0,
        ]
    }
}

/// The range of the polynomial `c` (power basis, degree `c.len() - 1`) over
/// s in 0 … 1, bounded by its Bernstein coefficients (a polynomial lies in
/// their hull): (lowest, highest), never narrower than the true range.
fn hull<const N: usize>(c: [f64; N]) -> (f64, f64) {
    // Binomial coefficients C(n, k) for n ≤ 5.
    const BINOM: [[f64; 6]; 6] = [
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, 2.0, 1.0, 0.0, 0.0, 0.0],
        [1.0, 3.0, 3.0, 1.0, 0.0, 0.0],
        [1.0, 4.0, 6.0, 4.0, 1.0, 0.0],
        [1.0, 5.0, 10.0, 10.0, 5.0, 1.0],
    ];
    let n = N - 1;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..=n {
        let mut b = 0.0;
        for i in 0..=k {
            b += BINOM[k][i] / BINOM[n][i] * c[i];
        }
        lo = lo.min(b);
        hi = hi.max(b);
    }
    (lo, hi)
}

/// Whether the piece from knot `a` to `b` keeps joint `j`'s limits by its
/// Bernstein hulls alone (a cheap, sufficient test).
fn piece_surely_within(j: &JointSpec, a: [f64; 4], b: [f64; 4], quintic: bool) -> bool {
    let h = b[0] - a[0];
    let c = poly(a, b, quintic);
    let dv = [c[1], 2.0 * c[2], 3.0 * c[3], 4.0 * c[4], 5.0 * c[5]];
    let da = [2.0 * c[2], 6.0 * c[3], 12.0 * c[4], 20.0 * c[5]];
    let (p_lo, p_hi) = hull(c);
    let (v_lo, v_hi) = hull(dv);
    let (a_lo, a_hi) = hull(da);
    p_lo >= j.min_m
        && p_hi <= j.max_m
        && v_lo.abs().max(v_hi.abs()) / h <= j.speed_max_mps.abs()
        && a_lo.abs().max(a_hi.abs()) / (h * h) <= j.accel_max_mps2.abs()
}

/// The first limit the piece from knot `a` to `b` breaks on joint `j`, with
/// times given from `start_s` and the piece named by `what`.
fn piece_within(
    j: &JointSpec,
    a: [f64; 4],
    b: [f64; 4],
    quintic: bool,
    start_s: f64,
    what: &dyn Fn() -> String,
) -> Result<(), Refusal> {
    if piece_surely_within(j, a, b, quintic) {
        return Ok(());
    }
    // Refined only near a limit: within 1 cm of the position range, above
    // half the speed or acceleration limit.
    let what = what();
    let e = extremes(
        a,
        b,
        quintic,
        [
            j.max_m - 0.01,
            -(j.min_m + 0.01),
            0.5 * j.speed_max_mps.abs(),
            0.5 * j.accel_max_mps2.abs(),
        ],
    );
    let slack = |lim: f64| lim.abs() * (1.0 + LIMIT_SLACK) + 1e-12;
    let name = j.name;
    let (lo, hi) = (
        j.min_m - slack(j.min_m) + j.min_m.abs(),
        j.max_m + slack(j.max_m) - j.max_m.abs(),
    );
    for (p, t) in [e.p_min, e.p_max] {
        if p < lo || p > hi {
            return Err(refuse(
                RefusalKind::PositionLimit,
                format!(
                    "joint `{name}`: position {p:.4} m at {:.4} s ({what}) outside its limits {:.4} … {:.4} m",
                    t - start_s,
                    j.min_m,
                    j.max_m
                ),
            ));
        }
    }
    if e.v_abs.0 > slack(j.speed_max_mps) {
        return Err(refuse(
            RefusalKind::SpeedLimit,
            format!(
                "joint `{name}`: speed {:.4} m/s at {:.4} s ({what}) over its limit {:.4} m/s",
                e.v_abs.0,
                e.v_abs.1 - start_s,
                j.speed_max_mps
            ),
        ));
    }
    if e.a_abs.0 > slack(j.accel_max_mps2) {
        return Err(refuse(
            RefusalKind::AccelLimit,
            format!(
                "joint `{name}`: acceleration {:.4} m/s² at {:.4} s ({what}) over its limit {:.4} m/s²",
                e.a_abs.0,
                e.a_abs.1 - start_s,
                j.accel_max_mps2
            ),
        ));
    }
    Ok(())
}

/// One joint's saturated step: constant acceleration `a` from (`p0`, `v0`)
/// at `t0`, up to `t1`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Saturated {
    t0: f64,
    t1: f64,
    p0: f64,
    v0: f64,
    a: f64,
}

impl Saturated {
    fn eval(&self, t: f64) -> [f64; 3] {
        let d = t - self.t0;
        [
            self.p0 + self.v0 * d + 0.5 * self.a * d * d,
            self.v0 + self.a * d,
            self.a,
        ]
    }
}

/// How close a saturated joint must come to its track to rejoin it, m.
const REJOIN_M: f64 = 1e-7;

/// Carries out joint trajectories on the robot's clock (see the module notes).
#[derive(Clone, Debug)]
pub struct TrajectoryExecutor {
    kind: PlantKind,
    joints: Vec<JointSpec>,
    tracks: Vec<Track>,
    /// Per joint, the saturated step it is on (None: on its track).
    saturated: Vec<Option<Saturated>>,
    saturations: u64,
    allow_nonzero_final_velocity: bool,
}

impl TrajectoryExecutor {
    /// An executor for the `joints` of a plant of `kind`, holding at
    /// `positions` (wire order; missing ones at 0), each clamped to its limits.
    pub fn new(kind: PlantKind, joints: Vec<JointSpec>, positions: &[f64]) -> TrajectoryExecutor {
        let tracks: Vec<Track> = joints
            .iter()
            .enumerate()
            .map(|(i, j)| {
                let p = positions.get(i).copied().filter(|p| p.is_finite());
                Track::hold(p.unwrap_or(0.0).clamp(j.min_m, j.max_m))
            })
            .collect();
        TrajectoryExecutor {
            kind,
            saturated: vec![None; tracks.len()],
            joints,
            tracks,
            saturations: 0,
            allow_nonzero_final_velocity: false,
        }
    }

    /// Accept trajectories that end moving (then braked within the limits
    /// after their last point), or refuse them (the default).
    pub fn set_allow_nonzero_final_velocity(&mut self, allow: bool) {
        self.allow_nonzero_final_velocity = allow;
    }

    /// The joints, wire order.
    pub fn joints(&self) -> &[JointSpec] {
        &self.joints
    }

    /// Joint-steps saturated at a speed or acceleration limit since the start
    /// (the last line: an accepted trajectory keeps the limits by itself).
    pub fn saturations(&self) -> u64 {
        self.saturations
    }

    /// The same count as [`TrajectoryExecutor::saturations`] (the name the
    /// diagnostics' `clamps` reports it under).
    pub fn clamps(&self) -> u64 {
        self.saturations
    }

    fn joint_at(&self, i: usize, t_s: f64) -> [f64; 3] {
        match self.saturated[i] {
            Some(s) if t_s >= s.t0 - 1e-12 && t_s <= s.t1 + 1e-9 => s.eval(t_s),
            _ => self.tracks[i].eval(t_s),
        }
    }

    /// The commanded positions, velocities and accelerations at `t_s`, wire order.
    pub fn state_at(&self, t_s: f64) -> [Vec<f64>; 3] {
        let mut out = [Vec::new(), Vec::new(), Vec::new()];
        for (i, j) in self.joints.iter().enumerate() {
            let [p, v, a] = self.joint_at(i, t_s);
            out[0].push(p.clamp(j.min_m, j.max_m));
            out[1].push(v);
            out[2].push(a);
        }
        out
    }

    /// Whether every joint has ended its track by `t_s` and none is saturated
    /// (the robot holds at rest).
    pub fn done(&self, t_s: f64) -> bool {
        self.tracks.iter().all(|tr| t_s >= tr.end_s()) && self.saturated.iter().all(Option::is_none)
    }

    /// One plant step from `t0_s` to `t0_s + dt_s`: each joint follows its
    /// track, or a saturated step towards it where the track would break its
    /// speed or acceleration limit (counted). See the module notes.
    pub fn step(&mut self, t0_s: f64, dt_s: f64) {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return;
        }
        let t1 = t0_s + dt_s;
        for i in 0..self.joints.len() {
            let j = &self.joints[i];
            let (v_max, a_max) = (j.speed_max_mps.abs(), j.accel_max_mps2.abs());
            let [p0, v0, _] = self.joint_at(i, t0_s);
            let on_track = self.saturated[i].is_none();
            let [pt, vt, _] = self.tracks[i].eval(t1);
            let dv_max = a_max * dt_s * (1.0 + 1e-6) + 1e-12;
            let fits = vt.abs() <= v_max * (1.0 + LIMIT_SLACK) + 1e-12
                && (vt - v0).abs() <= dv_max
                && (pt - p0).abs() <= v_max * dt_s * (1.0 + 1e-6) + 1e-12;
            let [ptrack0, _, _] = self.tracks[i].eval(t0_s);
            let near = on_track || (p0 - ptrack0).abs() <= REJOIN_M;
            if fits && near {
                self.saturated[i] = None;
                continue;
            }
            // Towards the track: its speed plus a braking curve on the error.
            let e = pt - (p0 + v0 * dt_s);
            let pull = (2.0 * a_max * e.abs()).sqrt().min(e.abs() / dt_s);
            let v_want = vt + pull.copysign(e);
            let v1 = v_want
                .clamp(v0 - a_max * dt_s, v0 + a_max * dt_s)
                .clamp(-v_max, v_max);
            self.saturated[i] = Some(Saturated {
                t0: t0_s,
                t1,
                p0,
                v0,
                a: (v1 - v0) / dt_s,
            });
            self.saturations += 1;
        }
    }

    /// The trajectory checked: the indices of its joints in the set, or why not.
    fn check(&self, traj: &JointTrajectory) -> Result<Vec<usize>, Refusal> {
        let names = &traj.joint_names;
        if names.is_empty() {
            return Err(malformed("no joint names"));
        }
        if traj.points.is_empty() {
            return Err(malformed("no points"));
        }
        if traj.points.len() > MAX_TRAJECTORY_POINTS {
            return Err(malformed(format!(
                "{} points: at most {MAX_TRAJECTORY_POINTS}",
                traj.points.len()
            )));
        }
        let mut idx = Vec::with_capacity(names.len());
        for n in names {
            let Some(i) = self.joints.iter().position(|j| j.name == n.as_str()) else {
                let known: Vec<_> = self.joints.iter().map(|j| j.name).collect();
                return Err(malformed(format!(
                    "unknown joint `{n}` (known: {})",
                    known.join(", ")
                )));
            };
            if idx.contains(&i) {
                return Err(malformed(format!("joint `{n}` named twice")));
            }
            idx.push(i);
        }
        let m = names.len();
        let first = &traj.points[0];
        let has_vel = !first.velocities.is_empty();
        let has_acc = !first.accelerations.is_empty();
        if has_acc && !has_vel {
            return Err(malformed("accelerations without velocities"));
        }
        let mut prev = f64::NEG_INFINITY;
        for (k, p) in traj.points.iter().enumerate() {
            let at = format!("point {}", k + 1);
            let want = |len: usize, what: &str, given: bool| -> Result<(), Refusal> {
                match (given, len) {
                    (true, l) if l == m => Ok(()),
                    (false, 0) => Ok(()),
                    _ => Err(malformed(format!(
                        "{at}: {len} {what} for {m} joints{}",
                        if given {
                            ""
                        } else {
                            " (the first point gave none)"
                        }
                    ))),
                }
            };
            want(p.positions.len(), "positions", true)?;
            want(p.velocities.len(), "velocities", has_vel)?;
            want(p.accelerations.len(), "accelerations", has_acc)?;
            let values = p
                .positions
                .iter()
                .chain(&p.velocities)
                .chain(&p.accelerations);
            if let Some(bad) = values.clone().find(|x| !x.is_finite()) {
                return Err(malformed(format!("{at}: {bad} is not a finite number")));
            }
            if p.time_from_start.nanosec > 999_999_999 || p.time_from_start.sec < 0 {
                return Err(malformed(format!(
                    "{at}: time_from_start is not a valid duration"
                )));
            }
            let t = p.time_from_start.as_s();
            if t <= prev {
                return Err(malformed(format!(
                    "{at}: time_from_start {t} s is not after the previous point's {prev} s"
                )));
            }
            prev = t;
        }
        if traj.header.stamp.nanosec > 999_999_999 {
            return Err(malformed("header.stamp is not a valid time"));
        }
        Ok(idx)
    }

    /// Take `traj` at `now_s` on the robot clock, starting at `start_s` (the
    /// robot clock instant its `header.stamp` names; None: now): checked
    /// against the motion it makes and spliced in (see the module notes);
    /// refused with the reason otherwise (nothing changes then).
    pub fn accept(
        &mut self,
        traj: &JointTrajectory,
        now_s: f64,
        start_s: Option<f64>,
    ) -> Result<(), Refusal> {
        let idx = self.check(traj)?;
        let start_s = match start_s {
            Some(s) if s.is_finite() => s,
            Some(_) => return Err(malformed("header.stamp is not a valid time")),
            None => now_s,
        };
        let splice_s = start_s.max(now_s);
        let last_s = traj
            .points
            .last()
            .map_or(f64::NEG_INFINITY, |p| start_s + p.time_from_start.as_s());
        if last_s < splice_s {
            return Err(refuse(
                RefusalKind::InThePast,
                format!(
                    "every point is in the past: the last was due {:.4} s ago",
                    splice_s - last_s
                ),
            ));
        }
        let has_vel = !traj.points[0].velocities.is_empty();
        let has_acc = !traj.points[0].accelerations.is_empty();
        let mut new_tracks = Vec::with_capacity(idx.len());
        for (c, &i) in idx.iter().enumerate() {
            let j = &self.joints[i];
            let [p0, v0, a0] = self.joint_at(i, splice_s);
            let mut knots = Vec::with_capacity(traj.points.len() + 2);
            knots.push([splice_s, p0, v0, a0]);
            // Which point each knot after the first is (for the reasons).
            let mut point_of = vec![0usize];
            for (k, p) in traj.points.iter().enumerate() {
                let t = start_s + p.time_from_start.as_s();
                if t < splice_s {
                    continue;
                }
                let pos = p.positions[c];
                if t - splice_s < 1e-9 {
                    if (pos - p0).abs() > START_TOLERANCE_M {
                        return Err(refuse(
                            RefusalKind::Jump,
                            format!(
                                "joint `{}`: point {} (at {:.4} s) is {:.4} m from the commanded position {:.4} m: a point due at the start must be within {START_TOLERANCE_M} m of it",
                                j.name,
                                k + 1,
                                t - start_s,
                                (pos - p0).abs(),
                                p0
                            ),
                        ));
                    }
                    continue;
                }
                let vel = if has_vel { p.velocities[c] } else { 0.0 };
                let acc = if has_acc { p.accelerations[c] } else { 0.0 };
                knots.push([t, pos, vel, acc]);
                point_of.push(k + 1);
            }
            let last = *knots.last().unwrap_or(&[splice_s, p0, 0.0, 0.0]);
            if last[2] != 0.0 && knots.len() > 1 {
                if !self.allow_nonzero_final_velocity {
                    return Err(refuse(
                        RefusalKind::FinalVelocity,
                        format!(
                            "joint `{}`: the last point (at {:.4} s) has velocity {} m/s: a trajectory must end at rest (the robot's --allow-nonzero-final-velocity lets it brake after the last point instead)",
                            j.name,
                            last[0] - start_s,
                            last[2]
                        ),
                    ));
                }
                let a_max = j.accel_max_mps2.abs().max(1e-9);
                let mut t_brake = last[2].abs() / a_max;
                let mut tried = Err(malformed("no braking tried"));
                for _ in 0..24 {
                    let knot = [
                        last[0] + t_brake,
                        last[1] + 0.5 * last[2] * t_brake,
                        0.0,
                        0.0,
                    ];
                    tried = piece_within(j, last, knot, has_acc, start_s, &|| "braking".into())
                        .map(|()| knot);
                    if tried.is_ok() {
                        break;
                    }
                    t_brake *= 1.25;
                }
                knots.push(tried?);
                point_of.push(0);
            }
            if knots.len() == 1 && v0 != 0.0 {
                return Err(refuse(
                    RefusalKind::AccelLimit,
                    format!(
                        "joint `{}`: the trajectory ends at its start while the joint moves at {v0:.4} m/s: stopping at once breaks its acceleration limit {:.4} m/s²",
                        j.name, j.accel_max_mps2
                    ),
                ));
            }
            for w in 1..knots.len() {
                let what = || match (point_of[w - 1], point_of[w]) {
                    (_, 0) => "braking after the last point".to_string(),
                    (0, b) => format!("from the current state to point {b}"),
                    (a, b) => format!("from point {a} to point {b}"),
                };
                piece_within(j, knots[w - 1], knots[w], has_acc, start_s, &what)?;
            }
            new_tracks.push((
                i,
                Track {
                    knots,
                    quintic: has_acc,
                },
            ));
        }
        for (i, tr) in new_tracks {
            self.tracks[i] = tr;
            self.saturated[i] = None;
        }
        Ok(())
    }

    /// A controlled stop from `now_s`: each joint decelerates from its
    /// commanded position and velocity to rest at constant deceleration and
    /// holds there. The winches stop at their own limits (`|v| / a_max` s);
    /// the stage (`cu_x`, `cu_y`) as one, along its velocity, its speed falling
    /// at the CU's limit (both axes at rest `|v_xy| / a_max` s later).
    pub fn controlled_stop(&mut self, now_s: f64) {
        let states: Vec<[f64; 3]> = (0..self.joints.len())
            .map(|i| self.joint_at(i, now_s))
            .collect();
        let a_of = |j: &JointSpec| {
            if j.accel_max_mps2.is_finite() && j.accel_max_mps2 > 0.0 {
                j.accel_max_mps2
            } else {
                1.0
            }
        };
        let stage = |n: &str| n == "cu_x" || n == "cu_y";
        let mut stage_speed = 0.0f64;
        let mut stage_a = f64::INFINITY;
        for (st, j) in states.iter().zip(&self.joints) {
            if stage(j.name) {
                stage_speed = stage_speed.hypot(st[1]);
                stage_a = stage_a.min(a_of(j));
            }
        }
        for ((tr, j), st) in self.tracks.iter_mut().zip(&self.joints).zip(&states) {
            let [p, v, _] = *st;
            let p = p.clamp(j.min_m, j.max_m);
            let stop_s = if stage(j.name) {
                stage_speed / stage_a
            } else {
                v.abs() / a_of(j)
            };
            *tr = if stop_s > 1e-9 && v != 0.0 {
                // A cubic Hermite from (p, v) to (p + v T / 2, 0) over T is the
                // parabola of constant deceleration v / T.
                Track {
                    knots: vec![
                        [now_s, p, v, 0.0],
                        [now_s + stop_s, p + 0.5 * v * stop_s, 0.0, 0.0],
                    ],
                    quintic: false,
                }
            } else {
                Track::hold(p)
            };
        }
        self.saturated.iter_mut().for_each(|s| *s = None);
    }

    /// When the last track ends, s on the robot clock (the robot is at rest after it).
    pub fn end_s(&self) -> f64 {
        self.tracks
            .iter()
            .map(Track::end_s)
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

impl CommandSource for TrajectoryExecutor {
    fn at(&self, t_s: f64) -> ActuatorCommand {
        let [p, v, a] = self.state_at(t_s);
        command_of_joints(self.kind, t_s, &p, &v, &a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inputs::Scene;
    use crate::link::{joint_set, Duration, JointTrajectoryPoint};

    fn exec() -> TrajectoryExecutor {
        let scene = Scene::prototype();
        TrajectoryExecutor::new(
            PlantKind::Single,
            joint_set(&scene, PlantKind::Single),
            &[0.0, 0.0, 0.9],
        )
    }

    fn point(p: Vec<f64>, v: Vec<f64>, t: f64) -> JointTrajectoryPoint {
        JointTrajectoryPoint {
            positions: p,
            velocities: v,
            time_from_start: Duration::from_s(t),
            ..Default::default()
        }
    }

    fn traj(names: &[&str], points: Vec<JointTrajectoryPoint>) -> JointTrajectory {
        JointTrajectory {
            joint_names: names.iter().map(|s| s.to_string()).collect(),
            points,
            ..Default::default()
        }
    }

    /// Step `e` from `t0` to `t1` at 1 ms; every step's speed and speed change
    /// checked against the limits. The largest |v| / v_max and |Δv| / (a_max dt).
    fn run_checked(e: &mut TrajectoryExecutor, t0: f64, t1: f64) -> (f64, f64) {
        let dt = 1e-3;
        let mut t = t0;
        let (mut worst_v, mut worst_a) = (0.0f64, 0.0f64);
        let mut prev = e.state_at(t);
        while t < t1 - 1e-12 {
            e.step(t, dt);
            t += dt;
            let now = e.state_at(t);
            for (k, j) in e.joints().iter().enumerate() {
                worst_v = worst_v.max(now[1][k].abs() / j.speed_max_mps);
                let dv = (now[1][k] - prev[1][k]).abs();
                worst_a = worst_a.max(dv / (j.accel_max_mps2 * dt));
                // Positions move as the speeds say (no jumps).
                let dp = (now[0][k] - prev[0][k]).abs();
                assert!(
                    dp <= j.speed_max_mps * dt * (1.0 + 1e-6) + 1e-12,
                    "{} jumped {dp} m at {t}",
                    j.name
                );
            }
            prev = now;
        }
        (worst_v, worst_a)
    }

    #[test]
    fn hermite_meets_its_knots() {
        let a = [1.0, 0.2, 0.5, -1.0];
        let b = [3.0, 1.2, -0.3, 2.0];
        for q in [true, false] {
            let s = hermite(a, b, 1.0, q);
            assert!((s[0] - 0.2).abs() < 1e-12 && (s[1] - 0.5).abs() < 1e-12);
            let e = hermite(a, b, 3.0, q);
            assert!((e[0] - 1.2).abs() < 1e-12 && (e[1] + 0.3).abs() < 1e-12);
            if q {
                assert!((s[2] + 1.0).abs() < 1e-9 && (e[2] - 2.0).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn the_extremes_of_a_piece_are_found_between_its_knots() {
        // A cubic from rest to rest over 2 s, 0.3 m: peak speed 1.5 d / T at
        // the middle, acceleration 6 d / T² at the ends.
        let all = [f64::NEG_INFINITY; 4];
        let e = extremes([0.0, 0.0, 0.0, 0.0], [2.0, 0.3, 0.0, 0.0], false, all);
        assert!((e.v_abs.0 - 0.225).abs() < 1e-12 && (e.v_abs.1 - 1.0).abs() < 1e-6);
        assert!((e.a_abs.0 - 0.45).abs() < 1e-12);
        // A quintic overshooting its end: the position's maximum lies inside.
        let q = extremes([0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 0.0, 0.0], true, all);
        let dense = (0..=100_000)
            .map(|k| {
                hermite(
                    [0.0, 0.0, 1.0, 0.0],
                    [1.0, 0.0, 0.0, 0.0],
                    k as f64 * 1e-5,
                    true,
                )[0]
            })
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            (q.p_max.0 - dense).abs() < 1e-9,
            "{} against {dense}",
            q.p_max.0
        );
        assert!(q.p_max.1 > 0.0 && q.p_max.1 < 1.0);
    }

    #[test]
    fn the_largest_trajectory_is_checked_in_a_fraction_of_the_watchdog() {
        let mut e = exec();
        let n = MAX_TRAJECTORY_POINTS;
        // A slow wave on every joint, 65 536 points at 100 Hz, near no limit,
        // ending at rest.
        // Four periods over the whole trajectory.
        let omega = 8.0 * std::f64::consts::PI / (n as f64 * 0.01);
        let mut points: Vec<JointTrajectoryPoint> = (1..=n)
            .map(|k| {
                let t = k as f64 * 0.01;
                let w = 0.2 * (1.0 - (omega * t).cos());
                let v = 0.2 * omega * (omega * t).sin();
                point(vec![w, w, 0.9 + 0.5 * w], vec![v, v, 0.5 * v], t)
            })
            .collect();
        if let Some(last) = points.last_mut() {
            last.velocities = vec![0.0; 3];
        }
        let t0 = std::time::Instant::now();
        e.accept(&traj(&["cu_x", "cu_y", "mc"], points), 0.0, None)
            .unwrap();
        let took = t0.elapsed().as_secs_f64();
        eprintln!("{n} points x 3 joints checked in {:.1} ms", took * 1e3);
        // Well inside the watchdog: the robot's loop waits for it.
        assert!(took < 0.15, "{took} s");
    }

    #[test]
    fn the_bernstein_hull_holds_the_polynomial() {
        for (a, b, q) in [
            ([0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 0.0, 0.0], true),
            ([0.0, 0.2, -0.5, 3.0], [0.3, -0.1, 0.2, -2.0], true),
            ([1.0, 0.0, 0.4, 0.0], [3.0, 0.5, 0.0, 0.0], false),
        ] {
            let c = poly(a, b, q);
            let (lo, hi) = hull(c);
            for k in 0..=1000 {
                let t = a[0] + (b[0] - a[0]) * k as f64 / 1000.0;
                let p = hermite(a, b, t, q)[0];
                let s = k as f64 / 1000.0;
                let pc = c.iter().rev().fold(0.0, |acc, x| acc * s + x);
                assert!((p - pc).abs() < 1e-12, "{p} {pc}");
                assert!(
                    p >= lo - 1e-12 && p <= hi + 1e-12,
                    "{p} outside {lo} … {hi}"
                );
            }
        }
    }

    #[test]
    fn a_partial_trajectory_moves_its_joints_only_and_holds_at_the_end() {
        let mut e = exec();
        e.accept(
            &traj(&["cu_y"], vec![point(vec![0.3], vec![0.0], 2.0)]),
            1.0,
            None,
        )
        .unwrap();
        let mid = e.state_at(2.0);
        assert_eq!([mid[0][0], mid[0][2]], [0.0, 0.9]);
        assert!((mid[0][1] - 0.15).abs() < 1e-12);
        assert!(!e.done(2.5) && e.done(3.0));
        assert_eq!(e.state_at(9.0)[0], vec![0.0, 0.3, 0.9]);
    }

    #[test]
    fn bad_trajectories_are_refused_with_a_reason() {
        let mut e = exec();
        let ok = point(vec![0.1], vec![], 1.0);
        let cases = [
            (vec!["cu_z"], vec![ok.clone()], "unknown joint"),
            (
                vec!["mc", "mc"],
                vec![point(vec![1.0, 1.0], vec![], 1.0)],
                "twice",
            ),
            (
                vec!["mc"],
                vec![point(vec![f64::NAN], vec![], 1.0)],
                "finite",
            ),
            (
                vec!["mc"],
                vec![ok.clone(), point(vec![1.0], vec![], 0.5)],
                "not after",
            ),
            (
                vec!["mc"],
                vec![point(vec![1.0, 2.0], vec![], 1.0)],
                "positions",
            ),
            (vec!["mc"], vec![], "no points"),
        ];
        for (names, points, why) in cases {
            let err = e.accept(&traj(&names, points), 0.0, None).unwrap_err();
            assert_eq!(err.kind, RefusalKind::Malformed);
            assert!(err.text.contains(why), "{err} (wanted {why})");
        }
        assert_eq!(e.state_at(5.0)[0], vec![0.0, 0.0, 0.9]);
        let past = traj(&["mc"], vec![point(vec![1.0], vec![], 1.0)]);
        let err = e.accept(&past, 5.0, Some(2.0)).unwrap_err();
        assert_eq!(err.kind, RefusalKind::InThePast);
        assert!(
            err.text.contains("in the past") && err.text.contains("2.0000 s ago"),
            "{err}"
        );
    }

    #[test]
    fn motions_beyond_the_limits_are_refused_with_joint_time_value_and_limit() {
        let mut e = exec();
        let cases = [
            // A far first point at 0 s: a jump.
            (point(vec![1.5], vec![], 0.0), RefusalKind::Jump, "1.5000 m from the commanded position 0.0000 m"),
            // The same at 0.5 s: 4.5 m/s at 0.25 s against 1 m/s.
            (point(vec![1.5], vec![], 0.5), RefusalKind::SpeedLimit, "speed 4.5000 m/s at 0.2500 s (from the current state to point 1) over its limit 1.0000 m/s"),
            // 0.1 m in 0.3 s: 0.5 m/s, but 6.67 m/s² at the start.
            (point(vec![0.1], vec![], 0.3), RefusalKind::AccelLimit, "acceleration 6.6667 m/s² at 0.0000 s"),
            // Beyond the room.
            (point(vec![1e308], vec![], 1.0), RefusalKind::PositionLimit, "outside its limits"),
        ];
        for (p, kind, why) in cases {
            let err = e.accept(&traj(&["cu_x"], vec![p]), 0.0, None).unwrap_err();
            assert_eq!(err.kind, kind, "{err}");
            assert!(
                err.text.contains("joint `cu_x`") && err.text.contains(why),
                "{err} (wanted {why})"
            );
        }
        // The winch +2 m in 10 ms.
        let err = e
            .accept(
                &traj(&["mc"], vec![point(vec![2.4], vec![], 0.01)]),
                0.0,
                None,
            )
            .unwrap_err();
        assert_eq!(err.kind, RefusalKind::SpeedLimit, "{err}");
        assert!(err.text.contains("limit 0.5000 m/s"), "{err}");
        assert_eq!(e.state_at(1.0)[0], vec![0.0, 0.0, 0.9], "nothing changed");
        // A point at the start within the tolerance stands for the current state.
        e.accept(
            &traj(
                &["cu_x"],
                vec![
                    point(vec![0.0005], vec![], 0.0),
                    point(vec![0.3], vec![], 2.0),
                ],
            ),
            0.0,
            None,
        )
        .unwrap();
        let (v, a) = run_checked(&mut e, 0.0, 2.5);
        assert!(v <= 1.0 && a <= 1.0 + 1e-6, "{v} {a}");
        assert_eq!(e.saturations(), 0);
        assert_eq!(e.state_at(2.5)[0][0], 0.3);
    }

    #[test]
    fn a_trajectory_that_ends_moving_is_refused_unless_allowed_then_braked_within_limits() {
        let mut e = exec();
        let moving = traj(&["cu_x"], vec![point(vec![0.4], vec![0.5], 1.0)]);
        let err = e.accept(&moving, 0.0, None).unwrap_err();
        assert_eq!(err.kind, RefusalKind::FinalVelocity);
        assert!(err.text.contains("velocity 0.5 m/s"), "{err}");
        e.set_allow_nonzero_final_velocity(true);
        e.accept(&moving, 0.0, None).unwrap();
        let (v, a) = run_checked(&mut e, 0.0, 3.0);
        assert!(v <= 1.0 && a <= 1.0 + 1e-6, "{v} {a}");
        assert_eq!(e.saturations(), 0);
        let end = e.state_at(3.0);
        assert_eq!(end[1][0], 0.0);
        assert!(
            end[0][0] > 0.4,
            "it braked past the last point: {}",
            end[0][0]
        );
        assert!(e.done(3.0));
    }

    #[test]
    fn a_replacing_trajectory_is_joined_from_the_current_state_within_limits() {
        let mut e = exec();
        e.accept(
            &traj(&["cu_x"], vec![point(vec![1.0], vec![], 2.0)]),
            0.0,
            None,
        )
        .unwrap();
        run_checked(&mut e, 0.0, 1.0);
        let v_mid = e.state_at(1.0)[1][0];
        assert!((v_mid - 0.75).abs() < 1e-9, "{v_mid}");
        // Reversing at once (back to 0.4 m in 0.1 s): refused, the move goes on.
        let back = traj(
            &["cu_x"],
            vec![point(vec![0.5], vec![], 0.0), point(vec![0.4], vec![], 0.1)],
        );
        let err = e.accept(&back, 1.0, None).unwrap_err();
        assert!(
            matches!(err.kind, RefusalKind::AccelLimit | RefusalKind::SpeedLimit),
            "{err}"
        );
        // Reversing over 2 s: joined from 0.75 m/s, within the limits.
        let slow = traj(&["cu_x"], vec![point(vec![0.4], vec![], 2.0)]);
        e.accept(&slow, 1.0, None).unwrap();
        let (v, a) = run_checked(&mut e, 1.0, 3.5);
        assert!(v <= 1.0 && a <= 1.0 + 1e-6, "{v} {a}");
        assert_eq!(e.saturations(), 0);
        assert!((e.state_at(3.5)[0][0] - 0.4).abs() < 1e-12);
    }

    #[test]
    fn stamps_start_the_points_skip_those_past_and_a_future_start_holds_until_then() {
        let mut e = exec();
        // Started 0.5 s ago: the points at 0 and 0.2 s are skipped, the one at 2 s due in 1.5 s.
        let t = traj(
            &["cu_x"],
            vec![
                point(vec![0.0], vec![], 0.0),
                point(vec![5.0], vec![], 0.2),
                point(vec![0.3], vec![], 2.0),
            ],
        );
        e.accept(&t, 10.0, Some(9.5)).unwrap();
        assert!((e.state_at(11.5)[0][0] - 0.3).abs() < 1e-12);
        assert!(!e.done(11.4) && e.done(11.5));
        // Starting in 1 s: holds until then, then reaches the point 1 s later.
        let mut f = exec();
        f.accept(
            &traj(&["cu_x"], vec![point(vec![0.3], vec![], 1.0)]),
            0.0,
            Some(1.0),
        )
        .unwrap();
        assert_eq!(f.state_at(0.9)[0][0], 0.0);
        assert!((f.state_at(2.0)[0][0] - 0.3).abs() < 1e-12);
    }

    #[test]
    fn the_last_line_saturates_a_track_that_breaks_the_limits_and_counts_it() {
        let mut e = exec();
        // A track no check would pass: 1 m in 1 ms (as if accepted unchecked).
        e.tracks[0] = Track {
            knots: vec![[0.0, 0.0, 0.0, 0.0], [0.001, 1.0, 0.0, 0.0]],
            quintic: false,
        };
        let (v, a) = run_checked(&mut e, 0.0, 4.0);
        assert!(v <= 1.0 + 1e-9 && a <= 1.0 + 1e-6, "{v} {a}");
        assert!(e.saturations() > 100, "{}", e.saturations());
        let end = e.state_at(4.0);
        assert!(
            (end[0][0] - 1.0).abs() <= REJOIN_M && end[1][0].abs() < 1e-3,
            "{:?}",
            end
        );
        assert!(e.done(4.0), "rejoined its track");
        let n = e.saturations();
        run_checked(&mut e, 4.0, 4.1);
        assert_eq!(e.saturations(), n, "on its track again");
    }

    #[test]
    fn a_controlled_stop_decelerates_at_the_limit_and_holds() {
        let mut e = exec();
        let traj = traj(
            &["cu_x"],
            vec![
                point(vec![0.5], vec![0.2], 1.0),
                point(vec![1.0], vec![0.0], 5.0),
            ],
        );
        e.accept(&traj, 0.0, None).unwrap();
        e.controlled_stop(1.0);
        let a_max = e.joints()[0].accel_max_mps2;
        let stop = 0.2 / a_max;
        let mid = e.state_at(1.0 + 0.5 * stop);
        assert!((mid[1][0] - 0.1).abs() < 1e-9 && (mid[2][0] + a_max).abs() < 1e-9);
        let end = e.state_at(1.0 + stop + 0.1);
        assert_eq!(end[1][0], 0.0);
        assert!((end[0][0] - (0.5 + 0.5 * 0.2 * stop)).abs() < 1e-12);
        assert!(e.done(1.0 + stop));
    }
}
