//! Plan output: the per-sample CSV and the summary JSON.
//!
//! CSV values are SI units printed in Rust's shortest round-trip form, so they
//! parse back to the same f64. Columns depend on the model (see README.md).

use crate::Plan;
use crate::{Model, Sample};
use serde_json::json;
use std::io::Write;

/// The CSV header columns for `model`.
pub fn csv_columns(model: Model) -> Vec<String> {
    let mut c: Vec<String> = [
        "t",
        "su_x",
        "su_y",
        "su_z",
        "cu_x",
        "cu_y",
        "cu_vx",
        "cu_vy",
        "cu_ax",
        "cu_ay",
        "mc_length",
        "mc_rate",
        "mc_tension",
        "cu_fx",
        "cu_fy",
        "cu_fz",
        "swing_rad",
        "mc_swing_rad",
        "tension_margin",
        "cu_q1",
        "cu_q2",
        "cu_q3",
        "anchor_i",
        "anchor_j",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    if model.has_cc() {
        for s in ["cc_x", "cc_y", "cc_z", "cc_ax", "cc_ay", "cc_az"] {
            c.push(s.into());
        }
    }
    if model == Model::Double {
        c.push("link_length".into());
        c.push("link_tension".into());
    }
    for k in 1..=model.orienting_cables() {
        c.push(format!("oc{k}_length"));
        c.push(format!("oc{k}_tension"));
    }
    if model == Model::Planar {
        c.push("planar_residual".into());
    }
    c
}

fn row_values(plan: &Plan, s: &Sample, out: &mut Vec<f64>) {
    let model = plan.model;
    let j = plan
        .gait
        .joints_at(s.t_s, s.cu_m, s.cu_vel_mps, s.cu_acc_mps2);
    out.clear();
    out.extend_from_slice(&[
        s.t_s,
        s.su_m[0],
        s.su_m[1],
        s.su_m[2],
        s.cu_m[0],
        s.cu_m[1],
        s.cu_vel_mps[0],
        s.cu_vel_mps[1],
        s.cu_acc_mps2[0],
        s.cu_acc_mps2[1],
        s.mc_length_m,
        s.mc_rate_mps,
        s.mc_tension_n,
        s.mc_force_on_cu_n[0],
        s.mc_force_on_cu_n[1],
        s.mc_force_on_cu_n[2],
        s.swing_rad(),
        s.mc_swing_rad(),
        s.tension_margin_mps2,
        j.q[0],
        j.q[1],
        j.q[2],
        j.anchor.0 as f64,
        j.anchor.1 as f64,
    ]);
    if model.has_cc() {
        out.extend_from_slice(&s.cc_m);
        out.extend_from_slice(&s.cc_acc_mps2);
    }
    if model == Model::Double {
        out.push(s.link_length_m);
        // The file writes NaN for a value the plan does not have.
        out.push(s.link_tension_n.unwrap_or(f64::NAN));
    }
    for k in 0..model.orienting_cables() {
        out.push(s.oc_length_m[k]);
        out.push(s.oc_tension_n[k]);
    }
    if model == Model::Planar {
        out.push(s.planar_residual_n.unwrap_or(f64::NAN));
    }
}

/// Write the plan's samples as CSV.
pub fn write_csv(plan: &Plan, w: impl Write) -> std::io::Result<()> {
    let mut w = csv::Writer::from_writer(w);
    w.write_record(csv_columns(plan.model))?;
    let mut vals = Vec::new();
    let mut fields: Vec<String> = Vec::new();
    for s in &plan.samples {
        row_values(plan, s, &mut vals);
        fields.clear();
        fields.extend(vals.iter().map(|v| v.to_string()));
        w.write_record(&fields)?;
    }
    w.flush()
}

/// The summary JSON of a plan. `context` adds keys (scene, move, overrides).
pub fn summary_json(plan: &Plan, context: serde_json::Value) -> serde_json::Value {
    let st = &plan.stats;
    let mut v = json!({
        "model": plan.model.name(),
        "smoothness": plan.smoothness,
        "rate_hz": plan.rate_hz,
        "duration_s": st.duration_s,
        "feasible": plan.feasible(),
        "stats": st,
        "max_swing_rad": st.max_swing_rad,
        "max_swing_deg": st.max_swing_rad.to_degrees(),
        "max_cu_speed_mps": st.max_cu_speed_mps,
        "max_cu_accel_mps2": st.max_cu_accel_mps2,
        "segments": plan.segments,
        "joins": plan.joins,
        "violations": plan.violations,
        "warnings": plan.warnings(),
        "swaps": plan.gait.swaps,
        "gait_rotations": plan.gait.phases.iter().filter(|p| p.is_rotation()).count(),
        "violation_messages": plan.violations.iter().map(|v| v.to_string()).collect::<Vec<_>>(),
    });
    if let (Some(obj), serde_json::Value::Object(extra)) = (v.as_object_mut(), context) {
        for (k, val) in extra {
            obj.insert(k, val);
        }
    }
    v
}
