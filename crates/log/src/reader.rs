//! Reading a log back: its channels, metadata and messages, each channel's
//! in time order and decoded to this crate's structs; a truncated or
//! corrupted file is reported with the byte offset where it breaks and how
//! many messages were read before it.
//!
//! How it works: the file is read whole and walked record by record from
//! the magic (opcode, length, body: the framing the `mcap` crate's
//! [`mcap::parse_record`] parses), so the offset of every record is known; a
//! chunk is uncompressed here into exactly the size its header states (at
//! most [`MAX_CHUNK_BYTES`]), checked against its CRC, and walked the same
//! way, every record's stated length within what is left (the crate's
//! `ChunkReader` reserves whatever a corrupted length claims: a panic on a
//! capacity overflow, or an allocation of that size). A chunk cut short (a
//! writer stopped while filling it: its length is still the placeholder, or
//! claims more than the file holds) is read as far as its compressed data
//! inflates, each whole record kept. The data section's
//! CRC (in `DataEnd`) and the summary's (in the footer) are checked too. [`Log::open`] refuses a file
//! with any break; [`Log::open_recovering`] keeps what came before it (and
//! says where it broke: [`Log::broken`]). Any MCAP with `cdr` channels reads
//! (schema names are only compared when decoding asks for a type).

use super::chunk::{chunk_content, chunk_records, le_u64};
use serde::de::DeserializeOwned;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Largest chunk inflated, bytes (a hostile header cannot ask for more).
pub const MAX_CHUNK_BYTES: u64 = 1 << 30;

/// Why a log could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The file could not be read.
    #[error("{}: {cause}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        cause: std::io::Error,
    },
    /// The file breaks at `offset`.
    #[error("{}: byte {offset}: {rule} ({recovered} messages recovered before it)", path.display())]
    Broken {
        /// The file.
        path: PathBuf,
        /// Where it breaks, bytes from the start.
        offset: u64,
        /// What is wrong there.
        rule: String,
        /// Messages read before it.
        recovered: usize,
    },
    /// A topic the log does not have.
    #[error("{}: no topic {topic} (it has {have})", path.display())]
    NoTopic {
        /// The file.
        path: PathBuf,
        /// The topic asked for.
        topic: String,
        /// The topics it has.
        have: String,
    },
    /// A message that does not decode as the type asked for.
    #[error("{}: {topic} message {index} (log time {t_ns} ns): {cause}", path.display())]
    Decode {
        /// The file.
        path: PathBuf,
        /// Its topic.
        topic: String,
        /// Its place in the channel, 0-based.
        index: usize,
        /// Its log time, ns.
        t_ns: u64,
        /// Why.
        cause: String,
    },
    /// Writing a log failed.
    #[error("writing the log: {0}")]
    Write(String),
}

/// One channel of a log.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ChannelInfo {
    /// Its topic.
    pub topic: String,
    /// Its schema's name (the message type), empty without a schema.
    pub type_name: String,
    /// The schema's encoding (`ros2msg`).
    pub schema_encoding: String,
    /// The schema's text.
    pub schema: String,
    /// The messages' encoding (`cdr`).
    pub message_encoding: String,
    /// Messages read.
    pub count: usize,
    /// The first and last log time, ns (0 without messages).
    pub first_ns: u64,
    /// The last log time, ns.
    pub last_ns: u64,
}

/// Where a file broke and what was kept of it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Broken {
    /// Bytes from the start.
    pub offset: u64,
    /// What is wrong there.
    pub rule: String,
    /// Messages read before it.
    pub recovered: usize,
}

/// A log read (see the module notes).
#[derive(Clone, Debug)]
pub struct Log {
    path: PathBuf,
    bytes: u64,
    channels: Vec<ChannelInfo>,
    /// Per channel: (log time ns, payload), in time order.
    messages: Vec<Vec<(u64, Vec<u8>)>>,
    metadata: Vec<(String, BTreeMap<String, String>)>,
    profile: String,
    broken: Option<Broken>,
}

/// The walk's state.
#[derive(Default)]
struct Walk {
    schemas: BTreeMap<u16, (String, String, String)>,
    /// Channel id → index in `channels`.
    ids: BTreeMap<u16, usize>,
    channels: Vec<ChannelInfo>,
    messages: Vec<Vec<(u64, Vec<u8>)>>,
    metadata: Vec<(String, BTreeMap<String, String>)>,
    profile: String,
    count: usize,
}

