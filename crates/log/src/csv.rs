//! A log's channel as CSV for pandas and PlotJuggler: one row per message
//! (per point of a trajectory, per marker), `t_s` (the log time, s) first,
//! then the message's fields flattened under their ROS paths
//! (`pose.position.x`; a joint state's arrays by joint: `position.cu_x`; a
//! frame by child: `su.translation.x`). Floats in Rust's shortest round-trip
//! form, `NaN` where not measured; the `csv` crate quotes a field that holds a
//! comma, quote or line break.
//!
//! How it works: each message type's [`CsvForm`] gives its columns (from the
//! channel's messages: the joints, the frames) and its rows; `CSV_FORMS`
//! maps a schema name to the writer of that type, which decodes the channel
//! and writes the header and the rows.

use super::messages::{LogEntry, MarkerArray, TfMessage};
use super::{Log, LogError};
use acroboter_link::{DiagnosticArray, JointState, JointTrajectory, PoseStamped, StringMsg, Time};
use serde::de::DeserializeOwned;
use std::io::Write;

/// The message types [`write_topic_csv`] flattens (the names of `CSV_FORMS`).
pub const CSV_TYPES: &[&str] = &[
    "sensor_msgs/msg/JointState",
    "geometry_msgs/msg/PoseStamped",
    "tf2_msgs/msg/TFMessage",
    "rcl_interfaces/msg/Log",
    "trajectory_msgs/msg/JointTrajectory",
    "visualization_msgs/msg/MarkerArray",
    "std_msgs/msg/String",
    "diagnostic_msgs/msg/DiagnosticArray",
];

/// The CSV writer a channel is written through.
type CsvWriter<'w> = ::csv::Writer<&'w mut dyn Write>;

/// Writes one channel of a type as CSV: the data rows written.
type WriteChannel = fn(&Log, &str, &mut CsvWriter) -> Result<usize, LogError>;

/// Each flattened type's schema name and the writer of its channels, in the
/// order of [`CSV_TYPES`].
const CSV_FORMS: [(&str, WriteChannel); 8] = [
    ("sensor_msgs/msg/JointState", write_channel::<JointState>),
    (
        "geometry_msgs/msg/PoseStamped",
        write_channel::<PoseStamped>,
    ),
    ("tf2_msgs/msg/TFMessage", write_channel::<TfMessage>),
    ("rcl_interfaces/msg/Log", write_channel::<LogEntry>),
    (
        "trajectory_msgs/msg/JointTrajectory",
        write_channel::<JointTrajectory>,
    ),
    (
        "visualization_msgs/msg/MarkerArray",
        write_channel::<MarkerArray>,
    ),
    ("std_msgs/msg/String", write_channel::<StringMsg>),
    (
        "diagnostic_msgs/msg/DiagnosticArray",
        write_channel::<DiagnosticArray>,
    ),
];

/// A message type's CSV form: the columns after `t_s` and the rows of each
/// message, every field already formatted.
trait CsvForm: DeserializeOwned {
    /// What the columns depend on, found from the channel's messages.
    type Columns;
    /// The columns of a channel of `msgs`.
    fn columns(msgs: &[(u64, Self)]) -> Self::Columns;
    /// The header's names after `t_s`.
    fn header(columns: &Self::Columns) -> Vec<String>;
    /// This message's rows, each without its `t_s`.
    fn rows(&self, columns: &Self::Columns) -> Vec<Vec<String>>;
}

/// The CSV file's name for `topic`: `/sim/su_pose` → `sim_su_pose.csv`.
pub fn csv_file_name(topic: &str) -> String {
    let s: String = topic
        .trim_start_matches('/')
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("{}.csv", if s.is_empty() { "topic" } else { &s })
}

/// A joint state's arrays in their column order: positions, velocities, efforts.
const JOINT_ARRAYS: [&str; 3] = ["position", "velocity", "effort"];

/// A joint state's positions (0), velocities (1) or efforts (2).
fn array(m: &JointState, k: usize) -> &[f64] {
    match k {
        0 => &m.position,
        1 => &m.velocity,
        _ => &m.effort,
    }
}

