//! A ROS 2 node on Zenoh: one Zenoh session as rmw_zenoh opens it (peer
//! mode, multicast scouting off, timestamping on, listening and/or connecting
//! on the given endpoints), its liveliness token, and typed publishers and
//! subscriptions laid out as rmw_zenoh lays them out
//! ([`crate::Token`], [`crate::topic_key`]).
//!
//! How it works: [`Node::open`] opens the session and declares the node's
//! token (`NN`). rmw_zenoh's own endpoints are [`RMW_ZENOH_CONNECT`] (the
//! router on this machine) and [`RMW_ZENOH_LISTEN`]; [`Router`] is a Zenoh
//! router on [`ROUTER_LISTEN`], a stand-in for `rmw_zenohd`. Timestamping on
//! means every sample carries the session's Zenoh (HLC) timestamp. [`Node::publisher`] declares a Zenoh publisher on the topic's
//! key and an `MP` token; [`Publisher::put`] sends the message's CDR with the
//! 33-byte attachment (sequence number from 1, the source time, the GID).
//! [`Node::subscribe`] declares a subscriber and an `MS` token; samples are
//! decoded on Zenoh's thread and queued (bounded: the oldest are dropped when
//! the reader falls behind); a sample that does not decode is counted, never
//! a panic. [`Node::watch`] follows another node's liveliness token, which
//! Zenoh removes when that node's session ends or its link is lost. In
//! secure mode ([`LinkConfig::tls`]) the session's links are TLS with mutual
//! authentication and, with operators, Zenoh's access control decides who
//! may command the node ([`crate::secure_entries`]).

use super::{
    decode, encode, gid_of, topic_key, unix_now_ns, Attachment, Entity, MessageType, Token,
};
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, AtomicI64, AtomicU32, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use zenoh::Wait;

/// Errors of the link.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// An endpoint, namespace or other option that Zenoh refused.
    #[error("{option} {value}: {rule}")]
    Option {
        /// The option (`--listen`, `--connect`, …).
        option: &'static str,
        /// Its value.
        value: String,
        /// Why not.
        rule: String,
    },
    /// A flag of secure mode refused (see [`crate::BadOption`]).
    #[error(transparent)]
    Secure(#[from] super::BadOption),
    /// Zenoh failed (the session could not open, a declaration failed).
    #[error("zenoh: {0}")]
    Zenoh(String),
    /// A message could not be encoded.
    #[error(transparent)]
    Cdr(#[from] super::CdrError),
}

fn zerr(e: impl std::fmt::Display) -> LinkError {
    LinkError::Zenoh(e.to_string())
}

/// Where and as whom a node joins the link.
#[derive(Clone, Debug)]
pub struct LinkConfig {
    /// Endpoints to listen on (`tcp/127.0.0.1:7447`).
    pub listen: Vec<String>,
    /// Endpoints to connect to.
    pub connect: Vec<String>,
    /// The ROS domain id.
    pub domain: u32,
    /// The namespace of the topics (`/acroboter`).
    pub namespace: String,
    /// The node's name (`robot`, `acroboter_app`).
    pub node: String,
    /// Secure mode: TLS with mutual authentication (see [`crate::TlsFiles`]);
    /// then every endpoint is `quic/HOST:PORT` (or `tls/HOST:PORT`).
    pub tls: Option<super::TlsFiles>,
    /// With TLS, the certificate common names allowed to command this node
    /// (put on [`crate::COMMAND_TOPICS`]); empty: any certificate from the CA.
    pub operators: Vec<String>,
}

impl Default for LinkConfig {
    /// No endpoint, domain 0, [`DEFAULT_NAMESPACE`], node `acroboter_app`, plain TCP.
    fn default() -> LinkConfig {
        LinkConfig {
            listen: Vec::new(),
            connect: Vec::new(),
            domain: 0,
            namespace: DEFAULT_NAMESPACE.into(),
            node: "acroboter_app".into(),
            tls: None,
            operators: Vec::new(),
        }
    }
}

impl LinkConfig {
    /// The parts secure mode checks and configures.
    pub fn secure(&self) -> super::Secure<'_> {
        super::Secure {
            listen: &self.listen,
            connect: &self.connect,
            domain: self.domain,
            namespace: &self.namespace,
            tls: self.tls.as_ref(),
            operators: &self.operators,
        }
    }
}

/// The default namespace of the link's topics.
pub const DEFAULT_NAMESPACE: &str = "/acroboter";

