//! The MCAP logs: `rehearse assets/programs/demo.ron` writes `run.mcap`,
//! which reads back with our reader and with the `mcap` crate's own message
//! stream; every payload decodes and encodes again to the same bytes; the SU
//! poses are the rehearsal's `sim.csv` at the same times; every channel's
//! times only grow and stamps, log times and `/clock` are one clock; the
//! scene's names are text markers; independent Python readers (`mcap` +
//! `mcap-ros2-support`, and rosbags, tests/interop/read_mcap.py) decode it
//! with the `ros2msg` schemas it carries; Foxglove's own libraries
//! (tests/foxglove/check.mjs, Node) read every channel of a rehearsal, a
//! simulate and a live teleop log of a real robot process; truncated and
//! bit-flipped copies are reported with the offset where they break and the
//! messages recovered; a teleop killed mid-way leaves a `.part` read up to its
//! break with its start record; `acroboter log` summarises and exports CSV;
//! `simulate --mcap` logs too, its verdict before its first message.

use crate::common;

use acroboter::link::{encode, JointState, JointTrajectory, PoseStamped};
use acroboter::log::{Clock, Log, LogEntry, Marker, MarkerArray, TfMessage, TOPICS};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const DEMO: &str = "assets/programs/demo.ron";

/// The demo's rehearsal, run once for every test here: its output folder.
fn demo_out() -> &'static Path {
    static DIR: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &DIR.get_or_init(|| {
        let dir = common::temp_dir();
        let out = dir.path().join("demo");
        common::acroboter(["rehearse", DEMO, "--out"])
            .arg(&out)
            .arg("--quiet")
            .run()
            .ok();
        (dir, out)
    })
    .1
}

fn demo_log() -> Log {
    Log::open(&demo_out().join("run.mcap")).expect("run.mcap reads back whole")
}

fn s(t_ns: u64) -> f64 {
    t_ns as f64 * 1e-9
}

