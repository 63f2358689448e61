//! Move programs and `acroboter rehearse`: files that round-trip, replay that is
//! bit-identical, an export that reproduces the plan, clear errors, frames.

use acroboter::apps::rehearse::{rehearse, ACTUATOR_COLUMNS};
use acroboter::inputs::Duration;
use acroboter::inputs::Scene;
use acroboter::inputs::{LoadError, MoveProgram, ProgramDisturbance, ProgramMove};
use acroboter::planning::forward_kinematics;
use acroboter::planning::Model;
use acroboter::plant::PlantKind;
use acroboter::plant::ProgramSchedule;
use acroboter::plant::Session;

use crate::common;
use common::{acroboter, demo, read_json, read_png, session_config, temp_dir, Csv, SHORT_PROGRAM};

fn every_kind_of_program() -> MoveProgram {
    MoveProgram {
        source: Default::default(),
        name: "all fields".into(),
        notes: "quotes \" and\nnewlines".into(),
        start_m: [0.6, 0.6, -0.9],
        model: Model::Double,
        plant: Some(PlantKind::Double),
        stabilise: false,
        smoothness: Some(5),
        rate_hz: Some(500.0),
        moves: vec![
            ProgramMove {
                name: "A".into(),
                target_m: [0.1 + 0.2, 1.0 / 3.0, -0.8 - 1e-7],
                duration: Duration::Seconds(2.0 / 3.0),
                dwell_s: 0.25,
                model: Some(Model::Single),
                at_s: None,
                jog: false,
                tolerances: None,
            },
            ProgramMove {
                name: String::new(),
                target_m: [1e-300, -0.0, -1.234_567_890_123_456_7],
                duration: Duration::Auto,
                dwell_s: 0.0,
                model: None,
                at_s: Some(1.001),
                jog: true,
                tolerances: None,
            },
        ],
        tolerances: None,
        disturbances: vec![
            ProgramDisturbance::Gust {
                at_s: 0.5,
                duration_s: 0.1,
                force_n: [5.0, -2.5, 1e-3],
            },
            ProgramDisturbance::Force {
                at_s: 0.7,
                force_n: [0.0, 2.0, 0.0],
            },
            ProgramDisturbance::Fan {
                at_s: 0.8,
                fan: 3,
                failed: true,
            },
            ProgramDisturbance::Stabilise {
                at_s: 0.9,
                on: true,
            },
        ],
        end_s: Some(3.5),
        settle_s: 0.75,
    }
}

#[test]
fn a_program_round_trips_through_save_and_load() {
    let dir = temp_dir();
    for p in [every_kind_of_program(), demo()] {
        let path = dir.path().join("p.ron");
        p.save(&path).unwrap();
        let back = MoveProgram::load(&path)
            .unwrap_or_else(|e| panic!("{e}\n{}", std::fs::read_to_string(&path).unwrap()));
        assert_eq!(p, back, "saved as\n{}", p.to_ron_string());
    }
    // one line per move in the saved file
    let text = demo().to_ron_string();
    assert!(
        text.lines()
            .any(|l| l.contains("name: \"corner\"") && l.contains("target_m")),
        "{text}"
    );
}

#[test]
fn the_same_program_gives_identical_csv_bytes() {
    let run = || {
        let r = rehearse(Scene::prototype(), &demo(), Some(PlantKind::Rapier), 500.0).unwrap();
        let (mut sim, mut act) = (Vec::new(), Vec::new());
        r.write_sim_csv(&mut sim).unwrap();
        r.write_actuators_csv(&mut act).unwrap();
        (sim, act, r.report())
    };
    let (sim_a, act_a, report) = run();
    let (sim_b, act_b, _) = run();
    assert!(sim_a.len() > 100_000 && act_a.len() > 100_000);
    assert!(sim_a == sim_b, "sim.csv differs between two runs");
    assert!(act_a == act_b, "actuators.csv differs between two runs");
    // the gust at 7 s pushes the SU off its plan during "over table", not before
    assert_eq!(report.moves.len(), 4);
    let over = &report.moves[2];
    assert_eq!(over.name, "over table");
    assert!(over.max_err_m > 0.02, "{over:?}");
    assert!(report.moves[0].max_err_m < 0.005, "{:?}", report.moves[0]);
    // moves without at_s start when the previous one ended plus its dwell
    let m = &report.moves;
    assert_eq!(m[0].start_s, 0.0);
    assert!((m[1].start_s - (m[0].end_s + 0.5)).abs() < 1e-9);
    assert!((m[2].start_s - (m[1].end_s + 0.5)).abs() < 1e-9);
}

