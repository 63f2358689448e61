//! The Program panel: a move-program editor. New, save, load and replay;
//! per move its name, target, duration (seconds or automatic), dwell and
//! model, with add, duplicate, delete and reorder; the disturbances in their
//! own list; each move's feasibility badge, planned as a replay would plan it
//! whenever the program changes (not while a value is being dragged); a click
//! on a move's number jumps the timeline to where the replay carried it out.

use crate::apps::viewer::context::ViewerContext;
use crate::apps::viewer::state::{ProgramChecks, ProgramFile, Replay};
use crate::inputs::{
    counted, Duration, Model, MoveProgram, ProgramDisturbance, ProgramMove, Scene,
};
use crate::plant::{ProgramSchedule, Session};

use super::{ERROR_RED, OK_GREEN};

/// What a row's buttons asked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum RowAction {
    Up(usize),
    Down(usize),
    Duplicate(usize),
    Delete(usize),
    Jump(usize),
}

/// The Program panel's state: the program loaded, its file, its moves'
/// badges, the editor's window, and the replay under way.
pub struct ProgramEditor {
    /// The loaded program (its moves editable in the list).
    pub(crate) program: Option<MoveProgram>,
    /// The move-program file the panel saves to and loads from.
    pub(crate) file: ProgramFile,
    /// Each move's feasibility, planned for the program as last checked.
    checks: ProgramChecks,
    /// The editor's window is open.
    pub(crate) editor_open: bool,
    /// A program being replayed: its events on the session clock and the next one.
    replay: Option<Replay>,
}

impl Default for ProgramEditor {
    fn default() -> ProgramEditor {
        ProgramEditor {
            program: None,
            file: ProgramFile {
                path: "session.ron".into(),
                status: None,
            },
            checks: ProgramChecks::default(),
            editor_open: false,
            replay: None,
        }
    }
}

/// Save what was done so far in `session` (moves, jogs, disturbances) as a
/// move program; the number of moves saved.
pub(crate) fn save_recording(session: &Session, path: &std::path::Path) -> Result<usize, String> {
    let p = MoveProgram::from_session(session).starting_at_first_action();
    p.save(path).map_err(|e| e.to_string())?;
    Ok(p.moves.len())
}

impl ProgramEditor {
    /// The loaded program.
    pub fn program(&self) -> Option<&MoveProgram> {
        self.program.as_ref()
    }

    /// The loaded program, to edit it.
    pub fn program_mut(&mut self) -> Option<&mut MoveProgram> {
        self.program.as_mut()
    }

    /// The file the panel saves to and loads from, and what it last said.
    pub fn file(&self) -> &ProgramFile {
        &self.file
    }

    /// Each move's feasibility, planned for the program as last checked.
    pub fn checks(&self) -> &ProgramChecks {
        &self.checks
    }

    /// The replay under way, or the last one (None: none started).
    pub fn replay(&self) -> Option<&Replay> {
        self.replay.as_ref()
    }

    /// Load a move program into the list (not yet replayed).
    pub fn load_program(&mut self, path: &std::path::Path) -> Result<(), String> {
        let p = MoveProgram::load(path).map_err(|e| e.to_string())?;
        self.program = Some(p);
        Ok(())
    }

    /// Restart at the loaded program's start and replay it (as edited in the
    /// list); the caller frames the robot there.
    pub(crate) fn start_replay(&mut self, ctx: &mut ViewerContext) -> Result<(), String> {
        let p = self.program.clone().ok_or("no program loaded")?;
        let session = p
            .start_session(ctx.scene_edit.clone(), None)
            .map_err(|e| e.to_string())?;
        let schedule = p.schedule(&session).map_err(|e| e.to_string())?;
        ctx.pending = session.config().clone();
        ctx.session = session;
        ctx.target_m = p.moves.last().map_or(p.start_m, |m| m.target_m);
        ctx.clear_preview();
        ctx.scrub_t_s = None;
        ctx.paused = false;
        self.replay = Some(Replay {
            events: schedule.events,
            next: 0,
            end_s: schedule.end_s,
        });
        Ok(())
    }

