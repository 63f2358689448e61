//! A log's channel as CSV for pandas and PlotJuggler: one row per message
//! (per point of a trajectory, per marker), `t_s` (the log time, s) first,
//! then the message's fields flattened under their ROS paths
//! (`pose.position.x`; a joint state's arrays by joint: `position.cu_x`; a
//! frame by child: `su.translation.x`). Floats in Rust's shortest round-trip
//! form, `NaN` where not measured; text quoted when it holds a comma, quote or
//! line break.

use super::messages::{LogEntry, MarkerArray, TfMessage};
use super::{Log, LogError};
use acroboter_link::{DiagnosticArray, JointState, JointTrajectory, PoseStamped, StringMsg, Time};
use std::io::Write;

/// The message types [`write_topic_csv`] flattens.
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

fn text(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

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

fn stamp(t: &Time) -> f64 {
    t.as_s()
}

fn io(log: &Log) -> impl Fn(std::io::Error) -> LogError + '_ {
    |cause| LogError::Io {
        path: log.path().to_path_buf(),
        cause,
    }
}

/// Write `topic` of `log` as CSV into `w` (see the module notes); the rows
/// written. A type outside [`CSV_TYPES`] is an error.
pub fn write_topic_csv(log: &Log, topic: &str, w: impl Write) -> Result<usize, LogError> {
    let mut w = std::io::BufWriter::new(w);
    let type_name = log
        .channel(topic)
        .map(|c| c.type_name.clone())
        .unwrap_or_default();
    let mut lines: Vec<String> = Vec::new();
    match type_name.as_str() {
        "sensor_msgs/msg/JointState" => {
            let msgs = log.read::<JointState>(topic)?;
            let first = msgs.first().map(|m| m.1.clone()).unwrap_or_default();
            let used: Vec<usize> = (0..3).filter(|&k| !array(&first, k).is_empty()).collect();
            let mut head = vec!["t_s".to_string(), "header.stamp_s".into()];
            for &k in &used {
                let a = ["position", "velocity", "effort"][k];
                head.extend(first.name.iter().map(|n| format!("{a}.{}", text(n))));
            }
            lines.push(head.join(","));
            for (t, m) in &msgs {
                let mut row = vec![ts(*t).to_string(), stamp(&m.header.stamp).to_string()];
                for &k in &used {
                    for n in &first.name {
                        let v = m
                            .name
                            .iter()
                            .position(|x| x == n)
                            .and_then(|i| array(m, k).get(i));
                        row.push(v.map_or(String::new(), |v| v.to_string()));
                    }
                }
                lines.push(row.join(","));
            }
        }
        "geometry_msgs/msg/PoseStamped" => {
            lines.push("t_s,header.stamp_s,header.frame_id,pose.position.x,pose.position.y,pose.position.z,pose.orientation.x,pose.orientation.y,pose.orientation.z,pose.orientation.w".into());
            for (t, m) in log.read::<PoseStamped>(topic)? {
                let (p, q) = (m.pose.position, m.pose.orientation);
                lines.push(format!(
                    "{},{},{},{},{},{},{},{},{},{}",
                    ts(t),
                    stamp(&m.header.stamp),
                    text(&m.header.frame_id),
                    p.x,
                    p.y,
                    p.z,
                    q.x,
                    q.y,
                    q.z,
                    q.w
                ));
            }
        }
        "tf2_msgs/msg/TFMessage" => {
            let msgs = log.read::<TfMessage>(topic)?;
            let mut frames: Vec<String> = Vec::new();
            for (_, m) in &msgs {
                for f in &m.transforms {
                    if !frames.contains(&f.child_frame_id) {
                        frames.push(f.child_frame_id.clone());
                    }
                }
            }
            let mut head = vec!["t_s".to_string()];
            for f in &frames {
                for k in [
                    "translation.x",
                    "translation.y",
                    "translation.z",
                    "rotation.x",
                    "rotation.y",
                    "rotation.z",
                    "rotation.w",
                ] {
                    head.push(format!("{}.{k}", text(f)));
                }
            }
            lines.push(head.join(","));
            for (t, m) in &msgs {
                let mut row = vec![ts(*t).to_string()];
                for f in &frames {
                    match m.transforms.iter().find(|x| &x.child_frame_id == f) {
                        Some(x) => {
                            let (p, q) = (x.transform.translation, x.transform.rotation);
                            row.extend(
                                [p.x, p.y, p.z, q.x, q.y, q.z, q.w]
                                    .iter()
                                    .map(|v| v.to_string()),
                            );
                        }
                        None => row.extend(std::iter::repeat_n(String::new(), 7)),
                    }
                }
                lines.push(row.join(","));
            }
        }
        "rcl_interfaces/msg/Log" => {
            lines.push("t_s,stamp_s,level,name,msg".into());
            for (t, m) in log.read::<LogEntry>(topic)? {
                lines.push(format!(
                    "{},{},{},{},{}",
                    ts(t),
                    stamp(&m.stamp),
                    m.level,
                    text(&m.name),
                    text(&m.msg)
                ));
            }
        }
        "trajectory_msgs/msg/JointTrajectory" => {
            let msgs = log.read::<JointTrajectory>(topic)?;
            let joints = msgs
                .first()
                .map(|m| m.1.joint_names.clone())
                .unwrap_or_default();
            let mut head = vec![
                "t_s".to_string(),
                "header.stamp_s".into(),
                "point".into(),
                "time_from_start_s".into(),
            ];
            for a in ["positions", "velocities", "accelerations"] {
                head.extend(joints.iter().map(|n| format!("{a}.{}", text(n))));
            }
            lines.push(head.join(","));
            for (t, m) in &msgs {
                for (k, p) in m.points.iter().enumerate() {
                    let mut row = vec![
                        ts(*t).to_string(),
                        stamp(&m.header.stamp).to_string(),
                        k.to_string(),
                        p.time_from_start.as_s().to_string(),
                    ];
                    for a in [&p.positions, &p.velocities, &p.accelerations] {
                        row.extend(
                            (0..joints.len())
                                .map(|i| a.get(i).map_or(String::new(), |v| v.to_string())),
                        );
                    }
                    lines.push(row.join(","));
                }
            }
        }
        "visualization_msgs/msg/MarkerArray" => {
            lines.push("t_s,ns,id,type,pose.position.x,pose.position.y,pose.position.z,scale.x,scale.y,scale.z,points,text".into());
            for (t, m) in log.read::<MarkerArray>(topic)? {
                for k in &m.markers {
                    let p = k.pose.position;
                    lines.push(format!(
                        "{},{},{},{},{},{},{},{},{},{},{},{}",
                        ts(t),
                        text(&k.ns),
                        k.id,
                        k.r#type,
                        p.x,
                        p.y,
                        p.z,
                        k.scale.x,
                        k.scale.y,
                        k.scale.z,
                        k.points.len(),
                        text(&k.text)
                    ));
                }
            }
        }
        "std_msgs/msg/String" => {
            lines.push("t_s,data".into());
            for (t, m) in log.read::<StringMsg>(topic)? {
                lines.push(format!("{},{}", ts(t), text(&m.data)));
            }
        }
        "diagnostic_msgs/msg/DiagnosticArray" => {
            lines.push("t_s,header.stamp_s,name,level,message,values".into());
            for (t, m) in log.read::<DiagnosticArray>(topic)? {
                for s in &m.status {
                    let kv: Vec<String> = s
                        .values
                        .iter()
                        .map(|v| format!("{}={}", v.key, v.value))
                        .collect();
                    lines.push(format!(
                        "{},{},{},{},{},{}",
                        ts(t),
                        stamp(&m.header.stamp),
                        text(&s.name),
                        s.level,
                        text(&s.message),
                        text(&kv.join(";"))
                    ));
                }
            }
        }
        other => {
            log.raw(topic)?;
            return Err(LogError::Decode {
                path: log.path().to_path_buf(),
                topic: topic.into(),
                index: 0,
                t_ns: 0,
                cause: format!(
                    "type {other:?} has no CSV form (these do: {})",
                    CSV_TYPES.join(", ")
                ),
            });
        }
    }
    for l in &lines {
        writeln!(w, "{l}").map_err(io(log))?;
    }
    w.flush().map_err(io(log))?;
    Ok(lines.len() - 1)
}
