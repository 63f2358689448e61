//! The link's secure mode: QUIC (or TLS) with mutual authentication, and
//! Zenoh's access control on who may command the robot.
//!
//! How it works: with [`TlsFiles`] (a CA certificate, the node's own
//! certificate and its private key, PEM) every endpoint is `quic/HOST:PORT`,
//! or `tls/HOST:PORT` for a peer that speaks only TLS, and the Zenoh session
//! gets `transport/link/tls` (Zenoh's QUIC link reads the same keys): the CA
//! as `root_ca_certificate`, the node's certificate and key on both sides
//! (`listen_*` and `connect_*`), `enable_mtls: true` (a listener refuses a
//! peer whose certificate the CA did not sign, a connector presents its own)
//! and `verify_name_on_connect: true` (the robot's certificate must name the
//! host connected to, as a DNS name or an IP address in its SAN). The files
//! are checked here before Zenoh opens, so a wrong path is one clear line.
//!
//! QUIC is the secure transport: Zenoh's QUIC link keeps each stream's send
//! and receive halves apart (quinn streams, the connection's state behind
//! quinn's own lock), so its reader and writer tasks share nothing
//! unsynchronised. Zenoh's TLS link reads and writes one rustls connection
//! from two tasks through an `UnsafeCell` (eclipse-zenoh/zenoh issue 2557),
//! which can drop the link or corrupt memory under traffic both ways:
//! [`tls_warning`] is the line a command prints when a `tls/` endpoint is used.
//!
//! With operators (certificate common names; the robot in secure mode needs
//! at least one) the node enables Zenoh's `access_control` (default deny)
//! on its side of every link:
//! any peer with a certificate from the CA may declare subscribers,
//! queryables and liveliness tokens, query, reply and follow the graph, the
//! node's own puts go out to everyone, and a peer may put on `ping`; only the
//! operators may put (or delete) on the command topics ([`COMMAND_TOPICS`]).
//! A put from anyone else on any other key is dropped on arrival. Zenoh
//! allows a put only where an allowed key expression includes the put's whole
//! key expression, so a non-operator's wildcard put (`0/acroboter/**`, `**`,
//! `0/acroboter/enable/*/*`) is dropped like any other.

use super::fully_qualified;
use serde_json::json;
use std::path::{Path, PathBuf};

/// A flag or option that secure mode refuses: its name, its value, the rule.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{option} {value}: {rule}")]
pub struct BadOption {
    /// The flag (`--tls-ca`, `--listen`, …).
    pub option: &'static str,
    /// Its value.
    pub value: String,
    /// Why not.
    pub rule: String,
}

/// Where a node joins the link, as secure mode checks it.
#[derive(Clone, Copy, Debug)]
pub struct Secure<'a> {
    /// Endpoints to listen on.
    pub listen: &'a [String],
    /// Endpoints to connect to.
    pub connect: &'a [String],
    /// The ROS domain.
    pub domain: u32,
    /// The topics' namespace.
    pub namespace: &'a str,
    /// The TLS files, if secure.
    pub tls: Option<&'a TlsFiles>,
    /// The operators' common names.
    pub operators: &'a [String],
}

/// The one-line warning printed when `endpoints` hold a `tls/` endpoint
/// (see the module notes), or `None`.
pub fn tls_warning<'a>(endpoints: impl IntoIterator<Item = &'a String>) -> Option<String> {
    let tls: Vec<&str> = endpoints
        .into_iter()
        .filter(|e| e.starts_with("tls/"))
        .map(String::as_str)
        .collect();
    (!tls.is_empty()).then(|| {
        format!(
            "warning: {}: zenoh's TLS link reads and writes one rustls connection from two tasks through an UnsafeCell (eclipse-zenoh/zenoh issue 2557: under traffic both ways it can drop the link or corrupt memory); use quic/HOST:PORT unless the peer speaks only TLS",
            tls.join(", ")
        )
    })
}

/// The PEM files of a node in secure mode.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TlsFiles {
    /// The certificate authority's certificate (`--tls-ca`): peers must
    /// present a certificate it signed.
    pub ca: PathBuf,
    /// This node's certificate (`--tls-cert`), signed by the CA.
    pub cert: PathBuf,
    /// This node's private key (`--tls-key`): PKCS#8, RSA or EC, unencrypted.
    pub key: PathBuf,
}

/// The topics only an operator may put on, when operators are given.
pub const COMMAND_TOPICS: [&str; 4] = ["joint_trajectory", "enable", "stop", "reset"];

/// The topics any peer with a certificate from the CA may put on.
pub const OPEN_TOPICS: [&str; 1] = ["ping"];

fn option(option: &'static str, value: impl Into<String>, rule: impl Into<String>) -> BadOption {
    BadOption {
        option,
        value: value.into(),
        rule: rule.into(),
    }
}

