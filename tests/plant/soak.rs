//! A long random program on the rapier platform never loses the SU: seeded
//! moves about the room with gusts, fan failures and the stabiliser switched
//! off and on. Measured: 300 moves, 704.7 s simulated, 450 events,
//! worst SU error 230 mm, no divergence, the SU always in the room.

use crate::common;
use acroboter::apps::rehearse::rehearse;
use acroboter::inputs::{MoveProgram, PlantKind, Scene};

/// A program of `moves` seeded moves within the crawler's reach, with a
/// disturbance or a switch every other move.
fn random_program(seed: u64, moves: usize) -> String {
    let mut next = common::seeded_unit(seed);
    let mut text = String::from(
        "MoveProgram(name: \"soak\", start_m: (1.2, 1.2, -0.9), model: spatial, stabilise: true, moves: [\n",
    );
    for k in 0..moves {
        let (x, y, z) = (0.9 + 1.2 * next(), 0.9 + 1.2 * next(), -1.2 + 0.4 * next());
        text += &format!(
            "  (name: \"m{k}\", target_m: ({x:.3}, {y:.3}, {z:.3}), duration: Auto, dwell_s: 0.3),\n"
        );
    }
    text += "], disturbances: [\n";
    // Moves take a few seconds each: spread the events over the first moves' span.
    let span_s = 2.0 * moves as f64;
    let mut failed = [false; 6];
    for k in 0..moves / 2 {
        let t = span_s * next();
        match k % 4 {
            0 => {
                let (f, a) = (5.0 * next(), std::f64::consts::TAU * next());
                text += &format!(
                    "  Gust(at_s: {t:.3}, duration_s: 0.3, force_n: ({:.3}, {:.3}, 0.0)),\n",
                    f * a.cos(),
                    f * a.sin()
                );
            }
            1 | 2 => {
                let fan = (6.0 * next()) as usize % 6;
                failed[fan] = !failed[fan];
                text += &format!(
                    "  Fan(at_s: {t:.3}, fan: {}, failed: {}),\n",
                    fan + 1,
                    failed[fan]
                );
            }
            _ => {
                text += &format!("  Stabilise(at_s: {t:.3}, on: false),\n");
                text += &format!("  Stabilise(at_s: {:.3}, on: true),\n", t + 2.0 * next());
            }
        }
    }
    text += "])\n";
    text
}

fn soak(moves: usize) {
    let text = random_program(7, moves);
    let program = MoveProgram::from_ron_str_for(&text, "soak.ron", Some(PlantKind::Rapier))
        .unwrap_or_else(|e| panic!("{e}\n{text}"));
    let scene = Scene::prototype();
    let run = rehearse(scene, &program, Some(PlantKind::Rapier), 100.0).expect("the soak runs");
    let s = &run.session;
    assert!(
        s.divergence().is_none(),
        "the plant diverged: {:?}",
        s.divergence()
    );
    let (lo, hi) = Scene::prototype().room_bounds_m();
    let ceiling = Scene::prototype().room.ceiling_offset_m;
    let mut worst = 0.0f64;
    for x in s.history() {
        worst = worst.max(x.err_m);
        assert!(
            x.su_m[2] < ceiling && (0..2).all(|k| x.su_m[k] > lo[k] && x.su_m[k] < hi[k]),
            "the SU left the room at t = {} s: {:?}",
            x.t_s,
            x.su_m
        );
        assert!(
            x.mc_tension_n < 200.0,
            "MC tension {} N at t = {} s",
            x.mc_tension_n,
            x.t_s
        );
    }
    eprintln!(
        "soak: {moves} moves, {:.1} s simulated, {} events, worst SU error {:.1} mm",
        s.time_s(),
        s.events().len(),
        worst * 1e3
    );
    assert!(worst < 0.5, "the SU strayed {worst} m from the plan");
    assert_eq!(s.moves().len(), moves);
}

#[test]
fn forty_random_moves_with_gusts_fan_failures_and_switches_never_lose_the_su() {
    soak(40);
}

/// The 300 moves (about 9 s in debug, so CI runs it whole).
#[test]
fn three_hundred_random_moves_never_lose_the_su() {
    soak(300);
}

/// Resident memory of a process, bytes (`VmRSS` of `/proc/PID/status`).
fn rss_of(pid: u32) -> Option<f64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// The 300-move program through the binary, twice: the outputs are the
/// same bytes run to run, and resident memory in the second half of each
/// run stays within 20 % (plus 16 MB of slack) of the first half's peak.
#[test]
fn three_hundred_moves_through_the_binary_are_byte_identical_with_flat_memory() {
    let dir = common::temp_dir();
    let program = dir.path().join("soak.ron");
    std::fs::write(&program, random_program(7, 300)).unwrap();
    let mut outputs = Vec::new();
    for run in ["a", "b"] {
        let out = dir.path().join(run);
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_acroboter"))
            .arg("rehearse")
            .arg(&program)
            .args(["--plant", "rapier", "--allow-infeasible", "-q", "--out"])
            .arg(&out)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let mut rss = Vec::new();
        while child.try_wait().unwrap().is_none() {
            if let Some(r) = rss_of(child.id()) {
                rss.push(r);
            }
            std::thread::sleep(std::time::Duration::from_millis(25));
        }
        let status = child.wait_with_output().unwrap();
        assert!(
            matches!(status.status.code(), Some(0 | 3 | 4)),
            "{}: {}",
            status.status,
            String::from_utf8_lossy(&status.stderr)
        );
        assert!(rss.len() >= 8, "too few memory samples: {rss:?}");
        let half = rss.len() / 2;
        let first = rss[..half].iter().cloned().fold(0.0, f64::max);
        let second = rss[half..].iter().cloned().fold(0.0, f64::max);
        eprintln!(
            "run {run}: {} samples, peak RSS first half {:.1} MB, second half {:.1} MB",
            rss.len(),
            first / 1e6,
            second / 1e6
        );
        assert!(
            second <= 1.2 * first + 16e6,
            "memory grew: {:.1} MB then {:.1} MB",
            first / 1e6,
            second / 1e6
        );
        outputs.push(out);
    }
    for f in ["sim.csv", "actuators.csv", "actuators.json"] {
        let (a, b) = (outputs[0].join(f), outputs[1].join(f));
        if a.exists() || b.exists() {
            assert!(
                std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(),
                "{f} differs run to run"
            );
        }
    }
    // The report, but for the wall-clock figures.
    let strip = |p: &std::path::Path| -> serde_json::Value {
        let mut v = common::read_json(p);
        fn scrub(v: &mut serde_json::Value) {
            match v {
                serde_json::Value::Object(m) => {
                    m.retain(|k, _| {
                        !["wall_s", "schedule_s", "real_time_factor"].contains(&k.as_str())
                    });
                    m.values_mut().for_each(scrub);
                }
                serde_json::Value::Array(a) => a.iter_mut().for_each(scrub),
                _ => {}
            }
        }
        scrub(&mut v);
        v
    };
    assert_eq!(
        strip(&outputs[0].join("report.json")),
        strip(&outputs[1].join("report.json")),
        "report.json differs run to run (beyond its wall-clock figures)"
    );
}