    /// Whether a replay has applied all its events and reached its end.
    pub fn replay_done(&self, session: &Session) -> bool {
        self.replay
            .as_ref()
            .is_none_or(|r| r.next >= r.events.len() && session.time_s() >= r.end_s - 1e-9)
    }

    /// Advance the session by `dt` simulated seconds: with the replayed
    /// program's events applied at their steps, or plainly without a replay.
    pub(crate) fn advance(&mut self, ctx: &mut ViewerContext, dt: f64) {
        match &mut self.replay {
            Some(r) => {
                let until = ctx.session.time_s() + dt;
                let k = r.next
                    + r.events[r.next..]
                        .iter()
                        .take_while(|e| ctx.session.step_of(e.t_s) <= ctx.session.step_of(until))
                        .count();
                let batch = r.events[r.next..k].to_vec();
                r.next = k;
                if let Err(e) = ctx.session.replay_events(&batch, until) {
                    self.file.status = Some(format!("replay stopped: {e}"));
                    self.replay = None;
                }
            }
            None => {
                ctx.session.advance(dt);
            }
        }
    }

    /// The Program panel: the file, New/Save/Load, each move with its badge
    /// (its number jumps the timeline), the editor's toggle, Replay; true
    /// when a replay started (the view frames the robot at its start).
    pub(crate) fn ui(&mut self, ui: &mut egui::Ui, ctx: &mut ViewerContext) -> bool {
        let mut started = false;
        ui.heading("Program");
        ui.horizontal(|ui| {
            let file = ui.label("file").id;
            ui.text_edit_singleline(&mut self.file.path)
                .labelled_by(file);
        });
        self.save_load_buttons(ui, ctx);
        if !ui.ctx().egui_is_using_pointer() {
            self.update_checks(&ctx.scene_edit);
        }
        let mut replay = false;
        let mut action = None;
        if let Some(p) = &self.program {
            egui::Grid::new("program summary")
                .num_columns(3)
                .show(ui, |ui| {
                    for (i, m) in p.moves.iter().enumerate() {
                        if ui
                            .small_button(format!("{}", i + 1))
                            .on_hover_text("jump the timeline to this move")
                            .clicked()
                        {
                            action = Some(RowAction::Jump(i));
                        }
                        ui.label(&m.name);
                        badge(ui, self.checks.checks.get(i));
                        ui.end_row();
                    }
                });
            ui.horizontal(|ui| {
                ui.toggle_value(&mut self.editor_open, "Edit")
                    .on_hover_text(
                        "the program editor: targets, durations, dwell, models, disturbances",
                    );
                replay = ui
                    .button("Replay from the start")
                    .on_hover_text("restart at the program's start and carry it out as listed")
                    .clicked();
            });
        }
        if let Some(a) = action {
            self.apply_row_action(ctx, a);
        }
        if replay {
            match self.start_replay(ctx) {
                Ok(()) => started = true,
                Err(e) => self.file.status = Some(e),
            }
        }
        if let Some(r) = &self.replay {
            ui.label(format!(
                "replay: {}/{} events, ends at {:.2} s",
                r.next,
                r.events.len(),
                r.end_s
            ));
        }
        if let Some(s) = &self.file.status {
            ui.label(s);
        }
        started
    }

    /// The program editor (a window of its own): every move's fields, the
    /// row actions, Add move, the disturbances. See the module notes.
    pub(crate) fn editor_ui(&mut self, ui: &mut egui::Ui, ctx: &mut ViewerContext) {
        let now_s = ctx.scrub_t_s.unwrap_or(ctx.session.time_s());
        let fans = ctx.session.scene().fans.count as usize;
        let target_m = ctx.target_m;
        let Some(p) = &mut self.program else {
            ui.label("no program: New or Load one");
            return;
        };
        let action = egui::ScrollArea::both()
            .max_height(360.0)
            .show(ui, |ui| moves_table(ui, p, &self.checks))
            .inner;
        if ui
            .button("Add move")
            .on_hover_text("a move to the gizmo's target, after the last")
            .clicked()
        {
            p.moves.push(ProgramMove {
                name: format!("move {}", p.moves.len() + 1),
                target_m,
                duration: Duration::Auto,
                dwell_s: 0.5,
                model: None,
                at_s: None,
                jog: false,
                tolerances: None,
            });
        }
        disturbances_list(ui, p, now_s, fans);
        if let Some(a) = action {
            self.apply_row_action(ctx, a);
        }
    }