/// `path` (given as `flag`) is a readable file holding a PEM block whose
/// label is one of `labels`.
fn check_pem(
    flag: &'static str,
    path: &Path,
    labels: &[&str],
    what: &str,
) -> Result<(), BadOption> {
    let shown = path.display().to_string();
    let text = match std::fs::read(path) {
        Ok(bytes) => bytes,
        Err(e) => return Err(option(flag, shown, format!("cannot be read: {e}"))),
    };
    let text = String::from_utf8_lossy(&text);
    let found = labels.iter().any(|l| {
        let begin = format!("-----BEGIN {l}-----");
        let end = format!("-----END {l}-----");
        text.find(&begin)
            .is_some_and(|at| text[at + begin.len()..].contains(&end))
    });
    if found {
        Ok(())
    } else {
        Err(option(flag, shown, format!("must be {what} (PEM)")))
    }
}

impl TlsFiles {
    /// Each file is readable and PEM of the right kind.
    pub fn check(&self) -> Result<(), BadOption> {
        check_pem("--tls-ca", &self.ca, &["CERTIFICATE"], "a CA certificate")?;
        check_pem("--tls-cert", &self.cert, &["CERTIFICATE"], "a certificate")?;
        check_pem(
            "--tls-key",
            &self.key,
            &["PRIVATE KEY", "RSA PRIVATE KEY", "EC PRIVATE KEY"],
            "an unencrypted private key (PKCS#8, RSA or EC)",
        )
    }
}

/// `e` as `--listen` or `--connect` take it: `tcp/HOST:PORT`, or in secure
/// mode (`secure`) `quic/HOST:PORT` or `tls/HOST:PORT`.
pub fn check_endpoint_mode(
    option_name: &'static str,
    e: &str,
    secure: bool,
) -> Result<(), BadOption> {
    let parsed = e.split_once('/').and_then(|(proto, addr)| {
        let (host, port) = addr.rsplit_once(':')?;
        (!host.is_empty() && port.parse::<u16>().is_ok()).then_some(proto)
    });
    match (parsed, secure) {
        (Some("tcp"), false) | (Some("quic" | "tls"), true) => Ok(()),
        (Some(proto @ ("quic" | "tls")), false) => Err(option(
            option_name,
            e,
            format!("a {proto} endpoint needs --tls-ca, --tls-cert and --tls-key"),
        )),
        (Some("tcp"), true) => Err(option(
            option_name,
            e,
            "with --tls-ca, --tls-cert and --tls-key every endpoint must be quic/HOST:PORT (or tls/HOST:PORT for a peer that speaks only TLS; a plain tcp link would bypass them)",
        )),
        (_, false) => Err(option(
            option_name,
            e,
            "must be tcp/HOST:PORT, e.g. tcp/127.0.0.1:7447 (or quic/HOST:PORT with --tls-ca, --tls-cert and --tls-key)",
        )),
        (_, true) => Err(option(
            option_name,
            e,
            "must be quic/HOST:PORT, e.g. quic/127.0.0.1:7447 (or tls/HOST:PORT for a peer that speaks only TLS)",
        )),
    }
}

/// Everything about `config` that secure mode needs, before Zenoh opens:
/// the endpoints match the mode, the files are there, operators only with TLS.
pub fn check_secure(config: Secure<'_>) -> Result<(), BadOption> {
    let tls = config.tls.is_some();
    for e in config.listen {
        check_endpoint_mode("--listen", e, tls)?;
    }
    for e in config.connect {
        check_endpoint_mode("--connect", e, tls)?;
    }
    for cn in config.operators {
        if !tls {
            return Err(option(
                "--operator",
                cn.clone(),
                "needs --tls-ca, --tls-cert and --tls-key (a peer's common name is known only over TLS)",
            ));
        }
        if cn.trim().is_empty() || cn.chars().any(char::is_control) {
            return Err(option(
                "--operator",
                format!("{cn:?}"),
                "must be a certificate's common name (not empty, no control characters)",
            ));
        }
    }
    match config.tls {
        Some(files) => files.check(),
        None => Ok(()),
    }
}

fn path_str(flag: &'static str, p: &Path) -> Result<String, BadOption> {
    p.to_str()
        .map(str::to_string)
        .ok_or_else(|| option(flag, p.display().to_string(), "must be a UTF-8 path"))
}

/// The Zenoh configuration entries (key, JSON5 value) of secure mode for
/// `config`: none without TLS.
pub fn secure_entries(config: Secure<'_>) -> Result<Vec<(&'static str, String)>, BadOption> {
    let Some(files) = config.tls else {
        return Ok(Vec::new());
    };
    let q = |s: String| serde_json::Value::String(s).to_string();
    let ca = q(path_str("--tls-ca", &files.ca)?);
    let cert = q(path_str("--tls-cert", &files.cert)?);
    let key = q(path_str("--tls-key", &files.key)?);
    let mut v = vec![
        ("transport/link/tls/root_ca_certificate", ca),
        ("transport/link/tls/listen_certificate", cert.clone()),
        ("transport/link/tls/listen_private_key", key.clone()),
        ("transport/link/tls/connect_certificate", cert),
        ("transport/link/tls/connect_private_key", key),
        ("transport/link/tls/enable_mtls", "true".into()),
        ("transport/link/tls/verify_name_on_connect", "true".into()),
    ];
    if !config.operators.is_empty() {
        v.push((
            "access_control",
            access_control(config.domain, config.namespace, config.operators).to_string(),
        ));
    }
    Ok(v)
}