#[test]
fn a_recorded_session_replays_bit_identically_from_its_program() {
    let cfg = session_config(Model::Spatial, PlantKind::Rapier, true, 500.0);
    let start = [0.6, 0.6, -0.9];
    let mut a = Session::new(Scene::prototype(), start, cfg.clone()).unwrap();
    a.advance(0.1);
    a.execute("A", [0.9, 0.7, -0.95], Duration::Auto, false)
        .unwrap();
    a.advance(0.4);
    a.gust([4.0, 0.0, 0.0], 0.2);
    a.gust([0.0, -1.5, 0.0], 0.1);
    a.advance(0.3);
    // replanned mid-move, as the viewer does
    a.execute("B", [0.7, 0.9, -0.9], Duration::Seconds(1.2), true)
        .unwrap();
    a.set_force([0.0, 2.0, 0.0]);
    a.advance(0.35);
    a.set_force([0.0; 3]);
    a.set_fan_failed(2, true).unwrap();
    a.set_stabilise(false);
    a.advance(0.2);
    a.set_stabilise(true);
    a.execute("", [0.75, 0.8, -0.92], Duration::Auto, false)
        .unwrap();
    a.advance(0.6);

    let program = MoveProgram::from_session(&a);
    assert_eq!(program.moves.len(), 3);
    assert_eq!(program.disturbances.len(), 7);
    // through the file format and back
    let text = program.to_ron_string();
    let program = MoveProgram::from_ron_str(&text, "recorded.ron").unwrap();
    let mut b = program
        .start_session(Scene::prototype(), None)
        .expect("the recorded program starts");
    program.replay_into(&mut b).unwrap();
    assert_eq!(a.time_s(), b.time_s());
    common::assert_same_history(&a, &b);
    assert_eq!(a.moves(), b.moves());
    assert_eq!(a.plans().len(), b.plans().len());
    for (p, q) in a.plans().iter().zip(b.plans()) {
        assert_eq!(p.t0_s, q.t0_s);
        assert_eq!(p.plan.path.duration_s(), q.plan.path.duration_s());
    }
}

