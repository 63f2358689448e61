//! Limits checked over a whole plan; each violation says what, when first, how bad and the limit.
//!
//! A [`Checker`] is fed every [`Sample`] of a plan in time order and keeps, per
//! rule (and per cable or obstacle), the first and last time it was broken and
//! the worst value. Rules that depend on how fast the move is (speeds,
//! accelerations, tensions, swing) are *time-scalable*: slowing the move down
//! cures them, which is what automatic duration relies on. The others
//! (clearance to walls, floor and obstacles, crawler reach, cable length) are
//! geometric and are reported whatever the duration.
//!
//! Clearance of the SU is exact for the SU as a vertical cylinder (plate radius ×
//! thickness, centred on the centre of mass) against axis-aligned boxes: the
//! horizontal gap `max(0, dist(centre, rectangle) − R)` and the vertical gap of the
//! two intervals combine as `√(h² + v²)`, since both shapes are products of a
//! planar set and an interval.

use crate::inputs::Scene;
use crate::planning::{norm2, Model, Sample};
use serde::Serialize;

/// One broken rule over a plan.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Violation {
    /// Machine-readable rule id (`cu_speed`, `oc2_tension`, `obstacle:table`, …).
    pub rule: String,
    /// What is limited, for people ("CU speed").
    pub what: String,
    /// First time the rule is broken, s.
    pub first_t_s: f64,
    /// Last time it is broken, s.
    pub last_t_s: f64,
    /// Time of the worst value, s.
    pub worst_t_s: f64,
    /// The worst value, in `unit`.
    pub worst_value: f64,
    /// The limit, in `unit`.
    pub limit: f64,
    /// "max" (value must not exceed the limit) or "min" (must not fall under it).
    pub bound: &'static str,
    /// Unit of `worst_value` and `limit` ("m/s", "N", …).
    pub unit: &'static str,
    /// Samples in which it is broken.
    pub samples: usize,
    /// Whether slowing the move down can cure it.
    pub time_scalable: bool,
    /// Where the SU (or, for crawler rules, the CU point) was at the worst instant, m.
    pub su_at_worst_m: [f64; 3],
    /// Whose position `su_at_worst_m` is: "SU" or "CU".
    pub subject: &'static str,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let rel = if self.bound == "max" {
            "above the maximum"
        } else {
            "below the minimum"
        };
        write!(
            f,
            "{} {rel} {} {}: first at t = {:.3} s, worst {:.6} {} at t = {:.3} s ({} at {:.3}, {:.3}, {:.3} m), last at t = {:.3} s",
            self.what,
            self.limit,
            self.unit,
            self.first_t_s,
            self.worst_value,
            self.unit,
            self.worst_t_s,
            self.subject,
            self.su_at_worst_m[0],
            self.su_at_worst_m[1],
            self.su_at_worst_m[2],
            self.last_t_s
        )
    }
}

/// One rule tracked over a time series: `see` each value in time order, then
/// `violation()` says whether, when and how badly it was broken.
#[derive(Clone, Debug)]
pub(crate) struct Track {
    rule: String,
    what: String,
    limit: f64,
    is_max: bool,
    unit: &'static str,
    time_scalable: bool,
    hit: Option<Violation>,
    /// Whose position is recorded with the worst value ("SU" or "CU").
    pub(crate) subject: &'static str,
}

impl Track {
    /// `is_max`: the value must not exceed `limit` (else: must not fall under it).
    /// `ts`: whether slowing the move down can cure it.
    pub(crate) fn new(
        rule: &str,
        what: &str,
        limit: f64,
        is_max: bool,
        unit: &'static str,
        ts: bool,
    ) -> Track {
        Track {
            rule: rule.into(),
            what: what.into(),
            limit,
            is_max,
            unit,
            time_scalable: ts,
            hit: None,
            subject: "SU",
        }
    }

    /// Record `value` at `t`; NaN counts as broken (the model has no valid answer there).
    #[inline(always)]
    pub(crate) fn see(&mut self, t: f64, value: f64, su: [f64; 3]) {
        let ok = if self.is_max {
            value <= self.limit
        } else {
            value >= self.limit
        };
        if !ok {
            self.broken(t, value, su);
        }
    }

    /// The violation, if the rule was broken.
    pub(crate) fn violation(&self) -> Option<Violation> {
        self.hit.clone()
    }

