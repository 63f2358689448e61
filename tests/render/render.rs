//! The renderer on a real (software) GPU: Mesa's lavapipe in CI. Frames show the
//! SU where the camera projects it, the background where nothing is, are
//! identical from run to run, and match the golden images within a stated
//! tolerance (the actual frame and a difference image are written on failure).

use acroboter::draw::{palette, DrawScene};
use acroboter::draw::{Camera, CameraPreset};
use acroboter::inputs::Scene;
use acroboter::planning::Model;
use acroboter::planning::Plan;
use acroboter::render::Headless;

use crate::common;
use common::{acroboter, read_json, read_png, repo_path, temp_dir, RECTANGLE_PATH};

/// The paper's rectangle, spatial model, k = 6.
fn spatial_rectangle() -> Plan {
    common::rectangle_plan_default_rate(Model::Spatial, 6)
}

fn srgb_byte(linear: f32) -> u8 {
    let c = if linear <= 0.0031308 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    };
    (c * 255.0).round() as u8
}

fn pixel(rgba: &[u8], w: u32, x: u32, y: u32) -> [u8; 3] {
    let i = ((y * w + x) * 4) as usize;
    [rgba[i], rgba[i + 1], rgba[i + 2]]
}

/// The background colour as the frame's sRGB bytes.
fn background_srgb() -> [u8; 3] {
    [0, 1, 2].map(|k| srgb_byte(palette::BACKGROUND[k]))
}

/// Whether `px`'s colour channels are each within 1 of the background's.
fn near_background(px: &[u8]) -> bool {
    let bg = background_srgb();
    (0..3).all(|k| (px[k] as i32 - bg[k] as i32).abs() <= 1)
}

#[test]
fn the_su_is_where_the_camera_projects_it_and_the_background_elsewhere() {
    let scene = Scene::prototype();
    let p = spatial_rectangle();
    let (w, h) = (320, 180);
    let mut gpu = Headless::new(w, h).expect("a GPU adapter (lavapipe in CI)");
    for preset in [
        CameraPreset::Iso,
        CameraPreset::Top,
        CameraPreset::Front,
        CameraPreset::Side,
    ] {
        let ds = DrawScene::build(&scene, &p, 3.0, None, &[]);
        let cam = Camera::framing(preset, &ds, w as f32 / h as f32);
        let rgba = gpu.render_rgba(&ds, &cam).unwrap();
        // Project points of the plate's upper face: its centre and eight at
        // 0.12 m from it (from above, the winch hangs over the centre).
        let centre = glam::Vec3::from(ds.su_centre_m) + glam::Vec3::Z * 0.019;
        let mut seen = 0;
        let mut looked = Vec::new();
        for k in 0..9 {
            let a = k as f32 * std::f32::consts::FRAC_PI_4;
            let r = if k == 8 { 0.0 } else { 0.12 };
            let c = centre + glam::Vec3::new(a.cos(), a.sin(), 0.0) * r;
            let clip = cam.clip_from_world(w as f32 / h as f32) * c.extend(1.0);
            let ndc = clip.truncate() / clip.w;
            let (x, y) = (
                ((ndc.x + 1.0) * 0.5 * w as f32) as u32,
                ((1.0 - ndc.y) * 0.5 * h as f32) as u32,
            );
            assert!(
                x < w && y < h,
                "{preset:?}: SU projects off the image at ({x}, {y})"
            );
            // The plate's blue around the point (a cable may cross the exact pixel).
            let blue = (0..3)
                .flat_map(|dy| {
                    (0..3)
                        .map(move |dx| (x + dx).saturating_sub(1).min(w - 1))
                        .map(move |xx| (xx, (y + dy).saturating_sub(1).min(h - 1)))
                })
                .map(|(xx, yy)| pixel(&rgba, w, xx, yy))
                .filter(|p| p[2] as i32 > p[0] as i32 + 60 && p[2] as i32 > p[1] as i32 + 30)
                .count();
            if blue >= 3 {
                seen += 1;
            }
            looked.push(((x, y), pixel(&rgba, w, x, y)));
        }
        assert!(
            seen >= 5,
            "{preset:?}: the SU's blue is at only {seen} of 9 points of its plate: {looked:?}"
        );
        // A pixel far from every object: the top-left corner in the iso view shows the background.
        if preset == CameraPreset::Iso {
            let corner = pixel(&rgba, w, 2, 2);
            assert!(
                near_background(&corner),
                "background {corner:?}, expected {:?}",
                background_srgb()
            );
        }
    }
}