#[test]
fn the_exported_joints_reproduce_the_planned_winch_path_and_are_continuous() {
    let scene = Scene::prototype();
    let d = scene.grid.spacing_m;
    let r = rehearse(scene, &demo(), Some(PlantKind::Rapier), 200.0).unwrap();
    let mut csv = Vec::new();
    r.write_actuators_csv(&mut csv).unwrap();
    let table = Csv::parse(std::str::from_utf8(&csv).unwrap());
    let (header, rows) = (&table.header, &table.rows);
    let names: Vec<&str> = ACTUATOR_COLUMNS.iter().map(|c| c.0).collect();
    assert_eq!(*header, names);
    let col = |name: &str| table.col(name);
    let (ct, ch, ca, cl, cend, ci, cj, cev) = (
        col("t_s"),
        col("bar_heading_rad"),
        col("arm_angle_rad"),
        col("arm_length_m"),
        col("gripping_end"),
        col("anchor_i"),
        col("anchor_j"),
        col("gripper_event"),
    );
    let plans = r.session.plans();
    let (mut compared, mut worst) = (0, 0.0f64);
    for row in rows {
        let f = |c: usize| row[c].parse::<f64>().unwrap();
        let t = f(ct);
        let active = plans.iter().rev().find(|a| a.t0_s <= t).unwrap();
        let plan = &active.plan;
        let tau = active.plan_time_s(t);
        // the plan's own sample at that time (same 1 kHz grid)
        let Some(s) = plan
            .samples
            .iter()
            .find(|s| (s.t_s - tau.min(plan.path.duration_s())).abs() < 1e-9)
        else {
            continue;
        };
        // back from the physical ends to the gait's gripped-end joints
        let flip = if f(cend) == 2.0 {
            std::f64::consts::PI
        } else {
            0.0
        };
        let anchor = [f(ci) * d, f(cj) * d];
        let p = forward_kinematics(d, anchor, [f(ch) + flip, f(ca) + flip, f(cl)]);
        let e = (p[0] - s.cu_m[0]).hypot(p[1] - s.cu_m[1]);
        worst = worst.max(e);
        compared += 1;
    }
    assert!(
        compared > rows.len() * 9 / 10,
        "{compared} of {} rows compared",
        rows.len()
    );
    assert!(
        worst < 1e-9,
        "forward kinematics of the exported joints misses the plan's CU by {worst} m"
    );
    // the run includes anchor swaps, marked where they happen, and no joint
    // column jumps there (no re-expression by π, no 2π wrap)
    let events: Vec<&str> = rows.iter().map(|r| r[cev].as_str()).collect();
    assert!(events[0].starts_with("grip 1 "), "{:?}", events[0]);
    assert!(
        events.iter().filter(|e| e.contains(";release ")).count() >= 3,
        "no swap"
    );
    for w in rows.windows(2) {
        let changed = (&w[0][ci], &w[0][cj]) != (&w[1][ci], &w[1][cj]);
        assert_eq!(
            changed,
            !w[1][cev].is_empty(),
            "anchor change and gripper event disagree at t = {}",
            w[1][ct]
        );
        for c in [ch, ca, cl] {
            let jump = (w[1][c].parse::<f64>().unwrap() - w[0][c].parse::<f64>().unwrap()).abs();
            assert!(
                jump < 0.05,
                "`{}` jumps {jump} at t = {}",
                header[c],
                w[1][ct]
            );
        }
    }
}

#[test]
fn an_infeasible_move_is_reported_with_its_name_and_time_and_exit_code_3() {
    let dir = temp_dir();
    let program = dir.path().join("short.ron");
    std::fs::write(&program, SHORT_PROGRAM).unwrap();
    let out = dir.path().join("out");
    let stdout = acroboter(["rehearse", "--plant", "double", "--rate", "250", "--out"])
        .arg(&out)
        .arg(&program)
        .run()
        .fails_with(3)
        .stdout;
    assert!(
        stdout.contains("dash") && stdout.contains("INFEASIBLE"),
        "{stdout}"
    );
    let report = read_json(&out.join("report.json"));
    let moves = report["moves"].as_array().unwrap();
    assert_eq!(moves[0]["name"], "step");
    assert_eq!(moves[0]["feasible"], true);
    assert_eq!(moves[1]["name"], "dash");
    assert_eq!(moves[1]["feasible"], false);
    let start = moves[1]["start_s"].as_f64().unwrap();
    assert!((start - 2.0).abs() < 1e-9, "dash starts at {start} s");
    let v = moves[1]["violations"].as_array().unwrap();
    assert!(!v.is_empty());
    for v in v {
        let t = v["first_t_s"].as_f64().unwrap();
        assert!(
            (start..=start + 0.35 + 1e-9).contains(&t),
            "violation at {t} s is not during the move (session clock): {v}"
        );
        assert!(v["message"].as_str().unwrap().starts_with("dash: "), "{v}");
    }
    assert_eq!(report["totals"]["infeasible_moves"], 1);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("| 2 | dash |") && md.contains("**no**"), "{md}");
    assert!(std::fs::metadata(out.join("sim.csv")).unwrap().len() > 1000);
    // nothing to send to a robot for a failing program …
    for f in ["actuators.csv", "actuators.json"] {
        assert!(
            !out.join(f).exists(),
            "{f} written for an infeasible program"
        );
    }
    assert!(stdout.contains("no actuator export"), "{stdout}");
    // … unless asked, and then the metadata says so and the check refuses it
    acroboter([
        "rehearse",
        "--plant",
        "double",
        "--rate",
        "250",
        "--allow-infeasible",
        "--out",
    ])
    .arg(&out)
    .arg(&program)
    .run()
    .fails_with(3);
    let meta = read_json(&out.join("actuators.json"));
    assert_eq!(meta["verdict"]["allowed_infeasible"], true);
    assert_eq!(meta["verdict"]["plans_feasible"], false);
    let check = acroboter(["check"])
        .arg(out.join("actuators.csv"))
        .run()
        .fails_with(5)
        .stdout;
    assert!(
        check.contains("verdict") && check.contains("dash"),
        "{check}"
    );
}

