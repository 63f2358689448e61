//! A long random program on the rapier platform never loses the SU: seeded
//! moves about the room with gusts, fan failures and the stabiliser switched
//! off and on (the soak, which used to end with the SU above the
//! ceiling at 14 kN). Measured: 300 moves, 704.7 s simulated, 450 events,
//! worst SU error 230 mm, no divergence, the SU always in the room.

mod common;
use acroboter::apps::rehearse::rehearse;
use acroboter::inputs::{MoveProgram, PlantKind, Scene};

/// A program of `moves` seeded moves within the crawler's reach, with a
/// disturbance or a switch every other move.
fn random_program(seed: u64, moves: usize) -> String {
    let mut s = seed;
    let mut next = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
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
