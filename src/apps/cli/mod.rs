//! The `acroboter` command line: one file per command, each with its
//! arguments (clap derives live only here) and one `run` function that the
//! binary's `main` calls; the work itself is the library's.
//!
//! Every failure is one line on stderr, `error: …`, naming the flag or field,
//! the value and the rule, and exit status 1 ([`EXIT_INFEASIBLE`] for a plan or
//! rehearsal that breaks a limit); clap's own errors are brought to the same
//! shape by [`parse_error`].

/// `print!` that ends quietly on a closed stdout (`| head`): see [`say_text`].
macro_rules! say {
    ($($t:tt)*) => { $crate::apps::cli::say_text(&format!($($t)*)) };
}

/// `println!` that ends quietly on a closed stdout (`| head`): see [`say_text`].
macro_rules! sayln {
    ($($t:tt)*) => { $crate::apps::cli::say_text(&(format!($($t)*) + "\n")) };
}

mod args;
mod check;
mod link_args;
mod log;
mod plan;
mod rehearse;
mod render;
mod robot;
mod router;
mod scene;
mod simulate;
mod teleop;
mod view;

pub use args::{DurationArgs, MoveSource, SceneSource};
pub use check::CheckArgs;
pub use log::LogArgs;
pub use plan::PlanArgs;
pub use rehearse::RehearseArgs;
pub use render::RenderArgs;
pub use robot::RobotArgs;
pub use router::RouterArgs;
pub use scene::SceneArgs;
pub use simulate::SimulateArgs;
pub use teleop::TeleopArgs;
pub use view::ViewArgs;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Exit code of a plan that breaks a limit (without --allow-infeasible).
pub const EXIT_INFEASIBLE: u8 = 3;
/// Exit code of a run whose plans hold but whose simulated outcome breaks a
/// tolerance or a rule (error, residual swing, contact, slack, divergence).
pub const EXIT_OUTCOME: u8 = 4;
/// Exit code of an export that fails `acroboter check`.
pub const EXIT_CHECK_FAILED: u8 = 5;

/// The command line.
#[derive(Parser, Debug)]
#[command(
    name = "acroboter",
    version,
    about = "Plan moves of the ACROBOTER ceiling service robot"
)]
pub struct Cli {
    /// What to do; with none, the interactive viewer opens on the default scene.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The commands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Plan a move: SU path, CU/winch/cable trajectories, feasibility.
    Plan(PlanArgs),
    /// Validate a scene (with overrides) and print it, or list the fields --set takes.
    Scene(SceneArgs),
    /// Plan a move and simulate the platform's response on a reference plant.
    Simulate(SimulateArgs),
    /// Render a move to PNG frames (and a video) off-screen, no display needed.
    Render(RenderArgs),
    /// Open the interactive viewer: drag the SU target, replan live, watch the response.
    View(ViewArgs),
    /// Rehearse a move program: plan, check and simulate every move; report and export.
    Rehearse(RehearseArgs),
    /// Pre-flight check of an actuator export against a scene before it goes to a robot.
    Check(CheckArgs),
    /// The simulated robot on the ROS 2 link (Zenoh): a plant behind the robot's safety rules.
    Robot(RobotArgs),
    /// A Zenoh router on `tcp/[::]:7447` for machines without ROS 2 (a stand-in for rmw_zenohd).
    Router(RouterArgs),
    /// Rehearse a program, then send it to a robot on the link with enable held.
    Teleop(TeleopArgs),
    /// Summarise an MCAP log (channels, counts, times, metadata, verdict); export topics to CSV.
    Log(LogArgs),
}

impl Command {
    /// Run the command; `Ok` holds the exit code (0, or [`EXIT_INFEASIBLE`]).
    pub fn run(self) -> anyhow::Result<ExitCode> {
        match self {
            Command::Plan(a) => plan::run(a),
            Command::Scene(a) => scene::run(a),
            Command::Simulate(a) => simulate::run(a),
            Command::Render(a) => render::run(a),
            Command::View(a) => view::run(a),
            Command::Rehearse(a) => rehearse::run(a),
            Command::Check(a) => check::run(a),
            Command::Robot(a) => robot::run(a),
            Command::Router(a) => router::run(a),
            Command::Teleop(a) => teleop::run(a),
            Command::Log(a) => log::run(a),
        }
    }