#[test]
fn a_move_may_name_its_own_plan_model() {
    let text = SHORT_PROGRAM.replace(
        "duration: Seconds(2.0))",
        "duration: Seconds(2.0), model: Some(single))",
    );
    let p = MoveProgram::from_ron_str_for(&text, "m.ron", Some(PlantKind::Double)).unwrap();
    let r = rehearse(Scene::prototype(), &p, Some(PlantKind::Double), 250.0).unwrap();
    let models: Vec<Model> = r.session.moves().iter().map(|m| m.model).collect();
    assert_eq!(models, [Model::Single, Model::Spatial]);
    assert_eq!(r.session.plans()[1].plan.model, Model::Single);
    // the single plan on the double plant is followed closely
    assert!(r.session.moves()[0].max_err_m < 0.02);
    // not on rapier: the file, line, column and field
    let e = MoveProgram::from_ron_str_for(&text, "m.ron", Some(PlantKind::Rapier)).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.starts_with("m.ron:5:") && msg.contains("moves[0].model") && msg.contains("spatial"),
        "{msg}"
    );
}

/// Line and column (1-based, bytes) of the first `needle` in `text`.
fn position_of(text: &str, needle: &str) -> (usize, usize) {
    let at = text
        .find(needle)
        .unwrap_or_else(|| panic!("no `{needle}` in {text}"));
    let line = text[..at].matches('\n').count() + 1;
    let col = at - text[..at].rfind('\n').map_or(0, |k| k + 1) + 1;
    (line, col)
}

#[test]
fn a_malformed_program_names_file_line_column_and_field() {
    // a value that breaks a rule, through the command line: one line, exit 1
    let dir = temp_dir();
    let bad = SHORT_PROGRAM.replace("dwell_s: 0.2", "dwell_s: -0.2");
    let path = dir.path().join("bad.ron");
    std::fs::write(&path, &bad).unwrap();
    let err = acroboter(["rehearse"])
        .arg(&path)
        .arg("--out")
        .arg(dir.path().join("out"))
        .run()
        .fails_with(1)
        .stderr;
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    let (line, col) = position_of(&bad, "-0.2");
    assert!(
        err.contains(&format!(
            "bad.ron:{line}:{col}: `moves[1].dwell_s` = -0.2: "
        )),
        "{err}"
    );
    assert!(!dir.path().join("out").exists(), "nothing is written");

    // a misspelt field: RON's position and the field read
    let typo = SHORT_PROGRAM.replace("dwell_s: 0.2", "dwel_s: 0.2");
    match MoveProgram::from_ron_str(&typo, "typo.ron").unwrap_err() {
        LoadError::Syntax {
            line,
            col,
            field,
            message,
            ..
        } => {
            assert_eq!(line, position_of(&typo, "dwel_s").0);
            assert!(col > 1);
            assert!(message.contains("dwel_s"), "{message}");
            assert!(field.starts_with("moves[1]"), "{field}");
        }
        e => panic!("expected a syntax error, got {e}"),
    }
    // a wrong type: the field is named
    let wrong = SHORT_PROGRAM.replace("Seconds(0.35)", "0.35");
    let e = MoveProgram::from_ron_str(&wrong, "wrong.ron").unwrap_err();
    let msg = e.to_string();
    let (line, _) = position_of(&wrong, "duration: 0.35");
    assert!(
        msg.starts_with(&format!("wrong.ron:{line}:")) && msg.contains("moves[1].duration"),
        "{msg}"
    );
    // a start above the winch exit
    let up = SHORT_PROGRAM.replace("start_m: (1.2, 1.2, -1.0)", "start_m: (1.2, 1.2, 0.5)");
    let msg = MoveProgram::from_ron_str(&up, "up.ron")
        .unwrap_err()
        .to_string();
    assert!(
        msg.starts_with("up.ron:3:")
            && msg.contains("`start_m[2]` = 0.5")
            && msg.contains("z must be < 0"),
        "{msg}"
    );
}

