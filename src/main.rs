//! The `acroboter` binary: parse the command line, run one command of
//! [`acroboter::apps::cli`], print its error as one line.

use acroboter::apps::cli::{
    ensure_runtime_dir, one_line, parse_args, parse_error, say_text, Command,
};
use std::process::ExitCode;

fn main() -> ExitCode {
    ensure_runtime_dir();
    let cli = match parse_args(std::env::args_os().collect()) {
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