    /// Re-plan the program's moves in `scene` when it differs from the one
    /// last checked.
    pub fn update_checks(&mut self, scene: &Scene) {
        let Some(p) = &self.program else {
            self.checks = ProgramChecks::default();
            return;
        };
        if self.checks.for_program.as_ref() == Some(p) {
            return;
        }
        // The session at the program's start with its configuration: each
        // move gets its own badge (one bad move does not hide the others'),
        // what is wrong with the program as a whole is said above them.
        let scene = scene.clone();
        // The program as edited: its file's lines no longer say where a move is.
        let edited = crate::inputs::MoveProgram {
            source: Default::default(),
            ..p.clone()
        };
        let whole = p
            .validate(None)
            .and_then(|()| edited.check_in_scene(&scene))
            .err()
            .map(|e| e.to_string());
        let (checks, error) =
            match crate::plant::Session::new(scene, p.start_m, p.session_config(None)) {
                Ok(session) => (p.plan_each_move(&session), whole),
                Err(e) => (Vec::new(), Some(e.to_string())),
            };
        self.checks = ProgramChecks {
            for_program: Some(p.clone()),
            checks,
            error,
        };
    }

    fn apply_row_action(&mut self, ctx: &mut ViewerContext, a: RowAction) {
        let Some(p) = &mut self.program else {
            return;
        };
        let n = p.moves.len();
        match a {
            RowAction::Up(i) if i > 0 && i < n => p.moves.swap(i - 1, i),
            RowAction::Down(i) if i + 1 < n => p.moves.swap(i, i + 1),
            RowAction::Duplicate(i) if i < n => {
                let mut m = p.moves[i].clone();
                m.name = format!("{} (copy)", m.name);
                m.at_s = None;
                p.moves.insert(i + 1, m);
            }
            RowAction::Delete(i) if i < n => {
                p.moves.remove(i);
            }
            RowAction::Jump(i) => self.jump_to_move(ctx, i),
            _ => {}
        }
    }

    /// Move the timeline's cursor to where move `i` started, when the
    /// session has carried it out in a replay of the program; else say
    /// when it will start and that a replay shows it.
    pub(crate) fn jump_to_move(&mut self, ctx: &mut ViewerContext, i: usize) {
        let done = self
            .replay
            .as_ref()
            .and_then(|_| ctx.session.moves().get(i))
            .map(|m| m.t0_s);
        match done {
            Some(t) => {
                ctx.scrub_t_s = Some(t);
                ctx.paused = true;
            }
            None => {
                let when = self.checks.checks.get(i).map_or(String::new(), |c| {
                    format!(" (it starts at {:.2} s)", c.start_s)
                });
                self.file.status = Some(format!(
                    "move {} has not been carried out{when}: Replay from the start shows it",
                    i + 1
                ));
            }
        }
    }

