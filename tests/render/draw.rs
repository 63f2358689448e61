//! What a frame shows, as data: every preset and both projections frame the
//! robot and its plan; the layers hide what they name and nothing else; the
//! gizmo is drawn in front; failed fans are dark and crossed, whichever fail;
//! forces are arrows as long as their newtons say; the anchors' grid and the
//! labels are there.

#![allow(clippy::unwrap_used)]

use acroboter::draw::{
    palette, Camera, CameraPreset, DrawScene, GizmoLook, Layers, FORCE_M_PER_N, FRAME_FILL,
};
use acroboter::inputs::Scene;
use acroboter::planning::{Model, Plan};
use acroboter::plant::{simulate, PlantKind, SimOptions};
use glam::Vec3;

use crate::common;

fn rectangle() -> Plan {
    common::rectangle_plan_default_rate(Model::Spatial, 6)
}

const PRESETS: [CameraPreset; 4] = [
    CameraPreset::Iso,
    CameraPreset::Top,
    CameraPreset::Front,
    CameraPreset::Side,
];

/// Where `p` falls in normalised device coordinates (−1 … 1 across the image).
fn ndc(cam: &Camera, aspect: f32, p: Vec3) -> Vec3 {
    let c = cam.clip_from_world(aspect) * p.extend(1.0);
    c.truncate() / c.w
}

fn corners((lo, hi): ([f32; 3], [f32; 3])) -> Vec<Vec3> {
    (0..8)
        .map(|k| {
            Vec3::new(
                if k & 1 == 0 { lo[0] } else { hi[0] },
                if k & 2 == 0 { lo[1] } else { hi[1] },
                if k & 4 == 0 { lo[2] } else { hi[2] },
            )
        })
        .collect()
}

#[test]
fn every_preset_in_both_projections_frames_the_robot_and_its_plan_with_a_margin() {
    let scene = Scene::prototype();
    let plan = rectangle();
    for t in [0.0, 3.0, 7.5] {
        let ds = DrawScene::build(&scene, &plan, t, None, &[]);
        let b = ds.subject_bounds_m;
        // The subject holds the SU, the whole planned SU path and the winch's path.
        for s in plan.samples.iter().step_by(50) {
            for (p, what) in [
                (
                    Vec3::new(s.su_m[0] as f32, s.su_m[1] as f32, s.su_m[2] as f32),
                    "SU path",
                ),
                (
                    Vec3::new(s.cu_m[0] as f32, s.cu_m[1] as f32, 0.0),
                    "CU path",
                ),
            ] {
                assert!(
                    (0..3).all(|k| p[k] >= b.0[k] - 1e-4 && p[k] <= b.1[k] + 1e-4),
                    "{what} point {p} outside the subject {b:?}"
                );
            }
        }
        for aspect in [16.0 / 9.0, 1.0, 0.6] {
            for ortho in [false, true] {
                for preset in PRESETS {
                    let cam = Camera::framing_with(preset, &ds, aspect, ortho);
                    assert_eq!(cam.orthographic, ortho);
                    let pts: Vec<Vec3> = corners(b).iter().map(|&c| ndc(&cam, aspect, c)).collect();
                    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
                    for p in &pts {
                        assert!(
                            p.x.abs() <= FRAME_FILL + 1e-3 && p.y.abs() <= FRAME_FILL + 1e-3,
                            "{preset:?} ortho={ortho} aspect={aspect} t={t}: a corner of the subject at {p} is outside the frame's fill"
                        );
                        assert!(
                            p.z >= 0.0 && p.z <= 1.0,
                            "{preset:?} ortho={ortho}: depth {}",
                            p.z
                        );
                        lo = lo.min(*p);
                        hi = hi.max(*p);
                    }
                    let span = ((hi.x - lo.x) * 0.5).max((hi.y - lo.y) * 0.5);
                    assert!(
                        span >= 0.8 * FRAME_FILL,
                        "{preset:?} ortho={ortho} aspect={aspect}: the subject spans only {span:.2} of the frame"
                    );
                }
            }
        }
    }
}

