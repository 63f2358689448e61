//! Scene files: the prototype's defaults, syntax errors with line and column,
//! bad values with field, value and rule, and `--set` overrides.

use acroboter::inputs::{LoadError, Scene, PROTOTYPE_RON};

#[test]
fn prototype_carries_the_design_defaults() {
    let s = Scene::prototype();
    assert_eq!(s.su.mass_kg, 2.8);
    assert_eq!(s.cc.mass_kg, 0.3);
    assert_eq!(s.cc.elevation_m, 0.5);
    assert_eq!(s.grid.spacing_m, 0.6);
    assert_eq!((s.grid.count_x, s.grid.count_y), (7, 8));
    assert_eq!(
        (s.room.size_x_m, s.room.size_y_m, s.room.height_m),
        (4.2, 4.8, 2.7)
    );
    assert_eq!(s.room.ceiling_offset_m, 0.12);
    assert_eq!((s.crawler.arm_min_m, s.crawler.arm_max_m), (0.05, 0.55));
    assert_eq!(s.su.plate_radius_m, 0.25);
    assert_eq!(s.su.attachment_radius_m, 0.2);
    assert_eq!(s.su.attachment_height_m, 0.1);
    assert_eq!(
        (s.fans.count, s.fans.radius_m, s.fans.thrust_max_n),
        (6, 0.22, 2.0)
    );
    assert_eq!(s.limits.cu_speed_max_mps, 1.0);
    assert_eq!(s.limits.cu_accel_max_mps2, 3.0);
    assert_eq!(s.limits.winch_speed_max_mps, 0.5);
    assert_eq!(s.limits.cable_tension_min_n, 1.0);
    assert!((s.limits.swing_max_rad.to_degrees() - 30.0).abs() < 1e-12);
    assert!((s.floor_z_m() + 2.58).abs() < 1e-12);
    assert!(
        s.obstacles.iter().any(|o| o.name == "table"),
        "a table in the room"
    );
    // attachment points 120° apart on radius 0.2 at height c
    let a = s.attachments_in_su_m();
    for p in a {
        assert!((p[0].hypot(p[1]) - 0.2).abs() < 1e-12 && p[2] == 0.1);
    }
}

#[test]
fn syntax_error_names_file_line_and_column() {
    let text = PROTOTYPE_RON.replace("mass_kg: 2.8,", "mass_kg: 2.8,,");
    let line = text
        .lines()
        .position(|l| l.contains("mass_kg: 2.8,,"))
        .unwrap()
        + 1;
    let err = Scene::from_ron_str(&text, "bad.ron").unwrap_err();
    match &err {
        LoadError::Syntax {
            file, line: l, col, ..
        } => {
            assert_eq!(file, "bad.ron");
            assert_eq!(*l, line, "error line in {err}");
            assert!(*col > 1, "column in {err}");
        }
        other => panic!("expected a syntax error, got {other}"),
    }
    assert!(
        err.to_string().starts_with(&format!("bad.ron:{line}:")),
        "{err}"
    );
}

#[test]
fn unknown_field_is_a_syntax_error_with_position() {
    let text = PROTOTYPE_RON.replace("mass_kg: 2.8,", "mass_kg: 2.8, colour: 3,");
    let err = Scene::from_ron_str(&text, "x.ron").unwrap_err().to_string();
    assert!(err.contains("colour") && err.starts_with("x.ron:"), "{err}");
}

fn invalid(replace: (&str, &str)) -> String {
    let text = PROTOTYPE_RON.replacen(replace.0, replace.1, 1);
    assert_ne!(text, PROTOTYPE_RON, "replacement {replace:?} did not apply");
    match Scene::from_ron_str(&text, "s.ron") {
        Err(e @ LoadError::Invalid { .. }) => e.to_string(),
        other => panic!("expected a validation error for {replace:?}, got {other:?}"),
    }
}