    #[cold]
    #[inline(never)]
    fn broken(&mut self, t: f64, value: f64, su: [f64; 3]) {
        match &mut self.hit {
            None => {
                self.hit = Some(Violation {
                    rule: self.rule.clone(),
                    what: self.what.clone(),
                    first_t_s: t,
                    last_t_s: t,
                    worst_t_s: t,
                    worst_value: value,
                    limit: self.limit,
                    bound: if self.is_max { "max" } else { "min" },
                    unit: self.unit,
                    samples: 1,
                    time_scalable: self.time_scalable,
                    su_at_worst_m: su,
                    subject: self.subject,
                })
            }
            Some(v) => {
                v.last_t_s = t;
                v.samples += 1;
                let worse = if self.is_max {
                    value > v.worst_value || value.is_nan()
                } else {
                    value < v.worst_value || value.is_nan()
                };
                if worse && !v.worst_value.is_nan() {
                    v.worst_value = value;
                    v.worst_t_s = t;
                    v.su_at_worst_m = su;
                }
            }
        }
    }
}

/// Checks samples against a scene's limits for one model.
#[derive(Clone, Debug)]
pub struct Checker {
    model: Model,
    tracks: Vec<Track>,
    // indices into tracks
    n_oc: usize,
    room_min: [f64; 3],
    room_max: [f64; 3],
    plate_r: f64,
    plate_half_t: f64,
    obstacles: Vec<([f64; 3], [f64; 3])>,
    reach: Reach,
    tan_swing_max: f64,
}

// Fixed track order.
const T_MARGIN: usize = 0;
const T_MC_TENSION: usize = 1;
const T_SWING: usize = 2;
const T_MC_SWING: usize = 3;
const T_CU_SPEED: usize = 4;
const T_CU_ACCEL: usize = 5;
const T_WINCH: usize = 6;
const T_MC_MIN: usize = 7;
const T_MC_MAX: usize = 8;
const T_REACH: usize = 9;
const T_ROOM: usize = 10;
const T_LINK: usize = 11;
const T_PLANAR: usize = 12;
const T_OC: usize = 13; // 3 of them
const T_OBST: usize = 16;

impl Checker {
    /// Every limit of `scene` that applies to `model`, nothing seen yet.
    pub fn new(scene: &Scene, model: Model) -> Checker {
        let tracks = limit_tracks(scene);
        let (room_min, room_max) = scene.room_bounds_m();
        Checker {
            model,
            tracks,
            n_oc: model.orienting_cables(),
            room_min,
            room_max,
            plate_r: scene.su.plate_radius_m,
            plate_half_t: 0.5 * scene.su.plate_thickness_m,
            obstacles: scene.obstacles.iter().map(|o| (o.min_m, o.max_m)).collect(),
            reach: Reach::from_scene(scene),
            tan_swing_max: scene.limits.swing_max_rad.tan(),
        }
    }

    /// Check one sample.
    #[inline]
    pub fn see(&mut self, s: &Sample) {
        let t = s.t_s;
        let su = s.su_m;
        let tr = &mut self.tracks;
        tr[T_MARGIN].see(t, s.tension_margin_mps2, su);
        tr[T_MC_TENSION].see(t, s.mc_tension_n, su);
        // Swing: compare tangents (no atan2 unless broken; NaN counts as broken).
        let a = s.su_acc_mps2;
        if !at_most(
            norm2(a[0], a[1]),
            s.tension_margin_mps2 * self.tan_swing_max,
        ) {
            tr[T_SWING].see(t, s.swing_rad(), su);
        }
        let f = s.mc_force_on_cu_n;
        if !at_most(norm2(f[0], f[1]), -f[2] * self.tan_swing_max) {
            tr[T_MC_SWING].see(t, s.mc_swing_rad(), su);
        }
        tr[T_CU_SPEED].see(t, norm2(s.cu_vel_mps[0], s.cu_vel_mps[1]), su);
        tr[T_CU_ACCEL].see(t, norm2(s.cu_acc_mps2[0], s.cu_acc_mps2[1]), su);
        tr[T_WINCH].see(t, s.mc_rate_mps.abs(), su);
        tr[T_MC_MIN].see(t, s.mc_length_m, su);
        tr[T_MC_MAX].see(t, s.mc_length_m, su);
        tr[T_REACH].see(t, self.reach.deficit_m(s.cu_m[0], s.cu_m[1]), su);
        // Room: the SU cylinder inside the box.
        let r = self.plate_r;
        let ht = self.plate_half_t;
        let room = (su[0] - r - self.room_min[0])
            .min(self.room_max[0] - su[0] - r)
            .min(su[1] - r - self.room_min[1])
            .min(self.room_max[1] - su[1] - r)
            .min(su[2] - ht - self.room_min[2])
            .min(self.room_max[2] - su[2] - ht);
        tr[T_ROOM].see(t, room, su);
        match self.model {
            Model::Double => tr[T_LINK].see(t, s.link_tension_n, su),
            Model::Planar => tr[T_PLANAR].see(t, s.planar_residual_n.abs(), su),
            _ => {}
        }
        for k in 0..self.n_oc {
            tr[T_OC + k].see(t, s.oc_tension_n[k], su);
        }
        for (k, (lo, hi)) in self.obstacles.iter().enumerate() {
            let c = cylinder_box_distance_m(su, r, ht, lo, hi);
            tr[T_OBST + k].see(t, c, su);
        }
    }