/// The robot's own points in `ds`: the centres of the parts that cast
/// shadows but the obstacles (crawler, winch, CC, SU, fans) and the cables'
/// ends.
fn robot_points(ds: &DrawScene) -> Vec<Vec3> {
    ds.meshes
        .iter()
        .filter(|m| m.casts_shadow && m.color != palette::OBSTACLE)
        .map(|m| m.world_from_local.transform_point3(Vec3::ZERO))
        .chain(
            ds.lines
                .iter()
                .filter(|l| l.casts_shadow)
                .flat_map(|l| [Vec3::from(l.a), Vec3::from(l.b)]),
        )
        .collect()
}

#[test]
fn the_robot_alone_spans_at_least_half_the_frame_in_every_preset() {
    let scene = Scene::prototype();
    let plan = rectangle();
    for t in [0.0, 3.0, 7.5] {
        let ds = DrawScene::build(&scene, &plan, t, None, &[]);
        let robot = robot_points(&ds);
        // The SU, the crawler's arms and the cables are all in it.
        assert!(robot.len() > 20, "t={t}: only {} robot points", robot.len());
        assert!(robot
            .iter()
            .any(|p| (*p - Vec3::from(ds.su_centre_m)).length() < 1e-4));
        for aspect in [16.0 / 9.0, 1.0, 0.6] {
            for ortho in [false, true] {
                for preset in PRESETS {
                    let cam = Camera::framing_with(preset, &ds, aspect, ortho);
                    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
                    for p in &robot {
                        let q = ndc(&cam, aspect, *p);
                        lo = lo.min(q);
                        hi = hi.max(q);
                    }
                    // Half the frame: a span of 1 in NDC (−1 … 1 across).
                    let (across, up) = ((hi.x - lo.x) * 0.5, (hi.y - lo.y) * 0.5);
                    assert!(
                        across.max(up) >= 0.5,
                        "{preset:?} ortho={ortho} aspect={aspect} t={t}: the robot spans {across:.2} of the width and {up:.2} of the height"
                    );
                }
            }
        }
    }
}

#[test]
fn only_the_robot_and_the_obstacles_cast_shadows() {
    let scene = Scene::prototype();
    let plan = rectangle();
    let ds = DrawScene::build(&scene, &plan, 3.0, None, &[]);
    let casting: Vec<_> = ds.meshes.iter().filter(|m| m.casts_shadow).collect();
    assert!(!casting.is_empty());
    for m in &ds.meshes {
        let is_room = [
            palette::FLOOR,
            palette::ANCHOR,
            palette::ANCHOR_GRIPPED,
            palette::FOOTPRINT,
        ]
        .contains(&m.color);
        assert!(
            !(is_room && m.casts_shadow),
            "a room part ({:?}, colour {:?}) casts a shadow",
            m.shape,
            m.color
        );
    }
    assert!(ds
        .meshes
        .iter()
        .any(|m| m.color == palette::OBSTACLE && m.casts_shadow));
    // Cables cast; the paths, the grid, the room's edges and the overlays do not.
    assert!(ds.lines.iter().any(|l| l.casts_shadow));
    for l in &ds.lines {
        if [
            palette::SU_PATH,
            palette::CU_PATH,
            palette::GRID,
            palette::ROOM_EDGE,
            palette::DROP_LINE,
        ]
        .contains(&l.color)
        {
            assert!(!l.casts_shadow, "a {:?} line casts a shadow", l.color);
        }
    }
    assert!(ds.overlay_meshes.iter().all(|m| !m.casts_shadow));
    assert!(ds.overlay_lines.iter().all(|l| !l.casts_shadow));
}

#[test]
fn orthographic_views_are_parallel_and_axis_aligned() {
    let scene = Scene::prototype();
    let ds = DrawScene::build(&scene, &rectangle(), 2.0, None, &[]);
    for (preset, along) in [
        (CameraPreset::Front, Vec3::Y),
        (CameraPreset::Side, Vec3::X),
        (CameraPreset::Top, Vec3::Z),
    ] {
        let cam = Camera::framing_with(preset, &ds, 1.5, true);
        // Points one behind the other along the view axis land on the same pixel.
        let p = Vec3::from(ds.su_centre_m);
        for d in [-2.0, 0.7, 3.0] {
            let (a, b) = (ndc(&cam, 1.5, p), ndc(&cam, 1.5, p + along * d));
            assert!(
                (a.truncate() - b.truncate()).length() < 2e-3,
                "{preset:?}: {a} and {b} differ across the view axis"
            );
        }
        // …and the perspective preset does not do that.
        let persp = Camera::framing_with(preset, &ds, 1.5, false);
        let (a, b) = (
            ndc(&persp, 1.5, p + Vec3::X * 0.5),
            ndc(&persp, 1.5, p + Vec3::X * 0.5 + along),
        );
        assert!(
            (a.truncate() - b.truncate()).length() > 1e-3,
            "{preset:?} perspective"
        );
    }
}