    /// What runs without a command: the viewer with its defaults.
    pub fn default_view() -> anyhow::Result<Command> {
        match Cli::try_parse_from(["acroboter", "view"])?.command {
            Some(c) => Ok(c),
            None => anyhow::bail!("the view command's defaults did not parse"),
        }
    }
}

pub use super::stdout::say_text;

/// The command line of `args` (the program's name first). The viewer's
/// flags work without `view` (`acroboter --exit-after 8 --screenshot s.png`),
/// as the usage `acroboter [view] …` says: a first argument that is a flag,
/// other than help and version, is taken as the viewer's.
pub fn parse_args(args: Vec<std::ffi::OsString>) -> Result<Cli, clap::Error> {
    let first = args.get(1).and_then(|a| a.to_str()).unwrap_or_default();
    let viewer_flag =
        first.starts_with('-') && !matches!(first, "-h" | "--help" | "-V" | "--version");
    if !viewer_flag {
        return Cli::try_parse_from(args);
    }
    let mut with_view = args;
    with_view.insert(1, "view".into());
    Cli::try_parse_from(with_view)
}

/// Windows and GPU libraries (winit, Mesa's Wayland code) complain on every
/// run when `XDG_RUNTIME_DIR` is unset or not a folder: then a private one
/// is made (`$TMPDIR/acroboter-runtime-UID`, mode 0700) and set for this
/// process, as a login session would. Returns the folder set, if any.
pub fn ensure_runtime_dir() -> Option<std::path::PathBuf> {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    let given = std::env::var_os("XDG_RUNTIME_DIR").map(std::path::PathBuf::from);
    if given
        .as_ref()
        .is_some_and(|d| d.is_absolute() && d.is_dir())
    {
        return None;
    }
    let uid = std::fs::metadata("/proc/self").ok()?.uid();
    let dir = std::env::temp_dir().join(format!("acroboter-runtime-{uid}"));
    match std::fs::create_dir(&dir) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
        Err(_) => return None,
    }
    // Ours and private, or not used at all.
    let meta = std::fs::symlink_metadata(&dir).ok()?;
    if !meta.is_dir() || meta.uid() != uid {
        return None;
    }
    std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)).ok()?;
    // Edition 2021: setting the environment is safe; this runs first in
    // `main`, before any thread starts.
    std::env::set_var("XDG_RUNTIME_DIR", &dir);
    Some(dir)
}

/// An error as one line: the chain of causes joined by `: `.
pub fn one_line(e: &anyhow::Error) -> String {
    let msg: Vec<String> = e.chain().map(|c| c.to_string()).collect();
    format!("error: {}", msg.join(": ").replace('\n', " "))
}

