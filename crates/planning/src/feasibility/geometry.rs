//! Geometry of the limits: the SU cylinder's clearance to a box and the set of
//! points the crawler can put the winch on.
//!
//! How it works: see [`cylinder_box_distance_m`] and [`Reach`]; both are exact
//! (to rounding) for the shapes they name.

use crate::norm2;
use acroboter_inputs::Scene;

/// Distance between a vertical cylinder (centre `c`, radius `r`, half height `ht`)
/// and the box `[lo, hi]`; 0 when they overlap.
pub(crate) fn cylinder_box_distance_m(
    c: [f64; 3],
    r: f64,
    ht: f64,
    lo: &[f64; 3],
    hi: &[f64; 3],
) -> f64 {
    let dx = (lo[0] - c[0]).max(0.0).max(c[0] - hi[0]);
    let dy = (lo[1] - c[1]).max(0.0).max(c[1] - hi[1]);
    let horiz = (norm2(dx, dy) - r).max(0.0);
    let vert = (lo[2] - (c[2] + ht)).max(0.0).max((c[2] - ht) - hi[2]);
    norm2(horiz, vert)
}

/// Where the crawler can put the winch: for a gripped anchor A, the bar's midpoint
/// lies on the circle of radius d/2 about A and the arm reaches `arm_min..arm_max`
/// from it, so a point p is reachable from A when
/// `d/2 − arm_max ≤ |p − A| ≤ d/2 + arm_max` and `|p − A| + d/2 ≥ arm_min`.
/// A point is reachable when some present anchor reaches it and it is inside the room.
#[derive(Clone, Debug)]
pub(crate) struct Reach {
    d: f64,
    nx: i64,
    ny: i64,
    present: Vec<bool>,
    r_out: f64,
    r_in: f64,
    arm_min: f64,
    room_min: [f64; 2],
    room_max: [f64; 2],
}

impl Reach {
    /// The scene's grid, crawler and room.
    pub(crate) fn from_scene(scene: &Scene) -> Reach {
        let g = &scene.grid;
        let (nx, ny) = (g.count_x as i64, g.count_y as i64);
        let present = g.presence();
        let half = 0.5 * g.spacing_m;
        let (lo, hi) = scene.room_bounds_m();
        Reach {
            d: g.spacing_m,
            nx,
            ny,
            present,
            r_out: half + scene.crawler.arm_max_m,
            r_in: (half - scene.crawler.arm_max_m).max(0.0),
            arm_min: scene.crawler.arm_min_m,
            room_min: [lo[0], lo[1]],
            room_max: [hi[0], hi[1]],
        }
    }

    /// How far (m) the point is from the reachable set: 0 when reachable.
    #[inline]
    pub(crate) fn deficit_m(&self, x: f64, y: f64) -> f64 {
        let outside_room = (self.room_min[0] - x)
            .max(x - self.room_max[0])
            .max(self.room_min[1] - y)
            .max(y - self.room_max[1])
            .max(0.0);
        // Fast path: the nearest anchor usually reaches the point.
        // (truncation of v/d + ½ rounds every value that the clamp keeps)
        let near = |v: f64, n: i64| ((v / self.d + 0.5) as i64).clamp(0, n - 1);
        let (ni, nj) = (near(x, self.nx), near(y, self.ny));
        if self.present[(nj * self.nx + ni) as usize] {
            let r2 = (x - ni as f64 * self.d).powi(2) + (y - nj as f64 * self.d).powi(2);
            if r2 <= self.r_out * self.r_out
                && r2 >= self.r_in * self.r_in
                && self.arm_min <= 0.5 * self.d
            {
                return outside_room;
            }
        }
        let idx = |v: f64, n: i64| ((v / self.d).floor() as i64).clamp(0, n - 1);
        let span = (self.r_out / self.d).ceil() as i64 + 1;
        let (ci, cj) = (idx(x, self.nx), idx(y, self.ny));
        let mut best = f64::INFINITY;
        for j in (cj - span).max(0)..=(cj + span).min(self.ny - 1) {
            for i in (ci - span).max(0)..=(ci + span).min(self.nx - 1) {
                if !self.present[(j * self.nx + i) as usize] {
                    continue;
                }
                let r = norm2(x - i as f64 * self.d, y - j as f64 * self.d);
                let def = (r - self.r_out)
                    .max(self.r_in - r)
                    .max(self.arm_min - (r + 0.5 * self.d))
                    .max(0.0);
                best = best.min(def);
                if best == 0.0 {
                    return outside_room;
                }
            }
        }
        best.max(outside_room)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cylinder_box_distance_cases() {
        let lo = [0.0, 0.0, 0.0];
        let hi = [1.0, 1.0, 1.0];
        // beside, same height: 2 − 1 − 0.25
        assert!(
            (cylinder_box_distance_m([2.0, 0.5, 0.5], 0.25, 0.02, &lo, &hi) - 0.75).abs() < 1e-12
        );
        // above: plate bottom at 1.48 → 0.48
        assert!(
            (cylinder_box_distance_m([0.5, 0.5, 1.5], 0.25, 0.02, &lo, &hi) - 0.48).abs() < 1e-12
        );
        // diagonal: horizontal gap 0.75 and vertical 0.48
        let d = cylinder_box_distance_m([2.0, 0.5, 1.5], 0.25, 0.02, &lo, &hi);
        assert!((d - 0.75f64.hypot(0.48)).abs() < 1e-12);
        // overlapping
        assert_eq!(
            cylinder_box_distance_m([0.5, 0.5, 0.5], 0.25, 0.02, &lo, &hi),
            0.0
        );
    }

    #[test]
    fn reach_of_the_prototype_grid() {
        let scene = Scene::prototype();
        let reach = Reach::from_scene(&scene);
        assert_eq!(reach.deficit_m(0.0, 0.0), 0.0);
        assert_eq!(reach.deficit_m(1.234, 2.1), 0.0);
        // 0.5 m outside the last column at x = 3.6: out of reach by 0.5 − 0.85 < 0 → reachable
        assert_eq!(reach.deficit_m(3.85, 1.0), 0.0);
        // beyond the room wall at x = 3.9
        assert!((reach.deficit_m(4.0, 1.0) - 0.1).abs() < 1e-12);
    }
}
