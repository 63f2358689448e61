//! Random mutations of the shipped scene, move and program files: each
//! mutant parses to a value that passes its own checks or to an error that
//! names a place, never a panic; a mutant scene that loads plans a move
//! without panicking, and a mutant program that loads is laid out on a
//! session without panicking.
//!
//! Mutations: a number replaced by a hostile one (±1e308, NaN, inf, 0, −0,
//! 1e-300, a 20-digit integer, a negative), a span of text deleted, a line
//! repeated, bytes inserted, the file cut short. Seeded: the same mutants on
//! every run. CI runs a few hundred of each; `cargo test --test planning mutations:: --
//! --ignored` runs 20 000.

use acroboter::inputs::{MovePath, MoveProgram, PlantKind, Scene, PROTOTYPE_RON};
use acroboter::planning::{self, PlanOptions};
use acroboter::plant::ProgramSchedule;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

use crate::common;

const HOSTILE_NUMBERS: &[&str] = &[
    "1e308",
    "-1e308",
    "NaN",
    "inf",
    "-inf",
    "0",
    "-0.0",
    "1e-300",
    "99999999999999999999",
    "-1",
    "1e5",
    "4294967296",
    "0.0000001",
];

/// One mutation of `text`, drawn from `m` (a number index, a choice and a span).
fn mutate(text: &str, (kind, a, b, pick): (u8, usize, usize, usize)) -> String {
    let numbers: Vec<(usize, usize)> = number_spans(text);
    match kind % 6 {
        0 | 1 if !numbers.is_empty() => {
            let (s, e) = numbers[a % numbers.len()];
            format!(
                "{}{}{}",
                &text[..s],
                HOSTILE_NUMBERS[pick % HOSTILE_NUMBERS.len()],
                &text[e..]
            )
        }
        2 => {
            let (s, e) = span(text, a, b % 40);
            format!("{}{}", &text[..s], &text[e..])
        }
        3 => {
            let lines: Vec<&str> = text.lines().collect();
            let k = a % lines.len().max(1);
            let mut out: Vec<&str> = lines.clone();
            if let Some(l) = lines.get(k) {
                out.insert(k, l);
            }
            out.join("\n")
        }
        4 => {
            let (s, _) = span(text, a, 0);
            let junk = [
                "(", ")", ",", "[", "]", ":", "\"", "Some(", "//", "\u{0}", "é",
            ];
            format!("{}{}{}", &text[..s], junk[pick % junk.len()], &text[s..])
        }
        _ => {
            let (s, _) = span(text, a, 0);
            text[..s].to_string()
        }
    }
}

/// Byte spans of the numbers in `text` (digits with sign, point, exponent).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if starts {
            let s = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            let mut e = i;
            while e < b.len() && (b[e].is_ascii_digit() || b[e] == b'.' || b[e] == b'e') {
                e += 1;
            }
            out.push((s, e));
            i = e;
        } else {
            i += 1;
        }
    }
    out
}

/// A span of `text` at `at` (wrapped) of up to `len` bytes, on char boundaries.
fn span(text: &str, at: usize, len: usize) -> (usize, usize) {
    let mut s = at % text.len().max(1);
    while !text.is_char_boundary(s) {
        s -= 1;
    }
    let mut e = (s + len).min(text.len());
    while !text.is_char_boundary(e) {
        e += 1;
    }
    (s, e)
}

fn runner(cases: u32, seed: u8) -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]),
    )
}

fn mutation() -> impl Strategy<Value = (u8, usize, usize, usize)> {
    (any::<u8>(), any::<usize>(), any::<usize>(), any::<usize>())
}

fn scenes(cases: u32) {
    let plans = std::cell::Cell::new(0usize);
    runner(cases, 11)
        .run(&mutation(), |m| {
            let text = mutate(PROTOTYPE_RON, m);
            match Scene::from_ron_str(&text, "mutant.ron") {
                Ok(scene) => {
                    // A scene that loads is sound: it passes its check again
                    // and survives a plan (feasible or not).
                    prop_assert!(scene.validate("again").is_ok());
                    let moves = MovePath::from_waypoint_list("0.6,0.6,-0.9;1.2,0.9,-1.0")
                        .expect("waypoints");
                    let mut opts = PlanOptions::new(acroboter::inputs::Model::Spatial);
                    opts.rate_hz = Some(100.0);
                    let _ = planning::plan(&scene, &moves, &opts);
                    plans.set(plans.get() + 1);
                }
                Err(e) => {
                    let msg = e.to_string();
                    prop_assert!(msg.starts_with("mutant.ron"), "{msg}");
                    prop_assert!(!msg.contains('\n'), "{msg}");
                }
            }
            Ok(())
        })
        .expect("no mutant scene panics or gives an unplaced error");
    assert!(
        plans.get() > 0,
        "no mutant scene loaded: the mutations are too coarse"
    );
}

fn programs(cases: u32) {
    let demo = std::fs::read_to_string(common::repo_path("assets/programs/demo.ron"))
        .expect("demo program");
    runner(cases, 12)
        .run(&mutation(), |m| {
            let text = mutate(&demo, m);
            match MoveProgram::from_ron_str(&text, "mutant.ron") {
                Ok(p) => {
                    // A program that loads is laid out on a session (its
                    // automatic moves planned) without a panic.
                    if let Ok(session) =
                        p.start_session(Scene::prototype(), Some(PlantKind::Single))
                    {
                        let _ = p.schedule(&session);
                    }
                }
                Err(e) => {
                    let msg = e.to_string();
                    prop_assert!(msg.starts_with("mutant.ron"), "{msg}");
                    prop_assert!(!msg.contains('\n'), "{msg}");
                }
            }
            Ok(())
        })
        .expect("no mutant program panics or gives an unplaced error");
}

fn move_files(cases: u32) {
    let rect = std::fs::read_to_string(common::repo_path("assets/moves/paper_rectangle.ron"))
        .expect("move file");
    runner(cases, 13)
        .run(&mutation(), |m| {
            let text = mutate(&rect, m);
            match MovePath::from_ron_str(&text, "mutant.ron") {
                Ok(moves) => {
                    let _ = planning::plan(
                        &Scene::prototype(),
                        &moves,
                        &PlanOptions::new(acroboter::inputs::Model::Single),
                    );
                }
                Err(e) => {
                    let msg = e.to_string();
                    prop_assert!(msg.starts_with("mutant.ron"), "{msg}");
                }
            }
            Ok(())
        })
        .expect("no mutant move panics");
}

#[test]
fn mutant_scenes_load_or_name_their_place() {
    scenes(400);
}

#[test]
fn mutant_programs_load_or_name_their_place() {
    programs(300);
}

#[test]
fn mutant_move_files_load_or_name_their_place() {
    move_files(300);
}

#[test]
#[ignore = "the long run: 20 000 mutants"]
fn mutants_long_run() {
    scenes(8000);
    programs(8000);
    move_files(4000);
}
