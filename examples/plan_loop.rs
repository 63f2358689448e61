//! Plans the paper's rectangle (spatial, 1 kHz) in a loop; for profiling with perf.
#![allow(clippy::unwrap_used)] // a benchmark or example that fails should stop with the error
use acroboter::planning::{plan, plan_reusing};

#[path = "common/mod.rs"]
mod common;

fn main() {
    let (scene, moves, mut opts) = common::paper_rectangle();
    opts.rate_hz = Some(1000.0);
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(300);
    let t = std::time::Instant::now();
    let mut acc = 0.0;
    for _ in 0..n {
        acc += plan(&scene, &moves, &opts).unwrap().stats.max_cu_speed_mps;
    }
    common::print_per_pass(t, n, &format!("plan, fresh ({acc})"));
    let mut buf = Vec::new();
    let t = std::time::Instant::now();
    for _ in 0..n {
        let p = plan_reusing(&scene, &moves, &opts, buf).unwrap();
        acc += p.stats.max_cu_speed_mps;
        buf = p.samples;
    }
    common::print_per_pass(t, n, &format!("plan, reused buffer ({acc})"));
}