#[test]
fn two_renders_of_the_same_scene_are_identical() {
    let scene = Scene::prototype();
    let p = spatial_rectangle();
    let ds = DrawScene::build(&scene, &p, 4.5, None, &[]);
    let cam = Camera::framing(CameraPreset::Iso, &ds, 16.0 / 9.0);
    let mut gpu = Headless::new(256, 144).unwrap();
    let a = gpu.render_rgba(&ds, &cam).unwrap();
    let b = gpu.render_rgba(&ds, &cam).unwrap();
    let mut gpu2 = Headless::new(256, 144).unwrap();
    let c = gpu2.render_rgba(&ds, &cam).unwrap();
    assert!(a == b && a == c, "frames differ");
    // and a different instant is a different picture
    let later = DrawScene::build(&scene, &p, 6.5, None, &[]);
    assert_ne!(
        gpu.render_rgba(
            &later,
            &Camera::framing(CameraPreset::Iso, &later, 16.0 / 9.0)
        )
        .unwrap(),
        a
    );
}

/// Golden images: per channel, the mean absolute difference must stay under 1.0
/// (of 255) and at most 0.5% of the pixels may differ by more than 32. Set
/// `ACROBOTER_BLESS=1` to rewrite the goldens.
#[test]
fn frames_match_the_golden_images() {
    let scene = Scene::prototype();
    let p = spatial_rectangle();
    let (w, h) = (320, 180);
    let mut gpu = Headless::new(w, h).unwrap();
    let golden_dir = repo_path("tests/golden");
    let fail_dir = repo_path("target/golden-failures");
    for (name, preset, t) in [
        ("rectangle_iso_t3", CameraPreset::Iso, 3.0),
        ("rectangle_top_t5", CameraPreset::Top, 5.0),
    ] {
        let ds = DrawScene::build(&scene, &p, t, None, &[]);
        let rgba = gpu
            .render_rgba(&ds, &Camera::framing(preset, &ds, w as f32 / h as f32))
            .unwrap();
        let golden = golden_dir.join(format!("{name}.png"));
        if std::env::var_os("ACROBOTER_BLESS").is_some() || !golden.exists() {
            acroboter::render::encode_png(&rgba, w, h, std::fs::File::create(&golden).unwrap())
                .unwrap();
            assert!(
                std::env::var_os("ACROBOTER_BLESS").is_some(),
                "{name}: no golden image yet; wrote {}",
                golden.display()
            );
            continue;
        }
        let (gw, gh, g) = read_png(&golden);
        assert_eq!((gw, gh), (w, h), "{name}: golden size");
        let diffs: Vec<u8> = rgba.iter().zip(&g).map(|(a, b)| a.abs_diff(*b)).collect();
        let mean = diffs.iter().map(|&d| d as f64).sum::<f64>() / diffs.len() as f64;
        let big = diffs
            .chunks(4)
            .filter(|px| px.iter().any(|&d| d > 32))
            .count() as f64
            / (w * h) as f64;
        if mean >= 1.0 || big > 0.005 {
            std::fs::create_dir_all(&fail_dir).unwrap();
            let actual = fail_dir.join(format!("{name}.actual.png"));
            let diff_path = fail_dir.join(format!("{name}.diff.png"));
            acroboter::render::encode_png(&rgba, w, h, std::fs::File::create(&actual).unwrap())
                .unwrap();
            let diff_img: Vec<u8> = diffs
                .chunks(4)
                .flat_map(|px| {
                    let m = px[..3].iter().copied().max().unwrap().saturating_mul(4);
                    [m, m, m, 255]
                })
                .collect();
            acroboter::render::encode_png(
                &diff_img,
                w,
                h,
                std::fs::File::create(&diff_path).unwrap(),
            )
            .unwrap();
            panic!(
                "{name}: mean difference {mean:.3}, {:.3}% of pixels off by > 32; wrote {} and {}",
                big * 100.0,
                actual.display(),
                diff_path.display()
            );
        }
    }
}

