//! The MCAP logs, read back by this crate's reader and by independent ones (Python mcap, rosbags, Foxglove's own libraries).

#[path = "../common/mod.rs"]
mod common;

mod log_mcap;
