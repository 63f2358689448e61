//! A recorded log replayed in the viewer (`view --log`), in a real window
//! under Xvfb: the demo's rehearsal log plays with the SU where the
//! rehearsal's `sim.csv` has it at the same times (the plan as its ghost); a
//! log cut in half opens with what comes before the break and names where it
//! breaks; a file that is not a log is refused before a window opens. The
//! Record toggle without a robot records the simulated session, closed and
//! whole when the window closes.

// Helpers here are test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use crate::common;

use common::window::{viewer, wait_for, Display, ONE_AT_A_TIME};
use common::{acroboter, temp_dir, Csv};

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

#[test]
fn the_viewer_replays_a_rehearsal_log_where_the_rehearsal_was_and_a_broken_log_degrades() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = temp_dir();
    let out = dir.path().join("demo");
    acroboter(["rehearse", "assets/programs/demo.ron", "--quiet", "--out"])
        .arg(&out)
        .run()
        .ok();
    let sim = Csv::read(&out.join("sim.csv"));
    let (ct, cx, cy, cz) = (
        sim.col("t"),
        sim.col("su_x"),
        sim.col("su_y"),
        sim.col("su_z"),
    );
    let rows = sim.numbers();
    let run = out.join("run.mcap");
    let display = Display::start();

    // The whole log: samples at three cursors, each where sim.csv has the SU.
    let d1 = dir.path().join("whole");
    std::fs::create_dir_all(&d1).unwrap();
    let mut v = viewer(
        &display,
        &d1,
        &["--log", run.to_str().unwrap(), "--exit-after", "90"],
    );
    let mut last_t = -1.0;
    for _ in 0..3 {
        let s = wait_for(&d1, &mut v, 60, "a later replayed sample", |s| {
            num(&s["log"]["sample_t_s"]) > last_t + 0.5
        });
        let log = &s["log"];
        assert!(
            log["missing"].as_array().is_some_and(|m| m.is_empty()),
            "{log:#?}"
        );
        assert!(log["broken"].is_null(), "{log:#?}");
        assert_eq!(log["actual_topic"], "/sim/su_pose");
        let t = num(&log["sample_t_s"]);
        let row = rows
            .iter()
            .min_by(|a, b| (a[ct] - t).abs().total_cmp(&(b[ct] - t).abs()))
            .unwrap();
        assert!((row[ct] - t).abs() < 1e-4, "no sim.csv row at {t} s");
        for (k, c) in [cx, cy, cz].into_iter().enumerate() {
            let got = num(&log["su_m"][k]);
            assert!(
                (got - row[c]).abs() < 1e-6,
                "at {t} s axis {k}: the replay shows {got}, sim.csv has {}",
                row[c]
            );
        }
        assert!(
            log["su_des_m"][0].as_f64().is_some(),
            "no plan (ghost): {log:#?}"
        );
        last_t = t;
    }
    let _ = v.child.kill();
    let _ = v.child.wait();

    // The first half of the file: what comes before the break is shown.
    let bytes = std::fs::read(&run).unwrap();
    let half = dir.path().join("half.mcap.part");
    std::fs::write(&half, &bytes[..bytes.len() / 2]).unwrap();
    let d2 = dir.path().join("half");
    std::fs::create_dir_all(&d2).unwrap();
    let mut v = viewer(
        &display,
        &d2,
        &["--log", half.to_str().unwrap(), "--exit-after", "60"],
    );
    let s = wait_for(&d2, &mut v, 60, "the broken log replayed", |s| {
        num(&s["log"]["sample_t_s"]) > 0.2 && s["log"]["broken"].is_string()
    });
    assert!(
        s["log"]["broken"]
            .as_str()
            .unwrap()
            .contains("breaks at byte"),
        "{s:#?}"
    );
    let _ = v.child.kill();
    let _ = v.child.wait();

    // Not a log: refused before a window opens, naming the file.
    let text = dir.path().join("notes.mcap");
    std::fs::write(&text, "not a log\n").unwrap();
    let e = acroboter(["view", "--log"])
        .arg(&text)
        .env("DISPLAY", &display.name)
        .run()
        .fails_with(1);
    assert!(e.stderr.contains("notes.mcap"), "{}", e.stderr);
}

#[test]
fn recording_without_a_robot_writes_the_simulated_session_whole_when_the_window_closes() {
    use acroboter::link::PoseStamped;
    use acroboter::log::Log;
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = temp_dir();
    let rec = dir.path().join("rec");
    let display = Display::start();
    let mut v = viewer(
        &display,
        dir.path(),
        &[
            "--path",
            "assets/moves/paper_rectangle.ron",
            "--record",
            "--record-dir",
            rec.to_str().unwrap(),
            "--exit-after",
            "12",
        ],
    );
    let s = wait_for(dir.path(), &mut v, 60, "recording", |s| {
        s["recording"]["active"] == true && num(&s["recording"]["messages"]) > 100.0
    });
    // The move file asks k = 4; the double model needs 6: planned at 6, no
    // CU jumps at the joins.
    assert_eq!(s["smoothness"], 6, "{s:#?}");
    assert_eq!(s["plan_warnings"], serde_json::json!([]), "{s:#?}");
    let path = std::path::PathBuf::from(s["recording"]["path"].as_str().unwrap());
    assert!(!path.exists(), "the file is in place before it is whole");
    let status = v.child.wait().unwrap();
    assert!(status.success(), "{status}");
    let names: Vec<String> = std::fs::read_dir(&rec)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
    assert!(
        names[0].starts_with("session-") && names[0].ends_with("Z.mcap"),
        "{names:?}"
    );
    let log = Log::open(&path).unwrap();
    assert!(log.broken().is_none());
    let poses = log.read::<PoseStamped>("/sim/su_pose").unwrap();
    assert!(poses.len() > 300, "{} poses in 12 s", poses.len());
    assert!(poses.windows(2).all(|w| w[0].0 < w[1].0));
    assert!(
        log.channel("/planned/su_pose")
            .is_some_and(|c| c.count == poses.len()),
        "the plan is not logged beside every pose"
    );
    assert_eq!(
        log.metadata_named("acroboter").unwrap()["kind"],
        "viewer session"
    );
}
