//! Shared helpers for the integration tests.
#![allow(dead_code)]

use acroboter::inputs::MovePath;
use acroboter::inputs::Scene;
use acroboter::planning::Model;
use acroboter::planning::{plan, Plan, PlanOptions};

pub const RECTANGLE: &str = include_str!("../../assets/moves/paper_rectangle.ron");

pub fn rectangle() -> MovePath {
    MovePath::from_ron_str(RECTANGLE, "paper_rectangle.ron").expect("the shipped rectangle parses")
}

/// The paper's rectangle, 2 s sides, at `rate_hz`, smoothness `k`.
pub fn rectangle_plan(model: Model, k: usize, rate_hz: f64) -> Plan {
    let mut opts = PlanOptions::new(model);
    opts.smoothness = Some(k);
    opts.rate_hz = Some(rate_hz);
    plan(&Scene::prototype(), &rectangle(), &opts).expect("the rectangle plans")
}

pub fn norm3(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

pub fn sub3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn cross3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// A folder `name` under `parent` that only its owner may enter (mode 700): a
/// private `XDG_RUNTIME_DIR` for Mesa and winit in a test's child processes.
pub fn private_dir(parent: &std::path::Path, name: &str) -> std::path::PathBuf {
    use std::os::unix::fs::PermissionsExt;
    let d = parent.join(name);
    std::fs::create_dir_all(&d).unwrap();
    std::fs::set_permissions(&d, std::fs::Permissions::from_mode(0o700)).unwrap();
    d
}
