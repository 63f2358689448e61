//! The robot link's round trip on loopback: a `ping` (`std_msgs/Header`) put
//! by one node, echoed as `pong` by another in the same process, received
//! back by the first: two Zenoh sessions over TCP on 127.0.0.1, CDR and the
//! attachment both ways. The time shown is one round trip.
//!
//! Then the command-to-measurement round trip through a real robot process:
//! `acroboter robot` (this build's binary) spawned on loopback, 1 000 pings
//! at 100 Hz answered by its 1 kHz loop (the same loop that takes commands
//! and publishes state), p50 and p99 printed, and the robot's real-time
//! margin from its `diagnostics` (`cycle_work_ms_p99` against `step_ms`,
//! `overruns`) while it ran.
//!
//! And the robot's check of the largest trajectory it takes (65 536 points
//! on three joints, every interpolated piece bounded against the limits)
//! before it is spliced in, work the robot's loop waits on.
//!
//! Run: `cargo bench --bench link`.
#![allow(missing_docs, clippy::unwrap_used)] // criterion_group! makes an undocumented pub fn; a failed setup should stop the bench

use acroboter::inputs::{percentile, PlantKind, Scene};
use acroboter::link::{
    joint_set, DiagnosticArray, Header, LinkConfig, Node, Time, TrajectoryExecutor,
    DIAGNOSTIC_ARRAY, HEADER,
};
use criterion::{criterion_group, criterion_main, Criterion};

#[path = "../tests/common/robot.rs"]
mod robot;
use robot::RobotProcess;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

fn node(listen: Vec<String>, connect: Vec<String>, name: &str) -> Node {
    Node::open(LinkConfig {
        listen,
        connect,
        domain: 0,
        namespace: "/acroboter".into(),
        node: name.into(),
        ..LinkConfig::default()
    })
    .unwrap()
}

fn bench_link(c: &mut Criterion) {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .unwrap()
        .port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let robot = node(vec![endpoint.clone()], Vec::new(), "robot");
    let app = node(Vec::new(), vec![endpoint], "app");
    let robot_ping = robot.subscribe::<Header>("ping", HEADER, 64).unwrap();
    let robot_pong = robot.publisher("pong", HEADER).unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    let echo = std::thread::spawn(move || {
        while !s.load(Ordering::SeqCst) {
            for r in robot_ping.take() {
                robot_pong.put(&r.msg).unwrap();
            }
            std::hint::spin_loop();
        }
    });
    let ping = app.publisher("ping", HEADER).unwrap();
    let pong = app.subscribe::<Header>("pong", HEADER, 64).unwrap();
    // Wait for the two sessions to find each other.
    let t = Instant::now();
    loop {
        ping.put(&Header::default()).unwrap();
        std::thread::sleep(Duration::from_millis(20));
        if !pong.take().is_empty() || t.elapsed() > Duration::from_secs(10) {
            break;
        }
    }
    let mut k = 0u32;
    c.bench_function("link_round_trip_loopback", |b| {
        b.iter(|| {
            k += 1;
            ping.put(&Header {
                stamp: Time { sec: 0, nanosec: k },
                frame_id: String::new(),
            })
            .unwrap();
            let t = Instant::now();
            loop {
                if pong.take().iter().any(|r| r.msg.stamp.nanosec == k) {
                    break;
                }
                if t.elapsed() > Duration::from_secs(1) {
                    break; // a lost ping counts as one second
                }
                std::hint::spin_loop();
            }
        })
    });
    stop.store(true, Ordering::SeqCst);
    echo.join().unwrap();
}

fn bench_robot_process(_c: &mut Criterion) {
    let robot = RobotProcess::start(&["--plant", "double"]);
    let endpoint = robot.endpoint.clone();
    let app = node(Vec::new(), vec![endpoint], "bench_app");
    let ping = app.publisher("ping", HEADER).unwrap();
    let pong = app.subscribe::<Header>("pong", HEADER, 256).unwrap();
    let diagnostics = app
        .subscribe::<DiagnosticArray>("diagnostics", DIAGNOSTIC_ARRAY, 64)
        .unwrap();
    let t = Instant::now();
    loop {
        ping.put(&Header::default()).unwrap();
        std::thread::sleep(Duration::from_millis(50));
        if !pong.take().is_empty() {
            break;
        }
        assert!(t.elapsed() < Duration::from_secs(20), "no robot");
    }
    let started = Instant::now();
    let mut sent: Vec<f64> = Vec::new();
    let mut rtt_s: Vec<f64> = Vec::new();
    for k in 0..1000u32 {
        ping.put(&Header {
            stamp: Time { sec: 0, nanosec: k },
            frame_id: k.to_string(),
        })
        .unwrap();
        sent.push(started.elapsed().as_secs_f64());
        let next = Duration::from_millis(10) * (k + 1);
        while started.elapsed() < next {
            for r in pong.take() {
                if let Ok(i) = r.msg.frame_id.parse::<usize>() {
                    if let Some(s) = sent.get(i) {
                        rtt_s.push(started.elapsed().as_secs_f64() - s);
                    }
                }
            }
            std::thread::sleep(Duration::from_micros(50));
        }
    }
    let lost = 1000 - rtt_s.len();
    rtt_s.sort_by(f64::total_cmp);
    let p = |q| percentile(&rtt_s, q).unwrap_or(f64::NAN);
    let (p50, p99) = (p(0.5), p(0.99));
    let d = diagnostics.latest().expect("the robot's diagnostics").msg;
    let value = |k: &str| d.value(k).unwrap_or("?").to_string();
    println!(
        "robot_process_round_trip: {} pings at 100 Hz, p50 {:.3} ms, p99 {:.3} ms, lost {lost}; \
         robot real-time margin: cycle work p99 {} ms against a {} ms step, {} overruns",
        rtt_s.len(),
        p50 * 1e3,
        p99 * 1e3,
        value("cycle_work_ms_p99"),
        value("step_ms"),
        value("overruns"),
    );
}

fn bench_executor_check(c: &mut Criterion) {
    let scene = Scene::prototype();
    let joints = joint_set(&scene, PlantKind::Single);
    let traj = TrajectoryExecutor::largest_wave();
    let mut group = c.benchmark_group("executor_check");
    group.sample_size(10);
    group.bench_function("largest_trajectory_65536_points_3_joints", |b| {
        b.iter(|| {
            let mut e =
                TrajectoryExecutor::new(PlantKind::Single, joints.clone(), &[0.0, 0.0, 0.9]);
            e.accept(&traj, 0.0, None).unwrap();
        })
    });
    group.finish();
}

criterion_group!(
    benches,
    bench_link,
    bench_robot_process,
    bench_executor_check
);
criterion_main!(benches);
