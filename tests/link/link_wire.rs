//! The link's wire against independent implementations: a Python peer on
//! eclipse-zenoh with rosbags' Jazzy typestore (tests/interop/ros2_peer.py),
//! in its own process, over loopback TCP with multicast scouting off; and a
//! ROS 2 peer on zenoh-ros2-sdk (tests/interop/rmw_peer.py) meeting the robot
//! in a stock rmw_zenoh setup through `acroboter router`.
//!
//! Both directions: it reads our `joint_states` (its CDR decoder, its own
//! key from its own RIHS01 hash, every attachment checked, our liveliness
//! tokens listed), and we read what it publishes (its CDR encoder). The type
//! hashes we compute from the definitions are the ones it computes. The
//! zenoh-ros2-sdk peer uses rmw_zenoh's default session config, and so do
//! the robot and the router, started with no endpoint flag.

use acroboter::link::{
    gid_of, type_hash, Bool, Header, JointState, LinkConfig, Node, Time, BOOL, JOINT_STATE,
    MESSAGE_TYPES,
};
use std::process::{Child, Command, Stdio};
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

/// A process of ours, killed when dropped.
struct Proc(Child);

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn spawn(args: &[&str], log: &std::path::Path) -> Proc {
    let log = std::fs::File::create(log).expect("a log file");
    Proc(
        Command::new(env!("CARGO_BIN_EXE_acroboter"))
            .args(args)
            .stdout(Stdio::null())
            .stderr(log)
            .spawn()
            .expect("acroboter starts"),
    )
}

