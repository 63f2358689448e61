//! The link's wire against an independent implementation: a Python peer on
//! eclipse-zenoh with rosbags' Jazzy typestore (tests/interop/ros2_peer.py),
//! in its own process, over loopback TCP with multicast scouting off.
//!
//! Both directions: it reads our `joint_states` (its CDR decoder, its own
//! key from its own RIHS01 hash, every attachment checked, our liveliness
//! tokens listed), and we read what it publishes (its CDR encoder). The type
//! hashes we compute from the definitions are the ones it computes.

use acroboter::link::{
    type_hash, Bool, Header, JointState, LinkConfig, Node, Time, BOOL, JOINT_STATE, MESSAGE_TYPES,
};
use std::process::Command;
use std::time::{Duration, Instant};

/// A free loopback port.
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

fn peer(args: &[&str]) -> serde_json::Value {
    let out = Command::new("python3")
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/interop/ros2_peer.py"
        ))
        .args(args)
        .output()
        .expect("python3 runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "ros2_peer.py {args:?}: {}\n{}\n{stdout}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("{e}: {stdout}"))
}

fn node(listen: &str, name: &str) -> Node {
    Node::open(LinkConfig {
        listen: vec![listen.to_string()],
        connect: Vec::new(),
        domain: 0,
        namespace: "/acroboter".into(),
        node: name.into(),
        ..LinkConfig::default()
    })
    .expect("the node opens")
}

#[test]
fn our_type_hashes_are_the_ones_rosbags_computes() {
    let theirs = peer(&["hashes"]);
    for t in MESSAGE_TYPES {
        assert_eq!(theirs[t.name].as_str(), Some(t.hash), "{}", t.name);
        assert_eq!(type_hash(t.name).as_deref(), Some(t.hash), "{}", t.name);
    }
}

#[test]
fn an_independent_peer_reads_our_joint_states_and_sees_our_graph() {
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let n = node(&endpoint, "robot");
    let publisher = n.publisher("joint_states", JOINT_STATE).expect("publisher");
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let s = stop.clone();
    let feeder = std::thread::spawn(move || {
        let mut k = 0u32;
        while !s.load(std::sync::atomic::Ordering::SeqCst) {
            let msg = JointState {
                header: Header {
                    stamp: Time::from_s(k as f64 * 0.01),
                    frame_id: "world".into(),
                },
                name: vec!["cu_x".into(), "cu_y".into(), "mc".into()],
                position: vec![0.6, 0.6, 0.8 + k as f64 * 1e-3],
                velocity: vec![0.0, 0.0, 0.1],
                effort: vec![0.0, 0.0, 30.4],
            };
            publisher.put(&msg).expect("put");
            k += 1;
            std::thread::sleep(Duration::from_millis(10));
        }
    });
    let seen = peer(&["listen", "--connect", &endpoint, "--seconds", "1.5"]);
    stop.store(true, std::sync::atomic::Ordering::SeqCst);
    feeder.join().expect("feeder");
    assert!(seen["samples"].as_u64().unwrap_or(0) > 50, "{seen}");
    assert_eq!(seen["bad_attachments"], 0, "{seen}");
    assert_eq!(seen["seq_increasing"], true, "{seen}");
    assert_eq!(seen["names"], serde_json::json!(["cu_x", "cu_y", "mc"]));
    let tokens: Vec<String> = seen["tokens"]
        .as_array()
        .expect("tokens")
        .iter()
        .filter_map(|t| t.as_str().map(String::from))
        .collect();
    assert!(
        tokens.iter().any(|t| t.contains("/NN/%/%acroboter/robot")),
        "no node token: {tokens:?}"
    );
    assert!(
        tokens.iter().any(|t| t.contains("/MP/%/%acroboter/robot/%acroboter%joint_states/sensor_msgs::msg::dds_::JointState_/RIHS01_")),
        "no publisher token: {tokens:?}"
    );
}

#[test]
fn we_read_what_an_independent_peer_publishes() {
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let n = node(&endpoint, "app_side");
    let enable = n.subscribe::<Bool>("enable", BOOL, 256).expect("sub");
    // The peer needs joint states to start: give it some, on the winch.
    let publisher = n.publisher("joint_states", JOINT_STATE).expect("publisher");
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let s = stop.clone();
    let feeder = std::thread::spawn(move || {
        while !s.load(std::sync::atomic::Ordering::SeqCst) {
            let msg = JointState {
                name: vec!["mc".into()],
                position: vec![0.8],
                velocity: vec![0.0],
                effort: vec![30.0],
                ..Default::default()
            };
            publisher.put(&msg).expect("put");
            std::thread::sleep(Duration::from_millis(10));
        }
    });
    let started = Instant::now();
    let out = peer(&["command", "--connect", &endpoint, "--mc", "0.9", "--enable"]);
    stop.store(true, std::sync::atomic::Ordering::SeqCst);
    feeder.join().expect("feeder");
    assert_eq!(out["start"], 0.8, "{out}");
    let got = enable.take();
    assert!(
        got.len() > 50,
        "{} enables in {:?}",
        got.len(),
        started.elapsed()
    );
    assert!(got.iter().all(|r| r.msg.data), "a false enable");
    let seqs: Vec<i64> = got
        .iter()
        .filter_map(|r| r.attachment.map(|a| a.sequence_number))
        .collect();
    assert_eq!(
        seqs.len(),
        got.len(),
        "an enable without a valid attachment"
    );
    assert!(seqs.windows(2).all(|w| w[1] > w[0]), "{seqs:?}");
    assert_eq!(enable.bad_samples(), 0);
}
