//! The robot's trajectory executor: joint trajectories carried out on the
//! robot's clock, as the plant's [`CommandSource`].
//!
//! How it works: each joint has a [`Track`], knots (time on the robot clock,
//! position, velocity, acceleration) joined by quintic Hermite polynomials
//! (cubic where the trajectory gave no accelerations; velocities missing are
//! taken as zero), holding at rest after its last knot. A trajectory is first
//! checked ([`TrajectoryExecutor::accept`]: points in strictly increasing time
//! order, every number finite, names known and not repeated, lengths
//! consistent, at most [`MAX_TRAJECTORY_POINTS`] points: otherwise rejected
//! with the reason), its positions, velocities and accelerations clamped to
//! the joints' limits (each clamp counted), then spliced in as ros2_control's joint_trajectory_controller
//! does: from its start (`header.stamp`, zero meaning now; a start in the past
//! is taken as now) each named joint's track becomes a knot where the old
//! track was then, followed by the new points (a point at the start itself
//! replaces that knot, as given: the sender starts a trajectory where the
//! robot is); one whose points all lie before now is rejected. Joints the trajectory does not name keep their
//! current command: the track they are on. A controlled stop
//! ([`TrajectoryExecutor::controlled_stop`]) replaces every track by one that
//! decelerates from the commanded state at the joint's acceleration limit to
//! rest and holds there. What the plant is told ([`CommandSource::at`]) is the
//! tracks evaluated, positions kept within the limits.

use crate::inputs::PlantKind;
use crate::link::{command_of_joints, JointSpec, JointTrajectory, MAX_TRAJECTORY_POINTS};
use crate::plant::{ActuatorCommand, CommandSource};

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

/// Carries out joint trajectories on the robot's clock (see the module notes).
#[derive(Clone, Debug)]
pub struct TrajectoryExecutor {
    kind: PlantKind,
    joints: Vec<JointSpec>,
    tracks: Vec<Track>,
    clamps: u64,
}

impl TrajectoryExecutor {
    /// An executor for the `joints` of a plant of `kind`, holding at
    /// `positions` (wire order; missing ones at 0), each clamped to its limits.
    pub fn new(kind: PlantKind, joints: Vec<JointSpec>, positions: &[f64]) -> TrajectoryExecutor {
        let tracks = joints
            .iter()
            .enumerate()
            .map(|(i, j)| {
                let p = positions.get(i).copied().filter(|p| p.is_finite());
                Track::hold(p.unwrap_or(0.0).clamp(j.min_m, j.max_m))
            })
            .collect();
        TrajectoryExecutor {
            kind,
            joints,
            tracks,
            clamps: 0,
        }
    }

    /// The joints, wire order.
    pub fn joints(&self) -> &[JointSpec] {
        &self.joints
    }

    /// How many trajectory values (positions, velocities, accelerations) were
    /// clamped to the joints' limits since the start.
    pub fn clamps(&self) -> u64 {
        self.clamps
    }

    /// The commanded positions, velocities and accelerations at `t_s`, wire order.
    pub fn state_at(&self, t_s: f64) -> [Vec<f64>; 3] {
        let mut out = [Vec::new(), Vec::new(), Vec::new()];
        for (tr, j) in self.tracks.iter().zip(&self.joints) {
            let [p, v, a] = tr.eval(t_s);
            out[0].push(p.clamp(j.min_m, j.max_m));
            out[1].push(v);
            out[2].push(a);
        }
        out
    }

    /// Whether every track has ended by `t_s` (the robot holds at rest).
    pub fn done(&self, t_s: f64) -> bool {
        self.tracks.iter().all(|tr| t_s >= tr.end_s())
    }

