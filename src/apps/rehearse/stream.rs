//! A rehearsal streamed out as it runs, so that its memory stays flat however
//! long it is.
//!
//! How it works: [`run_streamed`] runs the schedule in stretches of
//! [`STRETCH_S`] of session time (splitting the events at whole steps, so the
//! run is the same step for step as one [`Session::replay_events`]); after
//! each it takes the history the session recorded ([`Session::take_history`]),
//! appends its `sim.csv` and `actuators.csv` rows to spool files (text, in the
//! exports' own format) and keeps the report's running figures, and notes a
//! crawler jump at each new plan. The session then drops the plans and
//! samples behind it. [`Spool`] is a temporary file removed when dropped.

use super::actuators::{crawler_jump, rows_of, write_actuators_csv, Rower};
use super::mcap_out::LogSpool;
use super::report::CrawlerJump;
use crate::plant::{Session, SessionError, SessionEvent};
use std::fs::File;
use std::io::{BufRead, BufReader, Read, Seek, Write};
use std::path::PathBuf;

/// Session time run between two hand-overs of the history, s.
pub const STRETCH_S: f64 = 5.0;

/// A temporary file (in the system's temporary folder), removed when dropped.
pub struct Spool {
    path: PathBuf,
    file: std::io::BufWriter<File>,
}

impl Spool {
    /// A new empty spool named after `what`.
    pub fn new(what: &str) -> std::io::Result<Spool> {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let path =
            std::env::temp_dir().join(format!("acroboter-{}-{n}-{what}.spool", std::process::id()));
        let file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(true)
            .open(&path)?;
        Ok(Spool {
            path,
            file: std::io::BufWriter::new(file),
        })
    }

    /// Append `bytes`.
    fn append(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.file.write_all(bytes)
    }

