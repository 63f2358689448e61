//! `acroboter simulate`: plan a move and simulate the platform's response;
//! write the samples and the metrics, print them (open loop beside stabilised
//! with `--compare`).

use super::args::{kind, ranged, smoothness, PlanInputs};
use crate::inputs::{Integrator, Model, PlantKind, Staged};
use crate::planning::{self, Plan};
use crate::plant::{self, ContactEvent, Disturbance, SimOptions, SimRun};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// A fan number, 1-based.
fn fan_number(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(0) => Err("fans are numbered from 1".into()),
        Ok(n) => Ok(n),
        Err(_) => Err("must be a fan number, 1-based".into()),
    }
}

/// `acroboter simulate`'s arguments.
#[derive(Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    inputs: PlanInputs,
    /// The plant.
    #[arg(long, value_parser = kind::<PlantKind>(), default_value_t = PlantKind::Double)]
    plant: PlantKind,
    /// The model the plan is made with (default: the plant's own).
    #[arg(long, value_parser = kind::<Model>())]
    plan_model: Option<Model>,
    /// Smoothness order k of the plan (default as for `plan`).
    #[arg(long, value_name = "K", value_parser = smoothness)]
    smoothness: Option<usize>,
    /// Run the fan stabiliser.
    #[arg(long, overrides_with = "no_stabilise")]
    stabilise: bool,
    /// Run open loop (the default).
    #[arg(long)]
    no_stabilise: bool,
    /// A force on the SU over an interval, "t=1.0,dur=0.1,fx=5,fy=0,fz=0" (N; repeatable).
    #[arg(long, value_name = "SPEC")]
    disturb: Vec<String>,
    /// A fan that gives no thrust, 1-based (repeatable).
    #[arg(long, value_name = "N", value_parser = fan_number)]
    fail_fan: Vec<usize>,
    /// The plant's SU mass when it differs from the planner's, kg.
    #[arg(long, value_name = "KG", value_parser = ranged("su.mass_kg"), allow_negative_numbers = true)]
    plant_su_mass: Option<f64>,
    /// Added to every cable length the winches realise, m.
    #[arg(
        long,
        value_name = "M",
        default_value_t = 0.0,
        allow_negative_numbers = true,
        value_parser = ranged("flag.cable_bias_m")
    )]
    cable_bias: f64,
    /// Integrator of the reference plant.
    #[arg(long, value_parser = kind::<Integrator>(), default_value_t = Integrator::Rk4)]
    integrator: Integrator,
    /// Plant step, s (default: the scene's sim.step_s).
    #[arg(long, value_name = "S", value_parser = ranged("sim.step_s"), allow_negative_numbers = true)]
    step: Option<f64>,
    /// Total simulated time, s (default: the plan plus the scene's sim.settle_window_s).
    #[arg(long, value_name = "S", value_parser = ranged("flag.duration_s"), allow_negative_numbers = true)]
    duration: Option<f64>,
    /// Output rate of the CSV, Hz (default 100 Hz; the metrics use every step).
    #[arg(long, value_name = "HZ", value_parser = ranged("planner.rate_hz"), allow_negative_numbers = true)]
    rate: Option<f64>,
    /// Write the simulated samples as CSV.
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// Write the metrics as JSON.
    #[arg(long, value_name = "FILE.json")]
    summary: Option<PathBuf>,
    /// Write the run as an MCAP log of ROS 2 messages (joint states, SU poses,
    /// frames, tensions, fans, events, the plan, the scene; see `acroboter log`).
    #[arg(long, value_name = "FILE.mcap")]
    mcap: Option<PathBuf>,
    /// Run the move twice, open loop and fan-stabilised, and print both side by side
    /// (the CSV and summary are those of the stabilised run; the summary adds `open_loop`).
    #[arg(long, conflicts_with_all = ["stabilise", "no_stabilise"])]
    compare: bool,
    /// Print nothing on success.
    #[arg(long, short)]
    quiet: bool,
}

