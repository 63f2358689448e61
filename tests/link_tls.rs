//! The robot link's secure mode end to end: `acroboter robot` in its own
//! process listening on `tls/127.0.0.1:PORT` with mutual authentication, and
//! this test's nodes on the other end over loopback (multicast scouting off).
//! The certificates are made here (rcgen): a CA, the robot's (CN `robot`,
//! SAN `localhost` and `127.0.0.1`), an `operator`'s and an `observer`'s, and
//! a rogue CA with an `operator` of its own.
//!
//! What must hold: a peer with a certificate from the CA sees the robot's
//! liveliness and its joint states; a peer whose certificate another CA
//! signed, and a plain TCP peer, see nothing; with `--operator operator`, the
//! observer still reads the robot but its enable and trajectory never reach
//! it, while the operator's move the winch.

// Helpers here are test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use acroboter::link::{
    Bool, DiagnosticArray, Duration as RosDuration, Empty, Header, JointState, JointTrajectory,
    JointTrajectoryPoint, LinkConfig, Node, Publisher, Subscription, Time, TlsFiles, BOOL,
    DIAGNOSTIC_ARRAY, EMPTY, JOINT_STATE, JOINT_TRAJECTORY,
};
use rcgen::{
    BasicConstraints, CertificateParams, CertifiedIssuer, DnType, ExtendedKeyUsagePurpose, IsCa,
    KeyPair, KeyUsagePurpose,
};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

/// A CA (its certificate written as `<name>.crt`) that signs leaf certificates.
struct Ca {
    issuer: CertifiedIssuer<'static, KeyPair>,
}

impl Ca {
    fn new(dir: &Path, name: &str) -> Ca {
        let mut params = CertificateParams::new(Vec::<String>::new()).unwrap();
        params.is_ca = IsCa::Ca(BasicConstraints::Unconstrained);
        params
            .distinguished_name
            .push(DnType::CommonName, format!("{name} test CA"));
        params.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign];
        let issuer = CertifiedIssuer::self_signed(params, KeyPair::generate().unwrap()).unwrap();
        std::fs::write(dir.join(format!("{name}.crt")), issuer.pem()).unwrap();
        Ca { issuer }
    }

    /// A certificate with common name `cn` (and `sans`), as `<file>.crt` and `<file>.key`.
    fn sign(&self, dir: &Path, file: &str, cn: &str, sans: &[&str]) {
        let mut params =
            CertificateParams::new(sans.iter().map(|s| s.to_string()).collect::<Vec<_>>()).unwrap();
        params.distinguished_name.push(DnType::CommonName, cn);
        params.key_usages = vec![KeyUsagePurpose::DigitalSignature];
        params.extended_key_usages = vec![
            ExtendedKeyUsagePurpose::ServerAuth,
            ExtendedKeyUsagePurpose::ClientAuth,
        ];
        let key = KeyPair::generate().unwrap();
        let cert = params.signed_by(&key, &self.issuer).unwrap();
        std::fs::write(dir.join(format!("{file}.crt")), cert.pem()).unwrap();
        std::fs::write(dir.join(format!("{file}.key")), key.serialize_pem()).unwrap();
    }
}

/// The test's certificates in a temporary folder.
struct Pki {
    dir: tempfile::TempDir,
}

