//! The actuator export (`actuators.csv`): what each physical actuator is told
//! at every recorded instant, in a form a robot controller can execute.
//!
//! At each history sample's time the plan in force then ([`Session::plans`]) is
//! evaluated through the plant's own command path ([`PlanCommands`]) and the
//! plan's crawler gait ([`crate::planning::Gait::joints_at`]). The gait speaks
//! of the *gripped* end (`q1` from the gripped anchor to the free end, `q2`
//! relative to that), which flips by π at every anchor swap: a re-expression,
//! not a motion. The export names the bar's two physical ends instead (end 1
//! grips first): `bar_heading_rad` points from end 1 to end 2 and
//! `arm_angle_rad` is the arm relative to that heading, so both are continuous
//! across swaps; they are unwrapped (no 2π jumps), with their rates. Which end
//! grips which anchor changes only with a `grip`/`release` event.
//!
//! The fans' columns are the plan's feedforward (the closed-form plans move the
//! SU without fan thrust, so 0 N): the stabiliser's feedback to the simulated
//! state, test gusts included, is the simulation's and belongs on the robot.
//! Floats are printed in Rust's shortest round-trip form.

use super::report::{move_label, CrawlerJump};
use crate::planning::{wrap_angle, JointState};
use crate::plant::{Active, ActuatorCommand, CommandSource, PlanCommands, Session, SimOptions};
use std::f64::consts::PI;
use std::io::Write;

/// The columns of `actuators.csv` with their units, SI in their names.
pub const ACTUATOR_COLUMNS: [(&str, &str); 27] = [
    ("t_s", "s"),
    ("bar_heading_rad", "rad"),
    ("bar_rate_radps", "rad/s"),
    ("arm_angle_rad", "rad"),
    ("arm_rate_radps", "rad/s"),
    ("arm_length_m", "m"),
    ("arm_rate_mps", "m/s"),
    ("gripping_end", "1|2"),
    ("anchor_i", "index"),
    ("anchor_j", "index"),
    ("gripper_event", "text"),
    ("mc_length_m", "m"),
    ("mc_rate_mps", "m/s"),
    ("oc1_length_m", "m"),
    ("oc2_length_m", "m"),
    ("oc3_length_m", "m"),
    ("oc1_rate_mps", "m/s"),
    ("oc2_rate_mps", "m/s"),
    ("oc3_rate_mps", "m/s"),
    ("fan1_feedforward_n", "N"),
    ("fan2_feedforward_n", "N"),
    ("fan3_feedforward_n", "N"),
    ("fan4_feedforward_n", "N"),
    ("fan5_feedforward_n", "N"),
    ("fan6_feedforward_n", "N"),
    ("cu_x_m", "m"),
    ("cu_y_m", "m"),
];

/// The fan columns' names (left out with `--no-fans`).
pub fn is_fan_column(name: &str) -> bool {
    name.starts_with("fan") && name.ends_with("_feedforward_n")
}

/// What the actuators are told at one recorded instant.
#[derive(Clone, Debug, PartialEq)]
pub struct ActuatorRow {
    /// Session time, s.
    pub t_s: f64,
    /// From the bar's end 1 to its end 2, world frame, unwrapped, rad; its rate, rad/s.
    pub bar_heading_rad: [f64; 2],
    /// The arm relative to the bar's heading, unwrapped, rad; its rate, rad/s.
    pub arm_angle_rad: [f64; 2],
    /// The telescopic arm's length, m; its rate, m/s.
    pub arm_length_m: [f64; 2],
    /// Which of the bar's ends (1 or 2) grips `anchor`.
    pub gripping_end: u8,
    /// The gripped anchor `(i, j)`.
    pub anchor: (u32, u32),
    /// Gripper events at this row, `;`-separated: `grip E i j` (end E clamps
    /// anchor (i, j)), `release E i j`; empty when nothing changes.
    pub gripper_event: String,
    /// The main cable's commanded length (winch), m; its rate, m/s.
    pub mc_length_m: [f64; 2],
    /// The orienting cables' commanded lengths, m (0 where a model has none).
    pub oc_length_m: [f64; 3],
    /// Their rates, m/s.
    pub oc_rate_mps: [f64; 3],
    /// Each fan's feedforward thrust, N (what the plan needs: 0 for the
    /// closed-form plans).
    pub fan_feedforward_n: [f64; 6],
    /// The commanded winch point (z = 0), world frame, m.
    pub cu_m: [f64; 2],
}

/// The crawler's joints and the actuator commands of the plan `active` at
/// session time `t_s`.
fn joints(cmds: &PlanCommands, active: &Active, t_s: f64) -> (JointState, ActuatorCommand) {
    let tau = active.plan_time_s(t_s);
    let c = cmds.at(tau);
    let j = active.plan.gait.joints_at(
        tau,
        [c.s[0], c.s[1]],
        [c.s_vel[0], c.s_vel[1]],
        [c.s_acc[0], c.s_acc[1]],
    );
    (j, c)
}

