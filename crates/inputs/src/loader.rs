//! One loader for the RON formats (scenes, moves, programs, the gamepad
//! configuration) and the one error type they all report.
//!
//! How it works: [`read_text`] reads a file (an io error keeps the file's
//! name); [`parse`] deserialises RON into a type whose structs deny unknown
//! fields and, when that fails, gives RON's line and column and the path of
//! the field being read there (from the [`Locator`]). Rules checked after
//! parsing report a broken rule by its field's path; [`Locator::find`] turns
//! the path into a line and column, so an error from a file always names
//! file:line:col. Every format reports these as a [`LoadError`]; the
//! [`FileKind`] in a broken rule's error says which format it is.

use super::locator::Locator;
use super::rules::Bad;
use serde::de::DeserializeOwned;
use std::fmt;

/// Where a value was given, as an error names it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Origin {
    /// A file (or a text named like one), the place in it unknown.
    File(String),
    /// A place in a file: the value starts there (lines and columns from 1,
    /// columns in bytes; a file is at most `MAX_INPUT_BYTES`, so `u32`
    /// holds either, and every error of the inputs stays small to return).
    Place {
        /// The file's name as given.
        file: String,
        /// Line of the value.
        line: u32,
        /// Column of the value.
        col: u32,
    },
    /// One scene field set over a loaded scene by an override, as given:
    /// `key=value`, or the key alone when the key or the value's type is what
    /// is wrong (the command line's `--set`, and messages spell it so).
    Set(String),
    /// Waypoints given as one line of text, `x,y,z;x,y,z;…` (the command
    /// line's `--waypoints`, and messages spell it so).
    WaypointList,
}

impl Origin {
    /// `path`'s value in the RON `text` of `file`: where it starts.
    pub(crate) fn place(file: &str, text: &str, path: &str) -> Origin {
        let (line, col) = locate(text, path);
        let small = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
        Origin::Place {
            file: file.to_string(),
            line: small(line),
            col: small(col),
        }
    }
}

/// The file a value was read from, its name and text, so that a rule checked
/// later (a position against a scene's room) names its line and column too.
/// Every source equals every other: where a value came from is not part of it.
#[derive(Clone, Default)]
pub struct Source(Option<std::sync::Arc<(String, String)>>);

impl Source {
    /// The file `file` whose text is `text`.
    pub(crate) fn of(file: &str, text: &str) -> Source {
        Source(Some(std::sync::Arc::new((
            file.to_string(),
            text.to_string(),
        ))))
    }

    /// Whether the value was read from a file.
    pub(crate) fn is_file(&self) -> bool {
        self.0.is_some()
    }

    /// Where the position whose component `field` is (`moves[1].target_m[0]`)
    /// stands in the file, or `otherwise` for a value not read from one.
    pub(crate) fn origin_of_position(&self, field: &str, otherwise: Origin) -> Origin {
        let position = field.rsplit_once('[').map_or(field, |(p, _)| p);
        self.origin(position, otherwise)
    }

    /// Where field `path` stands in the file, or `otherwise` for a value not
    /// read from one.
    pub(crate) fn origin(&self, path: &str, otherwise: Origin) -> Origin {
        match &self.0 {
            Some(source) => Origin::place(&source.0, &source.1, path),
            None => otherwise,
        }
    }
}

impl PartialEq for Source {
    fn eq(&self, _: &Source) -> bool {
        true
    }
}

impl fmt::Debug for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.0 {
            Some(source) => write!(f, "Source({})", source.0),
            None => write!(f, "Source(none)"),
        }
    }
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::File(file) => write!(f, "{file}"),
            Origin::Place { file, line, col } => write!(f, "{file}:{line}:{col}"),
            Origin::Set(assignment) => write!(f, "--set {assignment}"),
            Origin::WaypointList => write!(f, "--waypoints"),
        }
    }
}

/// Which input format a file is, as errors name it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// A scene (`assets/scenes/*.ron`, `--set`).
    Scene,
    /// A move (`assets/moves/*.ron`, `--waypoints`).
    Move,
    /// A move program (`assets/programs/*.ron`).
    Program,
    /// A gamepad configuration (`assets/gamepad.ron`).
    Gamepad,
}

impl FileKind {
    /// What a broken rule's message puts before the field: `scene field ` for
    /// scenes, nothing for the others.
    fn field_prefix(self) -> &'static str {
        match self {
            FileKind::Scene => "scene field ",
            FileKind::Move | FileKind::Program | FileKind::Gamepad => "",
        }
    }
}