    /// Everything written so far, from the start (the spool itself unchanged).
    fn reader(&self) -> std::io::Result<impl Read> {
        let mut f = File::open(&self.path)?;
        f.rewind()?;
        Ok(BufReader::new(f))
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

impl Drop for Spool {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// What a streamed rehearsal kept: the exports' text in spools and the
/// report's running figures.
pub struct Streamed {
    sim: Spool,
    actuators: Spool,
    /// The first actuator row (the export's start state).
    pub first_row: Option<super::ActuatorRow>,
    /// History samples recorded (rows of both exports).
    pub samples: usize,
    /// The largest tracking error over them, m.
    pub max_err_m: f64,
    /// The sum of their squared tracking errors, m².
    pub sum_sq_m2: f64,
    /// Where a new plan's gait does not start where the previous one was.
    pub crawler_jumps: Vec<CrawlerJump>,
    rower: Rower,
    /// The plans whose jump was looked at, counted from the start.
    plans_seen: u64,
}

/// `text` without its first line (the header a chunk is written with).
fn body(text: &[u8]) -> &[u8] {
    match text.iter().position(|&b| b == b'\n') {
        Some(i) => &text[i + 1..],
        None => &[],
    }
}

impl Streamed {
    fn new(session: &Session) -> std::io::Result<Streamed> {
        Ok(Streamed {
            sim: Spool::new("sim")?,
            actuators: Spool::new("actuators")?,
            first_row: None,
            samples: 0,
            max_err_m: 0.0,
            sum_sq_m2: 0.0,
            crawler_jumps: Vec::new(),
            rower: Rower::new(session.scene().grid.spacing_m),
            plans_seen: 1,
        })
    }

    /// Take what `session` recorded since the last time and spool it (and
    /// log it into `log`).
    fn take(
        &mut self,
        session: &mut Session,
        log: Option<&mut LogSpool>,
    ) -> Result<(), StreamError> {
        while self.plans_seen < session.plans_carried() {
            self.crawler_jumps
                .extend(crawler_jump(session, self.plans_seen));
            self.plans_seen += 1;
        }
        let history = session.take_history();
        if let Some(log) = log {
            log.record(session, &history, false)?;
        }
        if history.is_empty() {
            return Ok(());
        }
        let first = self.samples == 0;
        for s in &history {
            self.max_err_m = self.max_err_m.max(s.err_m);
            self.sum_sq_m2 += s.err_m * s.err_m;
        }
        self.samples += history.len();
        let mut text = Vec::new();
        crate::plant::write_samples_csv(&history, session.config().plant, &mut text)?;
        self.sim.append(if first { &text } else { body(&text) })?;
        let mut rows = Vec::with_capacity(history.len());
        rows_of(session, &history, &mut self.rower, |r| rows.push(r));
        if self.first_row.is_none() {
            self.first_row = rows.first().cloned();
        }
        text.clear();
        write_actuators_csv(&rows, true, &mut text)?;
        self.actuators
            .append(if first { &text } else { body(&text) })?;
        Ok(())
    }

    /// Copy `sim.csv` into `w`.
    pub fn write_sim_csv(&self, mut w: impl Write) -> std::io::Result<()> {
        std::io::copy(&mut self.sim.reader()?, &mut w)?;
        w.flush()
    }

    /// Copy `actuators.csv` into `w`, the fan columns only with `fans`.
    pub fn write_actuators_csv(&self, fans: bool, w: impl Write) -> std::io::Result<()> {
        let mut w = std::io::BufWriter::new(w);
        if fans {
            std::io::copy(&mut self.actuators.reader()?, &mut w)?;
            return w.flush();
        }
        let keep: Vec<bool> = super::ACTUATOR_COLUMNS
            .iter()
            .map(|c| !super::is_fan_column(c.0))
            .collect();
        for line in BufReader::new(self.actuators.reader()?).lines() {
            let line = line?;
            let cells: Vec<&str> = line
                .split(',')
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(c, _)| c)
                .collect();
            writeln!(w, "{}", cells.join(","))?;
        }
        w.flush()
    }
}

/// Why a streamed run stopped.
#[derive(Debug, thiserror::Error)]
pub enum StreamError {
    /// The session refused an event.
    #[error(transparent)]
    Session(#[from] SessionError),
    /// A spool could not be written or read.
    #[error("the rehearsal's spool in the temporary folder: {0}")]
    Io(#[from] std::io::Error),
    /// The run's log could not be written.
    #[error(transparent)]
    Log(#[from] crate::log::LogError),
}

/// Run `events` on `session` to `until_s`, streaming the history out (see
/// the module notes).
pub fn run_streamed(
    session: &mut Session,
    events: &[SessionEvent],
    until_s: f64,
) -> Result<Streamed, StreamError> {
    run_streamed_logged(session, events, until_s, None)
}

/// [`run_streamed`], logging the run into `log` as it goes (closed by the caller).
pub fn run_streamed_logged(
    session: &mut Session,
    events: &[SessionEvent],
    until_s: f64,
    mut log: Option<&mut LogSpool>,
) -> Result<Streamed, StreamError> {
    let mut out = Streamed::new(session)?;
    let mut sorted: Vec<&SessionEvent> = events.iter().collect();
    sorted.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    let end = session.step_of(until_s);
    let stretch = session.step_of(STRETCH_S).max(1);
    let mut next = 0;
    loop {
        let step = session.step_of(session.time_s());
        let to = (step + stretch).min(end.max(step));
        let split = next
            + sorted[next..]
                .iter()
                .take_while(|e| session.step_of(e.t_s) < to)
                .count();
        let chunk: Vec<SessionEvent> = sorted[next..split].iter().map(|e| (*e).clone()).collect();
        next = split;
        session.replay_events(&chunk, to as f64 * session.step_s())?;
        out.take(session, log.as_deref_mut())?;
        if to >= end {
            // Events at or after the end act at their step, as one replay would.
            let rest: Vec<SessionEvent> = sorted[next..].iter().map(|e| (*e).clone()).collect();
            if !rest.is_empty() {
                session.replay_events(&rest, until_s)?;
                out.take(session, log.as_deref_mut())?;
            }
            break;
        }
    }
    if let Some(log) = log {
        log.record(session, std::iter::empty(), true)?;
    }
    out.sim.flush()?;
    out.actuators.flush()?;
    Ok(out)
}
