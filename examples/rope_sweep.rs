//! Sweeps the rapier platform's solver iterations and plant step, open loop, on
//! the paper's rectangle (k = 6), a seeded random path and (with `--deep`) a
//! path with long cables: the largest SU error from the plan, the residual
//! swing, the slack intervals reported, the MC tension's largest distance from
//! the plan's and the real-time factor.
//!
//! `cargo run --example rope_sweep [-- ITERS STEPS_MS] [--deep] [--stabilise]
//! [--kp-yaw X] [--kd-yaw X] [--series]`, e.g. `-- 1,2,4,8,16,32 1,0.5` (the
//! default). `--stabilise` adds, per setting, the move pushed at 3 s, open loop
//! and fan-stabilised (the yaw gains from the scene or the options);
//! `--series` prints every recorded sample (errors, tension, cable lengths).
#![allow(clippy::unwrap_used)] // a benchmark or example that fails should stop with the error
use acroboter::inputs::{MovePath, Scene};
use acroboter::planning::{plan, solve, Model, ModelParams, Plan, PlanOptions};
use acroboter::plant::{simulate, Disturbance, PlantKind, SimOptions, SimRun, SimSample};

/// The paper's rectangle, spatial, k = 6.
fn rectangle(scene: &Scene) -> Plan {
    let mut opts = PlanOptions::new(Model::Spatial);
    opts.smoothness = Some(6);
    let path =
        MovePath::from_ron_str(include_str!("../assets/moves/paper_rectangle.ron"), "r").unwrap();
    plan(scene, &path, &opts).unwrap()
}

/// Four waypoints from a seeded LCG in the middle of the room, automatic
/// durations (the same path as `tests/plant/platform.rs`).
fn random(scene: &Scene, seed: u64) -> Plan {
    let mut s = seed;
    let mut next = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let pts: Vec<String> = (0..4)
        .map(|_| {
            let (x, y, z) = (0.6 + 2.4 * next(), 0.6 + 2.4 * next(), -1.5 + 0.7 * next());
            format!("{x:.3},{y:.3},{z:.3}")
        })
        .collect();
    let path = MovePath::from_waypoint_list(&pts.join(";")).unwrap();
    plan(scene, &path, &PlanOptions::new(Model::Spatial)).unwrap()
}

/// Near the floor (MC up to 1.7 m), automatic durations.
fn deep(scene: &Scene) -> Plan {
    let path = MovePath::from_waypoint_list("0.8,0.8,-2.1;2.4,1.2,-1.9;1.0,2.0,-2.3;0.8,0.8,-2.0")
        .unwrap();
    plan(scene, &path, &PlanOptions::new(Model::Spatial)).unwrap()
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// `v` turned by the unit quaternion `q` (x, y, z, w).
fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let (x, y, z, w) = (q[0], q[1], q[2], q[3]);
    let c1 = [
        y * v[2] - z * v[1],
        z * v[0] - x * v[2],
        x * v[1] - y * v[0],
    ];
    let c2 = [
        y * c1[2] - z * c1[1],
        z * c1[0] - x * c1[2],
        x * c1[1] - y * c1[0],
    ];
    std::array::from_fn(|k| v[k] + 2.0 * (w * c1[k] + c2[k]))
}

fn yaw_of(s: &SimSample) -> f64 {
    let [x, y, z, w] = s.su_attitude_xyzw;
    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
}