#[test]
fn render_command_writes_frames_and_a_report() {
    let dir = temp_dir();
    acroboter([
        "render",
        "--path",
        RECTANGLE_PATH,
        "--smoothness",
        "6",
        "--plant",
        "single",
    ])
    .args([
        "--plan-model",
        "single",
        "--size",
        "160x90",
        "--fps",
        "10",
        "--frames",
        "4",
        "--camera",
        "top",
        "--out",
    ])
    .arg(dir.path())
    .runtime_dir_in(dir.path())
    .run()
    .ok();
    for f in 0..4 {
        let (w, h, _) = read_png(&dir.path().join(format!("frame_{f:05}.png")));
        assert_eq!((w, h), (160, 90));
    }
    assert!(!dir.path().join("frame_00004.png").exists());
    let info = read_json(&dir.path().join("render.json"));
    assert_eq!(info["frames"], 4);
    assert_eq!(info["width"], 160);
    assert!(info["adapter"]["name"].as_str().unwrap().len() > 1);
    assert!(info["frames_per_second"].as_f64().unwrap() > 0.0);
    // bad input: one line
    let bad = acroboter(["render", "--path", RECTANGLE_PATH, "--size", "abc", "--out"])
        .arg(dir.path())
        .run()
        .fails_with(1);
    assert!(bad.stderr.contains("--size abc"));
}

#[test]
fn no_adapter_is_a_clear_error_not_a_panic() {
    let dir = temp_dir();
    let err = acroboter(["render", "--path", RECTANGLE_PATH, "--frames", "1", "--out"])
        .arg(dir.path())
        .env("WGPU_BACKEND", "vulkan")
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .runtime_dir_in(dir.path())
        .run()
        .fails_with(1)
        .stderr;
    assert!(
        err.contains("no GPU adapter") && err.contains("apt-get install -y mesa-vulkan-drivers"),
        "{err}"
    );
}

#[test]
fn video_without_ffmpeg_says_how_to_get_it() {
    let dir = temp_dir();
    let err = acroboter([
        "render",
        "--path",
        RECTANGLE_PATH,
        "--size",
        "64x36",
        "--frames",
        "2",
        "--video",
    ])
    .arg(dir.path().join("v.mp4"))
    .arg("--out")
    .arg(dir.path())
    .env("PATH", "")
    .runtime_dir_in(dir.path())
    .run()
    .fails_with(1)
    .stderr;
    assert!(
        err.contains("ffmpeg is not on the PATH") && err.contains("apt-get install -y ffmpeg"),
        "{err}"
    );
    // asked before any frame is drawn: nothing is written
    assert!(!dir.path().join("frame_00000.png").exists());
    assert!(!dir.path().join("render.json").exists());
}

/// The plate is drawn at the simulated attitude, and its cables end on its posts.
#[test]
fn the_drawn_plate_follows_the_simulated_attitude() {
    use acroboter::plant::{simulate, Disturbance, PlantKind, SimOptions};
    let scene = Scene::prototype();
    let p = spatial_rectangle();
    let mut so = SimOptions::new(&scene, PlantKind::Rapier);
    so.disturbances
        .push(Disturbance::parse("t=3.0,dur=0.2,fx=6,fy=-3").unwrap());
    let run = simulate(&scene, &p, &so).unwrap();
    let s = run.samples.iter().find(|s| s.t_s >= 3.3).unwrap();
    let q = glam::Quat::from_xyzw(
        s.su_attitude_xyzw[0] as f32,
        s.su_attitude_xyzw[1] as f32,
        s.su_attitude_xyzw[2] as f32,
        s.su_attitude_xyzw[3] as f32,
    );
    assert!(
        q.angle_between(glam::Quat::IDENTITY) > 1e-4,
        "the push tilts or turns the plate"
    );
    let ds = DrawScene::build(&scene, &p, s.t_s, Some(s), &[]);
    let plate = ds
        .meshes
        .iter()
        .find(|m| m.color == palette::SU)
        .expect("the plate");
    let (_, rot, pos) = plate.world_from_local.to_scale_rotation_translation();
    assert!(
        rot.dot(q).abs() > 1.0 - 1e-6,
        "plate drawn at {rot:?}, simulated {q:?}"
    );
    assert!((pos - glam::Vec3::from(ds.su_centre_m)).length() < 1e-6);
}