#[test]
fn each_layer_hides_what_it_names_and_nothing_else() {
    let scene = Scene::prototype();
    let plan = rectangle();
    let run = simulate(&scene, &plan, &SimOptions::new(&scene, PlantKind::Double)).unwrap();
    let mut s = run.samples[run.samples.len() / 3];
    // The fans pushing (as the stabiliser would): every fan's thrust is an arrow.
    s.fan_thrust_n = [0.8, -0.5, 0.3, 1.1, -0.9, 0.4];
    let trail: Vec<[f64; 3]> = run.samples.iter().take(2000).map(|x| x.su_m).collect();
    let all = DrawScene::build_with(
        &Layers::default(),
        &scene,
        &plan,
        s.t_s,
        Some(&s),
        &trail,
        None,
    );
    let count_color =
        |ds: &DrawScene, c: [f32; 4]| ds.lines.iter().filter(|l| l.color == c).count();
    assert!(count_color(&all, palette::TRAIL) > 0 && count_color(&all, palette::SU_PATH) > 0);
    assert_eq!(
        count_color(&all, palette::THRUST),
        6 * 5,
        "six thrust arrows"
    );
    assert!(
        count_color(&all, palette::DROP_LINE) > 0 && count_color(&all, palette::CEILING_GRID) > 0
    );
    assert!(all.labels.iter().any(|l| l.text == "SU") && all.labels.iter().any(|l| l.text == "6"));
    assert!(
        !all.labels.iter().any(|l| l.text == "0,0"),
        "anchor indices off by default"
    );
    let hidden = |f: fn(&mut Layers)| {
        let mut l = Layers::default();
        f(&mut l);
        DrawScene::build_with(&l, &scene, &plan, s.t_s, Some(&s), &trail, None)
    };
    let no_trail = hidden(|l| l.trail = false);
    assert_eq!(count_color(&no_trail, palette::TRAIL), 0);
    assert_eq!(
        count_color(&no_trail, palette::SU_PATH),
        count_color(&all, palette::SU_PATH)
    );
    let no_paths = hidden(|l| l.paths = false);
    assert_eq!(
        count_color(&no_paths, palette::SU_PATH) + count_color(&no_paths, palette::CU_PATH),
        0
    );
    assert_eq!(
        count_color(&no_paths, palette::TRAIL),
        count_color(&all, palette::TRAIL)
    );
    let no_forces = hidden(|l| l.forces = false);
    assert_eq!(count_color(&no_forces, palette::THRUST), 0);
    let no_cables = hidden(|l| l.cables = false);
    assert!(count_color(&no_cables, palette::CABLE) < count_color(&all, palette::CABLE));
    let no_labels = hidden(|l| l.labels = false);
    assert!(no_labels
        .labels
        .iter()
        .all(|l| !["SU", "CC", "CU", "1"].contains(&l.text.as_str())));
    let no_grid = hidden(|l| l.grid = false);
    assert_eq!(
        count_color(&no_grid, palette::CEILING_GRID) + count_color(&no_grid, palette::GRID),
        0
    );
    let no_depth = hidden(|l| l.depth_cues = false);
    assert_eq!(count_color(&no_depth, palette::DROP_LINE), 0);
    assert!(!no_depth
        .meshes
        .iter()
        .any(|m| m.color == palette::FOOTPRINT));
    let indices = hidden(|l| l.anchor_labels = true);
    let n_anchors = (0..scene.grid.count_x)
        .flat_map(|i| (0..scene.grid.count_y).map(move |j| (i, j)))
        .filter(|&(i, j)| scene.anchor_present(i, j))
        .count();
    assert_eq!(indices.labels.len(), all.labels.len() + n_anchors);
    // The robot itself never goes: the plate, the fans, the crawler.
    for ds in [
        &no_trail, &no_paths, &no_forces, &no_cables, &no_labels, &no_grid, &no_depth,
    ] {
        assert!(ds.meshes.iter().any(|m| m.color == palette::SU));
        assert_eq!(ds.fans.len(), scene.fans.count as usize);
        assert!(ds.meshes.iter().any(|m| m.color == palette::CRAWLER));
    }
}