/// Where an rmw_zenoh node connects by default: the Zenoh router on this
/// machine (`rmw_zenohd`, or `acroboter router`).
pub const RMW_ZENOH_CONNECT: &str = "tcp/localhost:7447";

/// Where an rmw_zenoh node listens by default: loopback, a port the system
/// picks (the router tells other nodes where, so they connect directly).
pub const RMW_ZENOH_LISTEN: &str = "tcp/localhost:0";

/// Where `rmw_zenohd` listens by default, and so [`Router`].
pub const ROUTER_LISTEN: &str = "tcp/[::]:7447";

impl LinkConfig {
    /// This configuration with rmw_zenoh's default endpoints
    /// ([`RMW_ZENOH_LISTEN`], [`RMW_ZENOH_CONNECT`]) when it has none; any
    /// endpoint given replaces both defaults.
    pub fn or_rmw_zenoh_endpoints(mut self) -> LinkConfig {
        if self.listen.is_empty() && self.connect.is_empty() {
            self.listen = vec![RMW_ZENOH_LISTEN.into()];
            self.connect = vec![RMW_ZENOH_CONNECT.into()];
        }
        self
    }
}

/// The Zenoh configuration entries (key, JSON5 value) of every session here:
/// rmw_zenoh's (multicast scouting off, timestamping on, keep retrying a peer
/// or router that is not there yet or went away) in `mode`.
fn session_entries(
    mode: &str,
    listen: &[String],
    connect: &[String],
) -> Vec<(&'static str, String)> {
    let json = |v: &[String]| serde_json::to_string(v).unwrap_or_else(|_| "[]".into());
    vec![
        ("mode", format!("{mode:?}")),
        ("scouting/multicast/enabled", "false".into()),
        ("timestamping/enabled", "true".into()),
        ("listen/endpoints", json(listen)),
        ("connect/endpoints", json(connect)),
        ("connect/timeout_ms", "-1".into()),
        ("connect/exit_on_failure", "false".into()),
        ("listen/exit_on_failure", "true".into()),
    ]
}

/// `e` as `--listen` or `--connect` take it without TLS: `tcp/HOST:PORT`
/// (see [`crate::check_endpoint_mode`] for secure mode).
pub fn check_endpoint(option: &'static str, e: &str) -> Result<(), LinkError> {
    Ok(super::check_endpoint_mode(option, e, false)?)
}

/// `ns` as `--namespace` takes it: starts with `/`, no empty part.
pub fn check_namespace(ns: &str) -> Result<(), LinkError> {
    if ns.starts_with('/') && !ns.contains("//") {
        Ok(())
    } else {
        Err(LinkError::Option {
            option: "--namespace",
            value: ns.to_string(),
            rule: "must start with / and have no empty part".into(),
        })
    }
}

/// A node on the link. See the module notes.
pub struct Node {
    session: zenoh::Session,
    config: LinkConfig,
    zid: String,
    next_id: AtomicU32,
    _token: zenoh::liveliness::LivelinessToken,
}

/// The liveliness token at `key` on `session`: what `ros2 node list` and
/// `ros2 topic list` see of an entity while it is held.
fn live_token(
    session: &zenoh::Session,
    key: String,
) -> Result<zenoh::liveliness::LivelinessToken, LinkError> {
    session.liveliness().declare_token(key).wait().map_err(zerr)
}

impl Node {
    /// Open the session and announce the node.
    pub fn open(config: LinkConfig) -> Result<Node, LinkError> {
        super::check_secure(config.secure())?;
        check_namespace(&config.namespace)?;
        let mut zc = zenoh::Config::default();
        for (key, value) in session_entries("peer", &config.listen, &config.connect)
            .into_iter()
            .chain(super::secure_entries(config.secure())?)
        {
            zc.insert_json5(key, &value).map_err(zerr)?;
        }
        let session = zenoh::open(zc).wait().map_err(zerr)?;
        let zid = session.zid().to_string();
        let token_key = Token {
            domain: config.domain,
            zid: &zid,
            node_id: 0,
            entity_id: 0,
            entity: Entity::Node,
            namespace: &config.namespace,
            node: &config.node,
            topic: None,
        }
        .key();
        let token = live_token(&session, token_key)?;
        Ok(Node {
            session,
            config,
            zid,
            next_id: AtomicU32::new(1),
            _token: token,
        })
    }

    /// The node's configuration.
    pub fn config(&self) -> &LinkConfig {
        &self.config
    }

