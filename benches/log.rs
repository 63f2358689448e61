//! Writing an MCAP log: 10 000 `sensor_msgs/JointState` messages of six
//! joints (CDR, zstd chunks, indexes, summary) into memory; criterion's
//! throughput is messages per second.
//!
//! Run: `cargo bench --bench log`.
#![allow(missing_docs, clippy::unwrap_used)] // criterion_group! makes an undocumented pub fn; a failed setup should stop the bench

use acroboter::link::{Header, JointState, Time};
use acroboter::log::{LogWriter, SIM_JOINT_STATES};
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
    g.finish();
}

criterion_group!(benches, bench_log);
criterion_main!(benches);
