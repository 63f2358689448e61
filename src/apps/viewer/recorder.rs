//! The viewer's Record toggle: the session written as an MCAP log while it
//! is on, in files named by the date and time they start.
//!
//! How it works: in live mode recording is on from the start (unless
//! `--no-record`) and is the link client's ([`RobotClient::record`]): what
//! was sent and what the robot measured, on the client's thread, into
//! `DIR/live-YYYYMMDD-HHMMSSZ.mcap`. Without a robot it is off until the
//! toggle (or `--record`) turns it on, and records the simulated session
//! the way `rehearse` does ([`RunLog::record_session`]) into
//! `DIR/session-….mcap`; a session replaced (a restart, a program started)
//! closes its file and opens the next. Each file is written as `FILE.part`
//! and renamed when closed (the toggle off, the window closed), so a file
//! is whole or has `.part` on its name.
//!
//! [`RobotClient::record`]: crate::apps::live::RobotClient::record

use super::state::ViewerModel;
use crate::apps::live::{commit_part, free_log_path, open_part, RecordingStatus};
use crate::log::RunLog;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;

/// Where recordings go unless `--record-dir` says.
pub const RECORD_DIR_DEFAULT: &str = "recordings";

/// A simulated session being recorded.
struct SimRecording {
    log: RunLog<BufWriter<File>>,
    status: RecordingStatus,
    session_id: u64,
    last_t_s: f64,
}

/// The Record toggle's state. See the module notes.
pub struct Recorder {
    /// Recording is on.
    pub on: bool,
    /// The folder the files go in.
    pub dir: PathBuf,
    sim: Option<SimRecording>,
    /// Without a robot: the last recording closed (or failed).
    last: Option<RecordingStatus>,
    /// The Record toggle's rectangle last frame, points.
    pub(crate) button_rect: Option<egui::Rect>,
}

impl Recorder {
    /// Off, into `dir`.
    pub fn new(dir: PathBuf) -> Recorder {
        Recorder {
            on: false,
            dir,
            sim: None,
            last: None,
            button_rect: None,
        }
    }
}

impl Default for Recorder {
    fn default() -> Recorder {
        Recorder::new(PathBuf::from(RECORD_DIR_DEFAULT))
    }
}

fn close(rec: SimRecording, session: &crate::plant::Session) -> RecordingStatus {
    let mut status = rec.status;
    let mut m = BTreeMap::new();
    m.insert("version".into(), env!("CARGO_PKG_VERSION").into());
    m.insert("kind".into(), "viewer session".into());
    m.insert("moves".into(), session.moves().len().to_string());
    m.insert("warnings".into(), session.warnings().len().to_string());
    let done = rec.log.finish(m).and_then(|w| commit_part(w, &status.path));
    if let Err(e) = done {
        status.error = Some(e.to_string());
    }
    status.active = false;
    status
}

impl ViewerModel {
    /// Turn recording on or off (see the module notes).
    pub fn set_recording(&mut self, on: bool) {
        self.recorder.on = on;
        if let Some(live) = &self.live {
            let to = on.then(|| {
                (
                    free_log_path(&self.recorder.dir, "live"),
                    Some(self.ctx.session.scene().clone()),
                )
            });
            live.client.record(to);
            return;
        }
        if !on {
            if let Some(rec) = self.recorder.sim.take() {
                self.recorder.last = Some(close(rec, &self.ctx.session));
            }
        }
    }

    /// Once a frame: the simulated session's new samples into its file
    /// (live mode's recording runs on the link's thread).
    pub(crate) fn record_tick(&mut self) {
        if self.live.is_some() || !self.recorder.on || self.log.is_some() {
            return;
        }
        let id = self.ctx.session.id();
        if let Some(rec) = self.recorder.sim.take_if(|r| r.session_id != id) {
            self.recorder.last = Some(close(rec, &self.ctx.session));
        }
        if self.recorder.sim.is_none() {
            let path = free_log_path(&self.recorder.dir, "session");
            let s = &self.ctx.session;
            let started = open_part(&path)
                .and_then(|w| RunLog::new(w, s.scene(), s.config().plant, s.time_s()));
            match started {
                Ok(log) => {
                    self.recorder.sim = Some(SimRecording {
                        log,
                        status: RecordingStatus {
                            path,
                            messages: 0,
                            active: true,
                            error: None,
                        },
                        session_id: id,
                        last_t_s: f64::NEG_INFINITY,
                    })
                }
                Err(e) => {
                    self.recorder.on = false;
                    self.recorder.last = Some(RecordingStatus {
                        path,
                        error: Some(e.to_string()),
                        ..RecordingStatus::default()
                    });
                    return;
                }
            }
        }
        let Some(rec) = &mut self.recorder.sim else {
            return;
        };
        let since = rec.last_t_s;
        let new = self.ctx.session.history().iter().filter(|s| s.t_s > since);
        match rec.log.record_session(&self.ctx.session, new, false) {
            Ok(()) => {
                rec.last_t_s = self.ctx.session.state().t_s.max(rec.last_t_s);
                rec.status.messages = rec.log.messages();
            }
            Err(e) => {
                let mut status = rec.status.clone();
                status.error = Some(e.to_string());
                status.active = false;
                self.recorder.sim = None;
                self.recorder.on = false;
                self.recorder.last = Some(status);
            }
        }
    }

    /// The recording under way, or the last one (None: none yet).
    pub fn recording_status(&self) -> Option<RecordingStatus> {
        match &self.live {
            Some(live) => live.status.recording.clone(),
            None => self
                .recorder
                .sim
                .as_ref()
                .map(|r| r.status.clone())
                .or_else(|| self.recorder.last.clone()),
        }
    }

    /// The window closes: the simulated session's file is closed (the link
    /// client closes a live one when it is dropped).
    pub(crate) fn finish_recording(&mut self) {
        if let Some(rec) = self.recorder.sim.take() {
            self.recorder.last = Some(close(rec, &self.ctx.session));
        }
    }

    /// The Record toggle, for the toolbar.
    pub(crate) fn record_button(&mut self, ui: &mut egui::Ui) {
        let on = self.recorder.on;
        let text = egui::RichText::new(if on { "REC" } else { "Record" });
        let text = if on {
            text.color(egui::Color32::WHITE).strong()
        } else {
            text
        };
        let mut button = egui::Button::new(text);
        if on {
            button = button.fill(egui::Color32::from_rgb(170, 40, 40));
        }
        let hover = match self.recording_status() {
            Some(s) if s.active => format!(
                "recording into {} ({} messages); click to stop",
                s.path.display(),
                s.messages
            ),
            Some(s) => match &s.error {
                Some(e) => format!("the last recording failed: {e}"),
                None => format!("last recording: {}; click to record", s.path.display()),
            },
            None => format!(
                "record the session as MCAP into {}/",
                self.recorder.dir.display()
            ),
        };
        let resp = ui.add(button).on_hover_text(hover);
        self.recorder.button_rect = Some(resp.rect);
        if resp.clicked() {
            self.set_recording(!on);
        }
    }
}
