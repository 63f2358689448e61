//! The robot link's secure mode end to end: `acroboter robot` in its own
//! process listening on `quic/127.0.0.1:PORT` (and `tls/…` for peers that
//! speak only TLS) with mutual authentication, and this test's nodes on the
//! other end over loopback (multicast scouting off). The certificates are
//! made here (tests/secure_pki).
//!
//! What must hold: a peer with a certificate from the CA sees the robot's
//! liveliness and its joint states, and an operator's commands move it; a
//! peer whose certificate another CA signed, and a plain TCP peer, see
//! nothing; an observer (a certificate from the CA, not an operator) still
//! reads the robot but none of its commands reach it, on the exact keys or
//! on wildcard keys; `tls/` still connects, with the warning naming the
//! upstream issue; a secure robot needs an operator.

// Helpers here are test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use crate::secure_pki;

use acroboter::link::{
    encode, secure_entries, Bool, DiagnosticArray, JointState, LinkConfig, Node, Publisher, Secure,
    Subscription, TlsFiles, BOOL, DIAGNOSTIC_ARRAY, JOINT_STATE, JOINT_TRAJECTORY,
};
use secure_pki::{free_port, winch_move, Pki};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use zenoh::Wait;

/// The robot process; killed when dropped.
struct Robot(Child);

impl Drop for Robot {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The robot on `PROTO/127.0.0.1:port` with the robot's certificate; its
/// stderr in `robot<port>.log`.
fn robot(pki: &Pki, proto: &str, port: u16, extra: &[&str]) -> Robot {
    let log = std::fs::File::create(pki.path(&format!("robot{port}.log"))).unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_acroboter"))
        .args(["robot", "--plant", "double", "--exit-after", "60"])
        .arg("--listen")
        .arg(format!("{proto}/127.0.0.1:{port}"))
        .args(pki.flags("robot"))
        .args(extra)
        .stdout(Stdio::null())
        .stderr(log)
        .spawn()
        .expect("the robot starts");
    Robot(child)
}

/// This test's side of the link.
struct Peer {
    node: Node,
    enable: Publisher,
    trajectory: Publisher,
    joints: Subscription<JointState>,
    diagnostics: Subscription<DiagnosticArray>,
}

fn peer(endpoint: String, tls: Option<TlsFiles>, name: &str) -> Peer {
    let node = Node::open(LinkConfig {
        connect: vec![endpoint],
        node: name.into(),
        tls,
        ..LinkConfig::default()
    })
    .expect("the peer opens");
    Peer {
        enable: node.publisher("enable", BOOL).unwrap(),
        trajectory: node
            .publisher("joint_trajectory", JOINT_TRAJECTORY)
            .unwrap(),
        joints: node.subscribe("joint_states", JOINT_STATE, 4096).unwrap(),
        diagnostics: node.subscribe("diagnostics", DIAGNOSTIC_ARRAY, 64).unwrap(),
        node,
    }
}

fn secure_peer(pki: &Pki, proto: &str, port: u16, who: &str) -> Peer {
    peer(
        format!("{proto}/127.0.0.1:{port}"),
        Some(pki.files(who)),
        &format!("test_{who}"),
    )
}

/// A bare Zenoh session of `who` connected to `quic/127.0.0.1:port`, for
/// puts on keys no node would use (wildcards).
fn raw_session(pki: &Pki, port: u16, who: &str) -> zenoh::Session {
    let files = pki.files(who);
    let connect = vec![format!("quic/127.0.0.1:{port}")];
    let mut zc = zenoh::Config::default();
    let entries = secure_entries(Secure {
        listen: &[],
        connect: &connect,
        domain: 0,
        namespace: "/acroboter",
        tls: Some(&files),
        operators: &[],
    })
    .unwrap();
    for (key, value) in [
        ("mode", "\"peer\"".to_string()),
        ("scouting/multicast/enabled", "false".into()),
        ("listen/endpoints", "[]".into()),
        (
            "connect/endpoints",
            serde_json::to_string(&connect).unwrap(),
        ),
    ]
    .into_iter()
    .chain(entries)
    {
        zc.insert_json5(key, &value).unwrap();
    }
    zenoh::open(zc).wait().expect("the raw session opens")
}

impl Peer {
    /// Wait until the robot's joint states arrive.
    fn wait_for_robot(&self) -> JointState {
        crate::common::robot::first_joint_state(&self.joints)
    }

