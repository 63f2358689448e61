//! Smooth SU trajectories: polynomial segments, multi-waypoint paths, replanning.
//!
//! A segment is a polynomial in normalised time `τ = (t − t₀)/T ∈ [0, 1]`:
//! - **rest to rest** with smoothness `k`: `p = p₀ + (p₁ − p₀)·s(τ)` where `s` has
//!   degree `2k + 1`, `s(0) = 0`, `s(1) = 1` and derivatives `1..=k` zero at both
//!   ends (k = 4: `126τ⁵ − 420τ⁶ + 540τ⁷ − 315τ⁸ + 70τ⁹`);
//! - **from a moving state to rest**, for replanning mid-move: per axis, the
//!   degree-`2k + 1` Hermite polynomial that matches position and derivatives
//!   `1..=k` of the current motion at `τ = 0` and is at rest on the target at
//!   `τ = 1`, so the path stays `Cᵏ` across the switch;
//! - **the paper's fit**: `s` a degree-6 least-squares fit of the step (see
//!   [`paper_fit_coefficients`]), which is only C⁰ at the joins (kept to reproduce
//!   the paper's Figure 3 and to show what it costs);
//! - **a dwell**: the SU held at rest.
//!
//! Derivatives are exact: each segment keeps, for every order `n ≤ 8`, the
//! coefficients of `dⁿp/dtⁿ` (the chain rule's `1/Tⁿ` folded in), expanded about
//! both ends, and evaluates them as dot products with the powers of the local
//! variable.
//!
//! Files: `polynomial` (the two-ended coefficient tables, the Hermite and
//! rest-to-rest polynomials, the paper's fit), `segment` (one piece of a path,
//! by kind) and `path` (segments in sequence, replanning mid-move).

mod path;
mod polynomial;
mod segment;

pub use path::Path;
pub use polynomial::{paper_fit_coefficients, rest_to_rest_coefficients, PAPER_FIT_DATA};
pub use segment::{Segment, SegmentKind};

/// Highest derivative order that paths provide.
pub const MAX_ORDER: usize = 8;
/// Number of derivative orders kept (0..=MAX_ORDER).
pub const NDERIV: usize = MAX_ORDER + 1;
/// Highest supported smoothness order `k` (the files check it too).
pub use acroboter_inputs::MAX_SMOOTHNESS;
/// Most polynomial coefficients of a segment (degree 2·MAX_SMOOTHNESS + 1).
const NCOEF: usize = 2 * MAX_SMOOTHNESS + 2;

/// Position and time derivatives of the SU, `d[axis][order]`, SI units.
pub type Derivs = [[f64; NDERIV]; 3];

/// Errors building trajectories.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum TrajectoryError {
    /// A smoothness order `k` outside 1 … [`MAX_SMOOTHNESS`].
    #[error("smoothness k = {0}: must be between 1 and {MAX_SMOOTHNESS}")]
    Smoothness(usize),
    /// A segment's duration that is not a finite number > 0.
    #[error("segment {index}: duration {duration_s} s must be a finite number > 0")]
    Duration {
        /// The segment's index in its path, from 0.
        index: usize,
        /// The duration given, s.
        duration_s: f64,
    },
    /// A value that must be finite and is not.
    #[error("{what} = {value}: must be finite")]
    NotFinite {
        /// What the value is.
        what: String,
        /// The value.
        value: f64,
    },
}
