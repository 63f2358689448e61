//! The flags every command on the robot link shares: where to join it and,
//! in secure mode, the TLS files.

use crate::link::{LinkConfig, TlsFiles, DEFAULT_NAMESPACE};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// Where a command joins the link.
#[derive(Args, Clone, Debug)]
pub struct LinkArgs {
    /// Listen for peers on this endpoint, `tcp/HOST:PORT` (`tls/HOST:PORT`
    /// with the TLS files) (repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// Connect to a peer at this endpoint, `tcp/HOST:PORT` (`tls/HOST:PORT`
    /// with the TLS files; HOST must be a name or address in the peer's
    /// certificate) (repeatable).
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

    /// The node's configuration as `node`; at least one endpoint.
    pub fn config(&self, node: &str) -> Result<LinkConfig> {
        self.config_with_operators(node, &[])
    }

    /// The node's configuration as `node`, commanded only by `operators`
    /// (certificate common names; secure mode only, empty: anyone with a
    /// certificate from the CA). Every file and endpoint is checked here.
    pub fn config_with_operators(&self, node: &str, operators: &[String]) -> Result<LinkConfig> {
        if self.listen.is_empty() && self.connect.is_empty() {
            anyhow::bail!(
                "give --listen ENDPOINT or --connect ENDPOINT (e.g. --listen tcp/127.0.0.1:7447)"
            );
        }
        let config = LinkConfig {
            listen: self.listen.clone(),
            connect: self.connect.clone(),
            domain: self.domain,
            namespace: self.namespace.clone(),
            node: node.into(),
            tls: self.tls()?,
            operators: operators.to_vec(),
        };
        crate::link::check_secure(config.secure())?;
        crate::link::check_namespace(&self.namespace)?;
        Ok(config)
    }
}
