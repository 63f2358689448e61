//! The `acroboter` binary: parse the command line, run one command of
//! [`acroboter::apps::cli`], print its error as one line.

use acroboter::apps::cli::{one_line, parse_error, say_text, Cli, Command};
use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let (text, to_stderr, code) = parse_error(&e);
            if to_stderr {
                eprintln!("{text}");
            } else {
                say_text(&text);
            }
            return code;
        }
    };
    let command = match cli.command {
        Some(c) => Ok(c),
        None => Command::default_view(),
    };
    match command.and_then(Command::run) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("{}", one_line(&e));
            ExitCode::from(1)
        }
    }
}
