//! Layer 1, inputs: the files a user writes and the vocabulary they share.
//!
//! How it works: a scene (`assets/scenes/*.ron`), a move (`assets/moves/*.ron`
//! or `--waypoints`), a move program (`assets/programs/*.ron`) and a gamepad
//! configuration (`assets/gamepad.ron`) are parsed here into plain data and
//! checked for physical and formal sense; every error names the file, line and
//! column, the field, its value and the rule. One RON
//! loader (`loader`, with the `locator` that finds each field's place in the
//! text) serves them all; the rules they share live in `rules`. Nothing here
//! plans, simulates or draws: later layers read these types.

mod atomic;
mod bad;
mod budget;
mod gamepad;
mod kinds;
mod loader;
mod locator;
mod moves;
mod program;
mod ranges;
mod rules;
mod scene;
mod words;

pub use atomic::*;
pub use bad::fmt_num;
pub(crate) use bad::{bad, Bad};
pub use budget::*;
pub use gamepad::*;
pub(crate) use kinds::kind_enum;
pub use kinds::*;
pub use loader::Origin;
pub use moves::*;
pub use program::*;
pub(crate) use ranges::{count_within, within};
pub use ranges::{range_of, ranges_table, Range, RANGES};
pub use scene::*;
pub use words::{counted, counted_as};