    fn token(&self, entity: Entity, fq: &str, ty: &MessageType) -> String {
        Token {
            domain: self.config.domain,
            zid: &self.zid,
            node_id: 0,
            entity_id: self.next_id.fetch_add(1, Ordering::SeqCst),
            entity,
            namespace: &self.config.namespace,
            node: &self.config.node,
            topic: Some((fq, ty, 10)),
        }
        .key()
    }

    /// A publisher of `ty` on `topic` (relative to the namespace).
    pub fn publisher(&self, topic: &str, ty: MessageType) -> Result<Publisher, LinkError> {
        let fq = super::fully_qualified(&self.config.namespace, topic);
        let key = topic_key(self.config.domain, &fq, &ty);
        let token_key = self.token(Entity::Publisher, &fq, &ty);
        let gid = gid_of(&token_key);
        let token = live_token(&self.session, token_key)?;
        let inner = self
            .session
            .declare_publisher(key.clone())
            .wait()
            .map_err(zerr)?;
        Ok(Publisher {
            inner,
            key,
            gid,
            seq: AtomicI64::new(1),
            _token: token,
        })
    }

    /// A subscription to `ty` on `topic`, keeping at most `depth` messages
    /// not yet taken (older ones are dropped).
    pub fn subscribe<T: DeserializeOwned + Send + 'static>(
        &self,
        topic: &str,
        ty: MessageType,
        depth: usize,
    ) -> Result<Subscription<T>, LinkError> {
        let fq = super::fully_qualified(&self.config.namespace, topic);
        let key = topic_key(self.config.domain, &fq, &ty);
        let token_key = self.token(Entity::Subscription, &fq, &ty);
        let token = live_token(&self.session, token_key)?;
        let shared = Arc::new(Shared {
            queue: Mutex::new(VecDeque::new()),
            bad: AtomicU64::new(0),
            dropped: AtomicU64::new(0),
        });
        let s = shared.clone();
        let depth = depth.max(1);
        let inner = self
            .session
            .declare_subscriber(key.clone())
            .callback(move |sample| {
                let payload = sample.payload().to_bytes();
                let attachment = sample
                    .attachment()
                    .and_then(|a| Attachment::from_bytes(&a.to_bytes()));
                match decode::<T>(&payload) {
                    Ok(msg) => {
                        let mut q = s.queue.lock().unwrap_or_else(|e| e.into_inner());
                        // Numbered under the queue's lock: a sample numbered
                        // below `arrivals()` is in its queue.
                        let arrival = ARRIVAL.fetch_add(1, Ordering::SeqCst);
                        if q.len() >= depth {
                            q.pop_front();
                            s.dropped.fetch_add(1, Ordering::Relaxed);
                        }
                        q.push_back(Received {
                            msg,
                            attachment,
                            received_ns: unix_now_ns(),
                            arrival,
                        });
                    }
                    Err(_) => {
                        s.bad.fetch_add(1, Ordering::Relaxed);
                    }
                }
            })
            .wait()
            .map_err(zerr)?;
        Ok(Subscription {
            _inner: inner,
            _token: token,
            key,
            shared,
        })
    }

    /// A flag that is true while a node named `node` (in this node's domain
    /// and namespace) is on the link, following its liveliness token.
    pub fn watch(&self, node: &str) -> Result<Watch, LinkError> {
        let key = format!(
            "@ros2_lv/{}/*/*/*/NN/%/{}/{}",
            self.config.domain,
            super::mangle(self.config.namespace.trim_end_matches('/')),
            super::mangle(node)
        );
        let alive = Arc::new(AtomicBool::new(false));
        let changes = Arc::new(AtomicU64::new(0));
        let (a, c) = (alive.clone(), changes.clone());
        let inner = self
            .session
            .liveliness()
            .declare_subscriber(key)
            .history(true)
            .callback(move |sample| {
                let up = sample.kind() == zenoh::sample::SampleKind::Put;
                a.store(up, Ordering::SeqCst);
                c.fetch_add(1, Ordering::SeqCst);
            })
            .wait()
            .map_err(zerr)?;
        Ok(Watch {
            _inner: inner,
            alive,
            changes,
        })
    }

    /// The liveliness keys on the link now under `@ros2_lv/<domain>/**`
    /// (what `ros2 node list` and `ros2 topic list` read).
    pub fn graph(&self) -> Result<Vec<String>, LinkError> {
        let replies = self
            .session
            .liveliness()
            .get(format!("@ros2_lv/{}/**", self.config.domain))
            .timeout(std::time::Duration::from_millis(500))
            .wait()
            .map_err(zerr)?;
        let mut keys = Vec::new();
        while let Ok(r) = replies.recv() {
            if let Ok(s) = r.result() {
                keys.push(s.key_expr().to_string());
            }
        }
        keys.sort();
        Ok(keys)
    }
}

