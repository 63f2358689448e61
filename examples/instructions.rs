//! One case of `cargo bench --bench plan` or `--bench sim`, run `N` times, for
//! counting instructions: a VM's wall clock moves with its neighbours' load,
//! an instruction count does not.
//!
//! Run (one thread, so the count is one core's work; the count of `N = 0`,
//! the set-up, is subtracted):
//! ```sh
//! cargo build --release --example instructions
//! for n in 0 10; do RAYON_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!   target/release/examples/instructions plan_spatial $n 2>&1 | grep Collected; done
//! ```
//! Cases: `plan_spatial`, `plan_spatial_auto`, `plan_across_auto`, `preview_auto`, `preview_1s`,
//! `gait_rectangle`, `gait_across`, `gait_rectangle_track`, `gait_across_track` (on the 10 ms CU path),
//! `sim_single`, `sim_double`, `sim_rapier`.
#![allow(clippy::unwrap_used)] // a probe whose set-up fails should stop with the error

use acroboter::inputs::{Duration, MovePath, Scene};
use acroboter::planning::{plan, DurationOverride, Gait, Model, PlanOptions, GAIT_TRACK_S};
use acroboter::plant::{simulate, Integrator, PlantKind, Session, SessionConfig, SimOptions};
use std::hint::black_box;

const RECTANGLE: &str = include_str!("../assets/moves/paper_rectangle.ron");
/// The benches' four-segment move across the room.
const ACROSS: &str = "0.3,0.3,-0.9;3.3,3.9,-1.2;0.3,3.9,-1.0;0.3,0.3,-0.9";

fn main() {
    let mut args = std::env::args().skip(1);
    let case = args.next().unwrap_or_else(|| "plan_spatial".into());
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(10);
    let scene = Scene::prototype();
    let rect = MovePath::from_ron_str(RECTANGLE, "paper_rectangle.ron").unwrap();
    // The benches' options: spatial at 1 kHz, k = 6 (the gait: the move's k = 4).
    let opts = |model: Model, k: Option<usize>| {
        let mut o = PlanOptions::new(model);
        o.smoothness = k;
        o.rate_hz = Some(1000.0);
        o
    };
    let run: Box<dyn Fn()> = match case.as_str() {
        "plan_spatial" => {
            let o = opts(Model::Spatial, Some(6));
            Box::new(move || drop(black_box(plan(&scene, &rect, &o).unwrap())))
        }
        "plan_spatial_auto" => {
            let mut o = opts(Model::Spatial, None);
            o.durations = Some(DurationOverride::Auto);
            Box::new(move || drop(black_box(plan(&scene, &rect, &o).unwrap())))
        }
        "plan_across_auto" => {
            let mut o = opts(Model::Spatial, None);
            o.durations = Some(DurationOverride::Auto);
            let across = MovePath::from_waypoint_list(ACROSS).unwrap();
            Box::new(move || drop(black_box(plan(&scene, &across, &o).unwrap())))
        }
        "preview_auto" | "preview_1s" => {
            let mut s = Session::new(scene, [0.6, 0.6, -0.82], SessionConfig::default()).unwrap();
            let d = if case == "preview_auto" {
                Duration::Auto
            } else {
                Duration::Seconds(1.0)
            };
            let r = s.plan_request([0.9, 0.6, -0.85], d).unwrap();
            Box::new(move || drop(black_box(r.plan().unwrap())))
        }
        "gait_rectangle" | "gait_across" | "gait_rectangle_track" | "gait_across_track" => {
            let moves = if case.starts_with("gait_rectangle") {
                rect
            } else {
                MovePath::from_waypoint_list(ACROSS).unwrap()
            };
            let p = plan(&scene, &moves, &opts(Model::Spatial, None)).unwrap();
            // The 1 kHz samples, or the CU path a plan plans its gait on (every GAIT_TRACK_S).
            let every = if case.ends_with("_track") {
                (GAIT_TRACK_S * p.rate_hz).round() as usize
            } else {
                1
            };
            let cu: Vec<_> = p.samples.iter().step_by(every).copied().collect();
            Box::new(move || drop(black_box(Gait::plan(&scene, &cu[..]).unwrap())))
        }
        "sim_single" | "sim_double" | "sim_rapier" => {
            let (plant, model, k) = match case.as_str() {
                "sim_single" => (PlantKind::Single, Model::Single, 4),
                "sim_double" => (PlantKind::Double, Model::Double, 6),
                _ => (PlantKind::Rapier, Model::Spatial, 6),
            };
            let mut o = PlanOptions::new(model);
            o.smoothness = Some(k);
            let p = plan(&scene, &rect, &o).unwrap();
            let mut so = SimOptions::new(&scene, plant);
            so.integrator = Integrator::Rk4;
            Box::new(move || drop(black_box(simulate(&scene, &p, &so).unwrap())))
        }
        other => {
            eprintln!("instructions: no case {other:?} (plan_spatial, plan_spatial_auto, plan_across_auto, preview_auto, preview_1s, gait_rectangle, gait_across, gait_rectangle_track, gait_across_track, sim_single, sim_double, sim_rapier)");
            std::process::exit(2);
        }
    };
    for _ in 0..n {
        run();
    }
    println!("{case}: {n} runs");
}