fn ts(t_ns: u64) -> f64 {
    t_ns as f64 * 1e-9
}

fn stamp(t: &Time) -> String {
    t.as_s().to_string()
}

fn num(v: &f64) -> String {
    v.to_string()
}

/// A value, or an empty field where there is none.
fn num_or_empty(v: Option<&f64>) -> String {
    v.map_or(String::new(), num)
}

/// The joint names of the channel's first message and the arrays it fills.
struct JointColumns {
    names: Vec<String>,
    arrays: Vec<usize>,
}

impl CsvForm for JointState {
    type Columns = JointColumns;

    fn columns(msgs: &[(u64, Self)]) -> JointColumns {
        let first = msgs.first().map(|m| m.1.clone()).unwrap_or_default();
        let arrays = (0..3).filter(|&k| !array(&first, k).is_empty()).collect();
        JointColumns {
            names: first.name,
            arrays,
        }
    }

    fn header(c: &JointColumns) -> Vec<String> {
        let mut head = vec!["header.stamp_s".to_string()];
        for &k in &c.arrays {
            let a = JOINT_ARRAYS[k];
            head.extend(c.names.iter().map(|n| format!("{a}.{n}")));
        }
        head
    }

    fn rows(&self, c: &JointColumns) -> Vec<Vec<String>> {
        let mut row = vec![stamp(&self.header.stamp)];
        for &k in &c.arrays {
            for n in &c.names {
                let i = self.name.iter().position(|x| x == n);
                row.push(num_or_empty(i.and_then(|i| array(self, k).get(i))));
            }
        }
        vec![row]
    }
}

impl CsvForm for PoseStamped {
    type Columns = ();

    fn columns(_: &[(u64, Self)]) {}

    fn header(_: &()) -> Vec<String> {
        [
            "header.stamp_s",
            "header.frame_id",
            "pose.position.x",
            "pose.position.y",
            "pose.position.z",
            "pose.orientation.x",
            "pose.orientation.y",
            "pose.orientation.z",
            "pose.orientation.w",
        ]
        .map(String::from)
        .to_vec()
    }

    fn rows(&self, _: &()) -> Vec<Vec<String>> {
        let (p, q) = (self.pose.position, self.pose.orientation);
        let mut row = vec![stamp(&self.header.stamp), self.header.frame_id.clone()];
        row.extend([p.x, p.y, p.z, q.x, q.y, q.z, q.w].iter().map(num));
        vec![row]
    }
}

/// A transform's columns under its child frame, in order.
const TRANSFORM_FIELDS: [&str; 7] = [
    "translation.x",
    "translation.y",
    "translation.z",
    "rotation.x",
    "rotation.y",
    "rotation.z",
    "rotation.w",
];

impl CsvForm for TfMessage {
    /// The child frames in the order they first appear.
    type Columns = Vec<String>;

    fn columns(msgs: &[(u64, Self)]) -> Vec<String> {
        let mut frames: Vec<String> = Vec::new();
        for (_, m) in msgs {
            for f in &m.transforms {
                if !frames.contains(&f.child_frame_id) {
                    frames.push(f.child_frame_id.clone());
                }
            }
        }
        frames
    }

    fn header(frames: &Vec<String>) -> Vec<String> {
        frames
            .iter()
            .flat_map(|f| TRANSFORM_FIELDS.iter().map(move |k| format!("{f}.{k}")))
            .collect()
    }

    fn rows(&self, frames: &Vec<String>) -> Vec<Vec<String>> {
        let mut row = Vec::with_capacity(frames.len() * TRANSFORM_FIELDS.len());
        for f in frames {
            match self.transforms.iter().find(|x| &x.child_frame_id == f) {
                Some(x) => {
                    let (p, q) = (x.transform.translation, x.transform.rotation);
                    row.extend([p.x, p.y, p.z, q.x, q.y, q.z, q.w].iter().map(num));
                }
                None => row.extend(std::iter::repeat_n(String::new(), TRANSFORM_FIELDS.len())),
            }
        }
        vec![row]
    }
}

