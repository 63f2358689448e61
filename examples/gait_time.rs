//! How long the crawler gait search takes on the paper's rectangle at 1 kHz (a quick
//! timing loop beside `cargo bench --bench plan`).
#![allow(clippy::unwrap_used)] // a benchmark or example that fails should stop with the error
use acroboter::planning::{plan, Gait};

#[path = "common/mod.rs"]
mod common;

fn main() {
    let (scene, moves, opts) = common::paper_rectangle();
    let p = plan(&scene, &moves, &opts).unwrap();
    let n = 200;
    let t = std::time::Instant::now();
    for _ in 0..n {
        std::hint::black_box(Gait::plan(&scene, &p.samples[..]).unwrap());
    }
    common::print_per_pass(t, n, "gait");
}
