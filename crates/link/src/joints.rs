//! The joints a robot is driven by, per plant kind, and a plan as a joint
//! trajectory.
//!
//! How it works: as in the paper's experiment, where a Cartesian robot
//! emulated the climbing unit and its winch, the CU is a Cartesian stage
//! (`cu_x`, `cu_y`: the winch point, world frame, m) carrying the winches
//! (`mc`: the main cable's length, m; `link`: the CC–SU link of the `double`
//! plant, m; `oc1` … `oc3`: the orienting cables of the `rapier` plant, m).
//! [`joint_set`] gives the names, units, order and limits of a plant kind in
//! one place (limits from the scene: the room's x/y for the stage, the MC's
//! length range, the CU's speed and acceleration, the winch speed);
//! [`joints_of_command`] and [`command_of_joints`] map an
//! [`ActuatorCommand`] onto the joints and back. [`trajectory_from_plan`]
//! samples [`PlanCommands`] at a rate (positions, velocities, accelerations,
//! time from start), which is what the app sends the robot.

use crate::{Duration, Header, JointTrajectory, JointTrajectoryPoint, Time};
use acroboter_inputs::{PlantKind, Scene};
use acroboter_planning::Plan;
use acroboter_plant::{ActuatorCommand, CommandSource, PlanCommands, SimOptions};

/// Most points a trajectory may have (at 100 Hz, about 11 minutes): longer
/// ones are refused by the robot, and [`trajectory_from_plan`] lowers its rate
/// to stay within it.
pub const MAX_TRAJECTORY_POINTS: usize = 65_536;

/// One joint: its name, unit and limits.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSpec {
    /// The joint's name on the wire (`cu_x`, `mc`, …).
    pub name: &'static str,
    /// Its unit (`m`).
    pub unit: &'static str,
    /// Smallest position, m.
    pub min_m: f64,
    /// Largest position, m.
    pub max_m: f64,
    /// Largest speed, m/s.
    pub speed_max_mps: f64,
    /// Largest acceleration (a controlled stop decelerates at it), m/s².
    pub accel_max_mps2: f64,
}

/// The joint names of `kind`, in their order on the wire.
pub fn joint_names(kind: PlantKind) -> &'static [&'static str] {
    match kind {
        PlantKind::Single => &["cu_x", "cu_y", "mc"],
        PlantKind::Double => &["cu_x", "cu_y", "mc", "link"],
        PlantKind::Rapier => &["cu_x", "cu_y", "mc", "oc1", "oc2", "oc3"],
    }
}

/// The joints of `kind` with their limits in `scene`, in wire order. The
/// stage moves within the room's x/y bounds at the CU's speed and
/// acceleration limits; the winches (`mc` within `limits.mc_length_min_m …
/// mc_length_max_m`, `link` and the orienting cables within 0 … the room's
/// diagonal) at the winch speed limit, and, as the scene gives no winch
/// acceleration, at the CU's acceleration limit.
pub fn joint_set(scene: &Scene, kind: PlantKind) -> Vec<JointSpec> {
    let l = &scene.limits;
    let (lo, hi) = scene.room_bounds_m();
    let diag = ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2)).sqrt();
    let stage = |name, min_m, max_m| JointSpec {
        name,
        unit: "m",
        min_m,
        max_m,
        speed_max_mps: l.cu_speed_max_mps,
        accel_max_mps2: l.cu_accel_max_mps2,
    };
    let winch = |name, min_m, max_m| JointSpec {
        name,
        unit: "m",
        min_m,
        max_m,
        speed_max_mps: l.winch_speed_max_mps,
        accel_max_mps2: l.cu_accel_max_mps2,
    };
    joint_names(kind)
        .iter()
        .map(|&n| match n {
            "cu_x" => stage(n, lo[0], hi[0]),
            "cu_y" => stage(n, lo[1], hi[1]),
            "mc" => winch(n, l.mc_length_min_m, l.mc_length_max_m),
            _ => winch(n, 0.0, diag),
        })
        .collect()
}

/// The joints' positions, velocities and accelerations (wire order) that
/// `c` commands on a plant of `kind`.
pub fn joints_of_command(kind: PlantKind, c: &ActuatorCommand) -> [Vec<f64>; 3] {
    let mut out = [Vec::new(), Vec::new(), Vec::new()];
    for (d, v) in out.iter_mut().enumerate() {
        v.extend([
            [c.s[0], c.s_vel[0], c.s_acc[0]][d],
            [c.s[1], c.s_vel[1], c.s_acc[1]][d],
            c.l1[d],
        ]);
        match kind {
            PlantKind::Single => {}
            // A command without a link writes NaN (a joint not commanded).
            PlantKind::Double => v.push(c.l2.map_or(f64::NAN, |l| l[d])),
            PlantKind::Rapier => {
                for k in 0..3 {
                    v.push([c.oc_length_m[k], c.oc_rate_mps[k], 0.0][d]);
                }
            }
        }
    }
    out
}

