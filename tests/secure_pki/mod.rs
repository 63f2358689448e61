//! The certificates of the secure-mode tests, made here with rcgen in a
//! temporary folder: a CA, the robot's (CN `robot`, SAN `localhost` and
//! `127.0.0.1`), an `operator`'s and an `observer`'s, and a rogue CA with an
//! `operator` of its own. Shared by tests/link/link_tls.rs and
//! tests/link_quic_soak.rs.

// Test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used, dead_code)]

use acroboter::link::TlsFiles;
use rcgen::{
    BasicConstraints, CertificateParams, CertifiedIssuer, DnType, ExtendedKeyUsagePurpose, IsCa,
    KeyPair, KeyUsagePurpose,
};
use std::path::{Path, PathBuf};

/// A CA (its certificate written as `<name>.crt`) that signs leaf certificates.
pub struct Ca {
    issuer: CertifiedIssuer<'static, KeyPair>,
}

impl Ca {
    /// A self-signed CA named `name`.
    pub fn new(dir: &Path, name: &str) -> Ca {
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
    pub fn sign(&self, dir: &Path, file: &str, cn: &str, sans: &[&str]) {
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

/// The tests' certificates in a temporary folder.
pub struct Pki {
    dir: tempfile::TempDir,
}

impl Pki {
    /// A CA with the robot, an operator and an observer; a rogue CA with its operator.
    pub fn new() -> Pki {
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

    /// A file in the folder.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    /// The files of `who`, trusting the real CA.
    pub fn files(&self, who: &str) -> TlsFiles {
        TlsFiles {
            ca: self.path("ca.crt"),
            cert: self.path(&format!("{who}.crt")),
            key: self.path(&format!("{who}.key")),
        }
    }

    /// `--tls-ca … --tls-cert … --tls-key …` of `who`.
    pub fn flags(&self, who: &str) -> Vec<String> {
        let f = self.files(who);
        [
            ("--tls-ca", f.ca),
            ("--tls-cert", f.cert),
            ("--tls-key", f.key),
        ]
        .into_iter()
        .flat_map(|(flag, p)| [flag.to_string(), p.display().to_string()])
        .collect()
    }
}

/// A free loopback port, UDP and TCP (QUIC listens on UDP).
pub fn free_port() -> u16 {
    loop {
        let udp = std::net::UdpSocket::bind("127.0.0.1:0").expect("a free UDP port");
        let port = udp.local_addr().expect("its address").port();
        if std::net::TcpListener::bind(("127.0.0.1", port)).is_ok() {
            return port;
        }
    }
}

/// A smooth (minimum-jerk) move of the winch `mc` from `from_m` to `to_m`
/// over `duration_s`, starting now: 21 points with positions, velocities and
/// accelerations, at rest at both ends, well inside the winch's limits for
/// the distances the tests move.
pub fn winch_move(from_m: f64, to_m: f64, duration_s: f64) -> acroboter::link::JointTrajectory {
    use acroboter::link::{Duration as RosDuration, Header, JointTrajectoryPoint, Time};
    let d = to_m - from_m;
    let points = (0..=20)
        .map(|k| {
            let u = k as f64 / 20.0;
            let s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
            let ds = 30.0 * u * u * (1.0 - u) * (1.0 - u) / duration_s;
            let dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (duration_s * duration_s);
            JointTrajectoryPoint {
                positions: vec![from_m + d * s],
                velocities: vec![d * ds],
                accelerations: vec![d * dds],
                effort: Vec::new(),
                time_from_start: RosDuration::from_s(u * duration_s),
            }
        })
        .collect();
    acroboter::link::JointTrajectory {
        header: Header {
            stamp: Time::from_s(0.0),
            frame_id: "world".into(),
        },
        joint_names: vec!["mc".into()],
        points,
    }
}