#[test]
fn a_zenoh_ros2_sdk_peer_meets_the_robot_through_acroboter_router_with_no_flags() {
    assert!(
        std::net::TcpListener::bind("127.0.0.1:7447").is_ok(),
        "port 7447 is taken (a Zenoh router already running?): this test runs its own"
    );
    let dir = tempfile::tempdir().expect("a temporary folder");
    // A domain of its own, so no other robot on this machine's router is met.
    let domain = (100 + std::process::id() % 100).to_string();
    let mut router = spawn(
        &["router", "--exit-after", "120"],
        &dir.path().join("router.log"),
    );
    let _robot = spawn(
        &[
            "robot",
            "--plant",
            "double",
            "--exit-after",
            "120",
            "--domain",
            &domain,
        ],
        &dir.path().join("robot.log"),
    );
    let out = Command::new("python3")
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/interop/rmw_peer.py"
        ))
        .args(["check", "--domain", &domain, "--seconds", "5"])
        .env_remove("ZENOH_SESSION_CONFIG_URI")
        .env_remove("ZENOH_CONFIG_OVERRIDE")
        .env_remove("ROS_DOMAIN_ID")
        .output()
        .expect("python3 runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let logs = ["router.log", "robot.log"]
        .map(|f| std::fs::read_to_string(dir.path().join(f)).unwrap_or_default());
    assert!(
        out.status.success(),
        "rmw_peer.py: {}\n{}\n{stdout}\n{logs:?}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let r: serde_json::Value =
        serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("{e}: {stdout}"));
    let ctx = format!("{r:#}\n{logs:?}");
    assert_eq!(r["errors"], serde_json::json!([]), "{ctx}");
    // rmw_zenoh's session: peer, multicast scouting off, a router to connect to.
    assert_eq!(r["session_mode"], "peer", "{ctx}");
    assert_eq!(r["session_multicast"], false, "{ctx}");
    assert_eq!(
        r["session_listen"],
        serde_json::json!(["tcp/localhost:0"]),
        "{ctx}"
    );
    // The graph: our node and topics with the SDK's own type hashes.
    assert_eq!(r["sdk_type_hash"], JOINT_STATE.hash, "{ctx}");
    assert_eq!(r["rosbags_type_hash"], JOINT_STATE.hash, "{ctx}");
    for (topic, ty) in [
        ("joint_states", "sensor_msgs/msg/JointState"),
        ("su_pose", "geometry_msgs/msg/PoseStamped"),
        ("diagnostics", "diagnostic_msgs/msg/DiagnosticArray"),
        ("joint_trajectory", "trajectory_msgs/msg/JointTrajectory"),
        ("enable", "std_msgs/msg/Bool"),
        ("stop", "std_msgs/msg/Empty"),
    ] {
        assert_eq!(
            r["topics"][format!("/acroboter/{topic}")],
            serde_json::json!([ty]),
            "{topic}: {ctx}"
        );
    }
    let nodes: Vec<&str> = r["nodes"]
        .as_array()
        .expect("nodes")
        .iter()
        .filter_map(|n| n.as_str())
        .collect();
    assert!(
        nodes.iter().any(|n| n.ends_with("/NN/%/%acroboter/robot")),
        "{ctx}"
    );
    assert_eq!(
        r["joint_states_publishers"],
        serde_json::json!([{
            "node": "robot", "namespace": "/acroboter",
            "type": "sensor_msgs/msg/JointState", "type_hash": JOINT_STATE.hash
        }]),
        "{ctx}"
    );
    // joint_states at 100 Hz, stamped on ROS time (the peer's clock).
    let rate = r["rate_hz"].as_f64().expect("rate_hz");
    assert!(rate >= 99.0, "joint_states at {rate:.1} Hz: {ctx}");
    let off = r["stamp_offset_max_abs_s"].as_f64().expect("stamps");
    assert!(
        off < 0.05,
        "a stamp {off:.3} s from the peer's clock: {ctx}"
    );
    // Every sample: a valid attachment and a Zenoh timestamp.
    let raw = r["raw_samples"].as_u64().unwrap_or(0);
    assert!(raw > 100, "{ctx}");
    assert_eq!(r["bad_attachments"], 0, "{ctx}");
    assert_eq!(r["zenoh_timestamps"].as_u64(), Some(raw), "{ctx}");
    let ts_off = r["zenoh_timestamp_offset_max_abs_s"].as_f64().expect("ts");
    assert!(ts_off < 0.5, "a Zenoh timestamp {ts_off:.3} s off: {ctx}");
    // The attachment's GID is XXH3-128 of the publisher's token, as the
    // xxhash package computes it and as we do.
    let token = r["joint_states_tokens"][0].as_str().expect("a token");
    assert_eq!(
        r["joint_states_tokens"].as_array().map(Vec::len),
        Some(1),
        "{ctx}"
    );
    let ours: String = gid_of(token).iter().map(|b| format!("{b:02x}")).collect();
    assert_eq!(r["token_gids"], serde_json::json!([ours]), "{ctx}");
    assert_eq!(r["attachment_gids"], serde_json::json!([ours]), "{ctx}");
    // The winch moved with a trajectory stamped now(), within a centimetre.
    let target = r["mc_target"].as_f64().expect("target");
    let end = r["mc_end"].as_f64().expect("end");
    assert!(
        (end - target).abs() < 0.01,
        "mc {end} against {target}: {ctx}"
    );
    // A second router on the port is one error line; Ctrl+C ends the first
    // cleanly.
    let second = Command::new(env!("CARGO_BIN_EXE_acroboter"))
        .args(["router", "--exit-after", "5"])
        .output()
        .expect("acroboter runs");
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(1), "{err}");
    assert!(
        err.starts_with("error: --listen tcp/[::]:7447: the router could not start")
            && err.trim_end().lines().count() == 1,
        "{err}"
    );
    let interrupted = Command::new("kill")
        .args(["-INT", &router.0.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(interrupted.success());
    let t = Instant::now();
    let status = loop {
        if let Some(s) = router.0.try_wait().expect("the router's status") {
            break s;
        }
        assert!(
            t.elapsed() < Duration::from_secs(5),
            "the router did not end on Ctrl+C"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(status.success(), "the router ended with {status}");
}
