//! A live session recorded as a log: what the operator sent and what the
//! robot measured, side by side, on one clock: ROS time.
//!
//! How it works: [`LiveLog`] gives every message the log time
//! [`LiveLog::now_ns`], ROS time (the system clock, ns since the Unix
//! epoch, as a ROS 2 node's `now()` without `use_sim_time`) when it is
//! logged, never earlier than the message before it (a clock stepped back
//! holds the log time until it catches up). The messages the log makes
//! itself (`/tf`, `/tensions`, `/planned/*`, `/events`, `/scene`) are
//! stamped with that time too; the robot's own messages are logged as the
//! robot sent them, stamps included. A metadata record written at the
//! start ([`LIVE_METADATA_NAME`]: the version, the start, what the caller
//! adds with [`LiveLog::metadata`]) keeps what is known of the session in a
//! log cut short; [`LiveLog::finish`] writes the final one. Each
//! robot message is logged as it is taken off the link: `joint_states` on
//! `/measured/joint_states` with the cable tensions on `/tensions` and the
//! winch point on `/tf`; `su_pose` on `/measured/su_pose` and `/tf`; the
//! robot's `diagnostics` and `events`. Each trajectory sent is logged on
//! `/sent/joint_trajectory` at its send time; from then on, each measured
//! message is paired with the trajectory at the same time since it was sent
//! (`/planned/joint_states`, positions linear between points, the last held
//! after the end) and, when the sender gave the plan's SU path, with the
//! SU's planned position (`/planned/su_pose` and the frame `su_planned`), so PlotJuggler and the
//! viewer's replay put measured against planned at the same instants. The
//! operator's actions (enable held and released, stop, reset, a move sent
//! or refused) go on `/events` with the robot's own events (name `robot`).

use super::messages::{LogEntry, LogLevel, TfMessage, Transform, TransformStamped, Vector3};
use super::topics::*;
use super::{scene_markers, LogError, LogWriter};
use acroboter_inputs::Scene;
use acroboter_link::{
    unix_now_ns, DiagnosticArray, Header, JointState, JointTrajectory, Point, Pose, PoseStamped,
    Quaternion, Time,
};
use acroboter_planning::Path;
use std::collections::BTreeMap;
use std::io::{Seek, Write};

/// The metadata record's name in a live log.
pub const LIVE_METADATA_NAME: &str = "acroboter_live";

/// A live log's clock, in its metadata.
pub const LIVE_CLOCK: &str = "ROS time: system clock, ns since the Unix epoch";

/// A trajectory being carried out, as sent.
struct Running {
    sent_ns: u64,
    traj: JointTrajectory,
    su_path: Option<Path>,
}

/// A live session being logged (see the module notes).
pub struct LiveLog<W: Write + Seek> {
    out: LogWriter<W>,
    start_unix_ns: u64,
    last_ns: u64,
    running: Option<Running>,
    start_metadata: BTreeMap<String, String>,
    /// Measured messages logged (`joint_states` and `su_pose`).
    pub measured: u64,
    /// Trajectories logged as sent.
    pub sent: u64,
}

/// The level of a robot event from its words (a fault is an error; a
/// refusal, a stop or a watchdog trip a warning).
pub fn robot_event_level(text: &str) -> LogLevel {
    let t = text.to_ascii_lowercase();
    if t.contains("fault") {
        LogLevel::Error
    } else if ["refused", "stop", "watchdog", "trip", "clamp"]
        .iter()
        .any(|w| t.contains(w))
    {
        LogLevel::Warn
    } else {
        LogLevel::Info
    }
}

