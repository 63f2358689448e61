//! A long rehearsal holds its memory flat: the run is streamed out
//! as it goes, the session keeps only the plans and samples not yet handed
//! over, so the resident memory after a 900 s rehearsal is within 20% of its
//! value after a 60 s one.
//! Alone in its file, so that nothing else runs in this process.

use acroboter::apps::rehearse::{rehearse_with, RehearseOptions};
use acroboter::inputs::{MoveProgram, PlantKind, Scene};

mod common;

/// Resident memory of this process, bytes (Linux: /proc/self/statm).
fn rss_bytes() -> f64 {
    let text = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: f64 = text
        .split_whitespace()
        .nth(1)
        .and_then(|v| v.parse().ok())
        .expect("resident pages");
    pages * 4096.0
}

/// A seeded program of moves about the room lasting about `seconds`.
fn program(seconds: f64) -> MoveProgram {
    let mut next = common::seeded_unit(7u64);
    let mut text = String::from(
        "MoveProgram(name: \"long\", start_m: (1.2, 1.2, -0.9), model: spatial, stabilise: true, moves: [\n",
    );
    // Each move: 2.5 s and a dwell of 0.5 s.
    let moves = (seconds / 3.0).ceil() as usize;
    for k in 0..moves {
        let (x, y, z) = (0.9 + 1.2 * next(), 0.9 + 1.2 * next(), -1.2 + 0.4 * next());
        text += &format!(
            "  (name: \"m{k}\", target_m: ({x:.3}, {y:.3}, {z:.3}), duration: Seconds(2.5), dwell_s: 0.5),\n"
        );
    }
    text += "], disturbances: [])\n";
    MoveProgram::from_ron_str_for(&text, "long.ron", Some(PlantKind::Single))
        .expect("the program parses")
}

#[test]
fn a_900_s_rehearsal_holds_its_memory_flat() {
    let opts = RehearseOptions {
        stream: true,
        ..Default::default()
    };
    let run = |seconds: f64| {
        let r = rehearse_with(
            Scene::prototype(),
            &program(seconds),
            Some(PlantKind::Single),
            200.0,
            &opts,
        )
        .expect("the program rehearses");
        let rss = rss_bytes();
        let simulated = r.session.time_s();
        let samples = r.streamed.as_ref().map_or(0, |s| s.samples);
        drop(r);
        (rss, simulated, samples)
    };
    let (at_60, t60, _) = run(60.0);
    let (at_900, t900, samples) = run(900.0);
    eprintln!(
        "resident memory: {:.1} MB after {t60:.0} s, {:.1} MB after {t900:.0} s ({samples} samples)",
        at_60 / 1e6,
        at_900 / 1e6
    );
    assert!(t60 >= 60.0 && t900 >= 900.0, "{t60} s, {t900} s");
    // Within 20 %, with 4 MB for what does not scale with the run: the
    // allocator's arenas (reused, not always returned) and the run log's
    // zstd context and chunk buffers (the MCAP chunk index grows by one small
    // entry per 256 KiB chunk). The leak this guards against grew 0.4 MB per
    // simulated second: 340 MB here.
    assert!(
        at_900 <= 1.2 * at_60 + 4e6,
        "{:.1} MB after 900 s against {:.1} MB after 60 s",
        at_900 / 1e6,
        at_60 / 1e6
    );
}