/// Errors reading, parsing, overriding, checking or writing any of the
/// inputs' files (scenes, moves, programs, gamepad configurations).
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// RON that does not parse into the file's type (with the field being read).
    #[error("{file}:{line}:{col}: in `{field}`: {message}")]
    Syntax {
        /// The file's name.
        file: String,
        /// Line of the error, from 1.
        line: usize,
        /// Column of the error, from 1, in bytes.
        col: usize,
        /// Path of the field being read (`moves[1].dwell_s`; dotted for scenes,
        /// `su.mass_kg`), or the top value's type (`Scene`, `MovePath`,
        /// `MoveProgram`, `GamepadConfig`).
        field: String,
        /// What RON says.
        message: String,
    },
    /// A file that cannot be read.
    #[error("{file}: cannot read: {cause}")]
    Io {
        /// The file's name.
        file: String,
        /// Why not (its text is in the message, so it is no `source`).
        cause: std::io::Error,
    },
    /// A file that cannot be written.
    #[error("{file}: cannot write: {cause}")]
    Write {
        /// The file's name.
        file: String,
        /// Why not (its text is in the message, so it is no `source`).
        cause: std::io::Error,
    },
    /// A value that parses but breaks a rule.
    #[error("{origin}: {}`{field}` = {value}: {rule}", .kind.field_prefix())]
    Invalid {
        /// The format whose rule it breaks.
        kind: FileKind,
        /// The file (and the place of the value in it), the override or the
        /// waypoint list.
        origin: Origin,
        /// Path of the field (`waypoints[1].dwell_s`, `point 2 y`; dotted
        /// for scenes, `su.mass_kg`).
        field: String,
        /// The value as written.
        value: String,
        /// The rule it breaks.
        rule: String,
    },
    /// A rule broken by a value with no file (a program built in code), or
    /// found only when a program is scheduled on a session.
    #[error("`{field}` = {value}: {rule}")]
    Rule {
        /// Path of the field (`moves[1].at_s`).
        field: String,
        /// The value.
        value: String,
        /// The rule it breaks.
        rule: String,
    },
    /// A scene override whose key names no field or whose value is not of the
    /// field's type.
    #[error("{origin}: {message}")]
    Override {
        /// The override ([`Origin::Set`] with the key alone).
        origin: Origin,
        /// What is wrong.
        message: String,
    },
}

impl LoadError {
    /// The broken rule `b` of a `kind` file, its value given at `origin`.
    pub(crate) fn invalid(kind: FileKind, origin: Origin, b: Bad) -> LoadError {
        LoadError::Invalid {
            kind,
            origin,
            field: b.field,
            value: b.value,
            rule: b.rule,
        }
    }
}

impl From<Bad> for LoadError {
    /// A broken rule with no place to name ([`LoadError::Rule`]).
    fn from(b: Bad) -> LoadError {
        LoadError::Rule {
            field: b.field,
            value: b.value,
            rule: b.rule,
        }
    }
}

/// A file's name for messages and its text.
pub(crate) fn read_text(path: &std::path::Path) -> Result<(String, String), LoadError> {
    use std::io::Read;
    let file = path.display().to_string();
    let err = |cause| LoadError::Io {
        file: file.clone(),
        cause,
    };
    let f = std::fs::File::open(path).map_err(err)?;
    if f.metadata().map_err(err)?.is_dir() {
        return Err(err(std::io::Error::other("is a folder, not a file")));
    }
    // Read at most one byte past the cap, so a huge file or an endless one
    // (`/dev/zero`) is refused without holding it.
    let mut text = String::new();
    f.take(MAX_INPUT_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(err)?;
    if text.len() as u64 > MAX_INPUT_BYTES {
        return Err(err(std::io::Error::other(format!(
            "longer than {} MiB, the most a scene, move or program file may be",
            MAX_INPUT_BYTES >> 20
        ))));
    }
    Ok((file, text))
}

/// The longest scene, move or program file read, bytes (16 MiB).
pub const MAX_INPUT_BYTES: u64 = 16 << 20;

/// RON that does not parse into the type: where RON stopped and what it said.
pub(crate) struct SyntaxError {
    pub(crate) line: usize,
    pub(crate) col: usize,
    /// The path of the field being read there (`moves[1].dwell_s`); `top` when
    /// RON stopped outside every field.
    pub(crate) field: String,
    pub(crate) message: String,
}

impl SyntaxError {
    /// The error as `file` names it.
    pub(crate) fn in_file(self, file: &str) -> LoadError {
        LoadError::Syntax {
            file: file.to_string(),
            line: self.line,
            col: self.col,
            field: self.field,
            message: self.message,
        }
    }
}

/// Parse `text` as a `T`; `top` names the file's top value in errors outside every field.
pub(crate) fn parse<T: DeserializeOwned>(text: &str, top: &str) -> Result<T, SyntaxError> {
    ::ron::from_str(text).map_err(|e: ::ron::error::SpannedError| {
        let (line, col) = (e.position.line, e.position.col);
        let field = Locator::path_at(text, line, col);
        SyntaxError {
            line,
            col,
            field: if field.is_empty() {
                top.to_string()
            } else {
                field
            },
            message: e.code.to_string(),
        }
    })
}

/// Where the value of `path` (in the locator's spelling, `moves[1].dwell_s`)
/// starts in `text`, or its nearest parent's (see [`Locator::find`]).
pub(crate) fn locate(text: &str, path: &str) -> (usize, usize) {
    Locator::new(text).find(path)
}