#[test]
fn the_gizmo_is_drawn_in_front_of_the_plate_it_sits_in() {
    use acroboter::draw::GizmoLook;
    let scene = Scene::prototype();
    let p = spatial_rectangle();
    let (w, h) = (320, 180);
    let mut gpu = Headless::new(w, h).unwrap();
    let mut ds = DrawScene::build(&scene, &p, 0.0, None, &[]);
    // The gizmo at the SU's centre, inside the plate, as at start.
    let su = ds.su_centre_m.map(f64::from);
    ds.add_target_gizmo(su, scene.floor_z_m(), GizmoLook::Idle);
    for preset in [CameraPreset::Iso, CameraPreset::Front] {
        let cam = Camera::framing(preset, &ds, w as f32 / h as f32);
        let rgba = gpu.render_rgba(&ds, &cam).unwrap();
        let clip =
            cam.clip_from_world(w as f32 / h as f32) * glam::Vec3::from(ds.su_centre_m).extend(1.0);
        let ndc = clip.truncate() / clip.w;
        let (x, y) = (
            ((ndc.x + 1.0) * 0.5 * w as f32) as u32,
            ((1.0 - ndc.y) * 0.5 * h as f32) as u32,
        );
        let green = pixel(&rgba, w, x, y);
        assert!(
            green[1] as i32 > green[0] as i32 + 60 && green[1] as i32 > green[2] as i32 + 60,
            "{preset:?}: the gizmo's green is not at the SU's centre ({x}, {y}): {green:?}"
        );
    }
}

/// `render` of the rectangle (smoothness 6) as a still at 3 s with `extra`,
/// into `name` in `dir` (its runtime folder there too): the still's path.
fn rectangle_still(dir: &std::path::Path, name: &str, extra: &[&str]) -> std::path::PathBuf {
    let out = dir.join(name);
    acroboter([
        "render",
        "--path",
        RECTANGLE_PATH,
        "--smoothness",
        "6",
        "--still",
        "3.0",
    ])
    .args(extra)
    .arg("--out")
    .arg(&out)
    .runtime_dir_in(dir)
    .run()
    .ok();
    out
}

/// The PNG's iTXt chunks, keyword and text.
fn png_text(path: &std::path::Path) -> Vec<(String, String)> {
    let file = std::fs::File::open(path).expect("the still");
    let reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("a PNG");
    reader
        .info()
        .utf8_text
        .iter()
        .map(|c| (c.keyword.clone(), c.get_text().expect("UTF-8 text")))
        .collect()
}

#[test]
fn a_still_at_4k_has_its_size_its_text_and_the_same_bytes_from_a_fixed_shot() {
    let dir = temp_dir();
    let still = |name: &str, extra: &[&str]| rectangle_still(dir.path(), name, extra);
    let big = still("big.png", &["--size", "3840x2160"]);
    let (w, h, rgba) = read_png(&big);
    assert_eq!((w, h), (3840, 2160));
    assert_eq!(rgba.len(), 3840 * 2160 * 4);
    let text = png_text(&big);
    let get = |k: &str| {
        text.iter()
            .find(|(key, _)| key == k)
            .map(|(_, v)| v.clone())
            .unwrap_or_default()
    };
    assert!(get("Title").contains("t = 3.000 s"), "{text:?}");
    assert!(
        get("Description").contains("ACROBOTER prototype")
            && get("Description").contains("camera iso"),
        "{text:?}"
    );
    assert!(get("Software").starts_with("acroboter "), "{text:?}");
    // A fixed shot: the same bytes run to run, and not the preset's picture.
    let shot = "eye=4.5,-2.5,0.5;target=1.8,1.5,-1.0;fov=40";
    let a = read_png(&still("a.png", &["--size", "320x180", "--camera", shot])).2;
    let b = read_png(&still("b.png", &["--size", "320x180", "--camera", shot])).2;
    let iso = read_png(&still("iso.png", &["--size", "320x180"])).2;
    assert!(a == b, "a fixed shot differs run to run");
    assert!(a != iso, "the fixed shot is the preset's picture");
    // A still never leaves a folder's worth of frames.
    assert!(!dir.path().join("frame_00000.png").exists());
}