impl SimulateArgs {
    /// The simulation options these flags ask for, for `plan`.
    fn sim_options(&self, scene: &crate::inputs::Scene, plan: &Plan) -> Result<SimOptions> {
        let mut so = SimOptions::new(scene, self.plant);
        so.budget = self.inputs.budget.budget();
        so.integrator = self.integrator;
        if let Some(step) = self.step {
            so.step_s = step;
            so.output_every = ((0.01 / step).round() as usize).max(1);
        }
        if let Some(d) = self.duration {
            if !(d.is_finite() && d >= plan.stats.duration_s) {
                anyhow::bail!(
                    "--duration {d}: must be at least the plan's {:.3} s (the run simulates the whole move, then settles)",
                    plan.stats.duration_s
                );
            }
            so.settle_window_s = d - plan.stats.duration_s;
        }
        so.stabilise = self.stabilise && !self.no_stabilise;
        so.disturbances = self
            .disturb
            .iter()
            .map(|d| Disturbance::parse(d))
            .collect::<Result<_, _>>()?;
        so.failed_fans.extend(self.fail_fan.iter().map(|f| f - 1));
        if let Some(m) = self.plant_su_mass {
            so.plant_su_mass_kg = Some(m);
        }
        so.cable_length_bias_m = self.cable_bias;
        if let Some(r) = self.rate {
            so.output_every = ((1.0 / r) / so.step_s).round().max(1.0) as usize;
        }
        Ok(so)
    }
}

/// Plan, simulate (twice with `--compare`), write, print.
pub fn run(a: SimulateArgs) -> Result<ExitCode> {
    let model = a.plan_model.unwrap_or(a.plant.own_model());
    let (scene, moves, mut opts) = a.inputs.load(model)?;
    opts.smoothness = a.smoothness;
    let plan = planning::plan(&scene, &moves, &opts)?;
    let mut so = a.sim_options(&scene, &plan)?;
    let open_loop = if a.compare {
        let mut o = so.clone();
        o.stabilise = false;
        so.stabilise = true;
        Some(plant::simulate(&scene, &plan, &o)?)
    } else {
        None
    };
    let (run, contacts) = plant::simulate_with_contacts(&scene, &plan, &so)?;
    let m = &run.metrics;
    if run.divergence.is_none() && !(m.max_err_m.is_finite() && m.rms_err_m.is_finite()) {
        anyhow::bail!(
            "the simulation gave non-finite figures (max error {}, RMS {}) without tripping the divergence guard; nothing written",
            m.max_err_m,
            m.rms_err_m
        );
    }
    let mut outputs = Staged::new();
    if let Some(out) = &a.out {
        outputs.file(out, |f| plant::write_csv(&run, a.plant, f))?;
    }
    if let Some(path) = &a.summary {
        let json = serde_json::json!({
            "plant": a.plant,
            "plan_model": model.name(),
            "smoothness": plan.smoothness,
            "plan_feasible": plan.feasible(),
            "plan_violations": plan.violations.iter().map(|v| v.to_string()).collect::<Vec<_>>(),
            "options": so,
            "metrics": m,
            "max_err_m": m.max_err_m,
            "rms_err_m": m.rms_err_m,
            "residual_swing_m": m.residual_swing_m,
            "residual_swing_deg": m.residual_swing_deg,
            "settle_s": m.settle_s,
            "settled": so.settle_window_s <= 0.0 || m.settle_s < so.settle_window_s - 1e-9,
            "real_time_factor": m.real_time_factor,
            "slack": run.slack,
            "fan_saturation": run.saturation,
            "contacts": contacts,
            "divergence": run.divergence,
            "open_loop": open_loop.as_ref().map(|r| &r.metrics),
            "scene": scene.name,
            "move": moves.name,
        });
        outputs.json(path, &json)?;
    }
    if let Some(path) = &a.mcap {
        let log = SimLog {
            scene: &scene,
            moves: &moves,
            plan: &plan,
            opts: &so,
            run: &run,
            contacts: &contacts,
        };
        outputs.file(path, |f| log.write(f).map_err(std::io::Error::other))?;
    }
    outputs.commit()?;
    if !a.quiet {
        let header = Header {
            plant: a.plant,
            model,
            plan: &plan,
            stabilised: so.stabilise,
            settle_window_s: so.settle_window_s,
        };
        say!(
            "{}",
            summary_text(&header, &run, open_loop.as_ref(), &contacts)
        );
    }
    let diverged = [Some(&run), open_loop.as_ref()]
        .into_iter()
        .flatten()
        .find_map(|r| r.divergence.as_ref());
    if let Some(d) = diverged {
        sayln!(
            "  DIVERGED ({}): {}; the run stopped there",
            d.rule,
            d.message
        );
        return Ok(ExitCode::from(super::EXIT_OUTCOME));
    }
    Ok(ExitCode::SUCCESS)
}

