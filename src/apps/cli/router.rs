//! `acroboter router`: a Zenoh router for machines without ROS 2, a
//! stand-in for `ros2 run rmw_zenoh_cpp rmw_zenohd`: nodes in rmw_zenoh's
//! default setup (the robot, the viewer, `teleop`, ROS 2 nodes) connect to
//! it on `tcp/localhost:7447` and find each other through it.

use super::args::ranged;
use crate::link::{Router, ROUTER_LISTEN};
use anyhow::Result;
use clap::Args;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// `acroboter router`'s arguments.
#[derive(Args, Debug)]
pub struct RouterArgs {
    /// Listen on this endpoint, `tcp/HOST:PORT` (repeatable; default
    /// tcp/[::]:7447, as rmw_zenohd).
    #[arg(long, value_name = "ENDPOINT")]
    listen: Vec<String>,
    /// Connect to another router at this endpoint, `tcp/HOST:PORT` (repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    connect: Vec<String>,
    /// Stop after this long, s (default: until Ctrl+C).
    #[arg(long, value_name = "S", value_parser = ranged("flag.exit_after_s"), allow_negative_numbers = true)]
    exit_after: Option<f64>,
}

/// Route until Ctrl+C (or `--exit-after`), then close every link.
pub fn run(a: RouterArgs) -> Result<ExitCode> {
    let listen = if a.listen.is_empty() {
        vec![ROUTER_LISTEN.to_string()]
    } else {
        a.listen.clone()
    };
    let router = Router::open(&listen, &a.connect)?;
    let quit = Arc::new(AtomicBool::new(false));
    let q = quit.clone();
    ctrlc::set_handler(move || q.store(true, Ordering::SeqCst))
        .map_err(|e| anyhow::anyhow!("cannot catch Ctrl+C: {e}"))?;
    sayln!(
        "router {} listening on {}{}; Ctrl+C ends it",
        router.zid(),
        listen.join(", "),
        if a.connect.is_empty() {
            String::new()
        } else {
            format!(", connecting to {}", a.connect.join(", "))
        }
    );
    let started = Instant::now();
    let mut connected = Vec::new();
    while !quit.load(Ordering::SeqCst)
        && a.exit_after
            .is_none_or(|s| started.elapsed().as_secs_f64() < s)
    {
        let now = router.connected();
        if now != connected {
            eprintln!(
                "router: {} connected",
                crate::inputs::counted(now.len() as u64, "session")
            );
            connected = now;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    router.close()?;
    sayln!("router stopped");
    Ok(ExitCode::SUCCESS)
}