impl Walk {
    fn record(&mut self, rec: mcap::records::Record<'_>) -> Result<(), String> {
        use mcap::records::Record;
        match rec {
            Record::Header(h) => self.profile = h.profile,
            Record::Schema { header, data } => {
                let text = String::from_utf8_lossy(&data).into_owned();
                self.schemas
                    .entry(header.id)
                    .or_insert((header.name, header.encoding, text));
            }
            Record::Channel(c) => {
                if self.ids.contains_key(&c.id) {
                    return Ok(());
                }
                let (type_name, schema_encoding, schema) = match c.schema_id {
                    0 => Default::default(),
                    id => self.schemas.get(&id).cloned().ok_or(format!(
                        "channel {} ({}) names schema {id}, not defined before it",
                        c.id, c.topic
                    ))?,
                };
                self.ids.insert(c.id, self.channels.len());
                self.channels.push(ChannelInfo {
                    topic: c.topic,
                    type_name,
                    schema_encoding,
                    schema,
                    message_encoding: c.message_encoding,
                    count: 0,
                    first_ns: 0,
                    last_ns: 0,
                });
                self.messages.push(Vec::new());
            }
            Record::Message { header, data } => {
                let &i = self.ids.get(&header.channel_id).ok_or(format!(
                    "a message on channel {}, not defined before it",
                    header.channel_id
                ))?;
                self.messages[i].push((header.log_time, data.into_owned()));
                self.count += 1;
            }
            Record::Metadata(m) => self.metadata.push((m.name, m.metadata)),
            _ => {}
        }
        Ok(())
    }
}

/// Walk `buf` (see the module notes): what was read, and where it broke.
fn walk(buf: &[u8]) -> (Walk, Option<(u64, String)>) {
    let mut w = Walk::default();
    let magic = mcap::MAGIC;
    if buf.is_empty() {
        return (
            w,
            Some((
                0,
                "an empty file: an MCAP log starts with its 8-byte magic".into(),
            )),
        );
    }
    if buf.len() < magic.len() || &buf[..magic.len()] != magic {
        return (
            w,
            Some((
                0,
                "not an MCAP file: it does not start with the MCAP magic (89 4D 43 41 50 30 0D 0A)"
                    .into(),
            )),
        );
    }
    let mut pos = magic.len();
    loop {
        let at = pos as u64;
        let left = buf.len() - pos;
        if left == 0 {
            return (
                w,
                Some((
                    at,
                    "the file ends before the footer and closing magic (truncated)".into(),
                )),
            );
        }
        if left < 9 {
            return (
                w,
                Some((
                    at,
                    format!(
                        "a record's opcode and length cut short: {left} of 9 bytes (truncated)"
                    ),
                )),
            );
        }
        let op = buf[pos];
        let len = le_u64(&buf[pos + 1..pos + 9]);
        if len > (left - 9) as u64 && op == CHUNK_OPCODE {
            // A chunk cut short: its whole records are kept.
            let (n, why) = partial_chunk(&buf[pos + 9..], &mut w);
            let what = if len == u64::MAX {
                "a chunk still being written when the file ended (its length not yet filled in: the writer stopped)".to_string()
            } else {
                format!("a chunk claims {len} bytes, {} remain", left - 9)
            };
            return (
                w,
                Some((
                    at,
                    format!("{what}; its first {n} whole records read ({why}) (truncated)"),
                )),
            );
        }
        if len > (left - 9) as u64 {
            return (
                w,
                Some((
                    at,
                    format!(
                        "record 0x{op:02x} claims {len} bytes, {} remain (truncated or corrupted)",
                        left - 9
                    ),
                )),
            );
        }
        let body = &buf[pos + 9..pos + 9 + len as usize];
        let rec = match mcap::parse_record(op, body) {
            Ok(r) => r,
            Err(e) => return (w, Some((at, format!("record 0x{op:02x}: {e}")))),
        };
        use mcap::records::Record;
        match rec {
            Record::Chunk { header, data } => {
                if header.uncompressed_size > MAX_CHUNK_BYTES {
                    return (w, Some((at, format!("a chunk claims {} bytes uncompressed, over the {MAX_CHUNK_BYTES} read", header.uncompressed_size))));
                }
                let content = match chunk_content(&header, &data) {
                    Ok(c) => c,
                    Err(e) => return (w, Some((at, format!("chunk: {e}")))),
                };
                // A broken chunk is lost whole: its messages are not kept.
                let before: Vec<usize> = w.messages.iter().map(Vec::len).collect();
                let count = w.count;
                if let Err(e) = chunk_records(&content, |r| w.record(r)) {
                    for (m, n) in w.messages.iter_mut().zip(&before) {
                        m.truncate(*n);
                    }
                    w.count = count;
                    return (w, Some((at, format!("inside the chunk at byte {at}: {e}"))));
                }
            }
            Record::DataEnd(d) => {
                if d.data_section_crc != 0 {
                    let crc = crc32fast::hash(&buf[..pos]);
                    if crc != d.data_section_crc {
                        return (w, Some((at, format!("the data section's CRC is {crc:08x}, DataEnd records {:08x} (corrupted)", d.data_section_crc))));
                    }
                }
            }
            Record::Footer(f) => {
                let end = pos + 9 + len as usize;
                if f.summary_crc != 0 && f.summary_start != 0 {
                    let from = f.summary_start as usize;
                    // Up to and including the footer's summary_offset_start.
                    let to = pos + 9 + 16;
                    if from > to {
                        return (
                            w,
                            Some((
                                at,
                                format!("the footer's summary_start {from} lies after the footer"),
                            )),
                        );
                    }
                    let crc = crc32fast::hash(&buf[from..to]);
                    if crc != f.summary_crc {
                        return (w, Some((at, format!("the summary's CRC is {crc:08x}, the footer records {:08x} (corrupted)", f.summary_crc))));
                    }
                }
                if buf.len() < end + magic.len() || &buf[end..end + magic.len()] != magic {
                    return (
                        w,
                        Some((
                            end as u64,
                            "no closing magic after the footer (truncated or corrupted)".into(),
                        )),
                    );
                }
                return (w, None);
            }
            other => {
                if let Err(e) = w.record(other) {
                    return (w, Some((at, e)));
                }
            }
        }
        pos += 9 + len as usize;
    }
}

