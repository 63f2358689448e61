//! The simulated samples as CSV.
//!
//! How it works: one header row, then one row per sample in SI units, every
//! number in Rust's shortest exact float form (so a file reads back bit for
//! bit). The columns depend on the plant: the CC for `double` and `rapier`,
//! the link tension for `double` only.

use crate::{SimRun, SimSample};
use acroboter_inputs::PlantKind;

/// Write a run's samples as CSV (SI units, shortest exact floats).
pub fn write_csv(run: &SimRun, plant: PlantKind, w: impl std::io::Write) -> std::io::Result<()> {
    write_samples_csv(&run.samples, plant, w)
}

/// The columns every sample row has, in order (SI units: s, m, N;
/// `fans_saturated` 0 or 1).
pub const SAMPLE_COLUMNS: [&str; 19] = [
    "t",
    "su_x",
    "su_y",
    "su_z",
    "su_des_x",
    "su_des_y",
    "su_des_z",
    "err",
    "cu_x",
    "cu_y",
    "mc_length",
    "mc_tension",
    "fan1",
    "fan2",
    "fan3",
    "fan4",
    "fan5",
    "fan6",
    "fans_saturated",
];
/// The CC's columns, after [`SAMPLE_COLUMNS`] (every plant but `single`), m.
pub const CC_COLUMNS: [&str; 3] = ["cc_x", "cc_y", "cc_z"];
/// The CC–SU link's tension column, last (the `double` plant), N.
pub const LINK_TENSION_COLUMN: &str = "link_tension";

/// Write samples as CSV, with the columns of [`write_csv`] (a session's history, say).
pub fn write_samples_csv<'s>(
    samples: impl IntoIterator<Item = &'s SimSample>,
    plant: PlantKind,
    w: impl std::io::Write,
) -> std::io::Result<()> {
    let mut w = ::csv::Writer::from_writer(w);
    let mut header = SAMPLE_COLUMNS.to_vec();
    if plant != PlantKind::Single {
        header.extend(CC_COLUMNS);
    }
    if plant == PlantKind::Double {
        header.push(LINK_TENSION_COLUMN);
    }
    w.write_record(&header)?;
    let mut v = Vec::with_capacity(header.len());
    let mut line: Vec<String> = Vec::with_capacity(header.len());
    for s in samples {
        v.clear();
        v.extend_from_slice(&[
            s.t_s,
            s.su_m[0],
            s.su_m[1],
            s.su_m[2],
            s.su_des_m[0],
            s.su_des_m[1],
            s.su_des_m[2],
            s.err_m,
            s.cu_m[0],
            s.cu_m[1],
            s.mc_length_m,
            s.mc_tension_n,
        ]);
        v.extend_from_slice(&s.fan_thrust_n);
        v.push(if s.fans_saturated { 1.0 } else { 0.0 });
        // The file writes NaN for a value the run does not have.
        if plant != PlantKind::Single {
            v.extend_from_slice(&s.cc_m.unwrap_or([f64::NAN; 3]));
        }
        if plant == PlantKind::Double {
            v.push(s.link_tension_n.unwrap_or(f64::NAN));
        }
        line.clear();
        line.extend(v.iter().map(|x| x.to_string()));
        w.write_record(&line)?;
    }
    w.flush()
}
