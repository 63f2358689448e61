//! A live session's recording: a [`LiveLog`] in a file, for the client's
//! thread and for `teleop`.
//!
//! How it works: [`Recording::create`] makes the folder and starts the log
//! in `FILE.part` beside the file (the scene's markers first);
//! [`Recording::finish`] writes the metadata, syncs and renames it to the
//! file, so a file already there stays as it was until the new one is
//! whole. [`free_log_path`] names a session's file by its start (UTC) and
//! never one that is taken.
//! Each call logs one message; the first write that fails ends the recording
//! (the error is kept for the operator to see, what was written stays in the
//! file and `acroboter log` recovers it) and the session goes on, since a
//! full disk must never stop a robot's operator. A session that dies
//! before the end leaves `FILE.part` without its summary and with what was
//! still in memory lost (the chunk being filled, at most
//! [`crate::log::CHUNK_BYTES`] before compression); `acroboter log` and
//! `view --log` read it up to its break and say where it breaks, and its
//! start record keeps the version, the clock and the hashes.

use crate::inputs::Scene;
use crate::link::{DiagnosticArray, JointState, JointTrajectory, PoseStamped};
use crate::log::{LiveLog, LogError, LogLevel};
use crate::planning::Path as SuPath;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A recording as the operator sees it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RecordingStatus {
    /// The file (being written as `FILE.part` while active).
    pub path: PathBuf,
    /// Messages written so far.
    pub messages: u64,
    /// Still recording (false once finished or failed).
    pub active: bool,
    /// Why it stopped early, if it did.
    pub error: Option<String>,
}

/// A live session being recorded (see the module notes).
pub struct Recording {
    log: Option<LiveLog<BufWriter<File>>>,
    status: RecordingStatus,
}

/// The file for a session started now in `dir`:
/// `dir/PREFIX-YYYYMMDD-HHMMSSZ.mcap`, or with `-2`, `-3`, … before `.mcap`
/// if that is taken (or being written).
pub fn free_log_path(dir: &Path, prefix: &str) -> PathBuf {
    let unix_s = crate::link::unix_now_ns().div_euclid(1_000_000_000);
    free_name(&dir.join(crate::log::dated_log_name(prefix, unix_s)))
}

fn part_of(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_os_string();
    name.push(".part");
    PathBuf::from(name)
}

/// `path`, or the first of `NAME-2.mcap`, `NAME-3.mcap`, … not taken.
fn free_name(path: &Path) -> PathBuf {
    let taken = |p: &Path| p.exists() || part_of(p).exists();
    if !taken(path) {
        return path.to_path_buf();
    }
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|s| format!(".{}", s.to_string_lossy()))
        .unwrap_or_default();
    (2..10_000)
        .map(|k| path.with_file_name(format!("{stem}-{k}{ext}")))
        .find(|p| !taken(p))
        .unwrap_or_else(|| path.to_path_buf())
}

/// Open `path.part` for a log that becomes `path` at [`commit_part`] (the
/// folder is made if need be).
pub fn open_part(path: &Path) -> Result<BufWriter<File>, LogError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|cause| LogError::Io {
            path: dir.to_path_buf(),
            cause,
        })?;
    }
    let part = part_of(path);
    let file = std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(true)
        .open(&part)
        .map_err(|cause| LogError::Io { path: part, cause })?;
    Ok(BufWriter::new(file))
}

/// Flush and sync `w` (from [`open_part`]) and rename `path.part` to `path`.
pub fn commit_part(mut w: BufWriter<File>, path: &Path) -> Result<(), LogError> {
    let part = part_of(path);
    let io = |cause| LogError::Io {
        path: part.clone(),
        cause,
    };
    w.flush().map_err(io)?;
    w.get_ref().sync_all().map_err(io)?;
    drop(w);
    std::fs::rename(&part, path).map_err(io)
}

impl Recording {
    /// Start recording into `path` (through `path.part`: see the module notes).
    pub fn create(path: &Path, scene: Option<&Scene>) -> Result<Recording, LogError> {
        let log = LiveLog::new(open_part(path)?, scene)?;
        Ok(Recording {
            status: RecordingStatus {
                path: path.to_path_buf(),
                messages: log.messages(),
                active: true,
                error: None,
            },
            log: Some(log),
        })
    }

    /// Add `values` (the program and its hash) to the start's metadata,
    /// written now so that a file cut short keeps them.
    pub fn start_metadata(&mut self, values: BTreeMap<String, String>) {
        self.with(|l| l.metadata(values));
    }

    /// Where it is and how far it got.
    pub fn status(&self) -> &RecordingStatus {
        &self.status
    }

    fn with(&mut self, f: impl FnOnce(&mut LiveLog<BufWriter<File>>) -> Result<(), LogError>) {
        let Some(log) = &mut self.log else {
            return;
        };
        match f(log) {
            Ok(()) => self.status.messages = log.messages(),
            Err(e) => {
                self.status.error = Some(format!("{}: {e}", self.status.path.display()));
                self.status.active = false;
                // What was written stays; the buffer goes out with the drop.
                self.log = None;
            }
        }
    }

    /// Log a measured `joint_states`.
    pub fn joint_states(&mut self, js: &JointState) {
        self.with(|l| l.joint_states(js));
    }

    /// Log a measured `su_pose`.
    pub fn su_pose(&mut self, p: &PoseStamped) {
        self.with(|l| l.su_pose(p));
    }

    /// Log the robot's `diagnostics`.
    pub fn diagnostics(&mut self, d: &DiagnosticArray) {
        self.with(|l| l.diagnostics(d));
    }

    /// Log one of the robot's events.
    pub fn robot_event(&mut self, text: &str) {
        self.with(|l| l.robot_event(text));
    }

    /// Log what the operator did.
    pub fn operator(&mut self, level: LogLevel, msg: String) {
        self.with(|l| l.event(level, "operator", msg));
    }

    /// Log a trajectory sent now, with the plan's SU path if known.
    pub fn sent(&mut self, traj: &JointTrajectory, su_path: Option<&SuPath>) {
        self.with(|l| l.sent(traj, su_path));
    }

    /// Close the file with `metadata`; the final status.
    pub fn finish(mut self, metadata: BTreeMap<String, String>) -> RecordingStatus {
        if let Some(log) = self.log.take() {
            let done = log
                .finish(metadata)
                .and_then(|w| commit_part(w, &self.status.path));
            if let Err(e) = done {
                self.status.error = Some(format!("{}: {e}", self.status.path.display()));
            }
        }
        self.status.active = false;
        self.status.clone()
    }
}