impl Pki {
    fn new() -> Pki {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let ca = Ca::new(d, "ca");
        ca.sign(d, "robot", "robot", &["localhost", "127.0.0.1"]);
        ca.sign(d, "operator", "operator", &[]);
        ca.sign(d, "observer", "observer", &[]);
        let rogue = Ca::new(d, "rogue_ca");
        rogue.sign(d, "rogue_operator", "operator", &[]);
        Pki { dir }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    /// The files of `who`, trusting the real CA.
    fn files(&self, who: &str) -> TlsFiles {
        TlsFiles {
            ca: self.path("ca.crt"),
            cert: self.path(&format!("{who}.crt")),
            key: self.path(&format!("{who}.key")),
        }
    }
}

/// The robot process; killed when dropped.
struct Robot(Child);

impl Drop for Robot {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The robot on `tls/127.0.0.1:port` with the robot's certificate.
fn robot(pki: &Pki, port: u16, extra: &[&str]) -> Robot {
    let log = std::fs::File::create(pki.path(&format!("robot{port}.log"))).unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_acroboter"))
        .args(["robot", "--plant", "double", "--exit-after", "60"])
        .arg("--listen")
        .arg(format!("tls/127.0.0.1:{port}"))
        .arg("--tls-ca")
        .arg(pki.path("ca.crt"))
        .arg("--tls-cert")
        .arg(pki.path("robot.crt"))
        .arg("--tls-key")
        .arg(pki.path("robot.key"))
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
    reset: Publisher,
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
        reset: node.publisher("reset", EMPTY).unwrap(),
        joints: node.subscribe("joint_states", JOINT_STATE, 4096).unwrap(),
        diagnostics: node.subscribe("diagnostics", DIAGNOSTIC_ARRAY, 64).unwrap(),
        node,
    }
}

fn tls_peer(pki: &Pki, port: u16, who: &str) -> Peer {
    peer(
        format!("tls/127.0.0.1:{port}"),
        Some(pki.files(who)),
        &format!("test_{who}"),
    )
}

impl Peer {
    /// Wait until the robot's joint states arrive.
    fn wait_for_robot(&self) -> JointState {
        let t = Instant::now();
        loop {
            if let Some(r) = self.joints.latest() {
                return r.msg;
            }
            assert!(
                t.elapsed() < Duration::from_secs(15),
                "no joint_states from the robot"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// The robot's newest diagnostics as (key, value) pairs, waiting for one.
    fn diagnostics(&self) -> Vec<(String, String)> {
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

    /// Hold enable for `s` seconds at 50 Hz, returning the joint states seen.
    fn hold(&self, s: f64) -> Vec<JointState> {
        let t = Instant::now();
        let mut seen = Vec::new();
        while t.elapsed().as_secs_f64() < s {
            self.enable.put(&Bool { data: true }).unwrap();
            seen.extend(self.joints.take().into_iter().map(|r| r.msg));
            std::thread::sleep(Duration::from_millis(20));
        }
        seen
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

/// The winch from `from_m` to `to_m` over 2 s, starting now.
fn winch_move(from_m: f64, to_m: f64) -> JointTrajectory {
    let point = |t_s: f64, q: f64| JointTrajectoryPoint {
        positions: vec![q],
        velocities: Vec::new(),
        accelerations: Vec::new(),
        effort: Vec::new(),
        time_from_start: RosDuration::from_s(t_s),
    };
    JointTrajectory {
        header: Header {
            stamp: Time::from_s(0.0),
            frame_id: "world".into(),
        },
        joint_names: vec!["mc".into()],
        points: vec![point(0.0, from_m), point(2.0, to_m)],
    }
}

#[test]
fn a_certificate_from_the_ca_connects_and_sees_the_robot() {
    let pki = Pki::new();
    let port = free_port();
    let _robot = robot(&pki, port, &["--operator", "operator"]);
    let p = tls_peer(&pki, port, "operator");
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
}

#[test]
fn a_certificate_from_another_ca_and_a_plain_tcp_peer_are_refused() {
    let pki = Pki::new();
    let port = free_port();
    let _robot = robot(&pki, port, &[]);
    // The robot is up: a peer with a certificate from the CA hears it.
    let good = tls_peer(&pki, port, "observer");
    let _ = good.wait_for_robot();
    // Trusting the robot's CA but holding a certificate the rogue CA signed.
    let rogue = peer(
        format!("tls/127.0.0.1:{port}"),
        Some(TlsFiles {
            ca: pki.path("ca.crt"),
            cert: pki.path("rogue_operator.crt"),
            key: pki.path("rogue_operator.key"),
        }),
        "rogue",
    );
    // No certificate at all: plain TCP to the TLS port.
    let plain = peer(format!("tcp/127.0.0.1:{port}"), None, "plain");
    let watches = [
        rogue.node.watch("robot").unwrap(),
        plain.node.watch("robot").unwrap(),
    ];
    let t = Instant::now();
    while t.elapsed() < Duration::from_secs(4) {
        for (who, w) in ["rogue", "plain"].iter().zip(&watches) {
            assert!(!w.alive(), "the {who} peer sees the robot's token");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(
        rogue.joints.take().is_empty(),
        "the rogue peer got joint_states"
    );
    assert!(
        plain.joints.take().is_empty(),
        "the plain peer got joint_states"
    );
    assert!(rogue
        .node
        .graph()
        .unwrap()
        .iter()
        .all(|k| !k.ends_with("/robot")));
    // The good peer still hears the robot all along.
    assert!(!good.joints.take().is_empty());
}

#[test]
fn only_an_operator_commands_the_robot_and_an_observer_still_reads_it() {
    let pki = Pki::new();
    let port = free_port();
    let _robot = robot(&pki, port, &["--operator", "operator"]);
    let observer = tls_peer(&pki, port, "observer");
    let start = mc(&observer.wait_for_robot());
    let target = if (start - 0.5).abs() > 0.1 {
        0.5
    } else {
        start + 0.3
    };
    // The observer's enable and move never reach the robot.
    observer.hold(0.2);
    observer.trajectory.put(&winch_move(start, target)).unwrap();
    let seen = observer.hold(2.5);
    assert!(!seen.is_empty(), "the observer reads no joint states");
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
    // The operator's do. zenoh 1.10.2's TLS link can drop under traffic both
    // ways (eclipse-zenoh/zenoh#2557; README, Secure mode): the robot then
    // stops safely (watchdog) and the link comes back, so a dropped attempt is
    // reset and tried again (at most three); what is checked is who may
    // command, not the link's stability.
    let operator = tls_peer(&pki, port, "operator");
    let mut attempts = Vec::new();
    let mut watched: Vec<f64> = Vec::new();
    let mut arrived = false;
    for _ in 0..3 {
        let from = mc(&operator.wait_for_robot());
        operator.hold(0.2);
        operator.trajectory.put(&winch_move(from, target)).unwrap();
        let seen = operator.hold(2.8);
        watched.extend(observer.joints.take().iter().map(|r| mc(&r.msg)));
        let end = seen.last().map_or(f64::NAN, mc);
        let d = operator.diagnostics();
        let state = diag(&d, "state").to_string();
        attempts.push(format!(
            "mc {end} against {target} (from {from}), state {state}"
        ));
        arrived = (end - target).abs() < 0.01 && matches!(state.as_str(), "enabled" | "moving");
        if arrived {
            break;
        }
        operator.enable.put(&Bool { data: false }).unwrap();
        std::thread::sleep(Duration::from_millis(100));
        operator.reset.put(&Empty::default()).unwrap();
        std::thread::sleep(Duration::from_millis(500));
    }
    assert!(
        arrived,
        "the operator could not move the robot: {attempts:?}"
    );
    // The observer saw it move.
    assert!(
        watched.iter().any(|q| (q - target).abs() < 0.01),
        "the observer never saw mc at {target}: last {:?}",
        watched.last()
    );
}
