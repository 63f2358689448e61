//! README and the manual are true against the program: the command-line
//! reference is the one clap's definitions give, and every shell example
//! that starts with `acroboter` runs.
//!
//! The examples are the lines starting with `acroboter ` inside ` ```sh `
//! blocks of README.md and docs/src/*.md. Each document runs in a folder of
//! its own where `assets/` is the repository's, its blocks in order (a block
//! may use what an earlier one wrote). A line runs through `sh -c` with the
//! built binary first on the PATH and must exit 0 within
//! [`EXAMPLE_LIMIT`]; `view`, `robot` and `router` lines (and a bare
//! `acroboter`) run until they are stopped, so they are started, must still
//! be running [`SERVER_GRACE`] later (or have exited 0) with no error on
//! stderr, and are stopped when their block ends — a block can start a robot
//! and then run `acroboter teleop` against it.

use crate::common::window::Display;
use acroboter::apps::cli::Cli;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The longest an example that ends may take (the debug build).
const EXAMPLE_LIMIT: Duration = Duration::from_secs(150);
/// How long a server example must stay up before the next line runs.
const SERVER_GRACE: Duration = Duration::from_secs(4);

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The manual's command-line reference, as clap-markdown writes it.
fn cli_reference() -> String {
    let options = clap_markdown::MarkdownOptions::new()
        .title("Command-line reference".into())
        .show_footer(false);
    let body = clap_markdown::help_markdown_custom::<Cli>(&options);
    let body = body.replacen(
        "# Command-line reference\n",
        "# Command-line reference\n<!-- generated from the clap definitions by tests/app/docs.rs (ACROBOTER_BLESS=1 rewrites it); do not edit -->\n",
        1,
    );
    format!("{}\n", body.trim_end())
}

#[test]
fn the_command_line_reference_is_current() {
    let path = root().join("docs/src/cli.md");
    let want = cli_reference();
    if std::env::var_os("ACROBOTER_BLESS").is_some() {
        std::fs::write(&path, &want).expect("write docs/src/cli.md");
    }
    let have = std::fs::read_to_string(&path).expect("docs/src/cli.md");
    assert!(
        have == want,
        "docs/src/cli.md is not what the clap definitions give: run `ACROBOTER_BLESS=1 cargo test --test app docs::` and commit it"
    );
}

/// One example: its document, its line there, the command.
struct Example {
    file: String,
    line: usize,
    command: String,
}

impl Example {
    /// Whether it runs until stopped.
    fn is_server(&self) -> bool {
        let mut words = self.command.split_whitespace().skip(1);
        match words.next() {
            None => true,
            Some(w) if w.starts_with('-') => true,
            Some(w) => matches!(w, "view" | "robot" | "router"),
        }
    }

    fn at(&self) -> String {
        format!("{}:{}: `{}`", self.file, self.line, self.command)
    }
}

/// The ` ```sh ` blocks of `text`, each as its examples.
fn blocks(file: &str, text: &str) -> Vec<Vec<Example>> {
    let mut out = Vec::new();
    let mut current: Option<Vec<Example>> = None;
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        match &mut current {
            None if t.starts_with("```") => {
                let lang = t.trim_start_matches('`').trim();
                if matches!(lang, "sh" | "bash" | "shell") {
                    current = Some(Vec::new());
                }
            }
            None => {}
            Some(_) if t.starts_with("```") => out.extend(current.take()),
            Some(block) if t == "acroboter" || t.starts_with("acroboter ") => {
                block.push(Example {
                    file: file.to_string(),
                    line: i + 1,
                    command: t.to_string(),
                });
            }
            Some(_) => {}
        }
    }
    out
}

/// Every document with examples, in a fixed order.
fn documents() -> Vec<(String, String)> {
    let mut files = vec![root().join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root().join("docs/src"))
        .expect("docs/src")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
        .into_iter()
        .map(|p| {
            let name = p
                .strip_prefix(root())
                .expect("in the repository")
                .display()
                .to_string();
            (name, std::fs::read_to_string(&p).expect("read document"))
        })
        .collect()
}

/// `command` through `sh -c` in `dir`, its stderr to `err` (a file: a
/// pipe could fill, or outlive the shell). A line with no shell syntax is
/// `exec`ed, so the program itself is the child a signal reaches.
fn spawn(command: &str, dir: &Path, display: &str, err: &Path) -> Child {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_acroboter"));
    let path = format!(
        "{}:{}",
        bin.parent().expect("the binary's folder").display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let simple = !command.contains(['|', ';', '&', '>', '<', '`', '$']);
    let line = if simple {
        format!("exec {command}")
    } else {
        command.to_string()
    };
    Command::new("sh")
        .args(["-c", &line])
        .current_dir(dir)
        .env("PATH", path)
        .env("DISPLAY", display)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(err).expect("create the stderr file"))
        .spawn()
        .expect("run sh")
}