/// Largest |MC tension − plan's| over the recorded samples, N; with `series`,
/// prints every sample.
fn tension_error(scene: &Scene, p: &Plan, run: &SimRun, series: bool) -> f64 {
    let params = ModelParams::from_scene(scene);
    let end = p.path.duration_s();
    let mut worst = 0.0f64;
    for s in &run.samples {
        let t = s.t_s.min(end);
        let mut d = p.path.eval_upto(t, p.model.required_smoothness());
        if s.t_s >= end {
            d.iter_mut().for_each(|axis| axis[1..].fill(0.0));
        }
        let want = solve(p.model, &params, t, &d);
        worst = worst.max((s.mc_tension_n - want.mc_tension_n).abs());
        if series {
            // The rapier plant has a CC; a plant without one prints NaN.
            let cc = s.cc_m.unwrap_or([f64::NAN; 3]);
            let oc: Vec<String> = scene
                .attachments_in_su_m()
                .iter()
                .enumerate()
                .map(|(k, a)| {
                    let r = rotate(s.su_attitude_xyzw, *a);
                    let at = std::array::from_fn(|i| s.su_m[i] + r[i]);
                    format!("{:+.4}", (dist(at, cc) - want.oc_length_m[k]) * 1e3)
                })
                .collect();
            let mc = dist([s.cu_m[0], s.cu_m[1], 0.0], cc) - s.mc_length_m;
            println!(
                "  t {:.3} T {:.3} plan {:.3} N, SU error {:.4} mm ({:+.4} {:+.4} {:+.4}), \
                 CC error {:.4} mm, MC {:+.4} mm, OCs {} mm, yaw {:+.5}",
                s.t_s,
                s.mc_tension_n,
                want.mc_tension_n,
                s.err_m * 1e3,
                (s.su_m[0] - s.su_des_m[0]) * 1e3,
                (s.su_m[1] - s.su_des_m[1]) * 1e3,
                (s.su_m[2] - s.su_des_m[2]) * 1e3,
                dist(cc, want.cc_m) * 1e3,
                mc * 1e3,
                oc.join(" "),
                yaw_of(s)
            );
        }
    }
    worst
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let flag = |f: &str| args.iter().any(|a| a == f);
    let value = |f: &str| {
        args.iter()
            .position(|a| a == f)
            .map(|i| args[i + 1].parse::<f64>().unwrap())
    };
    let plain: Vec<&String> = args
        .iter()
        .enumerate()
        .filter(|(i, a)| {
            !a.starts_with("--")
                && (*i == 0 || !matches!(args[i - 1].as_str(), "--kp-yaw" | "--kd-yaw"))
        })
        .map(|(_, a)| a)
        .collect();
    let list = |k: usize, default: &str| -> Vec<f64> {
        plain
            .get(k)
            .map_or(default, |s| s.as_str())
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect()
    };
    let iters = list(0, "1,2,4,8,16,32");
    let steps_ms = list(1, "1,0.5");
    let mut scene = Scene::prototype();
    if let Some(k) = value("--kp-yaw") {
        scene.sim.kp_yaw_nm_per_rad = k;
    }
    if let Some(k) = value("--kd-yaw") {
        scene.sim.kd_yaw_nms_per_rad = k;
    }
    let mut plans = vec![
        ("rectangle", rectangle(&scene)),
        ("random", random(&scene, 7)),
    ];
    if flag("--deep") {
        plans.push(("deep", deep(&scene)));
    }
    for (name, p) in &plans {
        let oc_rate = p
            .samples
            .iter()
            .flat_map(|s| s.oc_rate_mps)
            .fold(0.0f64, |a, r| a.max(r.abs()));
        println!(
            "{name}: {:.2} s, feasible {}, MC {:.2}…{:.2} m at up to {:.3} m/s, \
             orienting cables up to {oc_rate:.3} m/s, MC tension {:.2}…{:.2} N, cables ≥ {:.2} N",
            p.path.duration_s(),
            p.feasible(),
            p.stats.mc_length_min_m,
            p.stats.mc_length_max_m,
            p.stats.max_winch_speed_mps,
            p.stats.mc_tension_min_n,
            p.stats.mc_tension_max_n,
            p.stats.cable_tension_min_n.unwrap_or(f64::NAN)
        );
    }
    println!(
        "{:>10} {:>5} {:>7} {:>11} {:>11} {:>6} {:>11} {:>8}",
        "path", "iters", "step ms", "max err mm", "swing mm", "slack", "|ΔT| max N", "RT ×"
    );
    for (name, p) in &plans {
        for &step in &steps_ms {
            for &it in &iters {
                scene.sim.rapier_solver_iterations = it as u32;
                let mut o = SimOptions::new(&scene, PlantKind::Rapier);
                o.step_s = step * 1e-3;
                o.output_every = ((0.01 / o.step_s).round() as usize).max(1);
                let run = simulate(&scene, p, &o).unwrap();
                let m = &run.metrics;
                let dt = tension_error(&scene, p, &run, flag("--series"));
                println!(
                    "{name:>10} {it:>5} {step:>7} {:>11.4} {:>11.4} {:>6} {dt:>11.3} {:>8.1}",
                    m.max_err_m * 1e3,
                    m.residual_swing_m * 1e3,
                    run.slack.len(),
                    m.real_time_factor
                );
                if flag("--stabilise") {
                    let mut open = o.clone();
                    open.disturbances
                        .push(Disturbance::parse("t=3,dur=0.2,fx=6,fy=-3").unwrap());
                    let mut closed = open.clone();
                    closed.stabilise = true;
                    let a = simulate(&scene, p, &open).unwrap();
                    let b = simulate(&scene, p, &closed).unwrap();
                    let yaw = |r: &SimRun| {
                        r.samples
                            .iter()
                            .map(|s| yaw_of(s).abs())
                            .fold(0.0, f64::max)
                    };
                    println!(
                        "{:>10} pushed: open max {:.2} mm, swing {:.3} mm, |yaw| ≤ {:.4} rad; \
                         stabilised max {:.2} mm, swing {:.3} mm, |yaw| ≤ {:.4} rad, {:+.5} rad at the end",
                        "",
                        a.metrics.max_err_m * 1e3,
                        a.metrics.residual_swing_m * 1e3,
                        yaw(&a),
                        b.metrics.max_err_m * 1e3,
                        b.metrics.residual_swing_m * 1e3,
                        yaw(&b),
                        yaw_of(b.samples.last().unwrap())
                    );
                }
            }
        }
    }
}
