//! The actuator export (`actuators.csv`): what each actuator was told at every
//! recorded instant, and where a new plan's crawler gait does not continue the
//! old one.
//!
//! At each history sample's time the plan in force then ([`Session::plans`]) is
//! evaluated through the plant's own command path ([`PlanCommands`]) and the
//! plan's crawler gait ([`crate::planning::Gait::joints_at`]); the fans'
//! thrusts come from the sample (what the stabiliser commanded for the next
//! step). Floats are printed in Rust's shortest round-trip form.

use super::report::{move_label, CrawlerJump};
use crate::planning::{wrap_angle, JointState};
use crate::plant::{Active, ActuatorCommand, CommandSource, PlanCommands, Session, SimOptions};
use std::io::Write;

/// The columns of `actuators.csv`, SI units in their names.
pub const ACTUATOR_COLUMNS: [&str; 19] = [
    "t_s",
    "cu_q1_rad",
    "cu_q2_rad",
    "cu_q3_m",
    "anchor_i",
    "anchor_j",
    "gripper_event",
    "mc_length_m",
    "oc1_length_m",
    "oc2_length_m",
    "oc3_length_m",
    "fan1_thrust_n",
    "fan2_thrust_n",
    "fan3_thrust_n",
    "fan4_thrust_n",
    "fan5_thrust_n",
    "fan6_thrust_n",
    "cu_x_m",
    "cu_y_m",
];

/// What the actuators were told at one recorded instant.
#[derive(Clone, Debug, PartialEq)]
pub struct ActuatorRow {
    /// Session time, s.
    pub t_s: f64,
    /// The crawler's joints and gripped anchor.
    pub joints: JointState,
    /// `grip i j` at the first row; `swap i j` at the first row on a new anchor
    /// within one plan (the gait clamped `(i, j)` and released the other, at
    /// rest); `regrip i j` where a new plan's gait starts on another anchor; else
    /// empty.
    pub gripper_event: String,
    /// The commanded winch point (z = 0), m.
    pub cu_m: [f64; 2],
    /// The main cable's commanded length (winch), m.
    pub mc_length_m: f64,
    /// The orienting cables' commanded lengths, m (0 where a model has none).
    pub oc_length_m: [f64; 3],
    /// Each fan's commanded thrust, N (0 beyond the scene's fan count).
    pub fan_thrust_n: [f64; 6],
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

/// The actuator commands of `session` at every history sample.
pub fn actuator_rows(session: &Session) -> Vec<ActuatorRow> {
    let scene = session.scene();
    let plans = session.plans();
    let opts = SimOptions::new(scene, session.config().plant);
    let mut rows: Vec<ActuatorRow> = Vec::with_capacity(session.history().len());
    let mut current: Option<(usize, PlanCommands)> = None;
    let mut prev: Option<(usize, JointState)> = None;
    for s in session.history() {
        let k = session.plan_index_at(s.t_s);
        if current.as_ref().is_none_or(|(i, _)| *i != k) {
            current = Some((k, PlanCommands::new(scene, &plans[k].plan, &opts)));
        }
        let (_, cmds) = current.as_ref().expect("set above");
        let active = &plans[k];
        let (j, c) = joints(cmds, active, s.t_s);
        let event = match &prev {
            None => format!("grip {} {}", j.anchor.0, j.anchor.1),
            Some((_, p)) if p.anchor == j.anchor => String::new(),
            // The first row on the new anchor: a swap of the gait within one
            // plan or onto the same bar's other gripper at a plan switch, or a
            // new plan whose gait starts elsewhere.
            Some((k_prev, _)) if *k_prev == k => format!("swap {} {}", j.anchor.0, j.anchor.1),
            Some((_, p)) if same_bar(scene.grid.spacing_m, p, &j) => {
                format!("swap {} {}", j.anchor.0, j.anchor.1)
            }
            Some(_) => format!("regrip {} {}", j.anchor.0, j.anchor.1),
        };
        prev = Some((k, j));
        rows.push(ActuatorRow {
            t_s: s.t_s,
            joints: j,
            gripper_event: event,
            cu_m: [c.s[0], c.s[1]],
            mc_length_m: c.l1[0],
            oc_length_m: c.oc_length_m,
            fan_thrust_n: s.fan_thrust_n,
        });
    }
    rows
}

/// Write `rows` as CSV ([`ACTUATOR_COLUMNS`]; floats in shortest round-trip form).
pub fn write_actuators_csv(rows: &[ActuatorRow], w: impl Write) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(w);
    writeln!(w, "{}", ACTUATOR_COLUMNS.join(","))?;
    for r in rows {
        let q = r.joints.q;
        write!(
            w,
            "{},{},{},{},{},{},{},{}",
            r.t_s,
            q[0],
            q[1],
            q[2],
            r.joints.anchor.0,
            r.joints.anchor.1,
            r.gripper_event,
            r.mc_length_m
        )?;
        for v in r.oc_length_m.iter().chain(&r.fan_thrust_n).chain(&r.cu_m) {
            write!(w, ",{v}")?;
        }
        writeln!(w)?;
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
    let flipped = wrap_angle(b.q[0] - a.q[0] - std::f64::consts::PI).abs() < 1e-6;
    (ma[0] - mb[0]).hypot(ma[1] - mb[1]) < 1e-9 && (flipped || a.anchor == b.anchor)
}

/// Where a new plan's gait does not start where the previous one was.
pub(crate) fn crawler_jumps(session: &Session) -> Vec<CrawlerJump> {
    let scene = session.scene();
    let opts = SimOptions::new(scene, session.config().plant);
    let plans = session.plans();
    let names: Vec<&str> = session.moves().iter().map(|m| m.name.as_str()).collect();
    let mut out = Vec::new();
    for k in 1..plans.len() {
        let (old, new) = (&plans[k - 1], &plans[k]);
        let t = new.t0_s;
        let (a, _) = joints(&PlanCommands::new(scene, &old.plan, &opts), old, t);
        let (b, _) = joints(&PlanCommands::new(scene, &new.plan, &opts), new, t);
        let jump = wrap_angle(b.q[0] - a.q[0]).abs();
        let moved = a.anchor != b.anchor || jump > 1e-6;
        if moved && !same_bar(scene.grid.spacing_m, &a, &b) {
            // plans[k] is the plan of moves[i] (plans keeps the latest ones).
            let i = (k + names.len()).saturating_sub(plans.len());
            out.push(CrawlerJump {
                t_s: t,
                move_name: move_label(i, names.get(i).copied().unwrap_or("")),
                from_anchor: a.anchor,
                to_anchor: b.anchor,
                bar_jump_rad: jump,
            });
        }
    }
    out
}