/// A clap error as this tool's errors read (one line, exit 1), or clap's own
/// output for `--help` and `--version` (exit 0): returns what to print, on
/// which stream, and the exit code.
pub fn parse_error(e: &clap::Error) -> (String, bool, ExitCode) {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    match e.kind() {
        ErrorKind::DisplayHelp
        | ErrorKind::DisplayVersion
        | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            return (e.render().to_string(), false, ExitCode::SUCCESS)
        }
        _ => {}
    }
    let text = |k| match e.get(k) {
        Some(ContextValue::String(s)) => Some(s.clone()),
        _ => None,
    };
    let line = match (
        e.kind(),
        text(ContextKind::InvalidArg),
        text(ContextKind::InvalidValue),
    ) {
        (ErrorKind::ValueValidation, Some(arg), Some(value)) => {
            let flag = arg.split_whitespace().next().unwrap_or(&arg).to_string();
            let rule = std::error::Error::source(e)
                .map(|s| s.to_string())
                .unwrap_or_else(|| "invalid value".into());
            format!("error: {flag} {value}: {rule}")
        }
        (ErrorKind::InvalidValue, Some(arg), Some(value)) => {
            let flag = arg.split_whitespace().next().unwrap_or(&arg).to_string();
            let expected = match e.get(ContextKind::ValidValue) {
                Some(ContextValue::Strings(v)) => v.join(", "),
                _ => String::new(),
            };
            format!("error: {flag} {value:?}: expected one of {expected}")
        }
        _ => {
            // clap's message up to its usage block, on one line.
            let rendered = e.render().to_string();
            let head: Vec<&str> = rendered
                .lines()
                .take_while(|l| !l.trim().is_empty() && !l.starts_with("Usage:"))
                .map(str::trim)
                .collect();
            let tip = [ContextKind::SuggestedSubcommand, ContextKind::SuggestedArg]
                .into_iter()
                .find_map(|k| match e.get(k) {
                    Some(ContextValue::String(s)) => Some(s.clone()),
                    Some(ContextValue::Strings(v)) if !v.is_empty() => Some(v.join("' or '")),
                    _ => None,
                });
            match tip {
                Some(t) => format!("{}: did you mean '{t}'? (see --help)", head.join(" ")),
                None => format!("{} (see --help)", head.join(" ")),
            }
        }
    };
    (line, true, ExitCode::from(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(args: &[&str]) -> (String, bool, ExitCode) {
        match Cli::try_parse_from(args) {
            Ok(_) => panic!("{args:?} parsed"),
            Err(e) => parse_error(&e),
        }
    }

    #[test]
    fn clap_errors_are_one_line_naming_the_flag_the_value_and_the_rule() {
        let r = "assets/moves/paper_rectangle.ron";
        for (args, want) in [
            (
                vec!["acroboter", "plan", "--path", r, "--model", "triple"],
                "error: --model \"triple\": expected one of single, double, planar, spatial",
            ),
            (
                vec![
                    "acroboter",
                    "render",
                    "--path",
                    r,
                    "--size",
                    "abc",
                    "--out",
                    "x",
                ],
                "error: --size abc: expected WIDTHxHEIGHT in pixels, each from 1 to 8192 (the largest texture a GPU must support), e.g. 1280x720",
            ),
            (
                vec!["acroboter", "view", "--msaa", "3"],
                "error: --msaa 3: must be 1 or 4",
            ),
            (
                vec!["acroboter", "simulate", "--path", r, "--fail-fan", "0"],
                "error: --fail-fan 0: fans are numbered from 1",
            ),
            (
                vec![
                    "acroboter",
                    "simulate",
                    "--path",
                    r,
                    "--plant-su-mass",
                    "-1",
                ],
                "error: --plant-su-mass -1: must be a finite number from 0.01 to 1000 kg (a load the cables and fans can carry)",
            ),
        ] {
            let (text, to_stderr, code) = line(&args);
            assert_eq!(text, want, "{args:?}");
            assert!(to_stderr);
            assert_eq!(code, ExitCode::from(1));
        }
        for args in [
            vec!["acroboter", "plan", "--bogus"],
            vec!["acroboter", "plan"],
            vec!["acroboter", "nonsense"],
        ] {
            let (text, _, code) = line(&args);
            assert!(
                text.starts_with("error: ") && !text.contains('\n'),
                "{text}"
            );
            assert_eq!(code, ExitCode::from(1));
        }
        let (text, _, _) = line(&["acroboter", "plan"]);
        assert!(text.contains("--waypoints"), "{text}");
        // A mistyped command or flag names the nearest one.
        for (args, want) in [
            (vec!["acroboter", "viwe"], "did you mean 'view'?"),
            (vec!["acroboter", "rehears"], "'rehearse'"),
            (
                vec!["acroboter", "plan", "--path", r, "--smoothnes", "3"],
                "did you mean '--smoothness'?",
            ),
            (
                vec!["acroboter", "render", "--path", r, "--frame", "3"],
                "did you mean '--frames'?",
            ),
        ] {
            let (text, _, code) = line(&args);
            assert!(
                text.contains(want) && !text.contains('\n'),
                "{args:?}: {text}"
            );
            assert_eq!(code, ExitCode::from(1));
        }
        let (help, to_stderr, code) = line(&["acroboter", "--help"]);
        assert!(help.contains("Usage:") && !to_stderr && code == ExitCode::SUCCESS);
    }
}