/// The opcode of a chunk record.
const CHUNK_OPCODE: u8 = 0x06;

/// What can be read of a chunk cut short (`body`: from its header to the
/// end of the file) into `w`: the header, then its records as far as the
/// compressed data that is there inflates (zstd's stream, up to where it
/// breaks off) and each record is whole. No CRC covers a part of a chunk:
/// each record is parsed and its lengths checked as in a whole one. The
/// records read and why the reading stopped.
fn partial_chunk(body: &[u8], w: &mut Walk) -> (usize, String) {
    use std::io::Read;
    // message_start_time, message_end_time, uncompressed_size, uncompressed_crc.
    let fixed = 8 + 8 + 8 + 4;
    if body.len() < fixed + 4 {
        return (0, "its header cut short".into());
    }
    let size = le_u64(&body[16..24]).min(MAX_CHUNK_BYTES);
    let name_len = u32::from_le_bytes([body[28], body[29], body[30], body[31]]) as usize;
    let data_at = fixed + 4 + name_len + 8;
    if body.len() < data_at {
        return (0, "its header cut short".into());
    }
    let compression = String::from_utf8_lossy(&body[fixed + 4..fixed + 4 + name_len]).into_owned();
    let data = &body[data_at..];
    let content = match compression.as_str() {
        "" => data[..data.len().min(size as usize)].to_vec(),
        "zstd" => {
            let mut out = Vec::new();
            let Ok(d) = zstd::stream::read::Decoder::with_buffer(data) else {
                return (0, "zstd could not start".into());
            };
            // Up to the stated size; an error is the end of what is there.
            let _ = d.take(size).read_to_end(&mut out);
            out
        }
        other => return (0, format!("compression {other:?} is not read")),
    };
    let mut n = 0;
    let mut pos = 0;
    let why = loop {
        let left = content.len() - pos;
        if left < 9 {
            break "the data ends there".to_string();
        }
        let op = content[pos];
        let len = le_u64(&content[pos + 1..pos + 9]);
        if len > (left - 9) as u64 {
            break "the data ends inside the next".to_string();
        }
        let rec = match mcap::parse_record(op, &content[pos + 9..pos + 9 + len as usize]) {
            Ok(r) => r,
            Err(e) => break format!("record 0x{op:02x}: {e}"),
        };
        if let Err(e) = w.record(rec) {
            break e;
        }
        n += 1;
        pos += 9 + len as usize;
    };
    (n, why)
}

impl Log {
    /// The log at `path`, whole: any break is an error
    /// ([`LogError::Broken`], with what would have been recovered).
    pub fn open(path: &Path) -> Result<Log, LogError> {
        let log = Log::open_recovering(path)?;
        match log.broken {
            Some(b) => Err(LogError::Broken {
                path: path.to_path_buf(),
                offset: b.offset,
                rule: b.rule,
                recovered: b.recovered,
            }),
            None => Ok(log),
        }
    }