/// The key expression covering `topic` of any type in `domain`/`namespace`.
fn topic_keys(domain: u32, namespace: &str, topic: &str) -> String {
    let fq = fully_qualified(namespace, topic);
    format!("{domain}/{}/**", fq.trim_start_matches('/'))
}

/// Zenoh's `access_control` section: only `operators` (certificate common
/// names) may put on the command topics (see the module notes).
pub fn access_control(domain: u32, namespace: &str, operators: &[String]) -> serde_json::Value {
    let keys = |topics: &[&str]| -> Vec<String> {
        topics
            .iter()
            .map(|t| topic_keys(domain, namespace, t))
            .collect()
    };
    json!({
        "enabled": true,
        "default_permission": "deny",
        "rules": [
            {
                "id": "graph",
                "messages": [
                    "declare_subscriber", "declare_queryable", "query", "reply",
                    "liveliness_token", "liveliness_query", "declare_liveliness_subscriber",
                ],
                "flows": ["ingress", "egress"],
                "permission": "allow",
                // `**` does not match a verbatim chunk (`@…`): the graph's
                // liveliness keys are named on their own.
                "key_exprs": ["**", "@ros2_lv/**"],
            },
            {
                "id": "own_data",
                "messages": ["put", "delete"],
                "flows": ["egress"],
                "permission": "allow",
                "key_exprs": ["**"],
            },
            {
                "id": "open_topics",
                "messages": ["put"],
                "flows": ["ingress"],
                "permission": "allow",
                "key_exprs": keys(&OPEN_TOPICS),
            },
            {
                "id": "commands",
                "messages": ["put", "delete"],
                "flows": ["ingress"],
                "permission": "allow",
                "key_exprs": keys(&COMMAND_TOPICS),
            },
        ],
        "subjects": [
            { "id": "anyone" },
            { "id": "operators", "cert_common_names": operators },
        ],
        "policies": [
            { "id": "everyone", "rules": ["graph", "own_data", "open_topics"], "subjects": ["anyone"] },
            { "id": "operators", "rules": ["commands"], "subjects": ["operators"] },
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoints_follow_the_mode() {
        assert!(check_endpoint_mode("--listen", "tcp/127.0.0.1:7447", false).is_ok());
        assert!(check_endpoint_mode("--listen", "tls/localhost:7447", true).is_ok());
        assert!(check_endpoint_mode("--listen", "quic/localhost:7447", true).is_ok());
        assert!(check_endpoint_mode("--listen", "tcp/[::]:7447", false).is_ok());
        for proto in ["tls", "quic"] {
            let e = check_endpoint_mode("--listen", &format!("{proto}/localhost:7447"), false)
                .unwrap_err()
                .to_string();
            assert!(
                e.contains(&format!("--listen {proto}/localhost:7447")) && e.contains("--tls-ca"),
                "{e}"
            );
        }
        let e = check_endpoint_mode("--connect", "tcp/127.0.0.1:1", true)
            .unwrap_err()
            .to_string();
        assert!(e.contains("must be quic/HOST:PORT"), "{e}");
        assert!(check_endpoint_mode("--listen", "quic/:1", true).is_err());
        assert!(check_endpoint_mode("--listen", "udp/127.0.0.1:1", false).is_err());
        assert!(check_endpoint_mode("--listen", "tls/:1", true).is_err());
        assert!(check_endpoint_mode("--listen", "tls/h:99999", true).is_err());
    }

    #[test]
    fn a_tls_endpoint_is_named_in_one_warning_line() {
        let eps = [
            "quic/127.0.0.1:1".to_string(),
            "tls/127.0.0.1:2".to_string(),
        ];
        let w = tls_warning(&eps).expect("a warning");
        assert!(
            w.contains("tls/127.0.0.1:2")
                && !w.contains("quic/127.0.0.1:1")
                && w.contains("eclipse-zenoh/zenoh issue 2557")
                && !w.contains('\n'),
            "{w}"
        );
        assert_eq!(tls_warning(&eps[..1]), None);
    }

    #[test]
    fn the_access_control_names_the_command_keys() {
        let acl = access_control(3, "/acroboter", &["operator".into()]);
        let rules = acl["rules"].as_array().expect("rules");
        let commands = rules
            .iter()
            .find(|r| r["id"] == "commands")
            .expect("commands");
        assert_eq!(commands["key_exprs"][0], "3/acroboter/joint_trajectory/**");
        assert_eq!(acl["subjects"][1]["cert_common_names"][0], "operator");
        assert_eq!(topic_keys(0, "/", "stop"), "0/stop/**");
        // Zenoh takes it.
        let mut zc = zenoh::Config::default();
        zc.insert_json5("access_control", &acl.to_string())
            .expect("a valid access_control section");
    }
}
