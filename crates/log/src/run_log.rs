//! A run recorded as a log: the simulated state against the plan at
//! [`STATE_RATE_HZ`] of the run's clock, the frames, the tensions and
//! thrusts, the events and the scene, all on the simulation's clock.
//!
//! One clock: the log time of every message, every stamp and `/clock` are
//! the simulation's time (ns from the run's start, `use_sim_time`
//! semantics), so the file is the same bytes on every run. The plan is
//! logged as time series, one message per logged instant
//! (`/planned/joint_states`, `/planned/su_pose` and the frame
//! `su_planned`), never as one message holding a whole move.
//!
//! How it works: [`RunLog::new`] writes a metadata record of what is known
//! of the run at its start (so a log cut short keeps it; more of it with
//! [`RunLog::with_metadata`]) and `/scene`; [`RunLog::sample`] takes every recorded sample and logs one each
//! `1/STATE_RATE_HZ` s (the first at or after each multiple of the period)
//! on eight channels. Events ([`RunLog::event`]) wait in a small
//! queue and go out in time order once nothing earlier can still come
//! ([`RunLog::flush_events_to`]), so `/events` is monotonic like every
//! channel. [`RunLog::record_session`] pulls all of it out of a
//! [`Session`] after each stretch of a run (new samples, moves, operator
//! events, warnings once their interval closed, a divergence), and
//! [`RunLog::finish`] writes the final metadata and closes the file. Memory stays
//! flat: nothing but the queue of pending events is kept.

use super::messages::{
    Clock, ColorRgba, LogEntry, LogLevel, Marker, MarkerArray, TfMessage, Transform,
    TransformStamped, Vector3,
};
use super::topics::*;
use super::{t_ns_of, LogError, LogWriter};
use acroboter_inputs::{PlantKind, Scene};
use acroboter_link::{
    joint_names, joints_of_command, Header, JointState, Point, Pose, PoseStamped, Quaternion, Time,
};
use acroboter_plant::{CommandSource, EventKind, Session, SimSample, WARNING_MERGE_S};
use std::collections::BTreeMap;
use std::io::{Seek, Write};

/// The metadata record's name.
pub const METADATA_NAME: &str = "acroboter";

/// A simulated log's clock, in its metadata.
pub const SIM_CLOCK: &str = "simulation time: ns from the run's start, published on /clock";

