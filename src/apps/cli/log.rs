//! `acroboter log FILE.mcap`: a log's summary (channels with their types,
//! counts and times, the span, the metadata, the verdict), and with `--csv
//! DIR` one CSV per chosen topic for pandas and PlotJuggler. A log cut short
//! (a `FILE.mcap.part` left by a session that was killed) is summarised up
//! to its break, with where it breaks; `--csv` exports only whole logs.

use crate::inputs::Staged;
use crate::log::{
    csv_file_name, write_topic_csv, Log, LogError, LIVE_METADATA_NAME, METADATA_NAME,
};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// `acroboter log`'s arguments.
#[derive(Args, Debug)]
pub struct LogArgs {
    /// The MCAP log (a rehearsal's run.mcap, `simulate --mcap`'s file, any MCAP of cdr channels).
    #[arg(value_name = "FILE.mcap")]
    file: PathBuf,
    /// Write one CSV per topic into this folder (`/sim/su_pose` → sim_su_pose.csv; `t_s` first).
    #[arg(long, value_name = "DIR")]
    csv: Option<PathBuf>,
    /// The topics to export, comma-separated (default: every topic of a type with a CSV form).
    #[arg(long, value_name = "TOPIC,…", value_delimiter = ',', requires = "csv")]
    topics: Vec<String>,
}

fn s_of(ns: u64) -> f64 {
    ns as f64 * 1e-9
}

/// The summary of `log`, for people.
pub fn summary_text(log: &Log) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let span = log.span_ns();
    let _ = writeln!(
        s,
        "{}: MCAP ({} profile), {}, {} on {}{}",
        log.path().display(),
        if log.profile().is_empty() {
            "no"
        } else {
            log.profile()
        },
        crate::inputs::counted(log.bytes(), "byte"),
        crate::inputs::counted(log.message_count() as u64, "message"),
        crate::inputs::counted(log.channels().len() as u64, "channel"),
        span.map_or(String::new(), |(a, b)| format!(
            ", t = {:.3} … {:.3} s ({:.3} s)",
            s_of(a),
            s_of(b),
            s_of(b - a)
        ))
    );
    let w = log
        .channels()
        .iter()
        .map(|c| c.topic.len())
        .max()
        .unwrap_or(5)
        .max(5);
    let tw = log
        .channels()
        .iter()
        .map(|c| c.type_name.len())
        .max()
        .unwrap_or(4)
        .max(4);
    let _ = writeln!(
        s,
        "  {:<w$}  {:<tw$}  {:>8}  {:>10}  {:>10}",
        "topic", "type", "messages", "first_s", "last_s"
    );
    for c in log.channels() {
        let _ = writeln!(
            s,
            "  {:<w$}  {:<tw$}  {:>8}  {:>10.3}  {:>10.3}",
            c.topic,
            c.type_name,
            c.count,
            s_of(c.first_ns),
            s_of(c.last_ns)
        );
    }
    if let Some(b) = log.broken() {
        let _ = writeln!(
            s,
            "  truncated: the file breaks at byte {}: {}; {} before it read",
            b.offset,
            b.rule,
            crate::inputs::counted(b.recovered as u64, "message")
        );
    }
    for (name, m) in log.metadata() {
        let _ = writeln!(s, "  metadata {name}:");
        for (k, v) in m {
            let _ = writeln!(s, "    {k}: {v}");
        }
    }
    let verdict = [METADATA_NAME, LIVE_METADATA_NAME]
        .iter()
        .find_map(|n| log.metadata_named(n).and_then(|m| m.get("verdict")))
        .map_or("not recorded", |v| v.as_str());
    let _ = writeln!(s, "  verdict: {verdict}");
    s
}

/// Summarise the log (up to its break, if it has one), or export its
/// topics; one error line for a file that is no log, or a broken one to export.
pub fn run(a: LogArgs) -> Result<ExitCode> {
    let log = Log::open_recovering(&a.file)?;
    if let Some(b) = log.broken() {
        // A log cut short is summarised; a file with nothing of a log before
        // its break (empty, not MCAP) and a broken log to export are refused.
        let nothing = log.channels().is_empty() && log.metadata().is_empty();
        if a.csv.is_none() && !nothing {
            say!("{}", summary_text(&log));
            return Ok(ExitCode::SUCCESS);
        }
        return Err(LogError::Broken {
            path: a.file.clone(),
            offset: b.offset,
            rule: b.rule.clone(),
            recovered: b.recovered,
        }
        .into());
    }
    let Some(dir) = &a.csv else {
        say!("{}", summary_text(&log));
        return Ok(ExitCode::SUCCESS);
    };
    let topics: Vec<String> = if a.topics.is_empty() {
        log.channels()
            .iter()
            .filter(|c| crate::log::CSV_TYPES.contains(&c.type_name.as_str()))
            .map(|c| c.topic.clone())
            .collect()
    } else {
        a.topics.iter().map(|t| t.trim().to_string()).collect()
    };
    for t in &topics {
        if log.channel(t).is_none() {
            anyhow::bail!(
                "--topics {t}: {} has no such topic (it has {})",
                a.file.display(),
                log.channels()
                    .iter()
                    .map(|c| c.topic.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
    }
    crate::inputs::make_output_folder(dir)
        .map_err(|e| anyhow::anyhow!("--csv {}: {}", dir.display(), e.cause))?;
    let mut outputs = Staged::new();
    let mut written = Vec::new();
    for t in &topics {
        let path = dir.join(csv_file_name(t));
        let mut failed = None;
        let mut rows = 0;
        outputs
            .file(&path, |f| match write_topic_csv(&log, t, f) {
                Ok(n) => {
                    rows = n;
                    Ok(())
                }
                Err(e) => {
                    let msg = e.to_string();
                    failed = Some(e);
                    Err(std::io::Error::other(msg))
                }
            })
            .map_err(|e| match failed.take() {
                Some(f) => anyhow::Error::from(f),
                None => e.into(),
            })?;
        written.push((path, rows));
    }
    outputs.commit()?;
    for (p, n) in written {
        sayln!("wrote {} ({n} rows)", p.display());
    }
    Ok(ExitCode::SUCCESS)
}