#[test]
fn the_rehearsal_log_has_every_channel_and_its_values_are_the_rehearsals() {
    let log = demo_log();
    assert_eq!(log.profile(), "ros2");
    for t in TOPICS.iter().filter(|t| t.in_logs.simulated()) {
        let c = log
            .channel(t.name)
            .unwrap_or_else(|| panic!("no {}", t.name));
        assert_eq!(c.type_name, t.type_name, "{}", t.name);
        assert_eq!(
            (c.schema_encoding.as_str(), c.message_encoding.as_str()),
            ("ros2msg", "cdr")
        );
        assert!(c.count > 0, "{}", t.name);
    }
    // SU poses against sim.csv at the same times (sim.csv at 200 Hz, the log at 100 Hz).
    let sim = common::Csv::read(&demo_out().join("sim.csv"));
    let (ct, cx, cdx) = (sim.col("t"), sim.col("su_x"), sim.col("su_des_x"));
    let rows: BTreeMap<u64, &Vec<String>> = sim
        .rows
        .iter()
        .map(|r| (((r[ct].parse::<f64>().expect("t")) * 1e9).round() as u64, r))
        .collect();
    let num = |r: &Vec<String>, c: usize| r[c].parse::<f64>().expect("a number");
    let poses = log.read::<PoseStamped>("/sim/su_pose").expect("poses");
    let planned = log
        .read::<PoseStamped>("/planned/su_pose")
        .expect("planned poses");
    assert_eq!(poses.len(), planned.len());
    let span = s(poses.last().expect("poses").0 - poses[0].0);
    assert!(
        (poses.len() as f64 - (span * 100.0 + 1.0)).abs() <= 1.0,
        "{} poses over {span} s: 100 Hz",
        poses.len()
    );
    for ((t, p), (tp, q)) in poses.iter().zip(&planned) {
        assert_eq!(t, tp);
        assert_eq!(p.header.stamp.as_s(), q.header.stamp.as_s());
        assert!(
            (p.header.stamp.as_s() - s(*t)).abs() < 1e-9,
            "stamp = log time"
        );
        let r = rows
            .get(t)
            .unwrap_or_else(|| panic!("no sim.csv row at {} s", s(*t)));
        let got = [p.pose.position.x, p.pose.position.y, p.pose.position.z];
        let want = [num(r, cx), num(r, cx + 1), num(r, cx + 2)];
        assert_eq!(got, want, "SU at {} s", s(*t));
        let got = [q.pose.position.x, q.pose.position.y, q.pose.position.z];
        let want = [num(r, cdx), num(r, cdx + 1), num(r, cdx + 2)];
        assert_eq!(got, want, "planned SU at {} s", s(*t));
    }
    // The frames: su where the SU pose is, cu at the ceiling, world the parent.
    let tf = log.read::<TfMessage>("/tf").expect("tf");
    assert_eq!(tf.len(), poses.len());
    for ((t, m), (_, p)) in tf.iter().zip(&poses) {
        let su = m
            .transforms
            .iter()
            .find(|x| x.child_frame_id == "su")
            .expect("su frame");
        assert_eq!(su.header.frame_id, "world");
        assert_eq!(su.transform.translation.x, p.pose.position.x, "{t}");
        assert_eq!(su.transform.rotation, p.pose.orientation);
        let cu = m
            .transforms
            .iter()
            .find(|x| x.child_frame_id == "cu")
            .expect("cu frame");
        assert_eq!(cu.transform.translation.z, 0.0);
    }
    // Joint states: the plant's joints, no efforts (the tensions are on
    // /tensions: a plotted effort is never NaN), cu from sim.csv.
    let js = log
        .read::<JointState>("/sim/joint_states")
        .expect("joint states");
    let tensions = log.read::<JointState>("/tensions").expect("tensions");
    assert_eq!(tensions.len(), js.len());
    let ccu = sim.col("cu_x");
    for ((t, j), (_, ts)) in js.iter().zip(&tensions).step_by(37) {
        assert_eq!(&j.name[..3], ["cu_x", "cu_y", "mc"]);
        assert_eq!(j.position[0], num(rows[t], ccu));
        assert!(j.effort.is_empty(), "{j:?}");
        assert_eq!(ts.name[0], "mc");
        assert!(ts.effort[0] > 0.0, "mc tension at {} s", s(*t));
    }
    // One clock: /clock at every logged instant, equal to the log time and
    // to every stamp at that instant (simulation time).
    let clock = log.read::<Clock>("/clock").expect("clock");
    assert_eq!(clock.len(), poses.len());
    for ((t, c), (tp, _)) in clock.iter().zip(&poses) {
        assert_eq!(t, tp);
        assert_eq!(
            c.clock.sec as u64 * 1_000_000_000 + c.clock.nanosec as u64,
            *t
        );
    }
    // The plan as time series (no message holding a whole move): the
    // planned joints beside every actual state.
    assert!(log.channel("/plan").is_none());
    let planned_js = log
        .read::<JointState>("/planned/joint_states")
        .expect("planned joints");
    assert_eq!(planned_js.len(), js.len());
    assert!(planned_js
        .iter()
        .all(|(_, p)| p.position.len() == p.name.len()));
    // Events for each move's start and end and the gust.
    let report = common::read_json(&demo_out().join("report.json"));
    let events = log.read::<LogEntry>("/events").expect("events");
    let text: Vec<&str> = events.iter().map(|e| e.1.msg.as_str()).collect();
    for name in ["out", "corner", "over table", "home"] {
        assert!(
            text.iter()
                .any(|m| m.contains(&format!("'{name}' started"))),
            "{text:?}"
        );
        assert!(
            text.iter().any(|m| m.contains(&format!("'{name}' ended"))),
            "{text:?}"
        );
    }
    assert!(
        text.iter()
            .any(|m| m.starts_with("gust of (5.000, -2.000, 0.000) N")),
        "{text:?}"
    );
    // The scene once: the room, the anchors, each obstacle, and as text
    // markers each anchor's grid index and each obstacle's name.
    let scene = log.read::<MarkerArray>("/scene").expect("scene");
    assert_eq!(scene.len(), 1);
    let markers = &scene[0].1.markers;
    let ns: Vec<&str> = markers.iter().map(|m| m.ns.as_str()).collect();
    assert_eq!(&ns[..2], ["room", "anchors"]);
    let of = |n: &'static str| markers.iter().filter(move |m| m.ns == n);
    let obstacles: Vec<&Marker> = of("obstacles").collect();
    let names: Vec<&Marker> = of("obstacle_names").collect();
    assert!(!obstacles.is_empty());
    assert_eq!(names.len(), obstacles.len());
    for (o, n) in obstacles.iter().zip(&names) {
        assert_eq!(n.r#type, Marker::TEXT_VIEW_FACING);
        assert!(!n.text.is_empty() && n.text == o.text, "{n:?}");
        assert!(n.pose.position.z > o.pose.position.z + 0.5 * o.scale.z);
    }
    let anchors = of("anchors").next().expect("anchors").points.len();
    let labels: Vec<&Marker> = of("anchor_names").collect();
    assert_eq!(labels.len(), anchors);
    assert!(labels
        .iter()
        .all(|m| m.r#type == Marker::TEXT_VIEW_FACING && m.text.contains(',')));
    // The metadata: hashes as the export records them, the version, the verdict.
    let meta = log.metadata_named("acroboter").expect("metadata");
    let export = common::read_json(&demo_out().join("actuators.json"));
    assert_eq!(
        meta["scene_sha256"],
        export["scene_sha256"].as_str().expect("hash")
    );
    assert_eq!(
        meta["program_sha256"],
        export["program_sha256"].as_str().expect("hash")
    );
    assert_eq!(meta["version"], env!("CARGO_PKG_VERSION"));
    let ok = report["totals"]["feasible"] == true && report["totals"]["outcome_ok"] == true;
    assert_eq!(meta["verdict"], if ok { "ok" } else { "failed" });
    // The start record, first in the file: the scene's hash as the export's.
    let (name, start) = &log.metadata()[0];
    assert_eq!(name, "acroboter");
    assert_eq!(start["scene_sha256"], meta["scene_sha256"]);
    assert!(start["clock"].starts_with("simulation time"), "{start:?}");
}

#[test]
fn every_payload_decodes_to_what_encodes_it_again_and_times_only_grow() {
    let log = demo_log();
    fn again<T: serde::de::DeserializeOwned + serde::Serialize>(log: &Log, topic: &str) {
        let raw = log.raw(topic).expect("topic");
        let msgs = log.read::<T>(topic).expect("decodes");
        assert_eq!(raw.len(), msgs.len());
        for ((t, bytes), (t2, m)) in raw.iter().zip(&msgs) {
            assert_eq!(t, t2);
            assert_eq!(&encode(m).expect("encodes"), bytes, "{topic} at {t} ns");
        }
    }
    for c in log.channels() {
        match c.type_name.as_str() {
            "sensor_msgs/msg/JointState" => again::<JointState>(&log, &c.topic),
            "geometry_msgs/msg/PoseStamped" => again::<PoseStamped>(&log, &c.topic),
            "tf2_msgs/msg/TFMessage" => again::<TfMessage>(&log, &c.topic),
            "rcl_interfaces/msg/Log" => again::<LogEntry>(&log, &c.topic),
            "trajectory_msgs/msg/JointTrajectory" => again::<JointTrajectory>(&log, &c.topic),
            "visualization_msgs/msg/MarkerArray" => again::<MarkerArray>(&log, &c.topic),
            "rosgraph_msgs/msg/Clock" => again::<Clock>(&log, &c.topic),
            other => panic!("{}: unexpected type {other}", c.topic),
        }
    }
    // In the file's own order (the mcap crate's message stream), every
    // channel's log times only grow and its sequence numbers count up.
    let bytes = std::fs::read(demo_out().join("run.mcap")).expect("read");
    let mut last: BTreeMap<String, (u64, u32)> = BTreeMap::new();
    let mut n = 0;
    for m in mcap::MessageStream::new(&bytes).expect("the mcap crate opens it") {
        let m = m.expect("the mcap crate reads every message");
        n += 1;
        if let Some((t, seq)) = last.get(&m.channel.topic) {
            assert!(
                m.log_time >= *t,
                "{}: {} after {t}",
                m.channel.topic,
                m.log_time
            );
            assert_eq!(m.sequence, seq + 1, "{}", m.channel.topic);
        }
        last.insert(m.channel.topic.clone(), (m.log_time, m.sequence));
    }
    assert_eq!(n, log.message_count());
    let summary = mcap::Summary::read(&bytes)
        .expect("summary")
        .expect("a summary");
    assert!(!summary.chunk_indexes.is_empty(), "chunked and indexed");
    assert!(summary
        .chunk_indexes
        .iter()
        .all(|c| c.compression == "zstd"));
    let stats = summary.stats.expect("statistics");
    assert_eq!(stats.message_count as usize, n);
}

/// (offset, opcode, length) of each top-level record.
fn records(b: &[u8]) -> Vec<(usize, u8, usize)> {
    let mut out = Vec::new();
    let mut pos: usize = 8;
    while pos.checked_add(9).is_some_and(|end| end <= b.len()) {
        let len = u64::from_le_bytes(b[pos + 1..pos + 9].try_into().expect("8 bytes")) as usize;
        out.push((pos, b[pos], len));
        pos = pos.saturating_add(9).saturating_add(len);
    }
    out
}

#[test]
fn truncated_and_bit_flipped_logs_are_reported_where_they_break_with_what_was_recovered() {
    let path = demo_out().join("run.mcap");
    let bytes = std::fs::read(&path).expect("read");
    let total = demo_log().message_count();
    let recs = records(&bytes);
    let chunks: Vec<_> = recs.iter().filter(|r| r.1 == 0x06).collect();
    let data_end = recs.iter().find(|r| r.1 == 0x0F).expect("DataEnd").0;
    let (c0, _, clen) = *chunks[0];
    let mut cuts = vec![
        0,
        5,
        8,
        12,
        c0 + 40,
        c0 + clen / 2,
        data_end,
        bytes.len() - 20,
        bytes.len() - 1,
    ];
    if let Some(c1) = chunks.get(1) {
        cuts.push(c1.0 + c1.2 / 3);
    }
    let dir = common::temp_dir();
    let mut last_recovered = 0;
    cuts.sort_unstable();
    for cut in cuts {
        let log = Log::from_bytes(Path::new("cut.mcap"), &bytes[..cut]);
        let b = log
            .broken()
            .unwrap_or_else(|| panic!("a log cut at {cut} reads as whole"));
        assert!(
            b.offset as usize <= cut,
            "cut at {cut}: broken at {}",
            b.offset
        );
        assert!(
            b.recovered <= total && b.recovered >= last_recovered,
            "cut at {cut}: {b:?}"
        );
        assert_eq!(b.recovered, log.message_count());
        last_recovered = b.recovered;
        if cut > c0 && cut < c0 + 9 + clen {
            assert_eq!(
                b.offset as usize, c0,
                "a cut inside the first chunk breaks at it"
            );
            assert!(b.rule.contains("truncated"), "{}", b.rule);
            // The first half of the chunk's compressed data inflates to
            // whole records: those messages are kept.
            if cut == c0 + clen / 2 {
                assert!(b.recovered > 0, "{b:?}");
            }
        }
        if cut >= data_end {
            assert_eq!(
                b.recovered, total,
                "cut at {cut}: every message is before it"
            );
        }
        // Log::open refuses it, one line naming the file, the offset and the count.
        let p = dir.path().join(format!("cut{cut}.mcap"));
        std::fs::write(&p, &bytes[..cut]).expect("write");
        let e = Log::open(&p).expect_err("a cut log is refused").to_string();
        assert!(
            e.contains(&format!("byte {}", b.offset)) && e.contains("messages recovered"),
            "{e}"
        );
        assert!(
            e.contains(&p.display().to_string()) && !e.contains('\n'),
            "{e}"
        );
    }
    // A flipped bit inside a chunk's compressed data: that chunk is lost
    // (its CRC or its zstd frame), the chunks before it are recovered.
    for (k, &&(at, _, len)) in chunks.iter().enumerate() {
        for frac in [0.3, 0.9] {
            let mut b = bytes.clone();
            let i = at + 9 + (len as f64 * frac) as usize;
            b[i] ^= 0x10;
            let log = Log::from_bytes(Path::new("flip.mcap"), &b);
            let broke = log
                .broken()
                .unwrap_or_else(|| panic!("a flip at {i} (chunk {k}) goes unseen"));
            assert_eq!(broke.offset as usize, at, "flip at {i}: {broke:?}");
            let before = Log::from_bytes(Path::new("before.mcap"), &bytes[..at]).message_count();
            assert_eq!(
                broke.recovered, before,
                "the chunks before it, whole: {broke:?}"
            );
            assert!(broke.recovered < total, "{broke:?}");
        }
    }
    // In the summary: its CRC.
    let mut b = bytes.clone();
    let i = data_end + 9 + 4 + 30;
    b[i] ^= 0x01;
    let log = Log::from_bytes(Path::new("flip.mcap"), &b);
    let broke = log.broken().expect("a flip in the summary is seen");
    assert!(
        broke.rule.contains("CRC") || broke.rule.contains("record"),
        "{broke:?}"
    );
    assert_eq!(broke.recovered, total);
}

/// A chunk record (opcode, length, header, `content` compressed with zstd,
/// its CRC left 0: not checked) with the header fields of the chunk at `at`
/// in `bytes`.
fn rechunked(bytes: &[u8], at: usize, content: &[u8]) -> Vec<u8> {
    let h = &bytes[at + 9..];
    let times = &h[..16];
    let packed = zstd::bulk::compress(content, 3).expect("zstd compresses");
    let mut body = times.to_vec();
    body.extend((content.len() as u64).to_le_bytes());
    body.extend(0u32.to_le_bytes());
    body.extend(4u32.to_le_bytes());
    body.extend(b"zstd");
    body.extend((packed.len() as u64).to_le_bytes());
    body.extend(&packed);
    let mut rec = vec![0x06];
    rec.extend((body.len() as u64).to_le_bytes());
    rec.extend(body);
    rec
}

/// A chunk's uncompressed content (zstd, as the writer makes it).
fn chunk_content(bytes: &[u8], at: usize) -> Vec<u8> {
    let h = &bytes[at + 9..];
    let size = u64::from_le_bytes(h[16..24].try_into().expect("8 bytes")) as usize;
    let name_len = u32::from_le_bytes(h[28..32].try_into().expect("4 bytes")) as usize;
    assert_eq!(
        &h[32..32 + name_len],
        b"zstd",
        "the writer's chunks are zstd"
    );
    let from = 32 + name_len;
    let packed_len = u64::from_le_bytes(h[from..from + 8].try_into().expect("8 bytes")) as usize;
    zstd::bulk::decompress(&h[from + 8..from + 8 + packed_len], size).expect("the chunk inflates")
}

/// Records inside a chunk whose stated lengths are corrupted, and bit flips
/// all over a chunk's header and data, are reported at that chunk (or later,
/// by the data section's CRC, where the chunk's own checks cannot see them),
/// never a panic or an allocation of what a corrupted length claims: each
/// record's length field inside the first chunk set to one more than the
/// chunk holds, to 2³², 2⁴⁰ and 2⁶³ (the content
/// recompressed, so only the record's framing is wrong), for the first
/// records, the last and 16 between; one bit of three flipped at every byte
/// of the first, second and last chunk's framing and header and at 32 places
/// across its data.
#[test]
fn corrupted_records_inside_a_chunk_are_reported_at_the_chunk() {
    let bytes = std::fs::read(demo_out().join("run.mcap")).expect("read");
    let recs = records(&bytes);
    let chunks: Vec<_> = recs.iter().filter(|r| r.1 == 0x06).copied().collect();
    let (c0, _, clen) = chunks[0];
    let data_end = recs.iter().find(|r| r.1 == 0x0F).expect("DataEnd").0;
    let content = chunk_content(&bytes, c0);
    let before = Log::from_bytes(Path::new("before.mcap"), &bytes[..c0]).message_count();
    // The file with the first chunk's content replaced.
    let with_first = |c: &[u8]| {
        [
            &bytes[..c0],
            &rechunked(&bytes, c0, c),
            &bytes[c0 + 9 + clen..],
        ]
        .concat()
    };
    // The same content recompressed reads whole.
    let log = Log::from_bytes(Path::new("rechunked.mcap"), &with_first(&content));
    assert_eq!(
        log.message_count(),
        demo_log().message_count(),
        "{:?}",
        log.broken()
    );
    let mut inner = Vec::new();
    let mut pos = 0;
    while pos + 9 <= content.len() {
        inner.push(pos);
        pos +=
            9 + u64::from_le_bytes(content[pos + 1..pos + 9].try_into().expect("8 bytes")) as usize;
    }
    assert!(
        inner.len() > 3,
        "{} records in the first chunk",
        inner.len()
    );
    // The first records (the schemas and channels), the last, and 16 between.
    let n = inner.len();
    let mut picked: Vec<usize> = (0..n.min(6)).chain(n.saturating_sub(2)..n).collect();
    picked.extend((1..=16).map(|j| j * n / 17));
    picked.sort_unstable();
    picked.dedup();
    for r in picked.into_iter().map(|j| inner[j]) {
        let left = (content.len() - r - 9) as u64;
        for claim in [left + 1, 1 << 32, 1 << 40, 1 << 63] {
            let mut c = content.clone();
            c[r + 1..r + 9].copy_from_slice(&claim.to_le_bytes());
            let log = Log::from_bytes(Path::new("claims.mcap"), &with_first(&c));
            let broke = log
                .broken()
                .unwrap_or_else(|| panic!("record at {r} claiming {claim} bytes goes unseen"));
            assert_eq!(broke.offset as usize, c0, "{broke:?}");
            assert!(
                broke.rule.contains(&format!("claims {claim} bytes")),
                "{broke:?}"
            );
            assert_eq!(broke.recovered, before, "{broke:?}");
        }
    }
    let last = chunks.len() - 1;
    for &(at, _, len) in [0, 1.min(last), last].map(|k| &chunks[k]) {
        // Every byte of the framing and the header, 32 across the data.
        let header = (at..at + 9 + 48).take_while(|&i| i < at + 9 + len);
        let data = (0..32).map(|j| at + 9 + 48 + j * (len - 48) / 32);
        for i in header.chain(data) {
            for bit in [0x01, 0x10, 0x80] {
                let mut b = bytes.clone();
                b[i] ^= bit;
                let log = Log::from_bytes(Path::new("flip.mcap"), &b);
                let broke = log
                    .broken()
                    .unwrap_or_else(|| panic!("flip {bit:#x} at {i} (chunk at {at}) goes unseen"));
                // In the framing (opcode, length) the walk goes on from where
                // the record now seems to end; the header's two times carry
                // no check of their own: the data section's CRC sees both,
                // and a flip in the compressed data that leaves the content
                // as it was (zstd's unused bits).
                if i < at + 9 + 16 {
                    assert!(
                        broke.offset as usize >= at,
                        "flip {bit:#x} at {i}: {broke:?}"
                    );
                } else {
                    assert!(
                        broke.offset as usize == at || broke.offset as usize == data_end,
                        "flip {bit:#x} at {i}: {broke:?}"
                    );
                }
            }
        }
    }
}

/// Equal but for the last bit: serde_json's default float parsing may be one
/// unit in the last place off the shortest form Python prints.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs())
}

#[test]
fn an_independent_reader_decodes_the_log_with_its_own_schemas() {
    let log = demo_log();
    let dir = common::temp_dir();
    let json = dir.path().join("read.json");
    succeeds(
        "read_mcap.py",
        std::process::Command::new("python3")
            .arg(common::repo_path("tests/interop/read_mcap.py"))
            .arg(demo_out().join("run.mcap"))
            .arg(&json),
    );
    let theirs = common::read_json(&json);
    for c in log.channels() {
        let t = &theirs["topics"][&c.topic];
        assert_eq!(t["count"].as_u64(), Some(c.count as u64), "{}", c.topic);
        assert_eq!(t["type"], c.type_name.as_str());
        assert_eq!(t["first_ns"].as_u64(), Some(c.first_ns), "{}", c.topic);
        assert_eq!(t["last_ns"].as_u64(), Some(c.last_ns), "{}", c.topic);
        assert_eq!(t["monotonic"], true, "{}", c.topic);
    }
    let poses = log.read::<PoseStamped>("/sim/su_pose").expect("poses");
    let vals = theirs["topics"]["/sim/su_pose"]["values"]
        .as_array()
        .expect("values");
    for ((_, p), v) in poses.iter().zip(vals) {
        let got: Vec<f64> = v
            .as_array()
            .expect("row")
            .iter()
            .map(|x| x.as_f64().expect("number"))
            .collect();
        assert!((got[0] - p.header.stamp.as_s()).abs() < 1e-9);
        let want = [p.pose.position.x, p.pose.position.y, p.pose.position.z];
        for (a, b) in got[1..].iter().zip(want) {
            assert!(close(*a, b), "{got:?} against {want:?}");
        }
    }
    let js = log.read::<JointState>("/sim/joint_states").expect("joints");
    let first = &theirs["topics"]["/sim/joint_states"]["values"][0];
    assert_eq!(first["name"], serde_json::json!(js[0].1.name));
    let theirs_p = first["position"].as_array().expect("positions");
    assert_eq!(theirs_p.len(), js[0].1.position.len());
    for (a, b) in theirs_p.iter().zip(&js[0].1.position) {
        assert!(close(a.as_f64().expect("number"), *b), "{a} against {b}");
    }
    let tf = log.read::<TfMessage>("/tf").expect("tf");
    let su = &theirs["topics"]["/tf"]["values"][0]["su"];
    let ours = &tf
        .last()
        .expect("tf")
        .1
        .transforms
        .iter()
        .find(|x| x.child_frame_id == "su")
        .expect("su")
        .transform;
    assert_eq!(su[0], "world");
    assert!(close(su[1].as_f64().expect("x"), ours.translation.x));
    assert!(close(su[4].as_f64().expect("w"), ours.rotation.w));
    let events = log.read::<LogEntry>("/events").expect("events");
    let theirs_ev = theirs["topics"]["/events"]["values"]
        .as_array()
        .expect("events");
    assert_eq!(theirs_ev.len(), events.len());
    for ((_, e), v) in events.iter().zip(theirs_ev) {
        assert_eq!(v, &serde_json::json!([e.level, e.name, e.msg]));
    }
    assert_eq!(
        theirs["metadata"]["acroboter"],
        serde_json::json!(log.metadata_named("acroboter"))
    );
}

#[test]
fn acroboter_log_summarises_and_exports_topics_as_csv() {
    let run = demo_out().join("run.mcap");
    let out = common::acroboter(["log"]).arg(&run).run().ok();
    let text = out.stdout.clone();
    let log = demo_log();
    for c in log.channels() {
        assert!(
            text.contains(&c.topic) && text.contains(&c.type_name),
            "{text}"
        );
    }
    assert!(
        text.contains("verdict: ok") || text.contains("verdict: failed"),
        "{text}"
    );
    assert!(text.contains("scene_sha256"), "{text}");
    let dir = common::temp_dir();
    common::acroboter(["log"])
        .arg(&run)
        .args(["--csv"])
        .arg(dir.path())
        .args([
            "--topics",
            "/sim/su_pose,/sim/joint_states,/tensions,/events",
        ])
        .run()
        .ok();
    let poses = common::Csv::read(&dir.path().join("sim_su_pose.csv"));
    assert_eq!(poses.header[0], "t_s");
    let want = log.read::<PoseStamped>("/sim/su_pose").expect("poses");
    assert_eq!(poses.rows.len(), want.len());
    let cx = poses.col("pose.position.x");
    let num = |v: &str| v.parse::<f64>().unwrap_or_else(|e| panic!("{v}: {e}"));
    for (row, (t, p)) in poses.rows.iter().zip(&want) {
        assert_eq!(num(&row[0]), s(*t));
        assert_eq!(num(&row[cx]), p.pose.position.x);
    }
    let joints = common::Csv::read(&dir.path().join("sim_joint_states.csv"));
    assert_eq!(joints.header[0], "t_s");
    joints.col("position.cu_x");
    let tensions = common::Csv::read(&dir.path().join("tensions.csv"));
    let mc = tensions.col("effort.mc");
    assert!(tensions.rows.iter().all(|r| num(&r[mc]) > 0.0));
    assert!(dir.path().join("events.csv").is_file());
    assert!(
        !dir.path().join("tf.csv").exists(),
        "only the topics asked for"
    );
}

#[test]
fn simulate_writes_its_run_as_mcap_too() {
    let dir = common::temp_dir();
    let path = dir.path().join("sim.mcap");
    simulate_rectangle_into("single", &path);
    let log = Log::open(&path).expect("reads back");
    let meta = log.metadata_named("acroboter").expect("metadata");
    assert_eq!(meta["writer"], "acroboter simulate");
    let poses = log.read::<PoseStamped>("/sim/su_pose").expect("poses");
    assert!(poses.len() > 100);
    // The run is judged before it is logged: the file cut at its first
    // chunk (nothing but the header and the start's metadata before it)
    // still has the verdict and the hashes.
    let bytes = std::fs::read(&path).expect("read");
    let first_chunk = records(&bytes)
        .into_iter()
        .find(|r| r.1 == 0x06)
        .expect("a chunk")
        .0;
    let cut = Log::from_bytes(Path::new("cut.mcap"), &bytes[..first_chunk]);
    assert!(cut.broken().is_some() && cut.message_count() == 0);
    let early = cut
        .metadata_named("acroboter")
        .expect("the start's metadata");
    for key in ["verdict", "scene_sha256", "move_sha256", "writer"] {
        assert_eq!(early[key], meta[key], "{key}");
    }
    let tf = log.read::<TfMessage>("/tf").expect("tf");
    assert!(
        tf[0].1.transforms.iter().all(|x| x.child_frame_id != "cc"),
        "the single plant has no CC"
    );
}

/// A robot on the double plant on a free loopback port: (it, its endpoint).
fn robot() -> (crate::common::robot::RobotProcess, String) {
    let r = crate::common::robot::RobotProcess::start(&["--plant", "double"]);
    let endpoint = r.endpoint.clone();
    (r, endpoint)
}

/// A program of `moves` moves of `each_s` s, out and back from where the
/// robot hangs at its start.
fn live_program(dir: &Path, moves: usize, each_s: f64) -> PathBuf {
    let path = dir.join(format!("live{moves}.ron"));
    let targets = ["(0.7, 0.65, -0.92)", "(0.6, 0.6, -0.9)"];
    let moves: Vec<String> = (0..moves)
        .map(|k| {
            format!(
                "(name: \"m{k}\", target_m: {}, duration: Seconds({each_s}))",
                targets[k % 2]
            )
        })
        .collect();
    std::fs::write(
        &path,
        format!(
            "MoveProgram(\n    name: \"live\",\n    start_m: (0.6, 0.6, -0.9),\n    model: double,\n    moves: [{}],\n    settle_s: 0.3,\n)",
            moves.join(", ")
        ),
    )
    .expect("written");
    path
}

/// `acroboter teleop` of `program` against the robot at `endpoint`, its
/// recording in `out` (`teleop.mcap`, `teleop.mcap.part` while it runs).
fn teleop(endpoint: &str, out: &Path, program: &Path) -> common::Bin {
    common::acroboter([
        "teleop", "--plant", "double", "--yes", "--robot", endpoint, "--out",
    ])
    .arg(out)
    .arg(program)
}

/// A live teleop log of a real robot process, made once for every test here.
fn live_log() -> &'static Path {
    static LOG: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &LOG.get_or_init(|| {
        let dir = common::temp_dir();
        let (_robot, endpoint) = robot();
        let program = live_program(dir.path(), 1, 1.5);
        let out = dir.path().join("teleop");
        teleop(&endpoint, &out, &program).run().ok();
        (dir, out.join("teleop.mcap"))
    })
    .1
}

/// A simulate log, made once.
fn simulate_log() -> &'static Path {
    static LOG: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &LOG.get_or_init(|| {
        let dir = common::temp_dir();
        let path = dir.path().join("sim.mcap");
        simulate_rectangle_into("double", &path);
        (dir, path)
    })
    .1
}