impl CsvForm for LogEntry {
    type Columns = ();

    fn columns(_: &[(u64, Self)]) {}

    fn header(_: &()) -> Vec<String> {
        ["stamp_s", "level", "name", "msg"]
            .map(String::from)
            .to_vec()
    }

    fn rows(&self, _: &()) -> Vec<Vec<String>> {
        vec![vec![
            stamp(&self.stamp),
            self.level.to_string(),
            self.name.clone(),
            self.msg.clone(),
        ]]
    }
}

impl CsvForm for JointTrajectory {
    /// The joint names of the channel's first trajectory.
    type Columns = Vec<String>;

    fn columns(msgs: &[(u64, Self)]) -> Vec<String> {
        msgs.first()
            .map(|m| m.1.joint_names.clone())
            .unwrap_or_default()
    }

    fn header(joints: &Vec<String>) -> Vec<String> {
        let mut head = ["header.stamp_s", "point", "time_from_start_s"]
            .map(String::from)
            .to_vec();
        for a in ["positions", "velocities", "accelerations"] {
            head.extend(joints.iter().map(|n| format!("{a}.{n}")));
        }
        head
    }

    fn rows(&self, joints: &Vec<String>) -> Vec<Vec<String>> {
        let header_stamp = stamp(&self.header.stamp);
        self.points
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let mut row = vec![
                    header_stamp.clone(),
                    k.to_string(),
                    p.time_from_start.as_s().to_string(),
                ];
                for a in [&p.positions, &p.velocities, &p.accelerations] {
                    row.extend((0..joints.len()).map(|i| num_or_empty(a.get(i))));
                }
                row
            })
            .collect()
    }
}

impl CsvForm for MarkerArray {
    type Columns = ();

    fn columns(_: &[(u64, Self)]) {}

    fn header(_: &()) -> Vec<String> {
        [
            "ns",
            "id",
            "type",
            "pose.position.x",
            "pose.position.y",
            "pose.position.z",
            "scale.x",
            "scale.y",
            "scale.z",
            "points",
            "text",
        ]
        .map(String::from)
        .to_vec()
    }

    fn rows(&self, _: &()) -> Vec<Vec<String>> {
        self.markers
            .iter()
            .map(|k| {
                let p = k.pose.position;
                let mut row = vec![k.ns.clone(), k.id.to_string(), k.r#type.to_string()];
                row.extend(
                    [p.x, p.y, p.z, k.scale.x, k.scale.y, k.scale.z]
                        .iter()
                        .map(num),
                );
                row.push(k.points.len().to_string());
                row.push(k.text.clone());
                row
            })
            .collect()
    }
}

impl CsvForm for StringMsg {
    type Columns = ();

    fn columns(_: &[(u64, Self)]) {}

    fn header(_: &()) -> Vec<String> {
        vec!["data".to_string()]
    }

    fn rows(&self, _: &()) -> Vec<Vec<String>> {
        vec![vec![self.data.clone()]]
    }
}

impl CsvForm for DiagnosticArray {
    type Columns = ();

    fn columns(_: &[(u64, Self)]) {}

    fn header(_: &()) -> Vec<String> {
        ["header.stamp_s", "name", "level", "message", "values"]
            .map(String::from)
            .to_vec()
    }