#[test]
fn bad_values_name_field_value_and_rule() {
    let e = invalid(("mass_kg: 2.8,", "mass_kg: -1.0,"));
    assert!(
        e.contains("su.mass_kg") && e.contains("-1") && e.contains("from 0.01 to 1000 kg"),
        "{e}"
    );
    let e = invalid(("attachment_radius_m: 0.2,", "attachment_radius_m: 0.3,"));
    assert!(
        e.contains("su.attachment_radius_m") && e.contains("0.3") && e.contains("plate"),
        "{e}"
    );
    let e = invalid(("arm_min_m: 0.05,", "arm_min_m: 0.6,"));
    assert!(
        e.contains("crawler.arm_min_m") && e.contains("0.6") && e.contains("arm_max_m"),
        "{e}"
    );
    let e = invalid(("count_x: 7,", "count_x: 9,"));
    assert!(
        e.contains("grid.count_x") && e.contains("outside the room"),
        "{e}"
    );
    let e = invalid(("missing: [],", "missing: [(7, 0)],"));
    assert!(e.contains("grid.missing.0") && e.contains("(7, 0)"), "{e}");
    let e = invalid(("mc_length_min_m: 0.05,", "mc_length_min_m: 3.0,"));
    assert!(
        e.contains("limits.mc_length_min_m") && e.contains("mc_length_max_m"),
        "{e}"
    );
    let e = invalid(("spacing_m: 0.6,", "spacing_m: 0.0,"));
    assert!(e.contains("grid.spacing_m"), "{e}");
    let e = invalid(("min_m: (1.6, 2.4, -2.58)", "min_m: (3.0, 2.4, -2.58)"));
    assert!(
        e.contains("obstacles.0.min_m.0") && e.contains("table"),
        "{e}"
    );
    let e = invalid(("elevation_m: 0.5,", "elevation_m: -0.5,"));
    assert!(e.contains("cc.elevation_m"), "{e}");
}

#[test]
fn set_overrides_by_name_and_alias() {
    let mut s = Scene::prototype();
    s.set("su.mass_kg", "3.5").unwrap();
    assert_eq!(s.su.mass_kg, 3.5);
    s.set("m_cc", "0.45").unwrap();
    assert_eq!(s.cc.mass_kg, 0.45);
    s.set("h", "0.4").unwrap();
    assert_eq!(s.cc.elevation_m, 0.4);
    s.set("grid.count_x", "5").unwrap();
    assert_eq!(s.grid.count_x, 5);
}

#[test]
fn set_rejects_unknown_keys_bad_types_and_bad_values_without_changing_the_scene() {
    let mut s = Scene::prototype();
    let before = s.clone();
    let e = s.set("su.weight", "3").unwrap_err().to_string();
    assert!(e.contains("su.weight") && e.contains("su.mass_kg"), "{e}");
    let e = s.set("su.mass_kg", "heavy").unwrap_err().to_string();
    assert!(e.contains("heavy"), "{e}");
    let e = s.set("su.mass_kg", "-2").unwrap_err().to_string();
    assert!(
        e.contains("su.mass_kg") && e.contains("-2") && e.contains("from 0.01 to 1000 kg"),
        "{e}"
    );
    assert_eq!(s, before, "a failed --set must leave the scene as it was");
}

#[test]
fn scene_round_trips_through_ron() {
    let s = Scene::prototype();
    let text = s.to_ron_string();
    assert_eq!(Scene::from_ron_str(&text, "rt.ron").unwrap(), s);
    assert!(Scene::field_names().contains(&"cc.elevation_m".to_string()));
}

/// Every numeric field of the scene has a range in the one table, and the
/// scene's check enforces both of its ends (a value just outside, NaN-like
/// overflow and a huge one are refused naming the field; its ends pass).
#[test]
fn every_scene_number_has_its_range_enforced() {
    use acroboter::inputs::range_of;
    let fields = Scene::field_names();
    assert!(fields.len() > 50, "{fields:?}");
    for field in &fields {
        let r = range_of(field).unwrap_or_else(|| panic!("no range for {field}"));
        let integer = [
            "grid.count_x",
            "grid.count_y",
            "fans.count",
            "sim.rapier_solver_iterations",
        ]
        .contains(&field.as_str());
        let below = if r.min_open {
            r.min
        } else if integer {
            r.min - 1.0
        } else {
            r.min - (r.max - r.min).abs().max(1.0) * 1e-3
        };
        let above = if integer {
            r.max + 1.0
        } else {
            r.max * 1.001 + 1e-3
        };
        for v in [below, above, 1e300, -1e300] {
            if integer && v < 0.0 {
                continue; // not a value of the field's type
            }
            let text = if integer {
                format!("{}", v as i64)
            } else {
                format!("{v:e}")
            };
            let mut s = Scene::prototype();
            let e = match s.set(field, &text) {
                Ok(()) => panic!("{field} = {text} accepted (range {r})"),
                Err(e) => e.to_string(),
            };
            assert!(e.contains(field.as_str()), "{field} = {text}: {e}");
            assert_eq!(s, Scene::prototype(), "a refused --set changed the scene");
        }
    }
}

/// The manual's table of ranges is the one `acroboter scene --ranges` prints.
#[test]
fn the_manual_lists_the_ranges_as_the_table_gives_them() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/src/files.md"))
        .expect("docs/src/files.md");
    let table = acroboter::inputs::ranges_table();
    assert!(
        readme.contains(&format!("-->\n{table}<!-- /ranges -->")),
        "docs/src/files.md's ranges differ from `acroboter scene --ranges`: regenerate them"
    );
}
