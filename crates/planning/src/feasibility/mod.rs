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
//!
//! A figure that is not a finite number (an overflow on a segment far too short,
//! or no valid answer of the model) breaks its rule whichever way the rule
//! bounds it; the violation then says so (`non_finite`) and reports the largest
//! finite value on the breaking side instead, so no printed or written figure is
//! NaN or infinite. Where the checker is fed from, and how densely, is
//! [`crate::dense`]'s business (the plan's verdict does not come from
//! its output samples).

mod geometry;

pub(crate) use geometry::{cylinder_box_distance_m, Reach};

use crate::{norm2, Model, Sample};
use acroboter_inputs::Scene;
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
    /// Check points at which it is broken (the dense check's, not the output samples).
    pub samples: usize,
    /// Whether slowing the move down can cure it.
    pub time_scalable: bool,
    /// Where the SU (or, for crawler rules, the CU point) was at the worst instant, m.
    pub su_at_worst_m: [f64; 3],
    /// Whose position `su_at_worst_m` is: "SU" or "CU".
    pub subject: &'static str,
    /// Whether the worst value was not a finite number (overflow, or no valid
    /// answer of the model); `worst_value` is then ±`f64::MAX` on the breaking side.
    pub non_finite: bool,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let rel = if self.bound == "max" {
            "above the maximum"
        } else {
            "below the minimum"
        };
        // Angles as a person reads them: degrees, with the radians after.
        let amount = |v: f64, decimals: usize| {
            if self.unit == "rad" {
                format!("{:.3}° ({v:.*} rad)", v.to_degrees(), decimals)
            } else {
                format!("{v:.*} {}", decimals, self.unit)
            }
        };
        let worst = if self.non_finite {
            "not a finite number (overflow, or no valid answer of the model)".to_string()
        } else {
            amount(self.worst_value, 6)
        };
        let limit = if self.unit == "rad" {
            amount(self.limit, 4)
        } else {
            format!("{} {}", self.limit, self.unit)
        };
        write!(
            f,
            "{} {rel} {limit}: first at t = {:.3} s, worst {worst} at t = {:.3} s ({} at {:.3}, {:.3}, {:.3} m), last at t = {:.3} s",
            self.what,
            self.first_t_s,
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

    /// Record `value` at `t`; a value that is not finite counts as broken (NaN:
    /// the model has no valid answer there; ±∞: an overflow).
    #[inline(always)]
    pub(crate) fn see(&mut self, t: f64, value: f64, su: [f64; 3]) {
        if self.breaks(value) {
            self.broken(t, value, su);
        }
    }

    /// Whether `value` breaks the rule (what [`Track::see`] records).
    #[inline(always)]
    fn breaks(&self, value: f64) -> bool {
        !(if self.is_max {
            value <= self.limit
        } else {
            value >= self.limit
        } && value.is_finite())
    }

    /// The violation, if the rule was broken (figures finite: see the module notes).
    pub(crate) fn violation(&self) -> Option<Violation> {
        let mut v = self.hit.clone()?;
        if !v.worst_value.is_finite() {
            v.non_finite = true;
            v.worst_value = if self.is_max { f64::MAX } else { -f64::MAX };
        }
        Some(v)
    }

    /// Whether `value` is worse than the worst so far, `worst` (a non-finite
    /// one is the worst of all, and stays).
    #[inline]
    fn worse(&self, value: f64, worst: f64) -> bool {
        worse_than(self.is_max, value, worst)
    }

    /// Fold in the findings of the same rule's track over the times right after this one's.
    pub(crate) fn merge_later(&mut self, later: Track) {
        let Some(b) = later.hit else { return };
        let worse = self
            .hit
            .as_ref()
            .is_some_and(|a| self.worse(b.worst_value, a.worst_value));
        match &mut self.hit {
            None => self.hit = Some(b),
            Some(a) => {
                a.last_t_s = b.last_t_s;
                a.samples += b.samples;
                if worse {
                    a.worst_value = b.worst_value;
                    a.worst_t_s = b.worst_t_s;
                    a.su_at_worst_m = b.su_at_worst_m;
                }
            }
        }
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
                    non_finite: false,
                })
            }
            Some(v) => {
                v.last_t_s = t;
                v.samples += 1;
                let worse = worse_than(self.is_max, value, v.worst_value);
                if worse {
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

    /// The time-scalable rules `s` breaks, as bits of their track indices (the
    /// same tests as [`Checker::see`]; nothing is recorded).
    #[inline]
    pub(crate) fn scalable_broken(&self, s: &Sample) -> u32 {
        let tr = &self.tracks;
        let mut bits = 0u32;
        let mut flag = |i: usize, broken: bool| bits |= u32::from(broken) << i;
        flag(T_MARGIN, tr[T_MARGIN].breaks(s.tension_margin_mps2));
        flag(T_MC_TENSION, tr[T_MC_TENSION].breaks(s.mc_tension_n));
        let a = s.su_acc_mps2;
        flag(
            T_SWING,
            !at_most(
                norm2(a[0], a[1]),
                s.tension_margin_mps2 * self.tan_swing_max,
            ) && tr[T_SWING].breaks(s.swing_rad()),
        );
        let f = s.mc_force_on_cu_n;
        flag(
            T_MC_SWING,
            !at_most(norm2(f[0], f[1]), -f[2] * self.tan_swing_max)
                && tr[T_MC_SWING].breaks(s.mc_swing_rad()),
        );
        flag(
            T_CU_SPEED,
            tr[T_CU_SPEED].breaks(norm2(s.cu_vel_mps[0], s.cu_vel_mps[1])),
        );
        flag(
            T_CU_ACCEL,
            tr[T_CU_ACCEL].breaks(norm2(s.cu_acc_mps2[0], s.cu_acc_mps2[1])),
        );
        flag(T_WINCH, tr[T_WINCH].breaks(s.mc_rate_mps.abs()));
        match self.model {
            Model::Double => flag(T_LINK, tr[T_LINK].breaks(s.link_tension_n)),
            Model::Planar => flag(T_PLANAR, tr[T_PLANAR].breaks(s.planar_residual_n.abs())),
            _ => {}
        }
        for k in 0..self.n_oc {
            flag(T_OC + k, tr[T_OC + k].breaks(s.oc_tension_n[k]));
        }
        bits
    }

    /// The rule of the lowest track index among `bits` (see [`Checker::scalable_broken`]).
    pub(crate) fn rule_of(&self, bits: u32) -> Option<String> {
        (bits != 0).then(|| self.tracks[bits.trailing_zeros() as usize].rule.clone())
    }

    /// Fold in the findings of a checker that saw the samples right after this one's.
    pub fn merge_later(&mut self, later: Checker) {
        for (mine, theirs) in self.tracks.iter_mut().zip(later.tracks) {
            mine.merge_later(theirs);
        }
    }

    /// The violations found so far, in rule order.
    pub fn violations(&self) -> Vec<Violation> {
        self.tracks.iter().filter_map(|t| t.violation()).collect()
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

/// Whether `value` is worse than `worst` for a rule bounding from above
/// (`is_max`) or below: a non-finite value is the worst of all, and stays.
#[inline]
fn worse_than(is_max: bool, value: f64, worst: f64) -> bool {
    worst.is_finite() && (!value.is_finite() || if is_max { value > worst } else { value < worst })
}

/// `v ≤ limit`, false for NaN.
#[inline(always)]
fn at_most(v: f64, limit: f64) -> bool {
    v <= limit
}
