//! `acroboter check FILE`: the pre-flight check of an actuator export against
//! a scene (and optionally its program), independent of how it was made.

use super::args::SceneSource;
use super::EXIT_CHECK_FAILED;
use crate::apps::rehearse::{check_export, CheckReport};
use crate::inputs::MoveProgram;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// `acroboter check`'s arguments.
#[derive(Args, Debug)]
pub struct CheckArgs {
    /// The export's CSV (its actuators.json beside it), e.g. rehearsal/actuators.csv.
    #[arg(value_name = "FILE.csv")]
    csv: PathBuf,
    #[command(flatten)]
    source: SceneSource,
    /// The program it should come from (its content hash is compared).
    #[arg(long, value_name = "FILE")]
    program: Option<PathBuf>,
}

/// The check's verdict for the terminal.
pub fn check_text(c: &CheckReport) -> String {
    if c.passed() {
        format!(
            "  check {}: OK ({} rows): continuous, within every limit, at its start state, hashes match\n",
            c.csv.display(),
            c.rows
        )
    } else {
        let mut s = format!(
            "  check {}: REFUSED, {} problem(s):\n",
            c.csv.display(),
            c.problems.len()
        );
        for p in &c.problems {
            s += &format!("  - {p}\n");
        }
        s
    }
}

/// Check, print, exit [`EXIT_CHECK_FAILED`] on any problem.
pub fn run(a: CheckArgs) -> Result<ExitCode> {
    let scene = a.source.load()?;
    let program = a
        .program
        .as_ref()
        .map(|p| MoveProgram::load(p))
        .transpose()?;
    let report = check_export(&a.csv, &scene, program.as_ref())?;
    say!("{}", check_text(&report));
    Ok(if report.passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_CHECK_FAILED)
    })
}