/// `acroboter simulate` of the paper's rectangle on `plant`, logged to `path`.
fn simulate_rectangle_into(plant: &str, path: &Path) {
    common::acroboter([
        "simulate",
        "--path",
        "assets/moves/paper_rectangle.ron",
        "--plant",
        plant,
        "--quiet",
        "--mcap",
    ])
    .arg(path)
    .run()
    .ok();
}

/// The output of `cmd` (`name` in messages), which must run and exit 0.
fn succeeds(name: &str, cmd: &mut std::process::Command) -> std::process::Output {
    let out = cmd.output().unwrap_or_else(|e| panic!("{name} runs: {e}"));
    assert!(
        out.status.success(),
        "{name}: {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// tests/foxglove/check.mjs on `files`: what Foxglove's own libraries read
/// (see the script's notes), keyed by file.
fn foxglove(files: &[&Path]) -> serde_json::Value {
    let dir = common::repo_path("tests/foxglove");
    assert!(
        dir.join("node_modules/@mcap/core").is_dir() && dir.join("node_modules/@foxglove/rosmsg").is_dir(),
        "Foxglove's libraries are not installed: run `npm ci --prefix tests/foxglove` (.ci/run does)"
    );
    let out = succeeds(
        "check.mjs",
        std::process::Command::new("node")
            .arg(dir.join("check.mjs"))
            .args(files),
    );
    serde_json::from_slice(&out.stdout).expect("check.mjs writes JSON")
}

fn ns_of(v: &serde_json::Value) -> u64 {
    v.as_str()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("{v} is not a time in ns"))
}

/// What every log must be in Foxglove: each channel our reader has decodes
/// there, with the same count in the indexed read, the streamed read and the
/// summary's statistics, the same first and last log time; both reads give
/// the same messages; the `/tf` tree has one root, `world`, and holds every
/// frame any message names.
fn check_in_foxglove(ours: &Log, theirs: &serde_json::Value) {
    let name = ours.path().display();
    assert_eq!(theirs["profile"], "ros2", "{name}");
    assert_eq!(theirs["indexed_and_streamed_agree"], true, "{name}");
    assert_eq!(
        theirs["indexed_messages"].as_u64(),
        Some(ours.message_count() as u64),
        "{name}"
    );
    assert_eq!(
        theirs["message_count"], theirs["indexed_messages"],
        "{name}"
    );
    assert_eq!(
        theirs["channels"].as_object().map(|c| c.len()),
        Some(ours.channels().len()),
        "{name}"
    );
    for c in ours.channels() {
        let t = &theirs["channels"][&c.topic];
        assert_eq!(t["type"], c.type_name.as_str(), "{name} {}", c.topic);
        assert_eq!(t["schema_encoding"], "ros2msg");
        assert_eq!(t["message_encoding"], "cdr");
        for k in ["indexed_count", "streamed_count", "statistics_count"] {
            assert_eq!(
                t[k].as_u64(),
                Some(c.count as u64),
                "{name} {} {k}",
                c.topic
            );
        }
        assert_eq!(ns_of(&t["first_log_ns"]), c.first_ns, "{name} {}", c.topic);
        assert_eq!(ns_of(&t["last_log_ns"]), c.last_ns, "{name} {}", c.topic);
    }
    let tf = &theirs["tf"];
    assert_eq!(tf["roots"], serde_json::json!(["world"]), "{name}: {tf}");
    for (child, parents) in tf["parents"].as_object().expect("parents") {
        assert_eq!(
            parents.as_array().map(Vec::len),
            Some(1),
            "{name}: {child} {parents}"
        );
    }
    let frames = tf["frames"].as_array().expect("frames");
    for f in theirs["frames_used"].as_array().expect("frames used") {
        assert!(
            frames.contains(f),
            "{name}: frame {f} is not in the /tf tree {frames:?}"
        );
    }
}

/// Every channel of a rehearsal log, a simulate log and a live teleop log
/// (a real robot process) decodes with Foxglove's own libraries
/// (`@mcap/core` 2.2.2, `@mcap/support`, `@foxglove/rosmsg` 5.0.5 with
/// `{ros2: true}`, `@foxglove/rosmsg2-serialization` 3.1.0) to what our
/// reader has; each file is on one clock (simulation time with /clock, or
/// ROS time), and the scene's names are text markers there.
#[test]
fn foxglove_reads_every_channel_of_every_kind_of_log_on_one_clock() {
    let demo = demo_out().join("run.mcap");
    let files = [demo.as_path(), simulate_log(), live_log()];
    let theirs = foxglove(&files);
    for f in files {
        let ours = Log::open(f).expect("whole");
        let t = &theirs[f.to_str().expect("a UTF-8 path")];
        check_in_foxglove(&ours, t);
        let live = f == live_log();
        let want: Vec<&str> = TOPICS
            .iter()
            .filter(|t| {
                if live {
                    t.in_logs.live()
                } else {
                    t.in_logs.simulated()
                }
            })
            .map(|t| t.name)
            .collect();
        for topic in &want {
            assert!(
                ours.channel(topic).is_some_and(|c| c.count > 0),
                "{f:?}: no {topic}"
            );
        }
        // The values: the first SU pose as Foxglove decodes it is ours.
        let pose_topic = if live {
            "/measured/su_pose"
        } else {
            "/sim/su_pose"
        };
        let p = ours.read::<PoseStamped>(pose_topic).expect("poses")[0]
            .1
            .pose
            .position;
        let q = &t["channels"][pose_topic]["first"]["pose"]["position"];
        for (k, want) in [("x", p.x), ("y", p.y), ("z", p.z)] {
            let got = q[k].as_f64().expect("a number");
            assert!(
                close(got, want),
                "{f:?} {pose_topic} {k}: {got} against {want}"
            );
        }
        for (topic, c) in t["channels"].as_object().expect("channels") {
            if c["first_stamp_ns"].is_null() {
                continue;
            }
            let gap = ns_of(&c["max_stamp_gap_ns"]);
            // A trajectory stamped 0 starts when it arrives (no time to agree with).
            if topic == "/sent/joint_trajectory" && ns_of(&c["first_stamp_ns"]) == 0 {
                continue;
            }
            if live {
                // ROS time: stamps (the robot's and the log's own) within
                // 1 s of the log time, and after 2020.
                assert!(
                    ns_of(&c["first_log_ns"]) > 1_577_836_800_000_000_000,
                    "{f:?} {topic}"
                );
                assert!(
                    gap < 1_000_000_000,
                    "{f:?} {topic}: a stamp {gap} ns from its log time"
                );
            } else {
                // Simulation time: every stamp is its log time.
                assert_eq!(gap, 0, "{f:?} {topic}: a stamp {gap} ns from its log time");
            }
        }
        if live {
            assert!(
                t["channels"]["/clock"].is_null(),
                "a live log is on ROS time"
            );
        } else {
            let clock = &t["channels"]["/clock"];
            assert_eq!(clock["first_log_ns"], clock["first_stamp_ns"]);
            assert_eq!(
                clock["indexed_count"],
                t["channels"]["/sim/su_pose"]["indexed_count"]
            );
        }
        // The names, as Foxglove decodes them: text markers.
        let markers = t["channels"]["/scene"]["first"]["markers"]
            .as_array()
            .expect("markers");
        let texts: Vec<&str> = markers
            .iter()
            .filter(|m| m["ns"] == "obstacle_names")
            .map(|m| {
                assert_eq!(m["type"].as_i64(), Some(Marker::TEXT_VIEW_FACING as i64));
                m["text"].as_str().expect("text")
            })
            .collect();
        assert_eq!(texts, ["table"], "{f:?}");
    }
}

/// A live session killed mid-way (SIGKILL, no chance to close its file)
/// leaves `teleop.mcap.part`: `acroboter log` summarises it up to its break
/// and says it is truncated, its start record keeps the version, the clock
/// and the hashes (the verdict: unfinished), every message before the break
/// decodes; the same file cut at a byte inside its last record reads the same
/// way, and the messages of a whole chunk are all kept.
#[test]
fn a_killed_session_leaves_a_part_file_read_up_to_its_break() {
    let dir = common::temp_dir();
    let (_robot, endpoint) = robot();
    let program = live_program(dir.path(), 4, 2.5);
    let out = dir.path().join("killed");
    let part = out.join("teleop.mcap.part");
    let mut run = teleop(&endpoint, &out, &program).spawn();
    // Until a chunk of measured poses is on disk (a chunk is 256 KiB of
    // messages before compression, a few seconds of a live session).
    let started = std::time::Instant::now();
    let measured = |b: &[u8]| {
        Log::from_bytes(Path::new("part"), b)
            .channel("/measured/su_pose")
            .map_or(0, |c| c.count)
    };
    loop {
        let bytes = std::fs::read(&part).unwrap_or_default();
        if measured(&bytes) >= 100 {
            break;
        }
        assert!(
            started.elapsed() < std::time::Duration::from_secs(60),
            "{} bytes in {part:?} after 60 s",
            bytes.len()
        );
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let _ = run.child.kill();
    let _ = run.child.wait();
    assert!(
        !out.join("teleop.mcap").exists(),
        "a killed session has no whole file"
    );
    let log = Log::open_recovering(&part).expect("readable");
    let broke = log
        .broken()
        .expect("a killed session's file is cut short")
        .clone();
    assert!(log.message_count() > 0 && broke.recovered == log.message_count());
    let start = log
        .metadata_named("acroboter_live")
        .expect("the start's record");
    assert!(start["verdict"].starts_with("unfinished"), "{start:?}");
    assert_eq!(start["program"], "live");
    assert_eq!(start["program_sha256"].len(), 64);
    assert_eq!(start["scene_sha256"].len(), 64);
    assert!(start["clock"].starts_with("ROS time"), "{start:?}");
    let poses = log
        .read::<PoseStamped>("/measured/su_pose")
        .expect("decodes");
    assert!(!poses.is_empty());
    let text = common::acroboter(["log"]).arg(&part).run().ok().stdout;
    assert!(
        text.contains("truncated") && text.contains(&format!("byte {}", broke.offset)),
        "{text}"
    );
    // Foxglove's streamed reader (the indexed one needs the summary) reads
    // the messages of the whole chunks before the break, each decoded; ours
    // reads those and the whole records of the chunk cut short.
    let theirs = &foxglove(&[&part])[part.to_str().expect("a UTF-8 path")];
    assert!(theirs["indexed_error"].is_string(), "{theirs}");
    assert_eq!(theirs["streamed_done"], false);
    let bytes = std::fs::read(&part).expect("read");
    let whole = Log::from_bytes(Path::new("whole"), &bytes[..broke.offset as usize]);
    assert!(log.message_count() >= whole.message_count());
    assert_eq!(
        theirs["streamed_messages"].as_u64(),
        Some(whole.message_count() as u64),
        "{theirs}"
    );
    for c in whole.channels() {
        assert_eq!(
            theirs["streamed_counts"][&c.topic].as_u64().unwrap_or(0),
            c.count as u64,
            "{}",
            c.topic
        );
    }
    assert!(text.contains("verdict: unfinished"), "{text}");
    assert!(text.contains("/measured/su_pose"), "{text}");
    // Cut inside its last whole record: broken at that record, with the
    // messages before it (and those of its first half, if it is a chunk).
    let recs = records(&bytes);
    let whole: Vec<_> = recs
        .iter()
        .filter(|r| {
            (r.0 + 9)
                .checked_add(r.2)
                .is_some_and(|end| end <= bytes.len())
        })
        .collect();
    let last = whole.last().expect("a whole record");
    let cut = dir.path().join("cut.mcap.part");
    std::fs::write(&cut, &bytes[..last.0 + 9 + last.2 / 2]).expect("written");
    let again = Log::open_recovering(&cut).expect("readable");
    let b = again.broken().expect("cut");
    assert_eq!(b.offset as usize, last.0);
    assert!(b.rule.contains("truncated"), "{b:?}");
    let before = Log::from_bytes(Path::new("before"), &bytes[..last.0]).message_count();
    assert!(again.message_count() >= before && again.message_count() <= log.message_count());
    let text = common::acroboter(["log"]).arg(&cut).run().ok().stdout;
    assert!(
        text.contains("truncated") && text.contains("program_sha256"),
        "{text}"
    );
}
