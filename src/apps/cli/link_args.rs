//! The flags every command on the robot link shares.

use crate::link::{LinkConfig, DEFAULT_NAMESPACE};
use anyhow::Result;
use clap::Args;

/// Where a command joins the link.
#[derive(Args, Clone, Debug)]
pub struct LinkArgs {
    /// Listen for peers on this endpoint, `tcp/HOST:PORT` (repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// Connect to a peer at this endpoint, `tcp/HOST:PORT` (repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// The ROS domain id.
    #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u32).range(0..=232))]
    pub domain: u32,
    /// The namespace of the topics.
    #[arg(long, default_value = DEFAULT_NAMESPACE)]
    pub namespace: String,
}

impl LinkArgs {
    /// The node's configuration as `node`; at least one endpoint.
    pub fn config(&self, node: &str) -> Result<LinkConfig> {
        if self.listen.is_empty() && self.connect.is_empty() {
            anyhow::bail!(
                "give --listen ENDPOINT or --connect ENDPOINT (e.g. --listen tcp/127.0.0.1:7447)"
            );
        }
        for e in &self.listen {
            crate::link::check_endpoint("--listen", e)?;
        }
        for e in &self.connect {
            crate::link::check_endpoint("--connect", e)?;
        }
        crate::link::check_namespace(&self.namespace)?;
        Ok(LinkConfig {
            listen: self.listen.clone(),
            connect: self.connect.clone(),
            domain: self.domain,
            namespace: self.namespace.clone(),
            node: node.into(),
        })
    }
}
