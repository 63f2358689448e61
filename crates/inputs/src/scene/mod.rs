//! The scene file: the room, the anchor grid, the robot's geometry and masses, its limits.
//!
//! Scenes are RON files (`assets/scenes/prototype.ron` is the default and is
//! embedded in the binary). Every field is in SI units and its name says which.
//! [`Scene::from_ron_str`] parses and then validates: a syntax or type error
//! names the file, line and column and the field being read; a value that makes
//! no physical sense names the place of its value in the file, the field by
//! its dotted path (the same path `--set` takes), the value and the rule it
//! breaks.
//!
//! How it works: `types` holds the data and the geometry derived from it,
//! `validate` one check per section, `overrides` the `key=value` overrides
//! ([`Scene::set`]) and `fields` the list of numeric fields they reach. Field
//! paths are dotted here (`obstacles.0.min_m.1`); the RON loader's
//! `Locator` spells entries in brackets
//! (`obstacles[0].min_m[1]`), and [`locator_path`] / [`dotted_path`] convert.
//!
//! Frames (DESIGN.md): world z up, `z = 0` is the winch exit of the main cable,
//! the ceiling (anchor plane) is at `z = +room.ceiling_offset_m`, the floor at
//! `z = −(room.height_m − room.ceiling_offset_m)`. Anchor `(i, j)` is at
//! `(i·d, j·d, ceiling_offset_m)`.

mod fields;
mod overrides;
mod types;
mod validate;

pub use overrides::SET_ALIASES;
pub use types::{
    CableConnector, Crawler, Fans, Grid, Limits, Obstacle, PlannerDefaults, Room, Scene,
    SimDefaults, SwingingUnit, DEFAULT_OUTCOME_MAX_ERR_M, DEFAULT_OUTCOME_RESIDUAL_SWING_M,
};

use super::loader::{parse, read_text, FileKind, LoadError, Origin};
use super::rules::Bad;

/// The default scene, embedded so the tool runs with no files at hand.
pub const PROTOTYPE_RON: &str = include_str!("../../../../assets/scenes/prototype.ron");

/// The broken rule `b` of a scene, its value given at `origin`.
fn invalid(origin: Origin, b: Bad) -> LoadError {
    LoadError::invalid(FileKind::Scene, origin, b)
}

impl Scene {
    /// The embedded prototype scene.
    pub fn prototype() -> Scene {
        Scene::from_ron_str(PROTOTYPE_RON, "<embedded prototype.ron>")
            .expect("the embedded prototype scene is valid (tested)")
    }

    /// Parse and validate; `file` names the source in errors.
    pub fn from_ron_str(text: &str, file: &str) -> Result<Scene, LoadError> {
        let scene: Scene = parse(text, "Scene").map_err(|mut e| {
            e.field = dotted_path(&e.field);
            e.in_file(file)
        })?;
        scene.check().map_err(|b| {
            let origin = Origin::place(file, text, &locator_path(&b.field));
            invalid(origin, b)
        })?;
        Ok(scene)
    }

    /// Read, parse and validate a scene file.
    pub fn load(path: &std::path::Path) -> Result<Scene, LoadError> {
        let (file, text) = read_text(path)?;
        Scene::from_ron_str(&text, &file)
    }

    /// The scene as RON text.
    pub fn to_ron_string(&self) -> String {
        ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::default())
            .expect("a scene always serialises")
    }

    /// Check every value for physical sense. `file` names the source in errors.
    pub fn validate(&self, file: &str) -> Result<(), LoadError> {
        self.check()
            .map_err(|b| invalid(Origin::File(file.to_string()), b))
    }
}

/// A float for messages: shortest round-trip form.
pub(crate) fn fmt_f(v: f64) -> String {
    super::bad::fmt_num(v)
}

/// A dotted scene path in the locator's spelling: `obstacles.0.min_m.1` →
/// `obstacles[0].min_m[1]`.
fn locator_path(dotted: &str) -> String {
    let mut out = String::new();
    for part in dotted.split('.') {
        if !part.is_empty() && part.bytes().all(|c| c.is_ascii_digit()) {
            out.push_str(&format!("[{part}]"));
        } else {
            if !out.is_empty() {
                out.push('.');
            }
            out.push_str(part);
        }
    }
    out
}

/// The locator's path dotted, as `--set` and the scene's messages spell it:
/// `obstacles[0].min_m` → `obstacles.0.min_m`.
fn dotted_path(path: &str) -> String {
    path.replace('[', ".").replace(']', "")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_convert_both_ways() {
        for (dotted, located) in [
            ("su.mass_kg", "su.mass_kg"),
            ("obstacles.0.min_m.1", "obstacles[0].min_m[1]"),
            ("grid.missing.3", "grid.missing[3]"),
            ("gravity_mps2", "gravity_mps2"),
        ] {
            assert_eq!(locator_path(dotted), located);
            assert_eq!(dotted_path(located), dotted);
        }
    }

    #[test]
    fn a_bad_value_names_its_place_in_the_file() {
        let text = PROTOTYPE_RON.replacen("mass_kg: 2.8,", "mass_kg: -1.0,", 1);
        let at = text.find("mass_kg: -1.0").expect("replaced") + "mass_kg: ".len();
        let line = text[..at].matches('\n').count() + 1;
        let col = at - text[..at].rfind('\n').map_or(0, |k| k + 1) + 1;
        let e = Scene::from_ron_str(&text, "s.ron").expect_err("invalid");
        assert_eq!(
            e.to_string(),
            format!(
                "s.ron:{line}:{col}: scene field `su.mass_kg` = -1: must be a finite number from 0.01 to 1000 kg (a load the cables and fans can carry)"
            )
        );
    }
}
