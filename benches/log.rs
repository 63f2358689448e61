//! Writing an MCAP log: 10 000 `sensor_msgs/JointState` messages of six
//! joints (CDR, zstd chunks, indexes, summary) into memory; and a live
//! session's recording ([`LiveLog`]) of 100 s at 100 Hz (each
//! `joint_states` with its tensions, frame and plan, each `su_pose` with its
//! frame and the plan's SU: 7 messages per instant) after one trajectory
//! sent, the work the link client's thread does per message. criterion's
//! throughput is messages (`write_joint_states_10k`) or robot messages
//! taken off the link (`live_100s`) per second.
//!
//! Run: `cargo bench --bench log`.
#![allow(missing_docs, clippy::unwrap_used)] // criterion_group! makes an undocumented pub fn; a failed setup should stop the bench

use acroboter::link::{
    Duration, Header, JointState, JointTrajectory, JointTrajectoryPoint, Point, Pose, PoseStamped,
    Quaternion, Time,
};
use acroboter::log::{LiveLog, LogWriter, SIM_JOINT_STATES};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

const N: u64 = 10_000;

fn bench_log(c: &mut Criterion) {
    let names: Vec<String> = ["cu_x", "cu_y", "mc", "oc1", "oc2", "oc3"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut g = c.benchmark_group("log");
    g.throughput(Throughput::Elements(N));
    g.bench_function("write_joint_states_10k", |b| {
        b.iter(|| {
            let mut w = LogWriter::new(std::io::Cursor::new(Vec::new())).unwrap();
            for k in 0..N {
                let t = k as f64 * 0.01;
                let m = JointState {
                    header: Header {
                        stamp: Time::from_s(t),
                        frame_id: "world".into(),
                    },
                    name: names.clone(),
                    position: (0..6).map(|j| (t + j as f64).sin()).collect(),
                    velocity: (0..6).map(|j| (t + j as f64).cos()).collect(),
                    effort: vec![27.0; 6],
                };
                w.write(&SIM_JOINT_STATES, k * 10_000_000, &m).unwrap();
            }
            w.finish().unwrap().into_inner().len()
        })
    });
    let traj = JointTrajectory {
        header: Header::default(),
        joint_names: names.clone(),
        points: (0..=1000)
            .map(|k| JointTrajectoryPoint {
                positions: vec![k as f64 * 1e-3; 6],
                velocities: vec![0.1; 6],
                accelerations: vec![0.0; 6],
                effort: Vec::new(),
                time_from_start: Duration::from_s(k as f64 * 0.01),
            })
            .collect(),
    };
    g.throughput(Throughput::Elements(20_000));
    g.bench_function("live_100s", |b| {
        b.iter(|| {
            let mut log = LiveLog::new(std::io::Cursor::new(Vec::new()), None).unwrap();
            log.sent(&traj, None).unwrap();
            for k in 0..10_000u32 {
                let t = k as f64 * 0.01;
                let h = Header {
                    stamp: Time::from_s(t),
                    frame_id: "world".into(),
                };
                log.joint_states(&JointState {
                    header: h.clone(),
                    name: names.clone(),
                    position: (0..6).map(|j| (t + j as f64).sin()).collect(),
                    velocity: vec![0.0; 6],
                    effort: vec![27.0; 6],
                })
                .unwrap();
                log.su_pose(&PoseStamped {
                    header: h,
                    pose: Pose {
                        position: Point {
                            x: t.sin(),
                            y: t.cos(),
                            z: -1.0,
                        },
                        orientation: Quaternion::default(),
                    },
                })
                .unwrap();
            }
            log.finish(Default::default()).unwrap().into_inner().len()
        })
    });
    g.finish();
}

criterion_group!(benches, bench_log);
criterion_main!(benches);