    /// New, save the recording, load.
    fn save_load_buttons(&mut self, ui: &mut egui::Ui, ctx: &ViewerContext) {
        let path = std::path::PathBuf::from(&self.file.path);
        ui.horizontal(|ui| {
            if ui
                .button("New")
                .on_hover_text("an empty program from where the SU starts, to add moves to")
                .clicked()
            {
                let mut p = MoveProgram::from_session(&ctx.session);
                p.name = "new program".into();
                p.notes = String::new();
                p.moves.clear();
                p.disturbances.clear();
                p.end_s = None;
                self.program = Some(p);
            }
            if ui
                .button("Save recording")
                .on_hover_text(
                    "every move, jog and disturbance so far, as a move program (from the first action)",
                )
                .clicked()
            {
                self.file.status = Some(match save_recording(&ctx.session, &path) {
                    Ok(n) => format!("saved {} to {}", counted(n as u64, "move"), path.display()),
                    Err(e) => e,
                });
            }
            if self.program.is_some() && ui.button("Save program").clicked() {
                self.file.status = Some(match self.program.as_ref().map(|p| p.save(&path)) {
                    Some(Ok(())) => format!("saved the program to {}", path.display()),
                    Some(Err(e)) => e.to_string(),
                    None => "no program".into(),
                });
            }
            if ui.button("Load").clicked() {
                self.file.status = Some(match self.load_program(&path) {
                    Ok(()) => format!("loaded {}", path.display()),
                    Err(e) => e,
                });
            }
        });
    }
}

/// The moves, one row each, with their badges; what a row's button asked.
fn moves_table(
    ui: &mut egui::Ui,
    p: &mut MoveProgram,
    checks: &ProgramChecks,
) -> Option<RowAction> {
    let mut action = None;
    if let Some(e) = &checks.error {
        ui.colored_label(ERROR_RED, e);
    }
    let n = p.moves.len();
    egui::Grid::new("program moves")
        .num_columns(8)
        .striped(true)
        .show(ui, |ui| {
            let heads: Vec<egui::Id> = [
                "#",
                "name",
                "target x, y, z (m)",
                "duration",
                "dwell",
                "model",
                "plan",
                "",
            ]
            .into_iter()
            .map(|h| ui.strong(h).id)
            .collect();
            ui.end_row();
            for (i, m) in p.moves.iter_mut().enumerate() {
                if ui
                    .button(format!("{}", i + 1))
                    .on_hover_text("jump the timeline to this move")
                    .clicked()
                {
                    action = Some(RowAction::Jump(i));
                }
                ui.add(egui::TextEdit::singleline(&mut m.name).desired_width(110.0))
                    .labelled_by(heads[1]);
                ui.horizontal(|ui| {
                    for (k, axis) in ["x ", "y ", "z "].into_iter().enumerate() {
                        ui.add(
                            egui::DragValue::new(&mut m.target_m[k])
                                .speed(0.01)
                                .fixed_decimals(2)
                                .prefix(axis),
                        );
                    }
                });
                duration_cell(ui, &mut m.duration, heads[3]);
                ui.add(
                    egui::DragValue::new(&mut m.dwell_s)
                        .speed(0.05)
                        .range(0.0..=60.0)
                        .suffix(" s"),
                )
                .labelled_by(heads[4]);
                model_cell(ui, i, &mut m.model, heads[5]);
                badge(ui, checks.checks.get(i));
                ui.horizontal(|ui| {
                    if ui.small_button("up").clicked() {
                        action = Some(RowAction::Up(i));
                    }
                    if ui.small_button("down").clicked() {
                        action = Some(RowAction::Down(i));
                    }
                    if ui.small_button("copy").clicked() {
                        action = Some(RowAction::Duplicate(i));
                    }
                    if ui.small_button("delete").clicked() {
                        action = Some(RowAction::Delete(i));
                    }
                });
                ui.end_row();
            }
        });
    if n == 0 {
        ui.label("no moves: Add move puts one at the gizmo's target");
    }
    action
}

/// Automatic, or a duration in seconds.
fn duration_cell(ui: &mut egui::Ui, d: &mut Duration, head: egui::Id) {
    ui.horizontal(|ui| {
        let mut auto = matches!(d, Duration::Auto);
        if ui
            .checkbox(&mut auto, "auto")
            .on_hover_text("the shortest duration the limits allow")
            .changed()
        {
            *d = if auto {
                Duration::Auto
            } else {
                Duration::Seconds(3.0)
            };
        }
        if let Duration::Seconds(s) = d {
            ui.add(
                egui::DragValue::new(s)
                    .speed(0.05)
                    .range(0.1..=600.0)
                    .suffix(" s"),
            )
            .labelled_by(head);
        }
    });
}