/// Stop `child` (SIGTERM, as an operator's `kill` would; SIGKILL after 10 s)
/// and reap it. A single command runs as the shell's own process (`sh -c`
/// execs it), so the signal reaches the program itself.
fn stop(child: &mut Child) {
    let _ = Command::new("kill")
        .args(["-s", "TERM", &child.id().to_string()])
        .status();
    let deadline = Instant::now() + Duration::from_secs(10);
    while Instant::now() < deadline {
        if let Ok(Some(_)) = child.try_wait() {
            return;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = child.kill();
    let _ = child.wait();
}

/// What a finished example wrote on stderr.
fn stderr_of(err: &Path) -> String {
    std::fs::read_to_string(err).unwrap_or_default()
}

/// Run one example that ends; `Err` says how it failed.
fn run_to_end(ex: &Example, dir: &Path, display: &str) -> Result<(), String> {
    let err = dir.join(".example.stderr");
    let mut child = spawn(&ex.command, dir, display, &err);
    let start = Instant::now();
    loop {
        match child.try_wait() {
            Ok(Some(status)) if status.success() => return Ok(()),
            Ok(Some(status)) => {
                return Err(format!("{}: {status}: {}", ex.at(), stderr_of(&err)));
            }
            Ok(None) if start.elapsed() > EXAMPLE_LIMIT => {
                stop(&mut child);
                return Err(format!(
                    "{}: still running after {EXAMPLE_LIMIT:?}",
                    ex.at()
                ));
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(20)),
            Err(e) => return Err(format!("{}: {e}", ex.at())),
        }
    }
}

/// Start one server example; `Err` if it failed within its grace.
fn start_server(
    ex: &Example,
    dir: &Path,
    display: &str,
    err: &Path,
) -> Result<Option<Child>, String> {
    let mut child = spawn(&ex.command, dir, display, err);
    let start = Instant::now();
    while start.elapsed() < SERVER_GRACE {
        if let Ok(Some(status)) = child.try_wait() {
            let err = stderr_of(err);
            return if status.success() && !err.contains("error") {
                Ok(None)
            } else {
                Err(format!("{}: ended {status}: {err}", ex.at()))
            };
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    Ok(Some(child))
}

/// One document's blocks in order, in a folder of its own; the failures.
fn run_document(file: &str, text: &str, display: &str) -> Vec<String> {
    let dir = tempfile::tempdir().expect("temp dir");
    std::os::unix::fs::symlink(root().join("assets"), dir.path().join("assets"))
        .expect("link assets");
    let mut failures = Vec::new();
    for block in blocks(file, text) {
        let mut servers = Vec::new();
        for ex in &block {
            eprintln!("example {}", ex.at());
            let result = if ex.is_server() {
                let err = dir.path().join(format!(".server{}.stderr", servers.len()));
                start_server(ex, dir.path(), display, &err)
                    .map(|c| servers.extend(c.map(|c| (c, err))))
            } else {
                run_to_end(ex, dir.path(), display)
            };
            if let Err(e) = result {
                failures.push(e);
            }
        }
        for (mut s, err) in servers {
            stop(&mut s);
            let err = stderr_of(&err);
            if err.contains("error:") {
                failures.push(format!("{file}: a server of this block reported: {err}"));
            }
        }
    }
    failures
}

#[test]
fn every_shell_example_in_readme_and_the_manual_runs() {
    let _one = crate::common::window::ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let display = Display::start();
    let documents = documents();
    let count: usize = documents
        .iter()
        .map(|(f, t)| blocks(f, t).iter().map(Vec::len).sum::<usize>())
        .sum();
    assert!(count >= 10, "only {count} examples found");
    let failures: Vec<String> = documents
        .iter()
        .flat_map(|(file, text)| run_document(file, text, &display.name))
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {count} examples failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn the_example_finder_reads_sh_blocks_only() {
    let text = "```sh\n# a comment\nacroboter plan --path a.ron\ncargo run\n```\n```text\nacroboter plan FILE\n```\n```sh\nacroboter robot\nacroboter teleop x.ron\n```\n";
    let found = blocks("x.md", text);
    let commands: Vec<Vec<(&str, bool)>> = found
        .iter()
        .map(|b| {
            b.iter()
                .map(|e| (e.command.as_str(), e.is_server()))
                .collect()
        })
        .collect();
    assert_eq!(
        commands,
        vec![
            vec![("acroboter plan --path a.ron", false)],
            vec![("acroboter robot", true), ("acroboter teleop x.ron", false)],
        ]
    );
    assert_eq!(found[1][1].line, 11);
}