    /// Fold in the findings of a checker that saw the samples right after this one's.
    pub fn merge_later(&mut self, later: Checker) {
        for (mine, theirs) in self.tracks.iter_mut().zip(later.tracks) {
            let Some(b) = theirs.hit else { continue };
            match &mut mine.hit {
                None => mine.hit = Some(b),
                Some(a) => {
                    a.last_t_s = b.last_t_s;
                    a.samples += b.samples;
                    let worse = if mine.is_max {
                        b.worst_value > a.worst_value
                    } else {
                        b.worst_value < a.worst_value
                    };
                    if !a.worst_value.is_nan() && (worse || b.worst_value.is_nan()) {
                        a.worst_value = b.worst_value;
                        a.worst_t_s = b.worst_t_s;
                        a.su_at_worst_m = b.su_at_worst_m;
                    }
                }
            }
        }
    }

    /// The violations found so far, in rule order.
    pub fn violations(&self) -> Vec<Violation> {
        self.tracks.iter().filter_map(|t| t.hit.clone()).collect()
    }

    /// Whether any rule is broken.
    pub fn any(&self) -> bool {
        self.tracks.iter().any(|t| t.hit.is_some())
    }

    /// Whether any time-scalable rule is broken.
    pub fn any_time_scalable(&self) -> bool {
        self.tracks
            .iter()
            .any(|t| t.time_scalable && t.hit.is_some())
    }
}

/// Every limit of `scene` as a track, in the fixed order of the `T_…` indices
/// (then one per orienting cable and one per obstacle).
fn limit_tracks(scene: &Scene) -> Vec<Track> {
    let l = &scene.limits;
    let mut tracks = vec![
        Track::new(
            "tension_margin",
            "SU z̈ + g (MC tension margin)",
            l.tension_margin_min_mps2,
            false,
            "m/s²",
            true,
        ),
        Track::new(
            "mc_tension",
            "MC tension",
            l.cable_tension_min_n,
            false,
            "N",
            true,
        ),
        Track::new(
            "swing",
            "swing angle of the SU's load line",
            l.swing_max_rad,
            true,
            "rad",
            true,
        ),
        Track::new(
            "mc_swing",
            "swing angle of the MC",
            l.swing_max_rad,
            true,
            "rad",
            true,
        ),
        Track::new(
            "cu_speed",
            "CU speed",
            l.cu_speed_max_mps,
            true,
            "m/s",
            true,
        ),
        Track::new(
            "cu_accel",
            "CU acceleration",
            l.cu_accel_max_mps2,
            true,
            "m/s²",
            true,
        ),
        Track::new(
            "winch_speed",
            "winch speed |dl/dt|",
            l.winch_speed_max_mps,
            true,
            "m/s",
            true,
        ),
        Track::new(
            "mc_length_min",
            "MC length",
            l.mc_length_min_m,
            false,
            "m",
            false,
        ),
        Track::new(
            "mc_length_max",
            "MC length",
            l.mc_length_max_m,
            true,
            "m",
            false,
        ),
        Track::new(
            "cu_reach",
            "distance of the CU point outside the crawler's reach over the grid",
            0.0,
            true,
            "m",
            false,
        ),
        Track::new(
            "room_clearance",
            "SU clearance to the walls, floor and ceiling",
            l.clearance_min_m,
            false,
            "m",
            false,
        ),
        Track::new(
            "link_tension",
            "CC–SU link tension",
            l.cable_tension_min_n,
            false,
            "N",
            true,
        ),
        Track::new(
            "planar_out_of_plane",
            "out-of-plane load the planar rod cannot carry (|residual|)",
            1e-6,
            true,
            "N",
            true,
        ),
    ];
    for k in 0..3 {
        tracks.push(Track::new(
            &format!("oc{}_tension", k + 1),
            &format!("orienting cable {} tension", k + 1),
            l.cable_tension_min_n,
            false,
            "N",
            true,
        ));
    }
    for o in &scene.obstacles {
        tracks.push(Track::new(
            &format!("obstacle:{}", o.name),
            &format!("SU clearance to obstacle `{}`", o.name),
            l.clearance_min_m,
            false,
            "m",
            false,
        ));
    }
    tracks
}

/// `v ≤ limit`, false for NaN.
#[inline(always)]
fn at_most(v: f64, limit: f64) -> bool {
    v <= limit
}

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
