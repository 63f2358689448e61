//! One loader for the three RON formats (scenes, moves, programs).
//!
//! How it works: [`read_text`] reads a file (an io error keeps the file's
//! name); [`parse`] deserialises RON into a type whose structs deny unknown
//! fields and, when that fails, gives RON's line and column and the path of
//! the field being read there (from the [`Locator`]). Rules checked after
//! parsing report a broken rule by its field's path; [`Locator::find`] turns
//! the path into a line and column, so an error from a file always names
//! file:line:col. Each format wraps these in its own error type, which keeps
//! its messages.

use super::locator::Locator;
use serde::de::DeserializeOwned;
use std::fmt;

/// Where a value was given, as an error names it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Origin {
    /// A file (or a text named like one), the place in it unknown.
    File(String),
    /// A place in a file: the value starts there (lines and columns from 1,
    /// columns in bytes).
    Place {
        /// The file's name as given.
        file: String,
        /// Line of the value.
        line: usize,
        /// Column of the value.
        col: usize,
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
        Origin::Place {
            file: file.to_string(),
            line,
            col,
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

/// A file that could not be read.
pub(crate) struct ReadError {
    /// The file's name (its path as given).
    pub(crate) file: String,
    pub(crate) source: std::io::Error,
}

/// A file's name for messages and its text.
pub(crate) fn read_text(path: &std::path::Path) -> Result<(String, String), ReadError> {
    use std::io::Read;
    let file = path.display().to_string();
    let err = |source| ReadError {
        file: file.clone(),
        source,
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