    /// One row per status, its values as `key=value` joined by `;`.
    fn rows(&self, _: &()) -> Vec<Vec<String>> {
        let header_stamp = stamp(&self.header.stamp);
        self.status
            .iter()
            .map(|s| {
                let kv: Vec<String> = s
                    .values
                    .iter()
                    .map(|v| format!("{}={}", v.key, v.value))
                    .collect();
                vec![
                    header_stamp.clone(),
                    s.name.clone(),
                    s.level.to_string(),
                    s.message.clone(),
                    kv.join(";"),
                ]
            })
            .collect()
    }
}

/// Decode `topic` of `log` as `T` and write its header and rows.
fn write_channel<T: CsvForm>(log: &Log, topic: &str, w: &mut CsvWriter) -> Result<usize, LogError> {
    let msgs = log.read::<T>(topic)?;
    let columns = T::columns(&msgs);
    let to_err = |e| csv_err(log, e);
    let mut head = vec!["t_s".to_string()];
    head.extend(T::header(&columns));
    w.write_record(&head).map_err(to_err)?;
    let mut rows = 0;
    let mut record = Vec::with_capacity(head.len());
    for (t, m) in &msgs {
        let t_s = ts(*t).to_string();
        for fields in m.rows(&columns) {
            record.clear();
            record.push(t_s.clone());
            record.extend(fields);
            w.write_record(&record).map_err(to_err)?;
            rows += 1;
        }
    }
    Ok(rows)
}

/// A CSV writer's failure as the log's I/O error.
fn csv_err(log: &Log, e: ::csv::Error) -> LogError {
    let cause = match e.into_kind() {
        ::csv::ErrorKind::Io(cause) => cause,
        other => std::io::Error::other(format!("{other:?}")),
    };
    LogError::Io {
        path: log.path().to_path_buf(),
        cause,
    }
}

/// Write `topic` of `log` as CSV into `w` (see the module notes); the rows
/// written. A type outside [`CSV_TYPES`] is an error.
pub fn write_topic_csv(log: &Log, topic: &str, mut w: impl Write) -> Result<usize, LogError> {
    let type_name = log
        .channel(topic)
        .map(|c| c.type_name.clone())
        .unwrap_or_default();
    let Some((_, write)) = CSV_FORMS.iter().find(|f| f.0 == type_name) else {
        log.raw(topic)?;
        return Err(LogError::Decode {
            path: log.path().to_path_buf(),
            topic: topic.into(),
            index: 0,
            t_ns: 0,
            cause: format!(
                "type {type_name:?} has no CSV form (these do: {})",
                CSV_TYPES.join(", ")
            ),
        });
    };
    let mut out = ::csv::Writer::from_writer(&mut w as &mut dyn Write);
    let rows = write(log, topic, &mut out)?;
    out.flush().map_err(|e| LogError::Io {
        path: log.path().to_path_buf(),
        cause: e,
    })?;
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::messages::{Marker, Transform, TransformStamped, Vector3};
    use crate::{LogWriter, Topic};
    use acroboter_link::{
        DiagnosticStatus, Duration, Header, HeaderEq, JointTrajectoryPoint, KeyValue, Point, Pose,
        Quaternion,
    };
    use std::path::Path;

    fn topic(name: &'static str, type_name: &'static str) -> Topic {
        Topic {
            name,
            type_name,
            content: "",
            in_logs: crate::InLogs::Both,
        }
    }

    fn header(t_s: f64, frame_id: &str) -> Header {
        Header {
            stamp: Time::from_s(t_s),
            frame_id: frame_id.into(),
        }
    }

    /// A log with one channel of every type in [`CSV_TYPES`], with text that
    /// needs quoting, NaN, joints missing from a later message and frames
    /// appearing late.
    fn every_type_log() -> Log {
        let mut w = LogWriter::new(std::io::Cursor::new(Vec::new())).unwrap();
        let js = topic("/js", "sensor_msgs/msg/JointState");
        w.write(
            &js,
            1_000_000_000,
            &JointState {
                header: header(1.0, "world"),
                name: vec!["a".into(), "b,\"c\"".into()],
                position: vec![0.1, f64::NAN],
                velocity: vec![1e-7, -2.5],
                effort: vec![],
            },
        )
        .unwrap();
        w.write(
            &js,
            1_500_000_001,
            &JointState {
                header: header(1.5, "world"),
                name: vec!["b,\"c\"".into()],
                position: vec![3.0],
                velocity: vec![],
                effort: vec![7.0],
            },
        )
        .unwrap();
        let pose = topic("/pose", "geometry_msgs/msg/PoseStamped");
        w.write(
            &pose,
            2_000_000_000,
            &PoseStamped {
                header: header(2.0, "wo,rld"),
                pose: Pose {
                    position: Point {
                        x: 0.1,
                        y: -0.2,
                        z: 1e21,
                    },
                    orientation: Quaternion {
                        x: 0.0,
                        y: 0.0,
                        z: 0.0,
                        w: 1.0,
                    },
                },
            },
        )
        .unwrap();
        let tf = topic("/tf", "tf2_msgs/msg/TFMessage");
        let frame = |child: &str, x: f64| TransformStamped {
            header: header(0.0, "world"),
            child_frame_id: child.into(),
            transform: Transform {
                translation: Vector3 { x, y: 2.0, z: 3.0 },
                rotation: Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 1.0,
                },
            },
        };
        w.write(
            &tf,
            0,
            &TfMessage {
                transforms: vec![frame("su", 0.5)],
            },
        )
        .unwrap();
        w.write(
            &tf,
            10,
            &TfMessage {
                transforms: vec![frame("c\nu", 1.0), frame("su", 0.25)],
            },
        )
        .unwrap();
        let events = topic("/events", "rcl_interfaces/msg/Log");
        w.write(
            &events,
            3_000_000_000,
            &LogEntry {
                stamp: Time::from_s(3.0),
                level: 30,
                name: "warning.x".into(),
                msg: "said \"hi\", then\r\nleft".into(),
                ..LogEntry::default()
            },
        )
        .unwrap();
        let traj = topic("/traj", "trajectory_msgs/msg/JointTrajectory");
        let point = |t_s: f64, x: f64| JointTrajectoryPoint {
            positions: vec![x, -x],
            velocities: vec![0.5],
            accelerations: vec![],
            effort: vec![],
            time_from_start: Duration::from_s(t_s),
        };
        w.write(
            &traj,
            4_000_000_000,
            &JointTrajectory {
                header: header(4.0, ""),
                joint_names: vec!["cu_x".into(), "cu y".into()],
                points: vec![point(0.0, 1.0), point(0.25, 2.0)],
            },
        )
        .unwrap();
        let scene = topic("/scene", "visualization_msgs/msg/MarkerArray");
        w.write(
            &scene,
            5,
            &MarkerArray {
                markers: vec![
                    Marker {
                        ns: "room".into(),
                        id: 3,
                        r#type: Marker::CUBE,
                        scale: Vector3 {
                            x: 1.0,
                            y: 2.0,
                            z: 0.125,
                        },
                        points: vec![Point::default(); 2],
                        ..Marker::default()
                    },
                    Marker {
                        ns: "anchors".into(),
                        id: -1,
                        r#type: Marker::TEXT_VIEW_FACING,
                        text: "A, \"1\"".into(),
                        ..Marker::default()
                    },
                ],
            },
        )
        .unwrap();
        let text = topic("/text", "std_msgs/msg/String");
        for (t, s) in [(6, "plain"), (7, "a,b"), (8, "")] {
            w.write(&text, t, &StringMsg { data: s.into() }).unwrap();
        }
        let diag = topic("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray");
        w.write(
            &diag,
            9_000_000_000,
            &DiagnosticArray {
                header: HeaderEq {
                    stamp: Time::from_s(9.0),
                    frame_id: String::new(),
                },
                status: vec![
                    DiagnosticStatus {
                        level: 1,
                        name: "link".into(),
                        message: "slow, late".into(),
                        hardware_id: String::new(),
                        values: vec![
                            KeyValue {
                                key: "rtt_ms".into(),
                                value: "12.5".into(),
                            },
                            KeyValue {
                                key: "q".into(),
                                value: "\"x\"".into(),
                            },
                        ],
                    },
                    DiagnosticStatus::default(),
                ],
            },
        )
        .unwrap();
        let bytes = w.finish().unwrap().into_inner();
        Log::from_bytes(Path::new("every_type.mcap"), &bytes)
    }

