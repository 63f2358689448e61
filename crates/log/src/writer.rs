//! The MCAP writer: ROS 2 messages on named channels, `cdr` encoded with
//! `ros2msg` schemas, in zstd-compressed chunks with message and chunk
//! indexes and a summary (statistics, channels, metadata index).
//!
//! How it works: [`LogWriter`] wraps the `mcap` crate's writer (profile
//! `ros2`). A channel is added the first time a topic is written (its
//! schema once per type, from [`super::ros2msg_schema`]); every message is
//! the link's CDR ([`acroboter_link::encode`]) with a log time in nanoseconds of
//! the run's clock. Compression runs on the calling thread (no worker
//! threads: the output is the same bytes on every run).

use super::{ros2msg_schema, LogError, Topic};
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{Seek, Write};

/// Target size of a chunk before compression, bytes.
pub const CHUNK_BYTES: u64 = 256 * 1024;

/// zstd's level: 1, its fastest, whose tables are small (the writer's
/// memory stays about 1 MB however long the run).
pub const ZSTD_LEVEL: u32 = 1;

/// The nanoseconds of `t_s` seconds on the run's clock (negative and
/// non-finite times are 0).
pub fn t_ns_of(t_s: f64) -> u64 {
    if t_s.is_finite() && t_s > 0.0 {
        (t_s * 1e9).round() as u64
    } else {
        0
    }
}

/// A log being written (see the module notes).
pub struct LogWriter<W: Write + Seek> {
    mcap: mcap::Writer<W>,
    /// (topic, channel id, next sequence number).
    channels: Vec<(&'static str, u16, u32)>,
    /// (type name, schema id).
    schemas: Vec<(&'static str, u16)>,
    messages: u64,
}

fn mcap_err(e: mcap::McapError) -> LogError {
    LogError::Write(e.to_string())
}

impl<W: Write + Seek> LogWriter<W> {
    /// A log written into `w` (a file, or a cursor).
    pub fn new(w: W) -> Result<LogWriter<W>, LogError> {
        let mcap = mcap::WriteOptions::new()
            .profile("ros2")
            .library(format!("acroboter {}", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(ZSTD_LEVEL)
            .compression_threads(0)
            .chunk_size(Some(CHUNK_BYTES))
            .create(w)
            .map_err(mcap_err)?;
        Ok(LogWriter {
            mcap,
            channels: Vec::new(),
            schemas: Vec::new(),
            messages: 0,
        })
    }

    fn channel(&mut self, topic: &Topic) -> Result<usize, LogError> {
        if let Some(i) = self.channels.iter().position(|c| c.0 == topic.name) {
            return Ok(i);
        }
        let schema = match self.schemas.iter().find(|s| s.0 == topic.type_name) {
            Some(s) => s.1,
            None => {
                let text = ros2msg_schema(topic.type_name).ok_or_else(|| {
                    LogError::Write(format!(
                        "{}: no definition of {}",
                        topic.name, topic.type_name
                    ))
                })?;
                let id = self
                    .mcap
                    .add_schema(topic.type_name, "ros2msg", text.as_bytes())
                    .map_err(mcap_err)?;
                self.schemas.push((topic.type_name, id));
                id
            }
        };
        let id = self
            .mcap
            .add_channel(schema, topic.name, "cdr", &BTreeMap::new())
            .map_err(mcap_err)?;
        self.channels.push((topic.name, id, 0));
        Ok(self.channels.len() - 1)
    }

    /// Write `msg` on `topic` at `t_ns` (log and publish time) of the run's clock.
    pub fn write<T: Serialize>(
        &mut self,
        topic: &Topic,
        t_ns: u64,
        msg: &T,
    ) -> Result<(), LogError> {
        let data = acroboter_link::encode(msg).map_err(|e| LogError::Write(e.to_string()))?;
        let i = self.channel(topic)?;
        let (_, channel_id, seq) = &mut self.channels[i];
        let header = mcap::records::MessageHeader {
            channel_id: *channel_id,
            sequence: *seq,
            log_time: t_ns,
            publish_time: t_ns,
        };
        *seq = seq.wrapping_add(1);
        self.mcap
            .write_to_known_channel(&header, &data)
            .map_err(mcap_err)?;
        self.messages += 1;
        Ok(())
    }

    /// Messages written so far.
    pub fn messages(&self) -> u64 {
        self.messages
    }

    /// A metadata record `name` of `values`.
    pub fn metadata(
        &mut self,
        name: &str,
        values: BTreeMap<String, String>,
    ) -> Result<(), LogError> {
        self.mcap
            .write_metadata(&mcap::records::Metadata {
                name: name.to_string(),
                metadata: values,
            })
            .map_err(mcap_err)
    }

    /// Close the log (the last chunk, the indexes, the summary and the
    /// footer) and give back what it was written into.
    pub fn finish(mut self) -> Result<W, LogError> {
        self.mcap.finish().map_err(mcap_err)?;
        Ok(self.mcap.into_inner())
    }
}