#[test]
fn a_transparent_frame_has_alpha_0_where_nothing_is_drawn_and_255_on_the_robot() {
    let scene = Scene::prototype();
    let p = spatial_rectangle();
    let (w, h) = (320, 180);
    let mut gpu = Headless::new(w, h).unwrap();
    let mut ds = DrawScene::build(&scene, &p, 3.0, None, &[]);
    let cam = Camera::framing(CameraPreset::Iso, &ds, w as f32 / h as f32);
    let opaque = gpu.render_rgba(&ds, &cam).unwrap();
    assert!(
        opaque.chunks(4).all(|px| px[3] == 255),
        "an opaque frame has alpha < 255"
    );
    ds.background[3] = 0.0;
    let clear = gpu.render_rgba(&ds, &cam).unwrap();
    let zero = clear.chunks(4).filter(|px| px[3] == 0).count();
    assert!(
        zero > (w * h / 50) as usize,
        "only {zero} pixels are transparent"
    );
    // The plate's centre: opaque, and the same colour as in the opaque frame.
    let c = glam::Vec3::from(ds.su_centre_m) + glam::Vec3::Z * 0.019;
    let clip = cam.clip_from_world(w as f32 / h as f32) * c.extend(1.0);
    let ndc = clip.truncate() / clip.w;
    let (x, y) = (
        ((ndc.x + 1.0) * 0.5 * w as f32) as u32,
        ((1.0 - ndc.y) * 0.5 * h as f32) as u32,
    );
    let i = ((y * w + x) * 4) as usize;
    assert_eq!(clear[i + 3], 255, "the robot is not opaque at ({x}, {y})");
    assert_eq!(clear[i..i + 3], opaque[i..i + 3]);
    // Where alpha is 0, nothing was drawn: the opaque frame has the background there.
    for (t, o) in clear.chunks(4).zip(opaque.chunks(4)) {
        if t[3] == 0 {
            assert!(near_background(o), "{o:?} behind a transparent pixel");
        }
    }
}

#[test]
fn frames_carry_a_title_a_legend_and_labels_drawn_the_same_every_run_and_hide_leaves_them_out() {
    let dir = temp_dir();
    let still = |name: &str, extra: &[&str]| {
        let args: Vec<&str> = ["--size", "1280x720"]
            .iter()
            .chain(extra)
            .copied()
            .collect();
        read_png(&rectangle_still(dir.path(), name, &args)).2
    };
    let with = still("with.png", &[]);
    let again = still("again.png", &[]);
    let bare = still("bare.png", &["--hide", "labels,legend,title,axes"]);
    assert!(with == again, "the text is not drawn the same run to run");
    let w = 1280;
    let count =
        |img: &[u8], (x0, y0, x1, y1): (u32, u32, u32, u32), f: &dyn Fn([u8; 3]) -> bool| {
            (y0..y1)
                .flat_map(|y| (x0..x1).map(move |x| (x, y)))
                .filter(|&(x, y)| f(pixel(img, w, x, y)))
                .count()
        };
    // The title's glyphs: dark pixels in the top-left corner.
    let dark = |p: [u8; 3]| (p[0] as u32 + p[1] as u32 + p[2] as u32) < 200;
    let title = (12, 12, 300, 32);
    assert!(count(&with, title, &dark) >= 40, "no title text");
    assert!(
        count(&bare, title, &dark) <= 5,
        "text where none was asked for"
    );
    // The legend's first swatch: the planned SU path's colour at the bottom left.
    let su_path = [
        srgb_byte(palette::SU_PATH[0]),
        srgb_byte(palette::SU_PATH[1]),
        srgb_byte(palette::SU_PATH[2]),
    ];
    let is_su_path = |p: [u8; 3]| (0..3).all(|k| (p[k] as i32 - su_path[k] as i32).abs() <= 2);
    let legend = (0, 720 - 120, 60, 720);
    assert!(count(&with, legend, &is_su_path) >= 20, "no legend swatch");
    assert_eq!(
        count(&bare, legend, &is_su_path),
        0,
        "a legend swatch with --hide legend"
    );
    // Labels: text boxes over the picture elsewhere too.
    let differ = with
        .chunks(4)
        .zip(bare.chunks(4))
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        differ > 2000,
        "only {differ} pixels differ with the overlays"
    );
}