#[test]
fn frames_are_rendered_and_not_blank() {
    let dir = temp_dir();
    let program = dir.path().join("short.ron");
    std::fs::write(&program, SHORT_PROGRAM.replace("Seconds(0.35)", "Auto")).unwrap();
    let out = dir.path().join("out");
    acroboter([
        "rehearse", "--frames", "--no-ui", "--size", "160x90", "--fps", "2",
    ])
    .runtime_dir_in(dir.path())
    .arg(&program)
    .arg("--out")
    .arg(&out)
    .run()
    .ok();
    let frames = out.join("frames");
    let info = read_json(&frames.join("render.json"));
    let n = info["frames"].as_u64().unwrap() as usize;
    assert!(n >= 6, "{info}");
    for f in [0, n - 1] {
        let (w, h, px) = read_png(&frames.join(format!("frame_{f:05}.png")));
        assert_eq!((w, h), (160, 90));
        let mut colours: Vec<&[u8]> = px.chunks(4).collect();
        colours.sort();
        colours.dedup();
        assert!(
            colours.len() > 20,
            "frame {f} has {} colours: blank",
            colours.len()
        );
    }
    assert!(!frames.join(format!("frame_{n:05}.png")).exists());
}

#[test]
fn frames_show_the_viewer_window_with_its_panels_and_the_3d_view() {
    let dir = temp_dir();
    let program = dir.path().join("short.ron");
    std::fs::write(&program, SHORT_PROGRAM.replace("Seconds(0.35)", "Auto")).unwrap();
    let out = dir.path().join("out");
    // Twice: the same program renders the same frames, byte for byte.
    let again = dir.path().join("again");
    for to in [&out, &again] {
        acroboter(["rehearse", "--frames", "--size", "800x500", "--fps", "1"])
            .runtime_dir_in(dir.path())
            .arg(&program)
            .arg("--out")
            .arg(to)
            .run()
            .ok();
    }
    for f in 0..2 {
        let name = format!("frame_{f:05}.png");
        let a = std::fs::read(out.join("frames").join(&name)).unwrap();
        let b = std::fs::read(again.join("frames").join(&name)).unwrap();
        assert!(
            a == b,
            "{name} differs between two renders of the same program"
        );
    }
    let (w, h, buf) = read_png(&out.join("frames").join("frame_00001.png"));
    assert_eq!((w, h), (800, 500));
    let at = |x: usize, y: usize| {
        let i = (y * 800 + x) * 4;
        [buf[i], buf[i + 1], buf[i + 2]]
    };
    // The left panel is egui's dark panel; the 3D view's background is light.
    let dark = (0..150)
        .flat_map(|x| (100..400).map(move |y| (x, y)))
        .filter(|&(x, y)| at(x, y).iter().all(|&c| c < 60))
        .count();
    assert!(
        dark > 150 * 300 / 2,
        "no dark panel on the left: {dark} dark pixels"
    );
    let light = (300..500)
        .flat_map(|x| (60..300).map(move |y| (x, y)))
        .filter(|&(x, y)| at(x, y).iter().all(|&c| c > 200))
        .count();
    assert!(
        light > 200 * 240 / 3,
        "no 3D view in the middle: {light} light pixels"
    );
    let blue = (0..800)
        .flat_map(|x| (0..500).map(move |y| (x, y)))
        .filter(|&(x, y)| {
            let p = at(x, y);
            p[2] > 150 && p[0] < 110 && p[2] as i32 - p[0] as i32 > 90
        })
        .count();
    assert!(blue > 30, "no SU blue in the frame ({blue} pixels)");
}