/// `a` plus the multiple of 2π that brings it nearest `prev`.
fn unwrap_near(a: f64, prev: f64) -> f64 {
    prev + wrap_angle(a - prev)
}

/// The bar's two ends in the plane for joints `j` (gripped end first), m.
fn ends(spacing_m: f64, j: &JointState) -> [[f64; 2]; 2] {
    let a = [j.anchor.0 as f64 * spacing_m, j.anchor.1 as f64 * spacing_m];
    [
        a,
        [
            a[0] + spacing_m * j.q[0].cos(),
            a[1] + spacing_m * j.q[0].sin(),
        ],
    ]
}

/// Follows the bar's physical ends from row to row.
struct EndTracker {
    spacing_m: f64,
    /// Where ends 1 and 2 were at the previous row.
    ends_m: [[f64; 2]; 2],
    gripping_end: u8,
    anchor: (u32, u32),
    heading_rad: f64,
    arm_rad: f64,
}

impl EndTracker {
    fn start(spacing_m: f64, j: &JointState) -> EndTracker {
        EndTracker {
            spacing_m,
            ends_m: ends(spacing_m, j),
            gripping_end: 1,
            anchor: j.anchor,
            heading_rad: j.q[0],
            arm_rad: j.q[1],
        }
    }

    /// The row's physical joints and events for the gait's joints `j`.
    fn next(&mut self, j: &JointState) -> (u8, f64, f64, String) {
        let mut event = String::new();
        if j.anchor != self.anchor {
            let grip = ends(self.spacing_m, j)[0];
            let near = |p: [f64; 2]| (p[0] - grip[0]).hypot(p[1] - grip[1]);
            // The end that was over the new anchor clamps it (a swap at rest);
            // otherwise (a regrip elsewhere) the same end grips the new anchor.
            let other = 3 - self.gripping_end;
            let new_end = if near(self.ends_m[other as usize - 1]) < 1e-6 {
                other
            } else {
                self.gripping_end
            };
            event = format!(
                "grip {new_end} {} {};release {} {} {}",
                j.anchor.0, j.anchor.1, self.gripping_end, self.anchor.0, self.anchor.1
            );
            self.gripping_end = new_end;
            self.anchor = j.anchor;
        }
        let flip = if self.gripping_end == 2 { PI } else { 0.0 };
        self.heading_rad = unwrap_near(j.q[0] + flip, self.heading_rad);
        self.arm_rad = unwrap_near(j.q[1] + flip, self.arm_rad);
        let e = ends(self.spacing_m, j);
        self.ends_m = if self.gripping_end == 1 {
            e
        } else {
            [e[1], e[0]]
        };
        (self.gripping_end, self.heading_rad, self.arm_rad, event)
    }
}

/// Makes the rows of the actuator export one after the other (the bar's
/// ends followed from row to row), from a history held whole or streamed.
pub(crate) struct Rower {
    spacing_m: f64,
    tracker: Option<EndTracker>,
}

impl Rower {
    /// A rower for a grid of `spacing_m`, before the first row.
    pub(crate) fn new(spacing_m: f64) -> Rower {
        Rower {
            spacing_m,
            tracker: None,
        }
    }

    /// The row at session time `t_s`, `active` in force then (`cmds` its commands).
    pub(crate) fn row(&mut self, cmds: &PlanCommands, active: &Active, t_s: f64) -> ActuatorRow {
        let (j, c) = joints(cmds, active, t_s);
        let (end, heading, arm, event) = match &mut self.tracker {
            None => {
                let t = self.tracker.insert(EndTracker::start(self.spacing_m, &j));
                (
                    1,
                    t.heading_rad,
                    t.arm_rad,
                    format!("grip 1 {} {}", j.anchor.0, j.anchor.1),
                )
            }
            Some(t) => t.next(&j),
        };
        ActuatorRow {
            t_s,
            bar_heading_rad: [heading, j.qd[0]],
            arm_angle_rad: [arm, j.qd[1]],
            arm_length_m: [j.q[2], j.qd[2]],
            gripping_end: end,
            anchor: j.anchor,
            gripper_event: event,
            mc_length_m: [c.l1[0], c.l1[1]],
            oc_length_m: c.oc_length_m,
            oc_rate_mps: c.oc_rate_mps,
            fan_feedforward_n: [0.0; 6],
            cu_m: [c.s[0], c.s[1]],
        }
    }
}

/// The actuator commands of `session` at every history sample in `samples`,
/// continuing `rower` (each sample's plan must still be in [`Session::plans`]).
pub(crate) fn rows_of<'s>(
    session: &Session,
    samples: impl IntoIterator<Item = &'s crate::plant::SimSample>,
    rower: &mut Rower,
    mut out: impl FnMut(ActuatorRow),
) {
    session.for_each_with_commands(samples, |s, cmds, active| {
        out(rower.row(cmds, active, s.t_s))
    });
}