/// The position of `traj` at `t_s` after its start: linear between points,
/// the first before it and the last after its end.
pub fn trajectory_positions_at(traj: &JointTrajectory, t_s: f64) -> Option<Vec<f64>> {
    let pts = &traj.points;
    let k = pts.partition_point(|p| p.time_from_start.as_s() <= t_s);
    let a = pts.get(k.saturating_sub(1))?;
    let b = pts.get(k).unwrap_or(a);
    let (ta, tb) = (a.time_from_start.as_s(), b.time_from_start.as_s());
    let w = if tb > ta {
        ((t_s - ta) / (tb - ta)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    Some(
        a.positions
            .iter()
            .zip(&b.positions)
            .map(|(p, q)| p * (1.0 - w) + q * w)
            .collect(),
    )
}

/// A log's file name for a session started at `unix_s` (UTC):
/// `PREFIX-YYYYMMDD-HHMMSSZ.mcap`.
pub fn dated_log_name(prefix: &str, unix_s: i64) -> String {
    let days = unix_s.div_euclid(86_400);
    let secs = unix_s.rem_euclid(86_400);
    // Days since 1970-01-01 to the civil date (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{prefix}-{year:04}{month:02}{day:02}-{:02}{:02}{:02}Z.mcap",
        secs / 3600,
        secs / 60 % 60,
        secs % 60
    )
}

impl<W: Write + Seek> LiveLog<W> {
    /// A live log into `w`, from now: the start's metadata record, then the
    /// scene's markers, if known.
    pub fn new(w: W, scene: Option<&Scene>) -> Result<LiveLog<W>, LogError> {
        let start_unix_ns = unix_now_ns().max(0) as u64;
        let mut start_metadata = BTreeMap::new();
        start_metadata.insert("version".into(), env!("CARGO_PKG_VERSION").into());
        start_metadata.insert("kind".into(), "live".into());
        start_metadata.insert("start_unix_ns".into(), start_unix_ns.to_string());
        start_metadata.insert("clock".into(), LIVE_CLOCK.into());
        start_metadata.insert(
            "verdict".into(),
            "unfinished (the session did not close its log)".into(),
        );
        if let Some(scene) = scene {
            start_metadata.insert("scene".into(), scene.name.clone());
            start_metadata.insert("scene_sha256".into(), super::scene_sha256(scene));
        }
        let mut log = LiveLog {
            out: LogWriter::new(w)?,
            start_unix_ns,
            last_ns: 0,
            running: None,
            start_metadata: start_metadata.clone(),
            measured: 0,
            sent: 0,
        };
        log.out.metadata(LIVE_METADATA_NAME, start_metadata)?;
        if let Some(scene) = scene {
            let t = log.now_ns();
            log.out.write(&SCENE, t, &scene_markers(scene, t))?;
        }
        Ok(log)
    }

    /// Write another start record [`LIVE_METADATA_NAME`]: what [`LiveLog::new`]
    /// wrote with `values` added (the hashes of the scene and the program),
    /// so that a log cut short keeps them; they are in the final record too.
    pub fn metadata(&mut self, values: BTreeMap<String, String>) -> Result<(), LogError> {
        self.start_metadata.extend(values);
        self.out
            .metadata(LIVE_METADATA_NAME, self.start_metadata.clone())
    }

    /// The log's clock now: ROS time, ns since the Unix epoch (see the
    /// module notes).
    pub fn now_ns(&mut self) -> u64 {
        let t = unix_now_ns().max(0) as u64;
        self.last_ns = self.last_ns.max(t);
        self.last_ns
    }

    /// Messages written so far.
    pub fn messages(&self) -> u64 {
        self.out.messages()
    }

    fn header(t_ns: u64) -> Header {
        Header {
            stamp: Time::from_ns(t_ns),
            frame_id: "world".into(),
        }
    }

    fn tf(
        &mut self,
        t_ns: u64,
        child: &str,
        at_m: [f64; 3],
        q: Quaternion,
    ) -> Result<(), LogError> {
        let msg = TfMessage {
            transforms: vec![TransformStamped {
                header: Self::header(t_ns),
                child_frame_id: child.into(),
                transform: Transform {
                    translation: Vector3 {
                        x: at_m[0],
                        y: at_m[1],
                        z: at_m[2],
                    },
                    rotation: q,
                },
            }],
        };
        self.out.write(&TF, t_ns, &msg)
    }

    /// The time since the running trajectory was sent, s.
    fn since_sent_s(&self, t_ns: u64) -> Option<f64> {
        let r = self.running.as_ref()?;
        Some(t_ns.saturating_sub(r.sent_ns) as f64 * 1e-9)
    }

    /// Log a `joint_states` from the robot (and the plan at the same time).
    pub fn joint_states(&mut self, js: &JointState) -> Result<(), LogError> {
        let t = self.now_ns();
        self.measured += 1;
        self.out.write(&MEASURED_JOINT_STATES, t, js)?;
        let at = |n: &str| js.name.iter().position(|x| x == n);
        let tensions: Vec<(String, f64)> = ["mc", "link"]
            .iter()
            .filter_map(|n| Some((n.to_string(), *js.effort.get(at(n)?)?)))
            .collect();
        if !tensions.is_empty() {
            let (name, effort) = tensions.into_iter().unzip();
            let msg = JointState {
                header: Self::header(t),
                name,
                effort,
                ..JointState::default()
            };
            self.out.write(&TENSIONS, t, &msg)?;
        }
        if let (Some(x), Some(y)) = (at("cu_x"), at("cu_y")) {
            if let (Some(&x), Some(&y)) = (js.position.get(x), js.position.get(y)) {
                self.tf(t, "cu", [x, y, 0.0], Quaternion::default())?;
            }
        }
        if let Some(since_s) = self.since_sent_s(t) {
            let r = self
                .running
                .as_ref()
                .ok_or(LogError::Write("no plan".into()))?;
            if let Some(position) = trajectory_positions_at(&r.traj, since_s) {
                let msg = JointState {
                    header: Self::header(t),
                    name: r.traj.joint_names.clone(),
                    position,
                    ..JointState::default()
                };
                self.out.write(&PLANNED_JOINT_STATES, t, &msg)?;
            }
        }
        Ok(())
    }

    /// Log a `su_pose` from the robot (and the plan's SU at the same time).
    pub fn su_pose(&mut self, p: &PoseStamped) -> Result<(), LogError> {
        let t = self.now_ns();
        self.measured += 1;
        self.out.write(&MEASURED_SU_POSE, t, p)?;
        let q = p.pose.position;
        self.tf(t, "su", [q.x, q.y, q.z], p.pose.orientation)?;
        let planned = self.since_sent_s(t).and_then(|since_s| {
            let path = self.running.as_ref()?.su_path.as_ref()?;
            let d = path.eval_upto(since_s, 0);
            Some([d[0][0], d[1][0], d[2][0]])
        });
        if let Some(at) = planned {
            let msg = PoseStamped {
                header: Self::header(t),
                pose: Pose {
                    position: Point {
                        x: at[0],
                        y: at[1],
                        z: at[2],
                    },
                    orientation: Quaternion::default(),
                },
            };
            self.out.write(&PLANNED_SU_POSE, t, &msg)?;
            self.tf(t, "su_planned", at, Quaternion::default())?;
        }
        Ok(())
    }

    /// Log the robot's `diagnostics`.
    pub fn diagnostics(&mut self, d: &DiagnosticArray) -> Result<(), LogError> {
        let t = self.now_ns();
        self.out.write(&DIAGNOSTICS, t, d)
    }

    /// Log an event: `name` is `robot` for the robot's own, `operator` for
    /// what the operator did.
    pub fn event(&mut self, level: LogLevel, name: &str, msg: String) -> Result<(), LogError> {
        let t = self.now_ns();
        let e = LogEntry {
            stamp: Time::from_ns(t),
            level: level as u8,
            name: name.into(),
            msg,
            ..LogEntry::default()
        };
        self.out.write(&EVENTS, t, &e)
    }

    /// Log one of the robot's `events`.
    pub fn robot_event(&mut self, text: &str) -> Result<(), LogError> {
        self.event(robot_event_level(text), "robot", text.to_string())
    }

    /// Log `traj` as sent now (with the plan's SU path, if the sender has
    /// it); the planned channels follow it from now on.
    pub fn sent(&mut self, traj: &JointTrajectory, su_path: Option<&Path>) -> Result<(), LogError> {
        let t = self.now_ns();
        self.sent += 1;
        self.out.write(&SENT_TRAJECTORY, t, traj)?;
        let end_s = traj.points.last().map_or(0.0, |p| p.time_from_start.as_s());
        self.event(
            LogLevel::Info,
            "operator",
            format!(
                "trajectory {} sent: {} points over {end_s:.3} s ({})",
                self.sent,
                traj.points.len(),
                traj.joint_names.join(", ")
            ),
        )?;
        self.running = Some(Running {
            sent_ns: t,
            traj: traj.clone(),
            su_path: su_path.cloned(),
        });
        Ok(())
    }

    /// Write the final metadata record [`LIVE_METADATA_NAME`]: the start's,
    /// `metadata`, the counts; and close the log.
    pub fn finish(mut self, metadata: BTreeMap<String, String>) -> Result<W, LogError> {
        let mut metadata = std::mem::take(&mut self.start_metadata)
            .into_iter()
            .filter(|(k, _)| k != "verdict")
            .chain(metadata)
            .collect::<BTreeMap<_, _>>();
        metadata.insert("start_unix_ns".into(), self.start_unix_ns.to_string());
        metadata.insert("measured_messages".into(), self.measured.to_string());
        metadata.insert("trajectories_sent".into(), self.sent.to_string());
        self.out.metadata(LIVE_METADATA_NAME, metadata)?;
        self.out.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dated_names_are_the_utc_date_and_time() {
        assert_eq!(dated_log_name("live", 0), "live-19700101-000000Z.mcap");
        // 1 797 644 901 s after the epoch is 01:48:21 UTC on 19 December 2026.
        assert_eq!(
            dated_log_name("live", 1_797_644_901),
            "live-20261219-014821Z.mcap"
        );
        // A leap day and the last second of a century's leap year.
        assert_eq!(dated_log_name("x", 951_782_400), "x-20000229-000000Z.mcap");
        assert_eq!(dated_log_name("x", 978_307_199), "x-20001231-235959Z.mcap");
        assert_eq!(dated_log_name("x", -1), "x-19691231-235959Z.mcap");
    }

    #[test]
    fn the_plan_at_a_time_is_linear_between_points_and_held_at_the_ends() {
        use acroboter_link::{Duration, JointTrajectoryPoint};
        let point = |t_s: f64, x: f64| JointTrajectoryPoint {
            positions: vec![x, -x],
            time_from_start: Duration::from_s(t_s),
            ..JointTrajectoryPoint::default()
        };
        let traj = JointTrajectory {
            joint_names: vec!["a".into(), "b".into()],
            points: vec![point(0.0, 1.0), point(0.5, 2.0), point(1.5, 4.0)],
            ..JointTrajectory::default()
        };
        for (t, want) in [
            (-1.0, 1.0),
            (0.0, 1.0),
            (0.25, 1.5),
            (0.5, 2.0),
            (1.0, 3.0),
            (1.5, 4.0),
            (9.0, 4.0),
        ] {
            let got = trajectory_positions_at(&traj, t).unwrap();
            assert!(
                (got[0] - want).abs() < 1e-12 && (got[1] + want).abs() < 1e-12,
                "{t}: {got:?}"
            );
        }
        assert_eq!(
            trajectory_positions_at(&JointTrajectory::default(), 0.0),
            None
        );
    }

    #[test]
    fn the_live_clock_never_runs_back_and_every_channel_is_monotonic() {
        let mut log = LiveLog::new(std::io::Cursor::new(Vec::new()), None).unwrap();
        let mut last = 0;
        for _ in 0..1000 {
            let t = log.now_ns();
            assert!(t >= last);
            last = t;
        }
        let js = JointState {
            name: vec!["cu_x".into(), "cu_y".into(), "mc".into()],
            position: vec![0.5, 0.6, 1.0],
            effort: vec![f64::NAN, f64::NAN, 27.0],
            ..JointState::default()
        };
        for _ in 0..50 {
            log.joint_states(&js).unwrap();
            log.su_pose(&PoseStamped::default()).unwrap();
        }
        let bytes = log.finish(BTreeMap::new()).unwrap().into_inner();
        let read = crate::Log::from_bytes(std::path::Path::new("mem.mcap"), &bytes);
        assert!(read.broken().is_none());
        for c in read.channels() {
            let raw = read.raw(&c.topic).unwrap();
            assert!(raw.windows(2).all(|w| w[0].0 <= w[1].0), "{}", c.topic);
        }
        let tensions = read.read::<JointState>(TENSIONS.name).unwrap();
        assert_eq!(tensions.len(), 50);
        assert_eq!(tensions[0].1.name, vec!["mc".to_string()]);
        assert_eq!(tensions[0].1.effort, vec![27.0]);
        // Nothing sent: no plan to pair the measured state with.
        assert!(read.channel(PLANNED_JOINT_STATES.name).is_none());
    }

    #[test]
    fn the_live_log_is_on_ros_time_and_its_start_record_comes_first() {
        let before = unix_now_ns() as u64;
        let mut log = LiveLog::new(std::io::Cursor::new(Vec::new()), None).unwrap();
        log.metadata(BTreeMap::from([("program".into(), "p".into())]))
            .unwrap();
        let js = JointState {
            name: vec!["cu_x".into(), "cu_y".into(), "mc".into()],
            position: vec![0.5, 0.6, 1.0],
            effort: vec![0.0, 0.0, 27.0],
            ..JointState::default()
        };
        log.joint_states(&js).unwrap();
        let after = unix_now_ns() as u64;
        let bytes = log
            .finish(BTreeMap::from([("verdict".into(), "passed".into())]))
            .unwrap()
            .into_inner();
        // The start records first, the final one last.
        let read = crate::Log::from_bytes(std::path::Path::new("mem.mcap"), &bytes);
        let first = &read.metadata()[0];
        assert_eq!(first.0, LIVE_METADATA_NAME);
        assert!(first.1["verdict"].starts_with("unfinished"));
        assert_eq!(first.1["clock"], LIVE_CLOCK);
        assert_eq!(read.metadata()[1].1["program"], "p");
        let last = read.metadata_named(LIVE_METADATA_NAME).unwrap();
        assert_eq!(last["verdict"], "passed");
        assert_eq!(last["program"], "p");
        // The log's own messages are stamped with their log time, ROS time.
        for topic in [TENSIONS.name, TF.name] {
            let raw = read.raw(topic).unwrap();
            assert_eq!(raw.len(), 1, "{topic}");
            let t = raw[0].0;
            assert!(
                before <= t && t <= after,
                "{topic}: {t} not in {before}…{after}"
            );
        }
        let tensions = read.read::<JointState>(TENSIONS.name).unwrap();
        let stamp = tensions[0].1.header.stamp;
        assert_eq!(
            stamp.sec as u64 * 1_000_000_000 + stamp.nanosec as u64,
            tensions[0].0
        );
    }

    #[test]
    fn robot_events_are_levelled_by_their_words() {
        assert_eq!(robot_event_level("state fault: diverged"), LogLevel::Error);
        assert_eq!(robot_event_level("trajectory refused: NaN"), LogLevel::Warn);
        assert_eq!(robot_event_level("state enabled → stopped"), LogLevel::Warn);
        assert_eq!(robot_event_level("trajectory accepted"), LogLevel::Info);
    }
}