/// A Zenoh router, as `rmw_zenohd` runs one (see the module notes): it
/// routes between the sessions connected to it and tells each node where the
/// others listen, so nodes on one machine find each other with multicast
/// scouting off. It runs until dropped or [`Router::close`]d.
pub struct Router {
    session: zenoh::Session,
}

impl Router {
    /// A router listening on `listen` and connecting to the routers at
    /// `connect` (each `tcp/HOST:PORT`); an endpoint it cannot listen on
    /// (a port in use) is an error.
    pub fn open(listen: &[String], connect: &[String]) -> Result<Router, LinkError> {
        if listen.is_empty() {
            return Err(LinkError::Option {
                option: "--listen",
                value: String::new(),
                rule: "a router needs at least one endpoint to listen on".into(),
            });
        }
        for e in listen {
            check_endpoint("--listen", e)?;
        }
        for e in connect {
            check_endpoint("--connect", e)?;
        }
        let mut zc = zenoh::Config::default();
        for (key, value) in session_entries("router", listen, connect) {
            zc.insert_json5(key, &value).map_err(zerr)?;
        }
        let session = zenoh::open(zc).wait().map_err(|e| {
            // Zenoh's message without the source locations it appends.
            let e = e.to_string();
            let why = e.split(" at /").next().unwrap_or(&e).trim_end_matches('.');
            LinkError::Option {
                option: "--listen",
                value: listen.join(", "),
                rule: format!(
                    "the router could not start (is another router, e.g. rmw_zenohd, on that port?): {why}"
                ),
            }
        })?;
        Ok(Router { session })
    }

    /// The router's Zenoh id, lower-case hex.
    pub fn zid(&self) -> String {
        self.session.zid().to_string()
    }

    /// The Zenoh ids of the peers and routers connected to it now.
    pub fn connected(&self) -> Vec<String> {
        let info = self.session.info();
        let mut ids: Vec<String> = info
            .peers_zid()
            .wait()
            .chain(info.routers_zid().wait())
            .map(|z| z.to_string())
            .collect();
        ids.sort();
        ids
    }

    /// Close every link and stop routing.
    pub fn close(self) -> Result<(), LinkError> {
        self.session.close().wait().map_err(zerr)
    }
}

/// A publisher (see [`Node::publisher`]).
pub struct Publisher {
    inner: zenoh::pubsub::Publisher<'static>,
    key: String,
    gid: [u8; 16],
    seq: AtomicI64,
    _token: zenoh::liveliness::LivelinessToken,
}

impl Publisher {
    /// Send `msg` (CDR with the attachment).
    pub fn put<T: Serialize>(&self, msg: &T) -> Result<(), LinkError> {
        let payload = encode(msg)?;
        let att = Attachment {
            sequence_number: self.seq.fetch_add(1, Ordering::SeqCst),
            source_timestamp_ns: unix_now_ns(),
            source_gid: self.gid,
        };
        self.inner
            .put(payload)
            .attachment(att.to_bytes())
            .wait()
            .map_err(zerr)
    }

    /// The data key it publishes on.
    pub fn key(&self) -> &str {
        &self.key
    }
}

struct Shared<T> {
    queue: Mutex<VecDeque<Received<T>>>,
    bad: AtomicU64,
    dropped: AtomicU64,
}

/// A message received, with its attachment (if it had a valid one).
#[derive(Clone, Debug)]
pub struct Received<T> {
    /// The message.
    pub msg: T,
    /// Its attachment.
    pub attachment: Option<Attachment>,
    /// When it arrived, ns since the Unix epoch.
    pub received_ns: i64,
    /// Its place in the order samples arrived in this process, across every
    /// subscription (taken in the subscriber's callback from one counter).
    pub arrival: u64,
}

/// The process-wide arrival counter of [`Received::arrival`].
static ARRIVAL: AtomicU64 = AtomicU64::new(0);

/// How many samples this process has numbered so far: every sample with an
/// [`Received::arrival`] below it is already in its subscription's queue
/// (a reader that takes its queues after reading this and keeps back the
/// samples numbered from it on applies samples in arrival order).
pub fn arrivals() -> u64 {
    ARRIVAL.load(Ordering::SeqCst)
}