/// The actuator commands of `session` at every history sample.
pub fn actuator_rows(session: &Session) -> Vec<ActuatorRow> {
    let mut rows: Vec<ActuatorRow> = Vec::with_capacity(session.history().len());
    let mut rower = Rower::new(session.scene().grid.spacing_m);
    rows_of(session, session.history(), &mut rower, |r| rows.push(r));
    rows
}

/// Write `rows` as CSV ([`ACTUATOR_COLUMNS`], without the fan columns unless
/// `fans`; floats in shortest round-trip form).
pub fn write_actuators_csv(rows: &[ActuatorRow], fans: bool, w: impl Write) -> std::io::Result<()> {
    let mut w = csv::Writer::from_writer(w);
    let names: Vec<&str> = ACTUATOR_COLUMNS
        .iter()
        .map(|c| c.0)
        .filter(|n| fans || !is_fan_column(n))
        .collect();
    w.write_record(&names)?;
    let mut fields: Vec<String> = Vec::with_capacity(names.len());
    for r in rows {
        fields.clear();
        fields.extend(
            [
                r.t_s,
                r.bar_heading_rad[0],
                r.bar_heading_rad[1],
                r.arm_angle_rad[0],
                r.arm_angle_rad[1],
                r.arm_length_m[0],
                r.arm_length_m[1],
            ]
            .iter()
            .map(|v| v.to_string()),
        );
        fields.push(r.gripping_end.to_string());
        fields.push(r.anchor.0.to_string());
        fields.push(r.anchor.1.to_string());
        fields.push(r.gripper_event.to_string());
        fields.extend(r.mc_length_m.iter().map(|v| v.to_string()));
        fields.extend(
            r.oc_length_m
                .iter()
                .chain(&r.oc_rate_mps)
                .map(|v| v.to_string()),
        );
        if fans {
            fields.extend(r.fan_feedforward_n.iter().map(|v| v.to_string()));
        }
        fields.extend(r.cu_m.iter().map(|v| v.to_string()));
        w.write_record(&fields)?;
    }
    w.flush()
}

/// Whether two crawler states are the same bar on the same two anchors, gripped
/// at either end (a new gait that starts on the other gripper swaps at rest).
fn same_bar(spacing_m: f64, a: &JointState, b: &JointState) -> bool {
    let mid = |j: &JointState| {
        [
            j.anchor.0 as f64 * spacing_m + 0.5 * spacing_m * j.q[0].cos(),
            j.anchor.1 as f64 * spacing_m + 0.5 * spacing_m * j.q[0].sin(),
        ]
    };
    let (ma, mb) = (mid(a), mid(b));
    let flipped = wrap_angle(b.q[0] - a.q[0] - PI).abs() < 1e-6;
    (ma[0] - mb[0]).hypot(ma[1] - mb[1]) < 1e-9 && (flipped || a.anchor == b.anchor)
}

/// Where a new plan's gait does not start where the previous one was.
pub(crate) fn crawler_jumps(session: &Session) -> Vec<CrawlerJump> {
    let plans = session.plans();
    let first = session.plans_carried() - plans.len() as u64;
    (1..plans.len())
        .filter_map(|k| crawler_jump(session, first + k as u64))
        .collect()
}

/// Whether plan number `n` (counted from the session's start, 0 the rest
/// hold) starts its gait away from where plan `n − 1` had the crawler; both
/// must still be in [`Session::plans`].
pub(crate) fn crawler_jump(session: &Session, n: u64) -> Option<CrawlerJump> {
    let scene = session.scene();
    let opts = SimOptions::new(scene, session.config().plant);
    let plans = session.plans();
    let first = session.plans_carried() - plans.len() as u64;
    let k = usize::try_from(n.checked_sub(first)?).ok()?;
    let (old, new) = (plans.get(k.checked_sub(1)?)?, plans.get(k)?);
    let t = new.t0_s;
    let (a, _) = joints(&PlanCommands::new(scene, &old.plan, &opts), old, t);
    let (b, _) = joints(&PlanCommands::new(scene, &new.plan, &opts), new, t);
    let jump = wrap_angle(b.q[0] - a.q[0]).abs();
    let moved = a.anchor != b.anchor || jump > 1e-6;
    if moved && !same_bar(scene.grid.spacing_m, &a, &b) {
        // Plan number n is the plan of moves[n − 1].
        let i = usize::try_from(n - 1).ok()?;
        let name = session.moves().get(i).map_or("", |m| m.name.as_str());
        return Some(CrawlerJump {
            t_s: t,
            move_name: move_label(i, name),
            from_anchor: a.anchor,
            to_anchor: b.anchor,
            bar_jump_rad: jump,
        });
    }
    None
}
