//! The rehearsal's `run.mcap`: the run logged as it goes into a temporary
//! file ([`LogSpool`]), closed with the verdict in its metadata when the
//! outputs are written (the report judges the run then), and copied into the output folder with the other outputs
//! (through the same [`crate::inputs::Staged`] commit).
//!
//! How it works: [`LogSpool::record`] hands each stretch's samples and the
//! session's news to [`RunLog::record_session`] (see [`crate::log`]), so
//! only the log's small event queue is held in memory; the spool is removed
//! when dropped.

use crate::log::{LogError, RunLog};
use crate::plant::{Session, SimSample};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;
use std::sync::Mutex;

/// A run's log in a temporary file (see the module notes).
pub struct LogSpool {
    path: PathBuf,
    inner: Mutex<Inner>,
}

struct Inner {
    log: Option<RunLog<BufWriter<File>>>,
    messages: u64,
    write_s: f64,
}

impl LogSpool {
    /// A new log of `session`'s run from its current time.
    pub fn new(session: &Session) -> Result<LogSpool, LogError> {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let path = std::env::temp_dir().join(format!(
            "acroboter-{}-{n}-run.mcap.spool",
            std::process::id()
        ));
        let file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(true)
            .open(&path)
            .map_err(|cause| LogError::Io {
                path: path.clone(),
                cause,
            })?;
        let started = std::time::Instant::now();
        let log = RunLog::new(
            BufWriter::new(file),
            session.scene(),
            session.config().plant,
            session.time_s(),
        );
        let log = match log {
            Ok(l) => l,
            Err(e) => {
                let _ = std::fs::remove_file(&path);
                return Err(e);
            }
        };
        Ok(LogSpool {
            path,
            inner: Mutex::new(Inner {
                messages: log.messages(),
                log: Some(log),
                write_s: started.elapsed().as_secs_f64(),
            }),
        })
    }

    fn inner(&self) -> std::sync::MutexGuard<'_, Inner> {
        self.inner.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Messages written so far.
    pub fn messages(&self) -> u64 {
        self.inner().messages
    }

    /// Wall time spent encoding, compressing and writing the log so far, s.
    pub fn write_s(&self) -> f64 {
        self.inner().write_s
    }

    /// Log `samples` and what else `session` did since the last call
    /// (`ended`: the run is over).
    pub fn record<'s>(
        &mut self,
        session: &Session,
        samples: impl IntoIterator<Item = &'s SimSample>,
        ended: bool,
    ) -> Result<(), LogError> {
        let started = std::time::Instant::now();
        let inner = self.inner.get_mut().unwrap_or_else(|p| p.into_inner());
        if let Some(log) = &mut inner.log {
            log.record_session(session, samples, ended)?;
            inner.messages = log.messages();
        }
        inner.write_s += started.elapsed().as_secs_f64();
        Ok(())
    }

    /// Close the log with `metadata` (once; later calls do nothing).
    pub fn finish(&self, metadata: BTreeMap<String, String>) -> Result<(), LogError> {
        let started = std::time::Instant::now();
        let mut inner = self.inner();
        if let Some(log) = inner.log.take() {
            inner.messages = log.messages();
            let mut w = log.finish(metadata)?;
            w.flush().map_err(|cause| LogError::Io {
                path: self.path.clone(),
                cause,
            })?;
        }
        inner.write_s += started.elapsed().as_secs_f64();
        Ok(())
    }

    /// Whether [`LogSpool::finish`] closed it.
    pub fn finished(&self) -> bool {
        self.inner().log.is_none()
    }

    /// Copy the closed log into `w`.
    pub fn copy_to(&self, mut w: impl Write) -> std::io::Result<()> {
        if !self.finished() {
            return Err(std::io::Error::other("the run's log was not closed"));
        }
        std::io::copy(&mut File::open(&self.path)?, &mut w)?;
        w.flush()
    }
}

impl Drop for LogSpool {
    fn drop(&mut self) {
        self.inner().log = None;
        let _ = std::fs::remove_file(&self.path);
    }
}
