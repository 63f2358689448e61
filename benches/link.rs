//! The robot link's round trip on loopback: a `ping` (`std_msgs/Header`) put
//! by one node, echoed as `pong` by another in the same process, received
//! back by the first: two Zenoh sessions over TCP on 127.0.0.1, CDR and the
//! attachment both ways. The time shown is one round trip.
//!
//! Run: `cargo bench --bench link`. The robot process's own figures (its
//! cycle's work against its 1 ms step) are in its `diagnostics`
//! (`cycle_work_ms_p99`, `overruns`) and in `acroboter teleop`'s round trip.
#![allow(missing_docs, clippy::unwrap_used)] // criterion_group! makes an undocumented pub fn; a failed setup should stop the bench

use acroboter::link::{Header, LinkConfig, Node, Time, HEADER};
use criterion::{criterion_group, criterion_main, Criterion};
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

criterion_group!(benches, bench_link);
criterion_main!(benches);