/// A subscription (see [`Node::subscribe`]).
pub struct Subscription<T> {
    _inner: zenoh::pubsub::Subscriber<()>,
    _token: zenoh::liveliness::LivelinessToken,
    key: String,
    shared: Arc<Shared<T>>,
}

impl<T> Subscription<T> {
    /// Every message received since the last call, oldest first.
    pub fn take(&self) -> Vec<Received<T>> {
        let mut q = self.shared.queue.lock().unwrap_or_else(|e| e.into_inner());
        q.drain(..).collect()
    }

    /// The newest message received since the last call (the others dropped).
    pub fn latest(&self) -> Option<Received<T>> {
        self.take().pop()
    }

    /// Samples that did not decode as the topic's type.
    pub fn bad_samples(&self) -> u64 {
        self.shared.bad.load(Ordering::Relaxed)
    }

    /// Messages dropped because the reader fell behind.
    pub fn dropped(&self) -> u64 {
        self.shared.dropped.load(Ordering::Relaxed)
    }

    /// The data key it listens on.
    pub fn key(&self) -> &str {
        &self.key
    }
}

/// Another node's presence (see [`Node::watch`]).
pub struct Watch {
    _inner: zenoh::pubsub::Subscriber<()>,
    alive: Arc<AtomicBool>,
    changes: Arc<AtomicU64>,
}

impl Watch {
    /// Whether the node is on the link now.
    pub fn alive(&self) -> bool {
        self.alive.load(Ordering::SeqCst)
    }

    /// How many times it appeared or went away.
    pub fn changes(&self) -> u64 {
        self.changes.load(Ordering::SeqCst)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rmw_zenoh_endpoints_are_the_default_and_any_endpoint_replaces_both() {
        let d = LinkConfig::default().or_rmw_zenoh_endpoints();
        assert_eq!(d.listen, vec![RMW_ZENOH_LISTEN.to_string()]);
        assert_eq!(d.connect, vec![RMW_ZENOH_CONNECT.to_string()]);
        let listen = LinkConfig {
            listen: vec!["tcp/127.0.0.1:7450".into()],
            ..LinkConfig::default()
        }
        .or_rmw_zenoh_endpoints();
        assert_eq!(listen.listen, vec!["tcp/127.0.0.1:7450".to_string()]);
        assert!(listen.connect.is_empty());
        let connect = LinkConfig {
            connect: vec!["tcp/10.0.0.2:7447".into()],
            ..LinkConfig::default()
        }
        .or_rmw_zenoh_endpoints();
        assert!(connect.listen.is_empty());
    }

    #[test]
    fn every_session_is_rmw_zenohs_and_zenoh_takes_it() {
        let e = session_entries(
            "peer",
            &[RMW_ZENOH_LISTEN.into()],
            &[RMW_ZENOH_CONNECT.into()],
        );
        let get = |k: &str| {
            e.iter()
                .find(|(key, _)| *key == k)
                .map(|(_, v)| v.as_str())
                .unwrap_or_else(|| panic!("no {k}"))
        };
        assert_eq!(get("mode"), "\"peer\"");
        assert_eq!(get("scouting/multicast/enabled"), "false");
        assert_eq!(get("timestamping/enabled"), "true");
        assert_eq!(get("connect/endpoints"), "[\"tcp/localhost:7447\"]");
        assert_eq!(get("listen/endpoints"), "[\"tcp/localhost:0\"]");
        for mode in ["peer", "router"] {
            let mut zc = zenoh::Config::default();
            for (k, v) in session_entries(mode, &[ROUTER_LISTEN.into()], &[]) {
                zc.insert_json5(k, &v)
                    .unwrap_or_else(|err| panic!("{k} = {v}: {err}"));
            }
        }
    }

    #[test]
    fn a_router_needs_an_endpoint_of_its_kind() {
        let e = Router::open(&[], &[]).err().expect("refused").to_string();
        assert!(
            e.starts_with("--listen") && e.contains("at least one"),
            "{e}"
        );
        let e = Router::open(&["udp/127.0.0.1:1".into()], &[])
            .err()
            .expect("refused")
            .to_string();
        assert!(e.contains("--listen udp/127.0.0.1:1"), "{e}");
        let e = Router::open(&[ROUTER_LISTEN.into()], &["quic/127.0.0.1:1".into()])
            .err()
            .expect("refused")
            .to_string();
        assert!(e.contains("--connect quic/127.0.0.1:1"), "{e}");
    }
}
