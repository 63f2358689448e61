//! Overrides: one scene field set by `key=value` (what the command line's
//! `--set` takes).
//!
//! How it works: the scene goes to a JSON tree, the key (a dotted path, array
//! entries by index, or an alias) walks to a leaf, the value (a number,
//! `true`/`false`, or a RON/JSON literal) replaces it when it is of the same
//! JSON type, and the tree comes back as a scene that must validate. The scene
//! changes only when all of that succeeds.

use super::{invalid, LoadError, Scene};
use crate::Origin;

/// Short names that `--set` accepts besides the dotted field paths.
pub const SET_ALIASES: &[(&str, &str)] = &[
    ("m_su", "su.mass_kg"),
    ("m_cc", "cc.mass_kg"),
    ("h", "cc.elevation_m"),
    ("c", "su.attachment_height_m"),
    ("g", "gravity_mps2"),
    ("d", "grid.spacing_m"),
];

impl Scene {
    /// Override one field by its dotted path (or an alias in [`SET_ALIASES`]);
    /// the value is a number, `true`/`false`, or a RON/JSON literal. Validates
    /// after; on any error the scene is left as it was.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), LoadError> {
        let path = SET_ALIASES
            .iter()
            .find(|(a, _)| *a == key)
            .map(|(_, p)| *p)
            .unwrap_or(key);
        let err = |message: String| LoadError::Override {
            origin: Origin::Set(key.to_string()),
            message,
        };
        let mut tree = serde_json::to_value(&*self).expect("a scene always serialises");
        let node = leaf(&mut tree, path).ok_or_else(|| err(unknown_field(path)))?;
        let new_value: serde_json::Value = serde_json::from_str(value)
            .or_else(|_| ron::from_str::<serde_json::Value>(value))
            .unwrap_or_else(|_| serde_json::Value::String(value.to_string()));
        if std::mem::discriminant(node) != std::mem::discriminant(&new_value) {
            return Err(err(format!(
                "`{value}` is not of the field's type (the field holds {node})"
            )));
        }
        *node = new_value;
        let scene: Scene =
            serde_json::from_value(tree).map_err(|e| err(format!("`{value}`: {e}")))?;
        scene
            .check()
            .map_err(|b| invalid(Origin::Set(format!("{key}={value}")), b))?;
        *self = scene;
        Ok(())
    }
}

/// The node at dotted `path` in `tree` (array entries by index).
fn leaf<'v>(tree: &'v mut serde_json::Value, path: &str) -> Option<&'v mut serde_json::Value> {
    let mut node = tree;
    for part in path.split('.') {
        node = match node {
            serde_json::Value::Object(map) => map.get_mut(part),
            serde_json::Value::Array(items) => {
                part.parse::<usize>().ok().and_then(|i| items.get_mut(i))
            }
            _ => None,
        }?;
    }
    Some(node)
}

/// What an unknown key gets: the nearest fields and aliases, and where the
/// whole list is.
fn unknown_field(path: &str) -> String {
    let fields = Scene::field_names();
    let known = fields
        .iter()
        .map(String::as_str)
        .chain(SET_ALIASES.iter().map(|(a, _)| *a));
    let mut near = crate::words::nearest_names(path, known);
    if near.is_empty() {
        // Nothing spelt alike: the fields of the same part (`su.` for `su.weight`).
        let group = path.split('.').next().unwrap_or_default();
        near = fields
            .iter()
            .map(String::as_str)
            .filter(|f| f.split('.').next() == Some(group))
            .take(8)
            .collect();
    }
    let near = crate::words::did_you_mean(&near);
    format!(
        "no scene field `{path}` ({}`acroboter scene --ranges` lists every field)",
        near.map(|n| format!("{n} ")).unwrap_or_default()
    )
}

#[cfg(test)]
mod tests {
    use crate::Scene;

    #[test]
    fn an_unknown_key_names_the_nearest_fields_not_all_of_them() {
        let mut scene = Scene::prototype();
        let e = scene.set("su.mass", "3").unwrap_err().to_string();
        assert!(e.contains("did you mean `su.mass_kg`"), "{e}");
        assert!(e.len() < 200, "one short line: {e}");
        let e = scene.set("room.size", "3").unwrap_err().to_string();
        assert!(e.contains("`acroboter scene --ranges`"), "{e}");
    }
}
