//! The room: the floor and its grid, the room's edges, the obstacles, the
//! ceiling's anchors on their grid (lines between neighbours, so a side view
//! reads as a ceiling, not a jumble of spheres), the axes triad and a scale bar.

use super::{f3, DrawScene, Layer, Shape};
use crate::palette;
use acroboter_inputs::Scene;
use acroboter_planning::Anchor;
use glam::{Mat4, Quat, Vec3};

/// The room's twelve edges, as pairs of corner numbers (bit 0: x, 1: y, 2: z high).
const ROOM_EDGES: [(usize, usize); 12] = [
    (0, 1),
    (2, 3),
    (4, 5),
    (6, 7),
    (0, 2),
    (1, 3),
    (4, 6),
    (5, 7),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
];

/// The axes triad's arms and the scale bar's length, m.
pub const AXES_LEN_M: f32 = 0.5;

impl DrawScene {
    /// The floor, its grid, the room's edges (lines, so walls never hide the
    /// robot) and the obstacles.
    pub(super) fn add_room(&mut self, scene: &Scene) {
        let (lo, hi) = scene.room_bounds_m();
        let (lo, hi) = (f3(lo), f3(hi));
        self.layer = Layer::Always;
        self.mesh(
            Shape::Box,
            Mat4::from_scale_rotation_translation(
                Vec3::new(hi.x - lo.x, hi.y - lo.y, 0.02),
                Quat::IDENTITY,
                Vec3::new((lo.x + hi.x) * 0.5, (lo.y + hi.y) * 0.5, lo.z - 0.01),
            ),
            palette::FLOOR,
        );
        self.layer = Layer::Grid;
        let d = scene.grid.spacing_m as f32;
        let z_grid = lo.z + 0.002;
        let mut x = (lo.x / d).ceil() * d;
        while x <= hi.x + 1e-4 {
            self.line(
                Vec3::new(x, lo.y, z_grid),
                Vec3::new(x, hi.y, z_grid),
                palette::GRID,
                1.0,
            );
            x += d;
        }
        let mut y = (lo.y / d).ceil() * d;
        while y <= hi.y + 1e-4 {
            self.line(
                Vec3::new(lo.x, y, z_grid),
                Vec3::new(hi.x, y, z_grid),
                palette::GRID,
                1.0,
            );
            y += d;
        }
        self.layer = Layer::Always;
        let corner = |k: usize| {
            Vec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            )
        };
        for (a, b) in ROOM_EDGES {
            self.line(corner(a), corner(b), palette::ROOM_EDGE, 1.5);
        }
        self.casting = true;
        for o in &scene.obstacles {
            let (a, b) = (f3(o.min_m), f3(o.max_m));
            self.mesh(
                Shape::Box,
                Mat4::from_scale_rotation_translation(b - a, Quat::IDENTITY, (a + b) * 0.5),
                palette::OBSTACLE,
            );
        }
        self.casting = false;
    }

    /// The ceiling's anchors as flat discs under their grid (a line between
    /// each present anchor and its +x and +y neighbours), the `gripped` one
    /// larger and coloured; their indices as labels when that layer is on.
    pub(super) fn add_anchors(&mut self, scene: &Scene, gripped: Anchor) {
        let g = &scene.grid;
        self.layer = Layer::Grid;
        for i in 0..g.count_x {
            for j in 0..g.count_y {
                if !scene.anchor_present(i, j) {
                    continue;
                }
                let here = f3(scene.anchor_m(i, j));
                for (ni, nj) in [(i + 1, j), (i, j + 1)] {
                    if ni < g.count_x && nj < g.count_y && scene.anchor_present(ni, nj) {
                        self.line(here, f3(scene.anchor_m(ni, nj)), palette::CEILING_GRID, 1.0);
                    }
                }
            }
        }
        for i in 0..g.count_x {
            for j in 0..g.count_y {
                if !scene.anchor_present(i, j) {
                    continue;
                }
                let at = f3(scene.anchor_m(i, j));
                let held = (i, j) == gripped;
                let r = if held { 0.045 } else { 0.028 };
                self.layer = Layer::Always;
                self.mesh(
                    Shape::Cylinder,
                    Mat4::from_scale_rotation_translation(
                        Vec3::new(r, r, if held { 0.03 } else { 0.012 }),
                        Quat::IDENTITY,
                        at,
                    ),
                    if held {
                        palette::ANCHOR_GRIPPED
                    } else {
                        palette::ANCHOR
                    },
                );
                self.layer = Layer::AnchorLabels;
                self.label(at, format!("{i},{j}"), palette::LABEL_FAINT);
            }
        }
        self.layer = Layer::Always;
    }

    /// The axes triad (x red, y green, z blue, [`AXES_LEN_M`] each) at the
    /// floor's corner nearest the world's origin, and a scale bar of the
    /// same length with end ticks along the floor's front edge.
    pub(super) fn add_axes(&mut self, scene: &Scene) {
        let (lo, hi) = scene.room_bounds_m();
        let (lo, hi) = (f3(lo), f3(hi));
        self.layer = Layer::Axes;
        let o = Vec3::new(lo.x + 0.15, lo.y + 0.15, lo.z + 0.005);
        for (axis, color, name) in [
            (Vec3::X, palette::AXIS_X, "x"),
            (Vec3::Y, palette::AXIS_Y, "y"),
            (Vec3::Z, palette::AXIS_Z, "z"),
        ] {
            self.arrow(o, axis * AXES_LEN_M, color, 3.0);
            self.label(o + axis * (AXES_LEN_M + 0.05), name, color);
        }
        let len = AXES_LEN_M.min(hi.x - lo.x - 1.0).max(0.1);
        let a = Vec3::new(hi.x - 0.15 - len, lo.y + 0.15, lo.z + 0.005);
        let b = a + Vec3::X * len;
        self.line(a, b, palette::SCALE_BAR, 4.0);
        for end in [a, b] {
            self.line(
                end - Vec3::Y * 0.05,
                end + Vec3::Y * 0.05,
                palette::SCALE_BAR,
                2.0,
            );
        }
        self.label(
            (a + b) * 0.5 + Vec3::Y * 0.08,
            format!("{len:.1} m"),
            palette::SCALE_BAR,
        );
        self.layer = Layer::Always;
    }
}
