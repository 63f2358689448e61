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

use crate::{command_of_joints, JointSpec, JointTrajectory, MAX_TRAJECTORY_POINTS};
use acroboter_inputs::PlantKind;
use acroboter_plant::{ActuatorCommand, CommandSource};

/// How far a point due at the splice may lie from the commanded position
/// (it stands for the current state), m.
pub const START_TOLERANCE_M: f64 = 1e-3;

/// Relative slack on every limit (rounding only).
const LIMIT_SLACK: f64 = 1e-9;

mod motion;

use motion::*;
pub use motion::{Refusal, RefusalKind};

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
    /// The largest trajectory an executor takes: four periods of a slow wave
    /// over [`MAX_TRAJECTORY_POINTS`] points at 100 Hz on `cu_x`, `cu_y` and
    /// `mc`, near no limit of the prototype scene's single plant, ending at
    /// rest. What the executor's check is measured on (`cargo bench --bench
    /// link -- executor_check`).
    pub fn largest_wave() -> JointTrajectory {
        let n = MAX_TRAJECTORY_POINTS;
        let omega = 8.0 * std::f64::consts::PI / (n as f64 * 0.01);
        let mut points: Vec<crate::JointTrajectoryPoint> = (1..=n)
            .map(|k| {
                let t = k as f64 * 0.01;
                let w = 0.2 * (1.0 - (omega * t).cos());
                let v = 0.2 * omega * (omega * t).sin();
                crate::JointTrajectoryPoint {
                    positions: vec![w, w, 0.9 + 0.5 * w],
                    velocities: vec![v, v, 0.5 * v],
                    time_from_start: crate::Duration::from_s(t),
                    ..Default::default()
                }
            })
            .collect();
        if let Some(last) = points.last_mut() {
            last.velocities = vec![0.0; 3];
        }
        JointTrajectory {
            joint_names: ["cu_x", "cu_y", "mc"].map(String::from).to_vec(),
            points,
            ..Default::default()
        }
    }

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
mod tests;
