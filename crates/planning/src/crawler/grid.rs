//! The grid as the gait search sees it: the present anchors, the nodes (grid
//! edges, where the bar can rest over two anchors) and the crawler's limits.
//!
//! How it works: anchors are integer pairs `(i, j)` at `(i·d, j·d)` in the
//! anchor plane; grid direction `k` is 0: +x, 1: +y, 2: −x, 3: −y. An edge is
//! stored from its lower anchor along +x or +y; the bar gripping either end
//! points at the other. A rotation's shortest duration follows from the extremes
//! of the bar's rest-to-rest profile against its speed and acceleration limits.

use super::gait::BAR_SMOOTHNESS;
use crate::Segment;
use acroboter_inputs::Scene;
use std::f64::consts::FRAC_PI_2;

/// Unit vector of grid direction `k` (0: +x, 1: +y, 2: −x, 3: −y).
fn dir(k: i64) -> (i64, i64) {
    match k.rem_euclid(4) {
        0 => (1, 0),
        1 => (0, 1),
        2 => (-1, 0),
        _ => (0, -1),
    }
}

/// The grid's present anchors and the crawler's limits, for planning.
pub(super) struct Geometry {
    /// Grid spacing `d`, m.
    pub(super) d: f64,
    /// Anchors along x and y.
    pub(super) nx: i64,
    pub(super) ny: i64,
    /// Whether anchor `(i, j)` is there, at `j·nx + i`.
    present: Vec<bool>,
    /// The arm's range, m, and the margin the planner keeps from its ends, m.
    pub(super) arm_min: f64,
    pub(super) arm_max: f64,
    pub(super) margin: f64,
    /// The bar's largest speed (rad/s) and acceleration (rad/s²).
    bar_speed: f64,
    bar_accel: f64,
    /// max |s'| and |s''| of the bar's rest-to-rest profile over τ ∈ [0, 1].
    s1_max: f64,
    s2_max: f64,
}

/// The largest `|s'|` and `|s''|` of the bar's unit rest-to-rest step over
/// 1001 points of τ ∈ [0, 1] (the same for every scene: found once).
fn unit_step_extremes() -> (f64, f64) {
    static EXTREMES: std::sync::OnceLock<(f64, f64)> = std::sync::OnceLock::new();
    *EXTREMES.get_or_init(|| {
        let unit = Segment::rest_to_rest(0.0, 1.0, [0.0; 3], [1.0, 0.0, 0.0], BAR_SMOOTHNESS)
            .expect("supported order");
        let (mut s1_max, mut s2_max) = (0.0f64, 0.0f64);
        for i in 0..=1000 {
            let d = unit.eval_upto(i as f64 / 1000.0, 2);
            s1_max = s1_max.max(d[0][1].abs());
            s2_max = s2_max.max(d[0][2].abs());
        }
        (s1_max, s2_max)
    })
}

impl Geometry {
    /// The scene's grid and crawler.
    pub(super) fn from_scene(scene: &Scene) -> Geometry {
        let g = &scene.grid;
        let (nx, ny) = (g.count_x as i64, g.count_y as i64);
        let present = g.presence();
        let (s1_max, s2_max) = unit_step_extremes();
        let c = &scene.crawler;
        Geometry {
            d: g.spacing_m,
            nx,
            ny,
            present,
            arm_min: c.arm_min_m,
            arm_max: c.arm_max_m,
            margin: c.arm_margin_m,
            bar_speed: c.bar_speed_max_radps,
            bar_accel: c.bar_accel_max_radps2,
            s1_max,
            s2_max,
        }
    }

    /// Whether anchor `a` exists (on the grid, not missing).
    pub(super) fn present(&self, a: (i64, i64)) -> bool {
        a.0 >= 0
            && a.1 >= 0
            && a.0 < self.nx
            && a.1 < self.ny
            && self.present[(a.1 * self.nx + a.0) as usize]
    }

    /// Position of anchor `a` in the anchor plane, m.
    pub(super) fn xy(&self, a: (i64, i64)) -> [f64; 2] {
        [a.0 as f64 * self.d, a.1 as f64 * self.d]
    }

    /// Shortest rest-to-rest rotation by `angle` within the bar's speed and acceleration.
    pub(super) fn rotation_s(&self, angle: f64) -> f64 {
        let a = angle.abs();
        (a * self.s1_max / self.bar_speed).max((a * self.s2_max / self.bar_accel).sqrt())
    }

    /// Signed distance of the arm length `r` inside its range (negative: outside).
    pub(super) fn arm_slack(&self, r: f64) -> f64 {
        (r - self.arm_min).min(self.arm_max - r)
    }
}

/// A node of the gait: the bar along the grid edge from anchor `a` in direction
/// `k` (0: +x, 1: +y), its midpoint at the edge's middle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) struct Edge {
    /// The anchor at the edge's lower end.
    pub(super) a: (i64, i64),
    /// Its direction: 0 along +x, 1 along +y.
    pub(super) k: i64,
}

impl Edge {
    /// The two anchors: `a` and its neighbour in direction `k`.
    pub(super) fn ends(&self) -> [(i64, i64); 2] {
        let (dx, dy) = dir(self.k);
        [self.a, (self.a.0 + dx, self.a.1 + dy)]
    }

    /// Bar angle when gripping end `e` (pointing at the other end).
    pub(super) fn angle_from(&self, e: usize) -> f64 {
        (self.k + 2 * e as i64) as f64 * FRAC_PI_2
    }

    /// The edge's middle (where the bar's midpoint rests), m.
    pub(super) fn midpoint(&self, d: f64) -> [f64; 2] {
        let (dx, dy) = dir(self.k);
        [
            (self.a.0 as f64 + 0.5 * dx as f64) * d,
            (self.a.1 as f64 + 0.5 * dy as f64) * d,
        ]
    }

    /// The edge from anchor `x` in grid direction `k` (any integer).
    pub(super) fn from_anchor(x: (i64, i64), k: i64) -> (Edge, usize) {
        let k = k.rem_euclid(4);
        if k < 2 {
            (Edge { a: x, k }, 0)
        } else {
            let (dx, dy) = dir(k);
            (
                Edge {
                    a: (x.0 + dx, x.1 + dy),
                    k: k - 2,
                },
                1,
            )
        }
    }
}
