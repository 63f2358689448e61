//! Colours of the parts: one constant per part, linear RGBA (the renderer's
//! target is sRGB, so these are what the shaders light and blend).

/// The clear colour behind the room.
pub const BACKGROUND: [f32; 4] = [0.93, 0.94, 0.96, 1.0];
/// The floor slab.
pub const FLOOR: [f32; 4] = [0.62, 0.63, 0.65, 1.0];
/// The floor grid (one line per anchor spacing).
pub const GRID: [f32; 4] = [0.45, 0.46, 0.48, 1.0];
/// The room's edges.
pub const ROOM_EDGE: [f32; 4] = [0.55, 0.56, 0.60, 1.0];
/// A ceiling anchor.
pub const ANCHOR: [f32; 4] = [0.20, 0.20, 0.22, 1.0];
/// The anchor the crawler holds.
pub const ANCHOR_GRIPPED: [f32; 4] = [0.95, 0.45, 0.05, 1.0];
/// The crawler's bar and grippers.
pub const CRAWLER: [f32; 4] = [0.85, 0.55, 0.10, 1.0];
/// The crawler's telescopic arm.
pub const ARM: [f32; 4] = [0.70, 0.40, 0.05, 1.0];
/// The winch hanging from the CU.
pub const WINCH: [f32; 4] = [0.25, 0.25, 0.28, 1.0];
/// The main cable (and an orienting cable of unknown tension).
pub const CABLE: [f32; 4] = [0.10, 0.10, 0.10, 1.0];
/// An orienting cable below the minimum tension.
pub const CABLE_SLACK: [f32; 4] = [0.70, 0.70, 0.70, 1.0];
/// An orienting cable at least twice the minimum tension.
pub const CABLE_NOMINAL: [f32; 4] = [0.05, 0.55, 0.15, 1.0];
/// An orienting cable between the minimum and twice it.
pub const CABLE_NEAR_LIMIT: [f32; 4] = [0.95, 0.55, 0.05, 1.0];
/// The cable connector.
pub const CC: [f32; 4] = [0.15, 0.15, 0.15, 1.0];
/// The SU plate: a saturated blue no other part uses (the tests look for it).
pub const SU: [f32; 4] = [0.08, 0.25, 0.90, 1.0];
/// The fan ducts and the plate's posts.
pub const FAN: [f32; 4] = [0.12, 0.12, 0.14, 1.0];
/// A fan's thrust (a line along it, 0.06 m/N).
pub const THRUST: [f32; 4] = [0.90, 0.05, 0.05, 1.0];
/// The plan's SU path.
pub const SU_PATH: [f32; 4] = [0.00, 0.65, 0.75, 1.0];
/// The plan's CU path, on the CU's plane.
pub const CU_PATH: [f32; 4] = [0.75, 0.10, 0.65, 1.0];
/// The SU's past positions.
pub const TRAIL: [f32; 4] = [0.95, 0.80, 0.05, 1.0];
/// The plan's end point, under the SU's.
pub const TARGET: [f32; 4] = [0.10, 0.75, 0.20, 1.0];
/// An obstacle box.
pub const OBSTACLE: [f32; 4] = [0.55, 0.38, 0.22, 1.0];
/// The footprint ring on the floor right under the SU.
pub const FOOTPRINT: [f32; 4] = [0.47, 0.48, 0.52, 1.0];
/// The viewer's target gizmo, reachable.
pub const GIZMO: [f32; 4] = [0.10, 0.80, 0.25, 1.0];
/// The gizmo hovered or being dragged.
pub const GIZMO_HOT: [f32; 4] = [0.55, 1.00, 0.35, 1.0];
/// The gizmo where the move is unreachable.
pub const GIZMO_BAD: [f32; 4] = [0.95, 0.10, 0.10, 1.0];
/// A previewed plan's SU path where it is feasible.
pub const PREVIEW: [f32; 4] = [0.15, 0.45, 1.00, 1.0];
/// A previewed plan's SU path where a rule is broken.
pub const PREVIEW_BAD: [f32; 4] = [1.00, 0.10, 0.10, 1.0];
/// The spring pull (Ctrl+drag on the SU).
pub const PULL: [f32; 4] = [0.95, 0.10, 0.75, 1.0];
/// The planned robot drawn as a ghost over the measured one (live mode).
pub const GHOST: [f32; 4] = [0.20, 0.75, 0.95, 1.0];
/// The ceiling's grid between the anchors.
pub const CEILING_GRID: [f32; 4] = [0.50, 0.51, 0.55, 1.0];
/// Text naming parts (CU, CC, SU, fan numbers).
pub const LABEL: [f32; 4] = [0.02, 0.02, 0.03, 1.0];
/// Text of lesser parts (anchors' indices).
pub const LABEL_FAINT: [f32; 4] = [0.30, 0.30, 0.33, 1.0];
/// The x axis (triad, gizmo ticks).
pub const AXIS_X: [f32; 4] = [0.85, 0.10, 0.10, 1.0];
/// The y axis.
pub const AXIS_Y: [f32; 4] = [0.10, 0.60, 0.10, 1.0];
/// The z axis (and the gizmo's height handle).
pub const AXIS_Z: [f32; 4] = [0.10, 0.25, 0.90, 1.0];
/// The scale bar on the floor.
pub const SCALE_BAR: [f32; 4] = [0.05, 0.05, 0.06, 1.0];
/// The dashed drop line from the SU to the floor.
pub const DROP_LINE: [f32; 4] = [0.35, 0.35, 0.40, 1.0];
/// A failed fan's duct.
pub const FAN_FAILED: [f32; 4] = [0.02, 0.02, 0.02, 1.0];
/// The cross over a failed fan.
pub const FAILED_CROSS: [f32; 4] = [1.00, 0.15, 0.05, 1.0];
/// A gust's force arrow.
pub const GUST: [f32; 4] = [0.95, 0.45, 0.00, 1.0];