    /// The trajectory checked: the indices of its joints in the set, or why not.
    fn check(&self, traj: &JointTrajectory) -> Result<Vec<usize>, String> {
        let names = &traj.joint_names;
        if names.is_empty() {
            return Err("no joint names".into());
        }
        if traj.points.is_empty() {
            return Err("no points".into());
        }
        if traj.points.len() > MAX_TRAJECTORY_POINTS {
            return Err(format!(
                "{} points: at most {MAX_TRAJECTORY_POINTS}",
                traj.points.len()
            ));
        }
        let mut idx = Vec::with_capacity(names.len());
        for n in names {
            let Some(i) = self.joints.iter().position(|j| j.name == n.as_str()) else {
                let known: Vec<_> = self.joints.iter().map(|j| j.name).collect();
                return Err(format!("unknown joint `{n}` (known: {})", known.join(", ")));
            };
            if idx.contains(&i) {
                return Err(format!("joint `{n}` named twice"));
            }
            idx.push(i);
        }
        let m = names.len();
        let first = &traj.points[0];
        let has_vel = !first.velocities.is_empty();
        let has_acc = !first.accelerations.is_empty();
        if has_acc && !has_vel {
            return Err("accelerations without velocities".into());
        }
        let mut prev = f64::NEG_INFINITY;
        for (k, p) in traj.points.iter().enumerate() {
            let at = format!("point {}", k + 1);
            let want = |len: usize, what: &str, given: bool| -> Result<(), String> {
                match (given, len) {
                    (true, l) if l == m => Ok(()),
                    (false, 0) => Ok(()),
                    _ => Err(format!(
                        "{at}: {len} {what} for {m} joints{}",
                        if given {
                            ""
                        } else {
                            " (the first point gave none)"
                        }
                    )),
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
                return Err(format!("{at}: {bad} is not a finite number"));
            }
            if p.time_from_start.nanosec > 999_999_999 || p.time_from_start.sec < 0 {
                return Err(format!("{at}: time_from_start is not a valid duration"));
            }
            let t = p.time_from_start.as_s();
            if t <= prev {
                return Err(format!(
                    "{at}: time_from_start {t} s is not after the previous point's {prev} s"
                ));
            }
            prev = t;
        }
        if traj.header.stamp.nanosec > 999_999_999 {
            return Err("header.stamp is not a valid time".into());
        }
        Ok(idx)
    }

    /// Take `traj` at `now_s` on the robot clock: checked, clamped and spliced
    /// in (see the module notes); `Err` with the reason when it is rejected
    /// (nothing changes then).
    pub fn accept(&mut self, traj: &JointTrajectory, now_s: f64) -> Result<(), String> {
        let idx = self.check(traj)?;
        let stamp = traj.header.stamp;
        let start_s = if stamp.is_zero() { now_s } else { stamp.as_s() };
        let splice_s = start_s.max(now_s);
        let last_s = traj
            .points
            .last()
            .map_or(f64::NEG_INFINITY, |p| start_s + p.time_from_start.as_s());
        if last_s < splice_s {
            return Err(format!(
                "every point is in the past (the last at {last_s:.3} s, now {splice_s:.3} s)"
            ));
        }
        let has_vel = !traj.points[0].velocities.is_empty();
        let has_acc = !traj.points[0].accelerations.is_empty();
        for (c, &i) in idx.iter().enumerate() {
            let j = &self.joints[i];
            let [p0, v0, a0] = self.tracks[i].eval(splice_s);
            let mut knots = Vec::with_capacity(traj.points.len() + 1);
            knots.push([splice_s, p0, v0, a0]);
            for p in &traj.points {
                let t = start_s + p.time_from_start.as_s();
                if t < splice_s {
                    continue;
                }
                let mut clamp = |raw: f64, lo: f64, hi: f64| {
                    let x = raw.clamp(lo, hi);
                    if x != raw {
                        self.clamps += 1;
                    }
                    x
                };
                let (v_max, a_max) = (j.speed_max_mps.abs(), j.accel_max_mps2.abs());
                let pos = clamp(p.positions[c], j.min_m, j.max_m);
                let vel = if has_vel {
                    clamp(p.velocities[c], -v_max, v_max)
                } else {
                    0.0
                };
                let acc = if has_acc {
                    clamp(p.accelerations[c], -a_max, a_max)
                } else {
                    0.0
                };
                let knot = [t, pos, vel, acc];
                match knots.last_mut() {
                    Some(last) if last[0] >= t => *last = knot,
                    _ => knots.push(knot),
                }
            }
            self.tracks[i] = Track {
                knots,
                quintic: has_acc,
            };
        }
        Ok(())
    }

    /// A controlled stop from `now_s`: each joint decelerates from its
    /// commanded position and velocity to rest at constant deceleration and
    /// holds there. The winches stop at their own limits (`|v| / a_max` s);
    /// the stage (`cu_x`, `cu_y`) as one, along its velocity, its speed falling
    /// at the CU's limit (both axes at rest `|v_xy| / a_max` s later).
    pub fn controlled_stop(&mut self, now_s: f64) {
        let states: Vec<[f64; 3]> = self.tracks.iter().map(|tr| tr.eval(now_s)).collect();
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
    fn a_partial_trajectory_moves_its_joints_only_and_holds_at_the_end() {
        let mut e = exec();
        let traj = JointTrajectory {
            joint_names: vec!["cu_y".into()],
            points: vec![point(vec![0.3], vec![0.0], 2.0)],
            ..Default::default()
        };
        e.accept(&traj, 1.0).unwrap();
        let mid = e.state_at(2.0);
        assert_eq!([mid[0][0], mid[0][2]], [0.0, 0.9]);
        assert!((mid[0][1] - 0.15).abs() < 1e-12);
        assert!(!e.done(2.5) && e.done(3.0));
        assert_eq!(e.state_at(9.0)[0], vec![0.0, 0.3, 0.9]);
    }

    #[test]
    fn bad_trajectories_are_rejected_with_a_reason() {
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
            let traj = JointTrajectory {
                joint_names: names.iter().map(|s| s.to_string()).collect(),
                points,
                ..Default::default()
            };
            let err = e.accept(&traj, 0.0).unwrap_err();
            assert!(err.contains(why), "{err} (wanted {why})");
        }
        assert_eq!(e.state_at(5.0)[0], vec![0.0, 0.0, 0.9]);
        let mut past = JointTrajectory {
            joint_names: vec!["mc".into()],
            points: vec![point(vec![1.0], vec![], 1.0)],
            ..Default::default()
        };
        past.header.stamp = crate::link::Time::from_s(2.0);
        let err = e.accept(&past, 5.0).unwrap_err();
        assert!(err.contains("in the past"), "{err}");
    }

    #[test]
    fn positions_beyond_the_limits_are_clamped_and_counted() {
        let mut e = exec();
        let traj = JointTrajectory {
            joint_names: vec!["mc".into()],
            points: vec![point(vec![1e308], vec![], 1.0)],
            ..Default::default()
        };
        e.accept(&traj, 0.0).unwrap();
        assert_eq!(e.clamps(), 1);
        let max = e.joints()[2].max_m;
        assert_eq!(e.state_at(2.0)[0][2], max);
    }

    #[test]
    fn a_controlled_stop_decelerates_at_the_limit_and_holds() {
        let mut e = exec();
        let traj = JointTrajectory {
            joint_names: vec!["cu_x".into()],
            points: vec![
                point(vec![0.5], vec![0.2], 1.0),
                point(vec![1.0], vec![0.0], 5.0),
            ],
            ..Default::default()
        };
        e.accept(&traj, 0.0).unwrap();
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