/// The move's model: the program's, or one of the models.
fn model_cell(ui: &mut egui::Ui, i: usize, model: &mut Option<Model>, head: egui::Id) {
    let shown = model.map_or("program's", |m| m.name());
    egui::ComboBox::from_id_salt(("move model", i))
        .selected_text(shown)
        .show_ui(ui, |ui| {
            ui.selectable_value(model, None, "program's");
            for &m in Model::ALL {
                ui.selectable_value(model, Some(m), m.name());
            }
        })
        .response
        .labelled_by(head);
}

/// "ok 3.20 s" in green, "fails" in red with the reason on hover, or "…".
fn badge(ui: &mut egui::Ui, check: Option<&crate::plant::MoveCheck>) {
    match check {
        Some(c) if c.feasible() => {
            ui.colored_label(
                OK_GREEN,
                format!("ok {:.2} s", c.duration_s.unwrap_or(f64::NAN)),
            )
            .on_hover_text(format!("starts at {:.2} s", c.start_s));
        }
        Some(c) => {
            ui.colored_label(ERROR_RED, "fails")
                .on_hover_text(c.problem.clone().unwrap_or_default());
        }
        None => {
            ui.label("…");
        }
    }
}

/// The disturbances, each in words with Delete; add a gust or a fan
/// failure at `now_s` (the timeline's cursor or the session's time).
fn disturbances_list(ui: &mut egui::Ui, p: &mut MoveProgram, now_s: f64, fans: usize) {
    ui.separator();
    ui.strong(format!("Disturbances ({})", p.disturbances.len()));
    let mut delete = None;
    for (i, d) in p.disturbances.iter_mut().enumerate() {
        ui.horizontal(|ui| {
            let at = match d {
                ProgramDisturbance::Gust { at_s, .. }
                | ProgramDisturbance::Force { at_s, .. }
                | ProgramDisturbance::Fan { at_s, .. }
                | ProgramDisturbance::Stabilise { at_s, .. } => at_s,
            };
            ui.add(
                egui::DragValue::new(at)
                    .speed(0.05)
                    .range(0.0..=3600.0)
                    .prefix("at ")
                    .suffix(" s"),
            );
            match d {
                ProgramDisturbance::Gust {
                    duration_s,
                    force_n,
                    ..
                } => {
                    for (k, axis) in ["fx ", "fy ", "fz "].into_iter().enumerate() {
                        ui.add(
                            egui::DragValue::new(&mut force_n[k])
                                .speed(0.1)
                                .range(-100.0..=100.0)
                                .prefix(axis)
                                .suffix(" N"),
                        );
                    }
                    ui.add(
                        egui::DragValue::new(duration_s)
                            .speed(0.01)
                            .range(0.01..=60.0)
                            .prefix("for ")
                            .suffix(" s"),
                    );
                }
                ProgramDisturbance::Fan { fan, failed, .. } => {
                    ui.add(egui::DragValue::new(fan).range(1..=fans).prefix("fan "));
                    ui.checkbox(failed, "fails");
                }
                _ => {}
            }
            ui.label(d.describe());
            if ui.small_button("delete").clicked() {
                delete = Some(i);
            }
        });
    }
    if let Some(i) = delete {
        p.disturbances.remove(i);
    }
    ui.horizontal(|ui| {
        if ui
            .button("Add gust")
            .on_hover_text("a 6 N push along +x for 0.2 s at the timeline's time")
            .clicked()
        {
            p.disturbances.push(ProgramDisturbance::Gust {
                at_s: now_s,
                duration_s: 0.2,
                force_n: [6.0, 0.0, 0.0],
            });
        }
        if ui
            .button("Add fan failure")
            .on_hover_text("fan 1 fails at the timeline's time")
            .clicked()
        {
            p.disturbances.push(ProgramDisturbance::Fan {
                at_s: now_s,
                fan: 1,
                failed: true,
            });
        }
    });
}
