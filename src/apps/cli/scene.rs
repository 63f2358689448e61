//! `acroboter scene`: validate a scene with its overrides and print it, or
//! list the numeric fields `--set` takes.

use super::args::SceneSource;
use anyhow::Result;
use clap::Args;
use std::process::ExitCode;

/// `acroboter scene`'s arguments.
#[derive(Args, Debug)]
pub struct SceneArgs {
    #[command(flatten)]
    source: SceneSource,
    /// List the numeric fields that --set accepts, with their current values.
    #[arg(long, conflicts_with = "ranges")]
    fields: bool,
    /// Print the range of every number a scene, move, program or flag takes
    /// (a Markdown table, as README shows it).
    #[arg(long)]
    ranges: bool,
}

/// Print the scene (RON) or its fields. A closed stdout (`| head`) ends the
/// listing quietly, as other tools do.
pub fn run(a: SceneArgs) -> Result<ExitCode> {
    let scene = a.source.load()?;
    let mut text = String::new();
    if a.ranges {
        text = crate::inputs::ranges_table();
    } else if a.fields {
        for (name, value) in scene.numeric_fields() {
            text += &format!("{name} = {value}\n");
        }
        for (alias, path) in crate::inputs::SET_ALIASES {
            text += &format!("# alias {alias} = {path}\n");
        }
    } else {
        text = scene.to_ron_string() + "\n";
    }
    super::say_text(&text);
    Ok(ExitCode::SUCCESS)
}