/// SHA-256 of `scene`'s RON text, lowercase hex (as `rehearse` records it).
pub fn scene_sha256(scene: &Scene) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(scene.to_ron_string().as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// A run being logged (see the module notes).
pub struct RunLog<W: Write + Seek> {
    out: LogWriter<W>,
    kind: PlantKind,
    /// The next state instant to log, ns.
    next_ns: u64,
    period_ns: u64,
    /// Events not yet written: (time ns, entry).
    pending: Vec<(u64, LogEntry)>,
    moves_seen: usize,
    events_seen: usize,
    warnings_seen: usize,
    divergence_seen: bool,
    /// Logged state instants.
    pub samples: u64,
}

fn header(t_ns: u64) -> Header {
    Header {
        stamp: Time::from_ns(t_ns),
        frame_id: "world".into(),
    }
}

fn v3(p: [f64; 3]) -> Vector3 {
    Vector3 {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

fn point(p: [f64; 3]) -> Point {
    Point {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

fn quat(q: [f64; 4]) -> Quaternion {
    Quaternion {
        x: q[0],
        y: q[1],
        z: q[2],
        w: q[3],
    }
}

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// Height of an anchor's label, m.
pub const ANCHOR_LABEL_M: f64 = 0.04;
/// Height of an obstacle's label, m.
pub const OBSTACLE_LABEL_M: f64 = 0.08;

/// A label: `text` facing the viewer at `at`, `height_m` high.
fn label(stamp: &Header, ns: &str, id: i32, at: [f64; 3], height_m: f64, text: String) -> Marker {
    Marker {
        header: stamp.clone(),
        ns: ns.into(),
        id,
        r#type: Marker::TEXT_VIEW_FACING,
        action: Marker::ADD,
        pose: Pose {
            position: point(at),
            orientation: Quaternion::default(),
        },
        scale: v3([height_m, height_m, height_m]),
        color: ColorRgba {
            r: 0.95,
            g: 0.95,
            b: 0.95,
            a: 1.0,
        },
        text,
        ..Marker::default()
    }
}

/// The markers of `scene` stamped `t_ns`: the room, the anchors and their
/// grid indices, the obstacles and their names.
pub fn scene_markers(scene: &Scene, t_ns: u64) -> MarkerArray {
    let h = header(t_ns);
    let (lo, hi) = scene.room_bounds_m();
    let cube = |ns: &str, id: i32, lo: [f64; 3], hi: [f64; 3], color: ColorRgba| Marker {
        header: h.clone(),
        ns: ns.into(),
        id,
        r#type: Marker::CUBE,
        action: Marker::ADD,
        pose: Pose {
            position: point([
                0.5 * (lo[0] + hi[0]),
                0.5 * (lo[1] + hi[1]),
                0.5 * (lo[2] + hi[2]),
            ]),
            orientation: Quaternion::default(),
        },
        scale: v3([hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]]),
        color,
        ..Marker::default()
    };
    let mut markers = vec![cube(
        "room",
        0,
        lo,
        hi,
        ColorRgba {
            r: 0.6,
            g: 0.6,
            b: 0.65,
            a: 0.08,
        },
    )];
    let mut anchors = Vec::new();
    let mut labels = Vec::new();
    for i in 0..scene.grid.count_x {
        for j in 0..scene.grid.count_y {
            if scene.anchor_present(i, j) {
                let a = scene.anchor_m(i, j);
                anchors.push(point(a));
                let at = [a[0], a[1], a[2] - 1.5 * ANCHOR_LABEL_M];
                let id = labels.len() as i32;
                labels.push(label(
                    &h,
                    "anchor_names",
                    id,
                    at,
                    ANCHOR_LABEL_M,
                    format!("{i},{j}"),
                ));
            }
        }
    }
    markers.push(Marker {
        header: h.clone(),
        ns: "anchors".into(),
        id: 0,
        r#type: Marker::SPHERE_LIST,
        action: Marker::ADD,
        pose: Pose::default(),
        scale: v3([0.04, 0.04, 0.04]),
        color: ColorRgba {
            r: 0.9,
            g: 0.8,
            b: 0.2,
            a: 1.0,
        },
        points: anchors,
        ..Marker::default()
    });
    for (k, o) in scene.obstacles.iter().enumerate() {
        let mut m = cube(
            "obstacles",
            k as i32,
            o.min_m,
            o.max_m,
            ColorRgba {
                r: 0.85,
                g: 0.35,
                b: 0.2,
                a: 0.6,
            },
        );
        m.text = o.name.clone();
        markers.push(m);
    }
    markers.extend(labels);
    for (k, o) in scene.obstacles.iter().enumerate() {
        let at = [
            0.5 * (o.min_m[0] + o.max_m[0]),
            0.5 * (o.min_m[1] + o.max_m[1]),
            o.min_m[2].max(o.max_m[2]) + OBSTACLE_LABEL_M,
        ];
        markers.push(label(
            &h,
            "obstacle_names",
            k as i32,
            at,
            OBSTACLE_LABEL_M,
            o.name.clone(),
        ));
    }
    MarkerArray { markers }
}

impl<W: Write + Seek> RunLog<W> {
    /// A log of a run on `scene` with a plant of `kind` into `w`, starting at
    /// `start_s` on the run's clock: a start record [`METADATA_NAME`] (the
    /// version, the scene and its hash, the plant, the clock, the verdict
    /// `unfinished`), then the scene.
    pub fn new(w: W, scene: &Scene, kind: PlantKind, start_s: f64) -> Result<RunLog<W>, LogError> {
        RunLog::with_metadata(w, scene, kind, start_s, BTreeMap::new())
    }

    /// [`RunLog::new`] with `metadata` added to the start record (the
    /// writer, the hashes of its inputs, the verdict where the run is judged
    /// before it is logged), so that a log cut short keeps it.
    pub fn with_metadata(
        w: W,
        scene: &Scene,
        kind: PlantKind,
        start_s: f64,
        metadata: BTreeMap<String, String>,
    ) -> Result<RunLog<W>, LogError> {
        let mut out = LogWriter::new(w)?;
        let mut start: BTreeMap<String, String> = [
            ("version", env!("CARGO_PKG_VERSION").to_string()),
            ("scene", scene.name.clone()),
            ("scene_sha256", scene_sha256(scene)),
            ("plant", kind.name().to_string()),
            ("clock", SIM_CLOCK.to_string()),
            (
                "verdict",
                "unfinished (the run did not close its log)".to_string(),
            ),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        start.extend(metadata);
        out.metadata(METADATA_NAME, start)?;
        let t_ns = t_ns_of(start_s);
        out.write(&SCENE, t_ns, &scene_markers(scene, t_ns))?;
        Ok(RunLog {
            out,
            kind,
            next_ns: 0,
            period_ns: (1e9 / STATE_RATE_HZ).round() as u64,
            pending: Vec::new(),
            moves_seen: 0,
            events_seen: 0,
            warnings_seen: 0,
            divergence_seen: false,
            samples: 0,
        })
    }

    /// Messages written so far.
    pub fn messages(&self) -> u64 {
        self.out.messages()
    }

    /// Log sample `s` if its instant is due; `plan` is the plan in force
    /// then, started at `t0_s` on the run's clock.
    pub fn sample(
        &mut self,
        s: &SimSample,
        plan: &dyn CommandSource,
        t0_s: f64,
    ) -> Result<(), LogError> {
        let t_ns = t_ns_of(s.t_s);
        // 1 µs of slack for the float clock.
        if t_ns + 1000 < self.next_ns {
            return Ok(());
        }
        self.next_ns = (t_ns + 1000) / self.period_ns * self.period_ns + self.period_ns;
        self.samples += 1;
        let kind = self.kind;
        let joints = joint_names(kind);
        let c = plan.at(s.t_s - t0_s);
        let [p, v, _] = joints_of_command(kind, &c);
        let h = header(t_ns);
        self.out.write(
            &CLOCK,
            t_ns,
            &Clock {
                clock: Time::from_ns(t_ns),
            },
        )?;
        self.out.write(
            &PLANNED_JOINT_STATES,
            t_ns,
            &JointState {
                header: h.clone(),
                name: names(joints),
                position: p.clone(),
                velocity: v.clone(),
                effort: Vec::new(),
            },
        )?;
        let mut sim_p = p;
        sim_p[0] = s.cu_m[0];
        sim_p[1] = s.cu_m[1];
        sim_p[2] = s.mc_length_m;
        self.out.write(
            &SIM_JOINT_STATES,
            t_ns,
            &JointState {
                header: h.clone(),
                name: names(joints),
                position: sim_p,
                velocity: v,
                effort: Vec::new(),
            },
        )?;
        self.out.write(
            &PLANNED_SU_POSE,
            t_ns,
            &PoseStamped {
                header: h.clone(),
                pose: Pose {
                    position: point(s.su_des_m),
                    orientation: Quaternion::default(),
                },
            },
        )?;
        let su = Pose {
            position: point(s.su_m),
            orientation: quat(s.su_attitude_xyzw),
        };
        self.out.write(
            &SIM_SU_POSE,
            t_ns,
            &PoseStamped {
                header: h.clone(),
                pose: su,
            },
        )?;
        let tf = |child: &str, at: [f64; 3], q: [f64; 4]| TransformStamped {
            header: h.clone(),
            child_frame_id: child.into(),
            transform: Transform {
                translation: v3(at),
                rotation: quat(q),
            },
        };
        let level = [0.0, 0.0, 0.0, 1.0];
        let mut transforms = vec![tf("cu", [s.cu_m[0], s.cu_m[1], 0.0], level)];
        if let Some(cc) = s.cc_m.filter(|c| c.iter().all(|x| x.is_finite())) {
            transforms.push(tf("cc", cc, level));
        }
        transforms.push(tf("su", s.su_m, s.su_attitude_xyzw));
        if s.su_des_m.iter().all(|x| x.is_finite()) {
            transforms.push(tf("su_planned", s.su_des_m, level));
        }
        self.out.write(&TF, t_ns, &TfMessage { transforms })?;
        let (tn, te) = if kind == PlantKind::Double {
            (
                names(&["mc", "link"]),
                // The message's effort is NaN where a tension is unknown (as ROS has it).
                vec![s.mc_tension_n, s.link_tension_n.unwrap_or(f64::NAN)],
            )
        } else {
            (names(&["mc"]), vec![s.mc_tension_n])
        };
        self.out.write(
            &TENSIONS,
            t_ns,
            &JointState {
                header: h.clone(),
                name: tn,
                effort: te,
                ..JointState::default()
            },
        )?;
        self.out.write(
            &FANS,
            t_ns,
            &JointState {
                header: h,
                name: names(&["fan1", "fan2", "fan3", "fan4", "fan5", "fan6"]),
                effort: s.fan_thrust_n.to_vec(),
                ..JointState::default()
            },
        )
    }

    /// Queue an event at `t_s` (written in time order: see the module notes).
    pub fn event(&mut self, t_s: f64, level: LogLevel, name: &str, msg: String) {
        self.pending.push((
            t_ns_of(t_s),
            LogEntry {
                stamp: Time::from_s(t_s),
                level: level as u8,
                name: name.into(),
                msg,
                ..LogEntry::default()
            },
        ));
    }

    /// Write the queued events at or before `t_s`, in time order.
    pub fn flush_events_to(&mut self, t_s: f64) -> Result<(), LogError> {
        let until = if t_s.is_finite() {
            t_ns_of(t_s)
        } else {
            u64::MAX
        };
        self.pending.sort_by_key(|e| e.0);
        let n = self.pending.iter().take_while(|e| e.0 <= until).count();
        for (t, e) in self.pending.drain(..n).collect::<Vec<_>>() {
            self.out.write(&EVENTS, t, &e)?;
        }
        Ok(())
    }

    /// Log what `session` did since the last call: `samples` (what it
    /// recorded since, their plans still in [`Session::plans`]), its moves,
    /// operator events, closed warnings and a divergence; `ended` at the
    /// run's end (every warning is closed then).
    pub fn record_session<'s>(
        &mut self,
        session: &Session,
        samples: impl IntoIterator<Item = &'s SimSample>,
        ended: bool,
    ) -> Result<(), LogError> {
        let mut result = Ok(());
        session.for_each_with_commands(samples, |s, cmds, active| {
            if result.is_ok() {
                result = self.sample(s, cmds, active.t0_s);
            }
        });
        result?;
        for m in &session.moves()[self.moves_seen..] {
            let label = if m.name.is_empty() {
                format!("move {}", m.index + 1)
            } else {
                format!("move {} '{}'", m.index + 1, m.name)
            };
            let t = m.target_m;
            self.event(
                m.t0_s,
                LogLevel::Info,
                "move",
                format!(
                    "{label} started: to ({:.3}, {:.3}, {:.3}) m in {:.3} s, {} model",
                    t[0], t[1], t[2], m.duration_s, m.model
                ),
            );
            if !m.violations.is_empty() {
                let v: Vec<String> = m.violations.iter().map(|v| v.to_string()).collect();
                self.event(
                    m.t0_s,
                    LogLevel::Warn,
                    "move",
                    format!("{label}: its plan breaks {}", v.join("; ")),
                );
            }
            self.event(
                m.t0_s + m.duration_s,
                LogLevel::Info,
                "move",
                format!("{label} ended (its plan's end)"),
            );
        }
        self.moves_seen = session.moves().len();
        for e in &session.events()[self.events_seen..] {
            let (level, msg) = match &e.kind {
                EventKind::Move { .. } => continue,
                EventKind::Force { force_n: f } => (
                    LogLevel::Info,
                    format!(
                        "steady force on the SU set to ({:.3}, {:.3}, {:.3}) N",
                        f[0], f[1], f[2]
                    ),
                ),
                EventKind::Gust {
                    force_n: f,
                    duration_s,
                } => (
                    LogLevel::Info,
                    format!(
                        "gust of ({:.3}, {:.3}, {:.3}) N for {duration_s:.3} s",
                        f[0], f[1], f[2]
                    ),
                ),
                EventKind::Fan { fan, failed: true } => {
                    (LogLevel::Warn, format!("fan {} failed", fan + 1))
                }
                EventKind::Fan { fan, failed: false } => {
                    (LogLevel::Info, format!("fan {} back", fan + 1))
                }
                EventKind::Stabilise { on } => (
                    LogLevel::Info,
                    format!("stabiliser {}", if *on { "on" } else { "off" }),
                ),
            };
            self.event(e.t_s, level, "disturbance", msg);
        }
        self.events_seen = session.events().len();
        let now = session.time_s();
        let mut open_since = f64::INFINITY;
        for w in &session.warnings()[self.warnings_seen..] {
            let closed = ended || now - w.t_end_s > WARNING_MERGE_S + 2.0 * session.step_s();
            if !closed {
                open_since = w.t_s;
                break;
            }
            self.warnings_seen += 1;
            self.pending.push((
                t_ns_of(w.t_s),
                LogEntry {
                    stamp: Time::from_s(w.t_s),
                    level: LogLevel::Warn as u8,
                    name: format!("warning.{}", w.kind),
                    msg: w.summary(),
                    ..LogEntry::default()
                },
            ));
        }
        if let (Some(d), false) = (session.divergence(), self.divergence_seen) {
            self.divergence_seen = true;
            self.event(
                d.t_s,
                LogLevel::Error,
                "fault",
                format!("the plant diverged ({}): {}", d.rule, d.message),
            );
        }
        let until = if ended {
            f64::INFINITY
        } else {
            now.min(open_since)
        };
        self.flush_events_to(until)
    }

    /// Write the queued events, the final metadata record [`METADATA_NAME`]
    /// of `metadata` (after any `RunLog::metadata` of the start), and close
    /// the log.
    pub fn finish(mut self, metadata: BTreeMap<String, String>) -> Result<W, LogError> {
        self.flush_events_to(f64::INFINITY)?;
        self.out.metadata(METADATA_NAME, metadata)?;
        self.out.finish()
    }
}
