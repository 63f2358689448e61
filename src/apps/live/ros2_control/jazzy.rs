//! The Jazzy joint_trajectory_controller's checks of an arriving
//! trajectory, made here before a trajectory is sent (see the parent's notes).

use super::Ros2ControlMap;
use crate::link::JointTrajectory;

impl Ros2ControlMap {
    /// `traj` (the plant's joint names) as the controller takes it: names
    /// mapped, efforts dropped (the controller refuses them), checked as
    /// [`Ros2ControlMap::validate`] does at `now_ns` (ns since the Unix epoch).
    pub fn to_controller(
        &self,
        traj: &JointTrajectory,
        now_ns: i64,
    ) -> Result<JointTrajectory, String> {
        let mut out = traj.clone();
        out.joint_names = traj
            .joint_names
            .iter()
            .map(|n| {
                self.by_joint(n)
                    .map(|j| j.name.clone())
                    .ok_or_else(|| format!("joint `{n}` is not in the mapping"))
            })
            .collect::<Result<_, _>>()?;
        for p in &mut out.points {
            p.effort.clear();
        }
        self.validate(&out, now_ns)?;
        Ok(out)
    }

    /// Whether the Jazzy joint_trajectory_controller (default parameters:
    /// no partial goals, no integration, a zero final velocity) accepts
    /// `traj` (the controller's joint names) arriving at `now_ns`, with its
    /// reason when not; also every number finite and within the joints'
    /// position limits, which the controller does not check.
    pub fn validate(&self, traj: &JointTrajectory, now_ns: i64) -> Result<(), String> {
        let dof = self.joints.len();
        if traj.joint_names.len() != dof {
            return Err(format!(
                "joints on the trajectory ({}) don't match the controller's joints ({dof})",
                traj.joint_names.len()
            ));
        }
        let stamp_ns =
            traj.header.stamp.sec as i64 * 1_000_000_000 + traj.header.stamp.nanosec as i64;
        if stamp_ns != 0 {
            let end_ns = stamp_ns
                + traj
                    .points
                    .last()
                    .map_or(0, |p| (p.time_from_start.as_s() * 1e9).round() as i64);
            if end_ns < now_ns {
                return Err(format!(
                    "a trajectory with a non-zero start time ({:.3} s) that ends in the past ({:.3} s before now)",
                    stamp_ns as f64 * 1e-9,
                    (now_ns - end_ns) as f64 * 1e-9
                ));
            }
        }
        for (i, n) in traj.joint_names.iter().enumerate() {
            let Some(j) = self.joints.iter().find(|j| &j.name == n) else {
                return Err(format!("joint `{n}` doesn't match the controller's joints"));
            };
            if traj.joint_names[..i].contains(n) {
                return Err(format!("joint `{n}` appears twice"));
            }
            let _ = j;
        }
        if traj.points.is_empty() {
            return Err("empty trajectory".into());
        }
        if let Some(last) = traj.points.last() {
            for (i, v) in last.velocities.iter().enumerate() {
                if v.abs() > f32::EPSILON as f64 {
                    return Err(format!(
                        "the velocity of joint `{}` at the last point is not zero: {v} m/s",
                        traj.joint_names.get(i).map_or("?", |s| s.as_str())
                    ));
                }
            }
        }
        let mut previous_s = None;
        for (k, p) in traj.points.iter().enumerate() {
            let t = p.time_from_start.as_s();
            if let Some(prev) = previous_s {
                if t <= prev {
                    return Err(format!(
                        "the times of points {} and {k} are not strictly increasing ({prev} s, {t} s)",
                        k - 1
                    ));
                }
            }
            previous_s = Some(t);
            for (field, v, may_be_empty) in [
                ("positions", &p.positions, false),
                ("velocities", &p.velocities, true),
                ("accelerations", &p.accelerations, true),
            ] {
                if !(v.len() == dof || (may_be_empty && v.is_empty())) {
                    return Err(format!(
                        "joint_names has {dof} joints and point {k}'s {field} has {}",
                        v.len()
                    ));
                }
                if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                    return Err(format!("point {k}'s {field} has {x}"));
                }
            }
            if !p.effort.is_empty() {
                return Err("trajectories with efforts are not supported".into());
            }
            for (i, x) in p.positions.iter().enumerate() {
                let j = self
                    .joints
                    .iter()
                    .find(|j| j.name == traj.joint_names[i])
                    .ok_or("a joint is not mapped")?;
                if *x < j.min_m - 1e-9 || *x > j.max_m + 1e-9 {
                    return Err(format!(
                        "joint `{}` at point {k} is at {x:.4} m, outside {} … {} m",
                        j.name, j.min_m, j.max_m
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::link::{Duration, Header, JointTrajectoryPoint, Time};

    fn map() -> Ros2ControlMap {
        let text = include_str!("../../../../assets/ros2_control/cartesian_stage.ron");
        Ros2ControlMap::from_ron_str(text, "cartesian_stage.ron").unwrap_or_else(|e| panic!("{e}"))
    }

    fn traj(points: &[(f64, [f64; 3], [f64; 3])]) -> JointTrajectory {
        JointTrajectory {
            header: Header::default(),
            joint_names: ["stage_x_joint", "stage_y_joint", "winch_joint"]
                .map(String::from)
                .to_vec(),
            points: points
                .iter()
                .map(|(t, p, v)| JointTrajectoryPoint {
                    positions: p.to_vec(),
                    velocities: v.to_vec(),
                    accelerations: Vec::new(),
                    effort: Vec::new(),
                    time_from_start: Duration::from_s(*t),
                })
                .collect(),
        }
    }

    #[test]
    fn the_checks_follow_the_jazzy_controller() {
        let m = map();
        let ok = traj(&[
            (0.5, [1.0, 1.0, 1.0], [0.1, 0.0, 0.0]),
            (1.0, [1.1, 1.0, 1.0], [0.0; 3]),
        ]);
        assert_eq!(m.validate(&ok, 0), Ok(()));
        let mut t = ok.clone();
        t.points.clear();
        assert!(m.validate(&t, 0).unwrap_err().contains("empty"));
        let mut t = ok.clone();
        t.points[1].velocities[0] = 1.0;
        assert!(m.validate(&t, 0).unwrap_err().contains("not zero"));
        let mut t = ok.clone();
        t.points[1].time_from_start = Duration::from_s(0.5);
        assert!(m
            .validate(&t, 0)
            .unwrap_err()
            .contains("strictly increasing"));
        let mut t = ok.clone();
        t.joint_names.pop();
        assert!(m.validate(&t, 0).unwrap_err().contains("don't match"));
        let mut t = ok.clone();
        t.joint_names[2] = "other".into();
        assert!(m.validate(&t, 0).unwrap_err().contains("`other`"));
        let mut t = ok.clone();
        t.points[0].effort = vec![0.0; 3];
        assert!(m.validate(&t, 0).unwrap_err().contains("efforts"));
        let now_ns = 1_800_000_000_000_000_000i64;
        let mut t = ok.clone();
        t.header.stamp = Time::from_ns((now_ns - 2_000_000_000) as u64);
        assert!(m
            .validate(&t, now_ns)
            .unwrap_err()
            .contains("ends in the past"));
        t.header.stamp = Time::from_ns((now_ns - 500_000_000) as u64);
        assert_eq!(m.validate(&t, now_ns), Ok(()));
    }
}
