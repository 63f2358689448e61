//! The climbing unit: RRT kinematics on the anchor grid and a gait that changes
//! anchors without disturbing the winch.
//!
//! Geometry (DESIGN.md, "The climbing unit"): a rigid bar of length `d` (the grid
//! spacing) with a gripper at each end turns about the gripped anchor `A` (joint
//! `q1`, the world-frame angle from `A` to the bar's free end). At the bar's
//! midpoint `M = A + d/2 (cos q1, sin q1)` a revolute joint turns a telescopic arm
//! (`q2`, relative to the bar) of length `q3 ∈ [arm_min, arm_max]` whose tip is the
//! winch, the CU point of the plan: `P = M + q3 (cos(q1 + q2), sin(q1 + q2))`.
//! The planar geometry lives in the anchor plane; the winch exit hangs
//! `ceiling_offset_m` below it, at `z = 0`.
//!
//! The bar angle is the redundant coordinate. When the bar points along a grid
//! edge its free end is over the neighbouring anchor: the crawler can clamp it
//! and release the other without moving the midpoint, so the winch does not move.
//! The midpoint is then at an *edge midpoint*, a node of the gait. A gait is a
//! sequence of holds at nodes and rest-to-rest rotations of the bar (±90° or 180°)
//! about one of the node's two anchors to a neighbouring node; a swap happens at
//! rest at a node whenever the next rotation turns about the other anchor.
//!
//! The planner is a dynamic programme over (decision time every 50 ms, node,
//! gripped end) on the CU path resampled every 10 ms. It minimises, in order, the
//! time integral of how far the winch is outside the arm's range (zero for a
//! sound gait), then maximises the worst arm slack clipped at the scene's margin,
//! then minimises rotations and swaps. Rotations may start every 100 ms, from the
//! best few states (a beam) whose hold is about to lose its margin. The arm's
//! angle and length then follow from inverse kinematics, exactly (to rounding),
//! so the winch follows the plan's CU path exactly. Every sample is checked
//! against the joint limits.
//!
//! Files: `kinematics` (the arm: forward and inverse kinematics, joint rates),
//! `arcs` (the bar's midpoint along each rotation, kept per scene),
//! `gait` (phases, the bar's rotation polynomials, the gait built from the
//! search's result, continuity between gaits), `grid` (present anchors, nodes,
//! rotation times), `search` (the dynamic programme) and `limits` (the
//! joint-limit check of every sample).

mod arcs;
mod dp;
mod gait;
mod grid;
mod kinematics;
mod limits;
mod search;

pub use gait::{CuPath, Gait, GaitPhase, GaitStart, SwapEvent};
pub use kinematics::{forward_kinematics, inverse_kinematics, wrap_angle, Anchor, JointState};
pub use limits::GaitCheck;
