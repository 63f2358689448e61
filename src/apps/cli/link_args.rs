//! The flags every command on the robot link shares: where to join it and,
//! in secure mode, the TLS files.
//!
//! Without `--listen` and `--connect` a command joins the link as an
//! rmw_zenoh node does (listen on `tcp/localhost:0`, connect to the router at
//! `tcp/localhost:7447`); any `--listen` or `--connect` replaces both
//! defaults, so the command listens and connects only where it is told.
//! Secure mode has no default: its endpoints are given.

use crate::link::{tls_warning, LinkConfig, TlsFiles, DEFAULT_NAMESPACE};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// Where a command joins the link.
#[derive(Args, Clone, Debug)]
pub struct LinkArgs {
    /// Listen for peers on this endpoint, `tcp/HOST:PORT`, or with the TLS
    /// files `quic/HOST:PORT` (`tls/HOST:PORT` for a peer that speaks only
    /// TLS) (repeatable). Without --listen and --connect: rmw_zenoh's
    /// defaults, listen on tcp/localhost:0 and connect to the router at
    /// tcp/localhost:7447; any --listen or --connect replaces both.
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// Connect to a peer or router at this endpoint, `tcp/HOST:PORT`, or with
    /// the TLS files `quic/HOST:PORT` (`tls/HOST:PORT` for a peer that speaks
    /// only TLS; HOST must be a name or address in the peer's certificate)
    /// (repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// The ROS domain id.
    #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u32).range(0..=232))]
    pub domain: u32,
    /// The namespace of the topics.
    #[arg(long, default_value = DEFAULT_NAMESPACE)]
    pub namespace: String,
    /// Secure mode: the CA certificate (PEM); peers must present a
    /// certificate it signed. With --tls-cert and --tls-key.
    #[arg(long, value_name = "FILE")]
    pub tls_ca: Option<PathBuf>,
    /// Secure mode: this node's certificate (PEM), signed by the CA.
    #[arg(long, value_name = "FILE")]
    pub tls_cert: Option<PathBuf>,
    /// Secure mode: this node's private key (PEM, unencrypted).
    #[arg(long, value_name = "FILE")]
    pub tls_key: Option<PathBuf>,
}

impl LinkArgs {
    /// The TLS files: all three flags or none.
    pub fn tls(&self) -> Result<Option<TlsFiles>> {
        match (&self.tls_ca, &self.tls_cert, &self.tls_key) {
            (None, None, None) => Ok(None),
            (Some(ca), Some(cert), Some(key)) => Ok(Some(TlsFiles {
                ca: ca.clone(),
                cert: cert.clone(),
                key: key.clone(),
            })),
            (ca, cert, key) => {
                let missing: Vec<&str> =
                    [("--tls-ca", ca), ("--tls-cert", cert), ("--tls-key", key)]
                        .iter()
                        .filter(|(_, v)| v.is_none())
                        .map(|(f, _)| *f)
                        .collect();
                anyhow::bail!(
                    "{}: missing; secure mode needs all three of --tls-ca, --tls-cert and --tls-key",
                    missing.join(", ")
                )
            }
        }
    }

    /// The node's configuration as `node` (an app: no access control).
    /// Every file and endpoint is checked here; a `tls/` endpoint prints
    /// [`tls_warning`]'s line on stderr.
    pub fn config(&self, node: &str) -> Result<LinkConfig> {
        self.build(node, &[])
    }

    /// The robot's configuration as `node`: in secure mode only `operators`
    /// (certificate common names, at least one) may command it; every other
    /// certificate from the CA only reads it.
    pub fn config_with_operators(&self, node: &str, operators: &[String]) -> Result<LinkConfig> {
        let config = self.build(node, operators)?;
        if config.tls.is_some() && operators.is_empty() {
            anyhow::bail!(
                "--operator: missing; secure mode needs at least one operator, the common name of a certificate that may command the robot (every other certificate from the CA only reads it)"
            );
        }
        Ok(config)
    }

    fn build(&self, node: &str, operators: &[String]) -> Result<LinkConfig> {
        let tls = self.tls()?;
        if tls.is_some() && self.listen.is_empty() && self.connect.is_empty() {
            anyhow::bail!(
                "give --listen ENDPOINT or --connect ENDPOINT: secure mode has no default endpoint (e.g. --listen quic/0.0.0.0:7447)"
            );
        }
        let config = LinkConfig {
            listen: self.listen.clone(),
            connect: self.connect.clone(),
            domain: self.domain,
            namespace: self.namespace.clone(),
            node: node.into(),
            tls,
            operators: operators.to_vec(),
        }
        .or_rmw_zenoh_endpoints();
        crate::link::check_secure(config.secure())?;
        crate::link::check_namespace(&self.namespace)?;
        if let Some(w) = tls_warning(config.listen.iter().chain(&config.connect)) {
            eprintln!("{w}");
        }
        Ok(config)
    }
}