/// The actuator command at `t_s` for joints `p` (m), `v` (m/s), `a` (m/s²)
/// in wire order on a plant of `kind`. The SU is wanted (for the fan
/// stabiliser) at rest under the winch point at the cables' length, moving
/// with the stage: the robot does not know the plan, only its joints.
pub fn command_of_joints(
    kind: PlantKind,
    t_s: f64,
    p: &[f64],
    v: &[f64],
    a: &[f64],
) -> ActuatorCommand {
    let at = |x: &[f64], i: usize| x.get(i).copied().unwrap_or(0.0);
    let (l2, oc, oc_rate) = match kind {
        PlantKind::Single => (None, [0.0; 3], [0.0; 3]),
        PlantKind::Double => (Some([at(p, 3), at(v, 3), at(a, 3)]), [0.0; 3], [0.0; 3]),
        PlantKind::Rapier => (
            None,
            [at(p, 3), at(p, 4), at(p, 5)],
            [at(v, 3), at(v, 4), at(v, 5)],
        ),
    };
    let hang_m = at(p, 2)
        + if kind == PlantKind::Double {
            at(p, 3)
        } else {
            0.0
        };
    ActuatorCommand {
        t_s,
        s: [at(p, 0), at(p, 1), 0.0],
        s_vel: [at(v, 0), at(v, 1), 0.0],
        s_acc: [at(a, 0), at(a, 1), 0.0],
        l1: [at(p, 2), at(v, 2), at(a, 2)],
        l2,
        oc_length_m: oc,
        oc_rate_mps: oc_rate,
        su_des: [at(p, 0), at(p, 1), -hang_m],
        su_des_vel: [at(v, 0), at(v, 1)],
    }
}

/// `plan` as a joint trajectory for a robot of `kind`: [`PlanCommands`]
/// sampled every `1/rate_hz` s from 0 to the plan's end (the last point at
/// the end exactly, at rest), with positions, velocities, accelerations and
/// time from start; stamp zero (start on arrival), frame `world`. A rate that
/// is not a positive number takes the scene's `planner.rate_hz`; one that would
/// give more than [`MAX_TRAJECTORY_POINTS`] points is lowered to fit.
pub fn trajectory_from_plan(
    scene: &Scene,
    plan: &Plan,
    kind: PlantKind,
    rate_hz: f64,
) -> JointTrajectory {
    let opts = SimOptions::new(scene, kind);
    let cmds = PlanCommands::new(scene, plan, &opts);
    let end_s = plan.path.duration_s().max(0.0);
    let mut rate = if rate_hz.is_finite() && rate_hz > 0.0 {
        rate_hz
    } else {
        scene.planner.rate_hz
    };
    let limit = (MAX_TRAJECTORY_POINTS - 2) as f64;
    if end_s * rate > limit {
        rate = limit / end_s;
    }
    let n = (end_s * rate).ceil() as usize;
    // Sample times, the last at the end; one closer than 1 µs before the end
    // is dropped (the wire's nanoseconds must still increase).
    let times = (0..=n)
        .map(|i| (i as f64 / rate).min(end_s))
        .filter(|&t| t == end_s || end_s - t >= 1e-6);
    let points = times
        .map(|t| {
            let [positions, velocities, accelerations] = joints_of_command(kind, &cmds.at(t));
            JointTrajectoryPoint {
                positions,
                velocities,
                accelerations,
                effort: Vec::new(),
                time_from_start: Duration::from_s(t),
            }
        })
        .collect();
    JointTrajectory {
        header: Header {
            stamp: Time::default(),
            frame_id: "world".into(),
        },
        joint_names: joint_names(kind).iter().map(|s| s.to_string()).collect(),
        points,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_has_its_joints_in_order_with_limits() {
        let scene = Scene::prototype();
        for kind in PlantKind::ALL {
            let set = joint_set(&scene, *kind);
            let names: Vec<_> = set.iter().map(|j| j.name).collect();
            assert_eq!(names, joint_names(*kind));
            for j in &set {
                assert!(j.min_m < j.max_m, "{}", j.name);
                assert!(j.speed_max_mps > 0.0 && j.accel_max_mps2 > 0.0);
                assert_eq!(j.unit, "m");
            }
        }
        assert_eq!(
            joint_names(PlantKind::Double),
            ["cu_x", "cu_y", "mc", "link"]
        );
    }

    #[test]
    fn a_plan_becomes_points_in_strict_time_order_ending_at_rest() {
        let scene = Scene::prototype();
        let path = acroboter_inputs::MovePath::from_waypoint_list("0.6,0.6,-0.9;1.2,0.9,-1.0")
            .expect("waypoints");
        let opts = acroboter_planning::PlanOptions::new(acroboter_inputs::Model::Double);
        let plan = acroboter_planning::plan(&scene, &path, &opts).expect("plans");
        for rate in [100.0, 333.3, f64::NAN, 1e9] {
            let traj = trajectory_from_plan(&scene, &plan, PlantKind::Double, rate);
            assert!(traj.points.len() <= MAX_TRAJECTORY_POINTS);
            let times: Vec<_> = traj.points.iter().map(|p| p.time_from_start).collect();
            assert!(
                times.windows(2).all(|w| w[1].as_s() > w[0].as_s()),
                "{rate}"
            );
            let last = traj.points.last().expect("points");
            assert!((last.time_from_start.as_s() - plan.path.duration_s()).abs() < 1e-9);
            assert!(last.velocities.iter().all(|v| *v == 0.0));
            assert!(traj.header.stamp.is_zero());
        }
    }

    #[test]
    fn commands_and_joints_map_both_ways() {
        for kind in PlantKind::ALL {
            let n = joint_names(*kind).len();
            let p: Vec<f64> = (0..n).map(|i| 0.5 + i as f64).collect();
            let v: Vec<f64> = (0..n).map(|i| 0.1 * i as f64).collect();
            let a: Vec<f64> = vec![0.0; n];
            let c = command_of_joints(*kind, 1.0, &p, &v, &a);
            let [p2, v2, _] = joints_of_command(*kind, &c);
            assert_eq!(p, p2);
            assert_eq!(v, v2);
        }
    }
}