/// What the summary's first line names.
struct Header<'a> {
    plant: PlantKind,
    model: Model,
    plan: &'a Plan,
    stabilised: bool,
    /// The window simulated after the plan, s.
    settle_window_s: f64,
}

/// The terminal summary: the run's figures, open loop beside stabilised with
/// `--compare`, then slack, saturation and contacts as warnings.
fn summary_text(
    h: &Header,
    run: &SimRun,
    open_loop: Option<&SimRun>,
    contacts: &[ContactEvent],
) -> String {
    use std::fmt::Write;
    let m = &run.metrics;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "simulate: plant {:?}, plan {} (k = {}), {}, {:.3} s simulated in {:.3} s ({:.0}× real time)",
        h.plant,
        h.model,
        h.plan.smoothness,
        if h.stabilised { "fan-stabilised" } else { "open loop" },
        m.simulated_s,
        m.wall_s,
        m.real_time_factor
    );
    let settled = if h.settle_window_s > 0.0 && m.settle_s >= h.settle_window_s - 1e-9 {
        format!(
            "never settled within the {:.3} s after the end (to {} mm)",
            h.settle_window_s,
            m.settle_tol_m * 1e3
        )
    } else {
        format!(
            "settled {:.3} s after the end (to {} mm)",
            m.settle_s,
            m.settle_tol_m * 1e3
        )
    };
    let _ = writeln!(
        s,
        "  SU error: max {:.3e} m, RMS {:.3e} m; residual swing {:.3} mm ({:.3}°); {settled}",
        m.max_err_m,
        m.rms_err_m,
        m.residual_swing_m * 1e3,
        m.residual_swing_deg,
    );
    let _ = writeln!(
        s,
        "  peak MC tension {:.2} N; fans saturated {:.3} s",
        m.peak_mc_tension_n, m.fan_saturation_s
    );
    if let Some(o) = open_loop {
        let o = &o.metrics;
        let _ = writeln!(s, "  {:<28}{:>14}{:>14}", "", "open loop", "stabilised");
        for (what, x, y) in [
            ("max SU error (mm)", o.max_err_m * 1e3, m.max_err_m * 1e3),
            ("RMS SU error (mm)", o.rms_err_m * 1e3, m.rms_err_m * 1e3),
            (
                "residual swing (mm)",
                o.residual_swing_m * 1e3,
                m.residual_swing_m * 1e3,
            ),
            (
                "residual swing (°)",
                o.residual_swing_deg,
                m.residual_swing_deg,
            ),
            ("settle time after end (s)", o.settle_s, m.settle_s),
            ("fans saturated (s)", o.fan_saturation_s, m.fan_saturation_s),
        ] {
            // A settle time at the window's end means it never settled in it.
            let cell = |v: f64| {
                let never = what.starts_with("settle")
                    && h.settle_window_s > 0.0
                    && v >= h.settle_window_s - 1e-9;
                if never {
                    "never".to_string()
                } else {
                    format!("{v:.4}")
                }
            };
            let _ = writeln!(s, "  {what:<28}{:>14}{:>14}", cell(x), cell(y));
        }
    }
    for iv in &run.slack {
        if h.plant == PlantKind::Rapier {
            let _ = writeln!(
                s,
                "  warning: a cable is slack from t = {:.3} s to {:.3} s",
                iv.t0_s, iv.t1_s
            );
        } else {
            let _ = writeln!(s, "  warning: a cable would be slack from t = {:.3} s to {:.3} s (the reference plant holds it taut)", iv.t0_s, iv.t1_s);
        }
    }
    for iv in &run.saturation {
        let _ = writeln!(
            s,
            "  warning: fans saturated from t = {:.3} s to {:.3} s",
            iv.t0_s, iv.t1_s
        );
    }
    for c in contacts {
        let _ = writeln!(
            s,
            "  warning: the SU touches {} from t = {:.3} s to {:.3} s",
            c.with, c.interval.t0_s, c.interval.t1_s
        );
    }
    if !h.plan.feasible() {
        let _ = writeln!(
            s,
            "  note: the plan breaks {} limit(s); see `acroboter plan`",
            h.plan.violations.len()
        );
    }
    s
}