    /// Each channel's CSV, byte for byte: (topic, data rows, text).
    const EVERY_TYPE_CSV: [(&str, usize, &str); 8] = [
        (
            "/diagnostics",
            2,
            "t_s,header.stamp_s,name,level,message,values\n9,9,link,1,\"slow, late\",\"rtt_ms=12.5;q=\"\"x\"\"\"\n9,9,,0,,\n",
        ),
        (
            "/events",
            1,
            "t_s,stamp_s,level,name,msg\n3,3,30,warning.x,\"said \"\"hi\"\", then\r\nleft\"\n",
        ),
        (
            "/js",
            2,
            "t_s,header.stamp_s,position.a,\"position.b,\"\"c\"\"\",velocity.a,\"velocity.b,\"\"c\"\"\"\n1,1,0.1,NaN,0.0000001,-2.5\n1.500000001,1.5,,3,,\n",
        ),
        (
            "/pose",
            1,
            "t_s,header.stamp_s,header.frame_id,pose.position.x,pose.position.y,pose.position.z,pose.orientation.x,pose.orientation.y,pose.orientation.z,pose.orientation.w\n2,2,\"wo,rld\",0.1,-0.2,1000000000000000000000,0,0,0,1\n",
        ),
        (
            "/scene",
            2,
            "t_s,ns,id,type,pose.position.x,pose.position.y,pose.position.z,scale.x,scale.y,scale.z,points,text\n0.000000005,room,3,1,0,0,0,1,2,0.125,2,\n0.000000005,anchors,-1,9,0,0,0,0,0,0,0,\"A, \"\"1\"\"\"\n",
        ),
        (
            "/text",
            3,
            "t_s,data\n0.000000006000000000000001,plain\n0.000000007000000000000001,\"a,b\"\n0.000000008,\n",
        ),
        (
            "/tf",
            2,
            "t_s,su.translation.x,su.translation.y,su.translation.z,su.rotation.x,su.rotation.y,su.rotation.z,su.rotation.w,\"c\nu.translation.x\",\"c\nu.translation.y\",\"c\nu.translation.z\",\"c\nu.rotation.x\",\"c\nu.rotation.y\",\"c\nu.rotation.z\",\"c\nu.rotation.w\"\n0,0.5,2,3,0,0,0,1,,,,,,,\n0.00000001,0.25,2,3,0,0,0,1,1,2,3,0,0,0,1\n",
        ),
        (
            "/traj",
            2,
            "t_s,header.stamp_s,point,time_from_start_s,positions.cu_x,positions.cu y,velocities.cu_x,velocities.cu y,accelerations.cu_x,accelerations.cu y\n4,4,0,0,1,-1,0.5,,,\n4,4,1,0.25,2,-2,0.5,,,\n",
        ),
    ];

