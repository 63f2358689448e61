//! The scene's numeric fields by the dotted paths overrides take
//! (`su.mass_kg`, array entries by index: `room.min_xy_m.0`).
//!
//! How it works: the scene goes to a JSON tree and a walk collects every
//! number with its path, in the order the fields are declared.

use super::{Scene, PROTOTYPE_RON};

impl Scene {
    /// Every numeric leaf of the prototype scene by its dotted path (for `--set`).
    pub fn field_names() -> Vec<String> {
        let scene: Scene = ron::from_str(PROTOTYPE_RON).expect("embedded scene parses");
        scene.numeric_fields().into_iter().map(|(k, _)| k).collect()
    }

    /// Every numeric leaf of this scene, by the dotted path `--set` takes (array
    /// entries by index: `room.min_xy_m.0`), with its value.
    pub fn numeric_fields(&self) -> Vec<(String, serde_json::Value)> {
        let mut out = Vec::new();
        walk(
            "",
            &serde_json::to_value(self).expect("a scene always serialises"),
            &mut out,
        );
        out
    }
}

/// Collect the numbers under `v`, whose path is `prefix`.
fn walk(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, serde_json::Value)>) {
    let join = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match v {
        serde_json::Value::Object(map) => {
            for (k, v) in map {
                walk(&join(k), v, out);
            }
        }
        serde_json::Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                walk(&join(&i.to_string()), v, out);
            }
        }
        serde_json::Value::Number(_) => out.push((prefix.to_string(), v.clone())),
        _ => {}
    }
}