    /// The robot's newest diagnostics as (key, value) pairs, waiting for one.
    fn diagnostics(&self) -> Vec<(String, String)> {
        let _ = self.diagnostics.take();
        let t = Instant::now();
        loop {
            if let Some(d) = self.diagnostics.latest() {
                return d.msg.status[0]
                    .values
                    .iter()
                    .map(|kv| (kv.key.clone(), kv.value.clone()))
                    .collect();
            }
            assert!(t.elapsed() < Duration::from_secs(5), "no diagnostics");
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// Call `enable` every 20 ms for `s` seconds, returning the joint states seen.
    fn hold_with(&self, s: f64, mut enable: impl FnMut()) -> Vec<JointState> {
        let t = Instant::now();
        let mut seen = Vec::new();
        while t.elapsed().as_secs_f64() < s {
            enable();
            seen.extend(self.joints.take().into_iter().map(|r| r.msg));
            std::thread::sleep(Duration::from_millis(20));
        }
        seen
    }

    /// Hold enable on its own key for `s` seconds.
    fn hold(&self, s: f64) -> Vec<JointState> {
        self.hold_with(s, || self.enable.put(&Bool { data: true }).unwrap())
    }
}

fn diag<'a>(d: &'a [(String, String)], key: &str) -> &'a str {
    d.iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
        .unwrap_or_else(|| panic!("no {key} in {d:?}"))
}

fn mc(js: &JointState) -> f64 {
    let i = js.name.iter().position(|n| n == "mc").expect("mc");
    js.position[i]
}

/// A target for the winch 0.3 m from `start`, inside its range.
fn target_from(start: f64) -> f64 {
    if start > 0.9 {
        start - 0.3
    } else {
        start + 0.3
    }
}

/// The operator moves the winch from where it is to `target` (enable held
/// on its own key) and it arrives, enabled.
fn operator_moves(op: &Peer, target: f64) {
    let from = mc(&op.wait_for_robot());
    op.hold(0.2);
    op.trajectory.put(&winch_move(from, target, 2.0)).unwrap();
    let seen = op.hold(2.8);
    let end = seen.last().map_or(f64::NAN, mc);
    let d = op.diagnostics();
    assert!(
        (end - target).abs() < 0.01,
        "mc {end} against {target} (from {from}): {d:?}"
    );
    assert!(matches!(diag(&d, "state"), "enabled" | "moving"), "{d:?}");
}

#[test]
fn quic_a_certificate_from_the_ca_connects_sees_the_robot_and_an_operator_commands_it() {
    let pki = Pki::new();
    let port = free_port();
    let _robot = robot(&pki, "quic", port, &["--operator", "operator"]);
    let p = secure_peer(&pki, "quic", port, "operator");
    let watch = p.node.watch("robot").unwrap();
    let js = p.wait_for_robot();
    assert!(js.name.iter().any(|n| n == "mc"), "{js:?}");
    let t = Instant::now();
    while !watch.alive() {
        assert!(t.elapsed() < Duration::from_secs(10), "no robot token");
        std::thread::sleep(Duration::from_millis(20));
    }
    // The graph (a liveliness query) shows the robot's node and topics.
    let graph = p.node.graph().unwrap();
    assert!(
        graph
            .iter()
            .any(|k| k.contains("/NN/") && k.ends_with("/robot")),
        "{graph:?}"
    );
    assert!(
        graph
            .iter()
            .any(|k| k.contains("/MP/") && k.contains("joint_states")),
        "{graph:?}"
    );
    // The operator's commands move the winch, first time, and back.
    let start = mc(&js);
    operator_moves(&p, target_from(start));
    operator_moves(&p, start);
    // The link never went away.
    assert_eq!(watch.changes(), 1, "the robot's token came and went");
}

#[test]
fn quic_a_certificate_from_another_ca_and_a_plain_tcp_peer_are_refused() {
    let pki = Pki::new();
    let port = free_port();
    let _robot = robot(&pki, "quic", port, &["--operator", "operator"]);
    // The robot is up: a peer with a certificate from the CA hears it.
    let good = secure_peer(&pki, "quic", port, "observer");
    let _ = good.wait_for_robot();
    // Trusting the robot's CA but holding a certificate the rogue CA signed
    // (its common name is an operator's).
    let rogue = peer(
        format!("quic/127.0.0.1:{port}"),
        Some(TlsFiles {
            ca: pki.path("ca.crt"),
            cert: pki.path("rogue_operator.crt"),
            key: pki.path("rogue_operator.key"),
        }),
        "rogue",
    );
    // Trusting only the rogue CA: the robot's certificate is refused.
    let distrust = peer(
        format!("quic/127.0.0.1:{port}"),
        Some(TlsFiles {
            ca: pki.path("rogue_ca.crt"),
            cert: pki.path("rogue_operator.crt"),
            key: pki.path("rogue_operator.key"),
        }),
        "distrust",
    );
    // No certificate at all: plain TCP to the port.
    let plain = peer(format!("tcp/127.0.0.1:{port}"), None, "plain");
    let refused = [
        ("rogue", &rogue),
        ("distrust", &distrust),
        ("plain", &plain),
    ];
    let watches: Vec<_> = refused
        .iter()
        .map(|(_, p)| p.node.watch("robot").unwrap())
        .collect();
    // The rogue operator's enable and move must not reach the robot either.
    let start = mc(&good.wait_for_robot());
    let t = Instant::now();
    let mut sent = false;
    while t.elapsed() < Duration::from_secs(4) {
        rogue.enable.put(&Bool { data: true }).unwrap();
        if !sent && t.elapsed() > Duration::from_millis(300) {
            rogue
                .trajectory
                .put(&winch_move(start, target_from(start), 1.0))
                .unwrap();
            sent = true;
        }
        for ((who, _), w) in refused.iter().zip(&watches) {
            assert!(!w.alive(), "the {who} peer sees the robot's token");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    for (who, p) in refused {
        assert!(
            p.joints.take().is_empty(),
            "the {who} peer got joint_states"
        );
        assert!(
            p.node
                .graph()
                .unwrap()
                .iter()
                .all(|k| !k.ends_with("/robot")),
            "the {who} peer sees the robot in the graph"
        );
    }
    // The good peer still hears the robot all along; it never moved.
    let seen: Vec<JointState> = good.joints.take().into_iter().map(|r| r.msg).collect();
    assert!(!seen.is_empty());
    assert!(seen.iter().all(|js| (mc(js) - start).abs() < 1e-6));
    let d = good.diagnostics();
    assert_eq!(diag(&d, "state"), "idle", "{d:?}");
    assert_eq!(diag(&d, "enable_age_s"), "inf", "{d:?}");
}

#[test]
fn quic_an_observer_cannot_command_on_exact_or_wildcard_keys_and_an_operator_can() {
    let pki = Pki::new();
    let port = free_port();
    let _robot = robot(&pki, "quic", port, &["--operator", "operator"]);
    let observer = secure_peer(&pki, "quic", port, "observer");
    let start = mc(&observer.wait_for_robot());
    let target = target_from(start);
    // The observer's own keys: enable held, a move sent.
    observer.hold(0.2);
    observer
        .trajectory
        .put(&winch_move(start, target, 1.0))
        .unwrap();
    let mut seen = observer.hold(1.5);
    // Wildcard keys that cover the command topics, from the observer's
    // certificate: enable on each, a move on each.
    let raw = raw_session(&pki, port, "observer");
    let enable_cdr = encode(&Bool { data: true }).unwrap();
    let move_cdr = encode(&winch_move(start, target, 1.0)).unwrap();
    let enable_keys = [
        "**",
        "0/**",
        "0/acroboter/**",
        "0/acroboter/*/**",
        "0/acroboter/enable/**",
        "0/*/enable/*/*",
        "0/acroboter/enable/std_msgs::msg::dds_::Bool_/*",
    ];
    let move_keys = [
        "**",
        "0/acroboter/**",
        "0/acroboter/joint_trajectory/**",
        "0/*/joint_trajectory/*/*",
    ];
    for k in &move_keys {
        // Enable first, so a move that got through would be carried out.
        for e in &enable_keys {
            raw.put(*e, enable_cdr.clone()).wait().unwrap();
        }
        raw.put(*k, move_cdr.clone()).wait().unwrap();
        seen.extend(observer.hold_with(0.6, || {
            for e in &enable_keys {
                raw.put(*e, enable_cdr.clone()).wait().unwrap();
            }
        }));
    }
    seen.extend(observer.hold_with(1.0, || {
        for e in &enable_keys {
            raw.put(*e, enable_cdr.clone()).wait().unwrap();
        }
    }));
    assert!(
        seen.len() > 100,
        "the observer reads {} joint states",
        seen.len()
    );
    for js in &seen {
        assert!(
            (mc(js) - start).abs() < 1e-6,
            "mc moved: {} from {start}",
            mc(js)
        );
    }
    let d = observer.diagnostics();
    assert_eq!(diag(&d, "state"), "idle", "{d:?}");
    assert_eq!(diag(&d, "enable_age_s"), "inf", "{d:?}");
    // Refused on arrival by access control, not by the robot's safety rules.
    assert_eq!(diag(&d, "rejected_trajectories"), "0", "{d:?}");
    drop(raw);
    // The operator's commands arrive, on its own keys and on a wildcard
    // within a command topic (so the wildcards above were delivered as puts,
    // and refused for who sent them).
    let operator = secure_peer(&pki, "quic", port, "operator");
    let op_raw = raw_session(&pki, port, "operator");
    let from = mc(&operator.wait_for_robot());
    let hold = || {
        op_raw
            .put("0/acroboter/enable/**", enable_cdr.clone())
            .wait()
            .unwrap()
    };
    operator.hold_with(0.3, hold);
    let d = operator.diagnostics();
    assert_eq!(diag(&d, "state"), "enabled", "{d:?}");
    operator
        .trajectory
        .put(&winch_move(from, target, 2.0))
        .unwrap();
    let moved = operator.hold_with(2.8, hold);
    let end = moved.last().map_or(f64::NAN, mc);
    assert!((end - target).abs() < 0.01, "mc {end} against {target}");
    // The observer saw it move.
    let watched: Vec<f64> = observer.joints.take().iter().map(|r| mc(&r.msg)).collect();
    assert!(
        watched.iter().any(|q| (q - target).abs() < 0.01),
        "the observer never saw mc at {target}: last {:?}",
        watched.last()
    );
}

#[test]
fn tls_still_connects_for_peers_that_speak_only_tls_and_the_robot_warns() {
    let pki = Pki::new();
    let port = free_port();
    let _robot = robot(&pki, "tls", port, &["--operator", "operator"]);
    let p = secure_peer(&pki, "tls", port, "observer");
    let js = p.wait_for_robot();
    assert!(js.name.iter().any(|n| n == "mc"), "{js:?}");
    let log = std::fs::read_to_string(pki.path(&format!("robot{port}.log"))).unwrap();
    let warnings: Vec<&str> = log.lines().filter(|l| l.starts_with("warning:")).collect();
    assert_eq!(warnings.len(), 1, "{log}");
    assert!(
        warnings[0].contains(&format!("tls/127.0.0.1:{port}"))
            && warnings[0].contains("eclipse-zenoh/zenoh issue 2557")
            && warnings[0].contains("quic/"),
        "{log}"
    );
}

#[test]
fn a_secure_robot_needs_an_operator_and_quic_needs_the_files() {
    let pki = Pki::new();
    let out = Command::new(env!("CARGO_BIN_EXE_acroboter"))
        .args(["robot", "--exit-after", "5", "--listen", "quic/127.0.0.1:1"])
        .args(pki.flags("robot"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.starts_with("error: --operator") && err.contains("at least one operator"),
        "{err}"
    );
    let out = Command::new(env!("CARGO_BIN_EXE_acroboter"))
        .args(["robot", "--exit-after", "5", "--listen", "quic/127.0.0.1:1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("--listen quic/127.0.0.1:1") && err.contains("needs --tls-ca"),
        "{err}"
    );
    // Secure mode has no default endpoint.
    let out = Command::new(env!("CARGO_BIN_EXE_acroboter"))
        .args(["robot", "--exit-after", "5", "--operator", "operator"])
        .args(pki.flags("robot"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("secure mode has no default endpoint"), "{err}");
}