    /// The log at `path`, with what precedes a break kept
    /// ([`Log::broken`] says where); only a file that cannot be read is an error.
    pub fn open_recovering(path: &Path) -> Result<Log, LogError> {
        let buf = std::fs::read(path).map_err(|cause| LogError::Io {
            path: path.to_path_buf(),
            cause,
        })?;
        Ok(Log::from_bytes(path, &buf))
    }

    /// The log in `buf` (named `path` in messages), breaks kept as in
    /// [`Log::open_recovering`].
    pub fn from_bytes(path: &Path, buf: &[u8]) -> Log {
        let (mut w, broke) = walk(buf);
        for (c, m) in w.channels.iter_mut().zip(w.messages.iter_mut()) {
            m.sort_by_key(|x| x.0);
            c.count = m.len();
            c.first_ns = m.first().map_or(0, |x| x.0);
            c.last_ns = m.last().map_or(0, |x| x.0);
        }
        Log {
            path: path.to_path_buf(),
            bytes: buf.len() as u64,
            broken: broke.map(|(offset, rule)| Broken {
                offset,
                rule,
                recovered: w.count,
            }),
            channels: w.channels,
            messages: w.messages,
            metadata: w.metadata,
            profile: w.profile,
        }
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The file's size, bytes.
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    /// The header's profile (`ros2`).
    pub fn profile(&self) -> &str {
        &self.profile
    }

    /// Where the file broke (only from [`Log::open_recovering`]).
    pub fn broken(&self) -> Option<&Broken> {
        self.broken.as_ref()
    }

    /// The channels, in the order they were defined.
    pub fn channels(&self) -> &[ChannelInfo] {
        &self.channels
    }

    /// The channel of `topic`.
    pub fn channel(&self, topic: &str) -> Option<&ChannelInfo> {
        self.channels.iter().find(|c| c.topic == topic)
    }

    /// The metadata records: (name, keys and values).
    pub fn metadata(&self) -> &[(String, BTreeMap<String, String>)] {
        &self.metadata
    }

    /// The last metadata record `name` (a log's final record, written at
    /// its end; the one written at its start where it was cut short).
    pub fn metadata_named(&self, name: &str) -> Option<&BTreeMap<String, String>> {
        self.metadata
            .iter()
            .rev()
            .find(|m| m.0 == name)
            .map(|m| &m.1)
    }

    /// Messages read, all channels.
    pub fn message_count(&self) -> usize {
        self.channels.iter().map(|c| c.count).sum()
    }

    /// The first and last log time over all channels, ns (`None` without messages).
    pub fn span_ns(&self) -> Option<(u64, u64)> {
        let with: Vec<&ChannelInfo> = self.channels.iter().filter(|c| c.count > 0).collect();
        let first = with.iter().map(|c| c.first_ns).min()?;
        let last = with.iter().map(|c| c.last_ns).max()?;
        Some((first, last))
    }

    fn index(&self, topic: &str) -> Result<usize, LogError> {
        self.channels
            .iter()
            .position(|c| c.topic == topic)
            .ok_or_else(|| LogError::NoTopic {
                path: self.path.clone(),
                topic: topic.into(),
                have: self
                    .channels
                    .iter()
                    .map(|c| c.topic.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// `topic`'s payloads in time order: (log time ns, CDR bytes).
    pub fn raw(&self, topic: &str) -> Result<&[(u64, Vec<u8>)], LogError> {
        Ok(&self.messages[self.index(topic)?])
    }

    /// `topic`'s messages in time order, decoded as `T` (the CDR of
    /// [`acroboter_link::decode`]): (log time ns, message).
    pub fn read<T: DeserializeOwned>(&self, topic: &str) -> Result<Vec<(u64, T)>, LogError> {
        let i = self.index(topic)?;
        let c = &self.channels[i];
        if c.message_encoding != "cdr" {
            return Err(LogError::Decode {
                path: self.path.clone(),
                topic: topic.into(),
                index: 0,
                t_ns: c.first_ns,
                cause: format!(
                    "message encoding {:?}: only cdr is read",
                    c.message_encoding
                ),
            });
        }
        self.messages[i]
            .iter()
            .enumerate()
            .map(|(index, (t, data))| {
                acroboter_link::decode::<T>(data)
                    .map(|m| (*t, m))
                    .map_err(|e| LogError::Decode {
                        path: self.path.clone(),
                        topic: topic.into(),
                        index,
                        t_ns: *t,
                        cause: e.to_string(),
                    })
            })
            .collect()
    }
}