#[test]
fn the_gizmo_goes_in_front_and_grows_the_framing() {
    let scene = Scene::prototype();
    let mut ds = DrawScene::build(&scene, &rectangle(), 0.0, None, &[]);
    let before = ds.subject_bounds_m;
    let n = (ds.meshes.len(), ds.lines.len());
    let far = [before.1[0] as f64 + 1.0, before.0[1] as f64 - 0.5, -1.2];
    ds.add_target_gizmo(far, scene.floor_z_m(), GizmoLook::Hot);
    assert!(ds
        .overlay_meshes
        .iter()
        .any(|m| m.color == palette::GIZMO_HOT));
    assert!(
        ds.overlay_lines.len() >= 48,
        "the ring and handles are overlays"
    );
    assert_eq!(
        ds.meshes.len(),
        n.0,
        "no gizmo mesh in the depth-tested list"
    );
    assert_eq!(
        ds.lines.len(),
        n.1 + 1,
        "only the floor line is depth-tested"
    );
    let b = ds.subject_bounds_m;
    assert!(b.1[0] as f64 >= far[0] - 1e-6 && b.0[1] as f64 <= far[1] + 1e-6);
}

#[test]
fn every_subset_of_failed_fans_is_drawn_dark_and_crossed() {
    let scene = Scene::prototype();
    let plan = rectangle();
    let base = DrawScene::build(&scene, &plan, 1.0, None, &[]);
    let n = base.fans.len();
    assert_eq!(n, 6);
    for mask in 0u32..(1 << n) {
        let failed: Vec<usize> = (0..n).filter(|i| mask & (1 << i) != 0).collect();
        let mut ds = base.clone();
        ds.mark_failed_fans(&failed);
        for (i, f) in ds.fans.iter().enumerate() {
            let dark = ds.meshes[f.mesh].color == palette::FAN_FAILED;
            assert_eq!(dark, failed.contains(&i), "fan {} in {failed:?}", i + 1);
        }
        let crosses = ds
            .overlay_lines
            .iter()
            .filter(|l| l.color == palette::FAILED_CROSS)
            .count();
        assert_eq!(crosses, 2 * failed.len(), "{failed:?}");
    }
    // Out of range is ignored, not a panic.
    let mut ds = base.clone();
    ds.mark_failed_fans(&[6, 99]);
    assert_eq!(ds, base);
}

#[test]
fn forces_are_arrows_as_long_as_their_newtons_and_end_at_the_su() {
    let scene = Scene::prototype();
    let base = DrawScene::build(&scene, &rectangle(), 1.0, None, &[]);
    let su = [0.4, 0.3, -1.5];
    for f in [
        [6.0, 0.0, 0.0],
        [0.0, -2.5, 0.0],
        [3.0, 4.0, -1.0],
        [0.0, 0.0, 0.0],
        [f64::NAN, 1.0, 0.0],
    ] {
        let mut ds = base.clone();
        ds.add_force(su, f, palette::GUST);
        assert_eq!(
            ds.lines.len(),
            base.lines.len(),
            "drawn in front, not depth-tested"
        );
        let shaft: Vec<_> = ds.overlay_lines[base.overlay_lines.len()..].to_vec();
        let n = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        if n.is_nan() || n <= 1e-3 {
            assert!(
                shaft.is_empty() && ds.labels.len() == base.labels.len(),
                "{f:?}: nothing drawn"
            );
            continue;
        }
        assert_eq!(shaft.len(), 5, "a shaft and four head lines");
        let (a, b) = (Vec3::from(shaft[0].a), Vec3::from(shaft[0].b));
        assert!(
            (b - Vec3::new(0.4, 0.3, -1.5)).length() < 1e-5,
            "the arrow ends at the SU"
        );
        assert!(
            (((b - a).length() / FORCE_M_PER_N) as f64 - n).abs() < 1e-4,
            "{f:?}"
        );
        let label = ds.labels.last().unwrap();
        assert_eq!(label.text, format!("{n:.1} N"));
    }
}