/// The mean of a `(2r+1)²` patch's channels round (x, y), 0…255 sRGB.
fn patch_mean(rgba: &[u8], w: u32, h: u32, (x, y): (u32, u32), r: u32) -> f32 {
    let mut sum = 0.0;
    let mut n = 0.0;
    for yy in y.saturating_sub(r)..=(y + r).min(h - 1) {
        for xx in x.saturating_sub(r)..=(x + r).min(w - 1) {
            let p = pixel(rgba, w, xx, yy);
            sum += (p[0] as f32 + p[1] as f32 + p[2] as f32) / 3.0;
            n += 1.0;
        }
    }
    sum / n
}

/// Where `p` falls in `cam`'s image of `w`×`h`, pixels (None off the image).
fn project_px(cam: &Camera, w: u32, h: u32, p: glam::Vec3) -> Option<(u32, u32)> {
    let c = cam.clip_from_world(w as f32 / h as f32) * p.extend(1.0);
    let ndc = c.truncate() / c.w;
    let (x, y) = (
        (ndc.x + 1.0) * 0.5 * w as f32,
        (1.0 - ndc.y) * 0.5 * h as f32,
    );
    (c.w > 0.0 && x >= 0.0 && y >= 0.0 && x < w as f32 && y < h as f32)
        .then_some((x as u32, y as u32))
}

#[test]
fn the_su_casts_a_soft_shadow_on_the_floor_where_the_light_puts_it_and_the_undersides_are_lit() {
    let scene = Scene::prototype();
    let p = spatial_rectangle();
    let (w, h) = (640, 480);
    let mut gpu = Headless::new(w, h).expect("a GPU adapter (lavapipe in CI)");
    let l = glam::Vec3::from(acroboter::render::KEY_LIGHT_DIR).normalize();
    let floor_z = scene.room_bounds_m().0[2] as f32;
    let no_shadows = acroboter::draw::Layers {
        shadows: false,
        ..Default::default()
    };
    for t in [0.0, 3.0, 6.0] {
        let lit = DrawScene::build(&scene, &p, t, None, &[]);
        let unlit = DrawScene::build_with(&no_shadows, &scene, &p, t, None, &[], None);
        let su = glam::Vec3::from(lit.su_centre_m);
        // Where the light puts the SU's centre on the floor, and a point
        // beside it: as far again sideways, across the light.
        let under = su - l * ((su.z - floor_z) / l.z);
        let across = glam::Vec3::new(-l.y, l.x, 0.0).normalize();
        let beside = under + across * 0.5;
        // Looking straight down from 1 m above the shadow (below the SU).
        let cam = Camera::look_from(
            [under.x, under.y + 1e-3, floor_z + 1.0],
            [under.x, under.y, floor_z],
            60.0,
        );
        let with = gpu.render_rgba(&lit, &cam).unwrap();
        let without = gpu.render_rgba(&unlit, &cam).unwrap();
        let at_under = project_px(&cam, w, h, under).expect("the shadow's point in view");
        let at_beside = project_px(&cam, w, h, beside).expect("the point beside in view");
        let floor_lit = patch_mean(&without, w, h, at_under, 2);
        let floor_shadowed = patch_mean(&with, w, h, at_under, 2);
        let beside_with = patch_mean(&with, w, h, at_beside, 2);
        let beside_without = patch_mean(&without, w, h, at_beside, 2);
        assert!(
            floor_shadowed < 0.8 * floor_lit,
            "t={t}: the floor where the SU's shadow falls is {floor_shadowed:.0} with shadows and {floor_lit:.0} without"
        );
        assert!(
            floor_shadowed < 0.8 * beside_with,
            "t={t}: the floor in the SU's shadow ({floor_shadowed:.0}) is not darker than beside it ({beside_with:.0})"
        );
        assert!(
            (beside_with - beside_without).abs() < 2.0,
            "t={t}: beside the shadow the floor changed with shadows: {beside_with:.0} against {beside_without:.0}"
        );
        // Soft edges: between the shadow and the lit floor there are grey
        // levels between the two (not a hard step), scanned every 2.5 mm
        // (a pixel here is about 2.4 mm of floor).
        let steps = 200;
        let levels: Vec<f32> = (0..=steps)
            .filter_map(|k| {
                let q = under + across * (0.5 * k as f32 / steps as f32);
                project_px(&cam, w, h, q).map(|px| patch_mean(&with, w, h, px, 0))
            })
            .collect();
        let (dark, bright) = (floor_shadowed, beside_with);
        let between = levels
            .iter()
            .filter(|v| {
                **v > dark + 0.15 * (bright - dark) && **v < bright - 0.15 * (bright - dark)
            })
            .count();
        assert!(
            between >= 1,
            "t={t}: no penumbra between the shadow and the lit floor: {levels:?}"
        );
    }
    // Undersides: from below, the plate's bottom is lit by the hemisphere
    // (not black), and the same with or without shadows' maps.
    let ds = DrawScene::build(&scene, &p, 3.0, None, &[]);
    let su = glam::Vec3::from(ds.su_centre_m);
    let cam = Camera::look_from([su.x + 0.3, su.y - 0.6, su.z - 0.6], su.into(), 40.0);
    let rgba = gpu.render_rgba(&ds, &cam).unwrap();
    // Off the centre, where the drop line hangs.
    let bottom = project_px(&cam, w, h, su + glam::Vec3::new(0.07, -0.05, -0.02)).unwrap();
    let px = pixel(&rgba, w, bottom.0, bottom.1);
    assert!(
        px[2] > 60 && px[2] as i32 > px[0] as i32 + 20,
        "the plate's underside is {px:?}, too dark to read"
    );
}