/// What `simulate --mcap` logs.
struct SimLog<'a> {
    scene: &'a crate::inputs::Scene,
    moves: &'a crate::inputs::MovePath,
    plan: &'a Plan,
    opts: &'a SimOptions,
    run: &'a SimRun,
    contacts: &'a [ContactEvent],
}

impl SimLog<'_> {
    /// The run as MCAP into `w` (see [`crate::log::RunLog`]): the metadata
    /// with the verdict first, every sample (at 100 Hz), disturbances, contacts, slack and fan
    /// saturation as events, a divergence as a fault.
    fn write(&self, w: &mut std::io::BufWriter<std::fs::File>) -> Result<(), crate::log::LogError> {
        use crate::log::{LogLevel, RunLog};
        let kind = self.opts.plant;
        let sha = |b: &[u8]| crate::apps::rehearse::sha256_hex(b);
        let ok = self.plan.feasible() && self.run.divergence.is_none();
        let meta = [
            ("writer", "acroboter simulate".to_string()),
            ("version", env!("CARGO_PKG_VERSION").to_string()),
            ("scene", self.scene.name.clone()),
            (
                "scene_sha256",
                crate::apps::rehearse::scene_hash(self.scene),
            ),
            ("move", self.moves.name.clone()),
            (
                "move_sha256",
                sha(serde_json::to_string(self.moves)
                    .unwrap_or_default()
                    .as_bytes()),
            ),
            ("plant", kind.name().to_string()),
            ("feasible", self.plan.feasible().to_string()),
            ("outcome_ok", self.run.divergence.is_none().to_string()),
            ("verdict", if ok { "ok" } else { "failed" }.to_string()),
            ("max_err_m", self.run.metrics.max_err_m.to_string()),
            ("clock", crate::log::SIM_CLOCK.to_string()),
        ];
        let meta: std::collections::BTreeMap<String, String> =
            meta.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
        // The run is judged before it is logged: the verdict at the start too.
        let mut log = RunLog::with_metadata(&mut *w, self.scene, kind, 0.0, meta.clone())?;
        let cmds = plant::PlanCommands::new(self.scene, self.plan, self.opts);
        let end = self.plan.path.duration_s();
        log.event(
            0.0,
            LogLevel::Info,
            "move",
            format!(
                "move '{}' started: {:.3} s, {} model",
                self.moves.name, end, self.plan.model
            ),
        );
        log.event(
            end,
            LogLevel::Info,
            "move",
            format!("move '{}' ended (its plan's end)", self.moves.name),
        );
        for d in &self.opts.disturbances {
            let f = d.force_n;
            log.event(
                d.t_s,
                LogLevel::Info,
                "disturbance",
                format!(
                    "force of ({:.3}, {:.3}, {:.3}) N for {:.3} s",
                    f[0], f[1], f[2], d.duration_s
                ),
            );
        }
        for c in self.contacts {
            log.event(
                c.interval.t0_s,
                LogLevel::Warn,
                "warning.contact",
                format!(
                    "contact with {} (t = {:.3}…{:.3} s)",
                    c.with, c.interval.t0_s, c.interval.t1_s
                ),
            );
        }
        for (intervals, code, what) in [
            (&self.run.slack, "warning.slack", "a cable went slack"),
            (
                &self.run.saturation,
                "warning.fan_saturation",
                "the fans saturated",
            ),
        ] {
            for i in intervals {
                log.event(
                    i.t0_s,
                    LogLevel::Warn,
                    code,
                    format!("{what} (t = {:.3}…{:.3} s)", i.t0_s, i.t1_s),
                );
            }
        }
        if let Some(d) = &self.run.divergence {
            log.event(
                d.t_s,
                LogLevel::Error,
                "fault",
                format!("the plant diverged ({}): {}", d.rule, d.message),
            );
        }
        for s in &self.run.samples {
            log.sample(s, &cmds, 0.0)?;
        }
        log.finish(meta)?;
        Ok(())
    }
}