    #[test]
    fn every_type_is_written_as_its_rows_quoted_where_needed() {
        let log = every_type_log();
        assert_eq!(log.channels().len(), EVERY_TYPE_CSV.len());
        for (topic, rows, text) in EVERY_TYPE_CSV {
            let mut out = Vec::new();
            let written = write_topic_csv(&log, topic, &mut out).unwrap();
            assert_eq!(String::from_utf8(out).unwrap(), text, "{topic}");
            assert_eq!(written, rows, "{topic}");
        }
    }

    #[test]
    fn the_forms_are_the_csv_types_in_order() {
        let names: Vec<&str> = CSV_FORMS.iter().map(|f| f.0).collect();
        assert_eq!(names, CSV_TYPES);
    }

    #[test]
    fn a_type_without_a_form_is_refused_naming_it() {
        let mut w = LogWriter::new(std::io::Cursor::new(Vec::new())).unwrap();
        let clock = topic("/clock", "rosgraph_msgs/msg/Clock");
        w.write(&clock, 0, &crate::Clock::default()).unwrap();
        let bytes = w.finish().unwrap().into_inner();
        let log = Log::from_bytes(Path::new("clock.mcap"), &bytes);
        let e = write_topic_csv(&log, "/clock", Vec::new()).unwrap_err();
        assert!(
            e.to_string()
                .contains("\"rosgraph_msgs/msg/Clock\" has no CSV form"),
            "{e}"
        );
    }
}