/// The shadow map is kept while the casters and the light stay (the camera
/// orbiting a scene at rest, a layer that casts nothing switched) and drawn
/// again when they move: every frame is byte-identical to one from a fresh
/// renderer, whatever came before it.
#[test]
fn a_kept_shadow_map_gives_the_frame_a_fresh_one_gives() {
    let scene = Scene::prototype();
    let p = spatial_rectangle();
    let (w, h) = (320, 180);
    let at = |t: f64| DrawScene::build(&scene, &p, t, None, &[]);
    let a = at(3.0);
    let b = at(6.0);
    let mut a_no_paths = a.clone();
    a_no_paths.layers.paths = false;
    let mut a_flat = a.clone();
    a_flat.layers.shadows = false;
    let iso = Camera::framing(CameraPreset::Iso, &a, w as f32 / h as f32);
    let front = Camera::framing(CameraPreset::Front, &a, w as f32 / h as f32);
    // (scene, camera, whether the map must be drawn for it)
    let sequence: [(&DrawScene, &Camera, bool); 8] = [
        (&a, &iso, true),
        (&a, &front, false),        // orbit: the same casters, the same light
        (&a_no_paths, &iso, false), // paths cast nothing
        (&a_flat, &iso, false),     // no shadows: no pass, the map stays
        (&a, &front, false),        // back on: still the map of `a`
        (&b, &iso, true),           // the robot moved
        (&a, &iso, true),           // and back
        (&b, &front, true),
    ];
    let mut kept = Headless::new(w, h).expect("a GPU adapter (lavapipe in CI)");
    let mut passes = kept.renderer.shadow_passes();
    for (i, (ds, cam, draws)) in sequence.iter().enumerate() {
        let frame = kept.render_rgba(ds, cam).unwrap();
        let now = kept.renderer.shadow_passes();
        assert_eq!(
            now - passes,
            u64::from(*draws),
            "frame {i}: shadow passes drawn {} (expected {})",
            now - passes,
            u64::from(*draws)
        );
        passes = now;
        let mut fresh = Headless::new(w, h).unwrap();
        assert!(
            fresh.render_rgba(ds, cam).unwrap() == frame,
            "frame {i} differs from a fresh renderer's"
        );
    }
    // And a kept map does shadow: the frame with shadows differs from the flat one.
    assert_ne!(
        kept.render_rgba(&a, &iso).unwrap(),
        kept.render_rgba(&a_flat, &iso).unwrap()
    );
}
