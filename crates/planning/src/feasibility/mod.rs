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
mod rules;
mod track;

pub(crate) use geometry::{cylinder_box_distance_m, Reach};
pub(crate) use track::{Track, TrackKey, Tracks};

use crate::{norm2, Model, Sample};
use acroboter_inputs::Scene;
use rules::{Rule, RuleTracks};
use serde::Serialize;

/// Which way a rule bounds its value; written `max` or `min`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Bound {
    /// The value must not exceed the limit (`max`).
    Max,
    /// The value must not fall under the limit (`min`).
    Min,
}

impl Bound {
    /// The name in reports and files: `max` or `min`.
    pub const fn as_str(self) -> &'static str {
        match self {
            Bound::Max => "max",
            Bound::Min => "min",
        }
    }
}

impl std::fmt::Display for Bound {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.as_str())
    }
}

/// Whose position a violation records; written `SU` or `CU`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Subject {
    /// The swinging unit's centre of mass (`SU`).
    #[serde(rename = "SU")]
    Su,
    /// The climbing unit's point, the winch (`CU`): the crawler's rules.
    #[serde(rename = "CU")]
    Cu,
}

impl Subject {
    /// The name in reports and files: `SU` or `CU`.
    pub const fn as_str(self) -> &'static str {
        match self {
            Subject::Su => "SU",
            Subject::Cu => "CU",
        }
    }
}

impl std::fmt::Display for Subject {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.as_str())
    }
}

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
    /// Whether the value must not exceed the limit or not fall under it.
    pub bound: Bound,
    /// Unit of `worst_value` and `limit` ("m/s", "N", …).
    pub unit: &'static str,
    /// Check points at which it is broken (the dense check's, not the output samples).
    pub samples: usize,
    /// Whether slowing the move down can cure it.
    pub time_scalable: bool,
    /// Where the SU (or, for crawler rules, the CU point) was at the worst instant, m.
    pub su_at_worst_m: [f64; 3],
    /// Whose position `su_at_worst_m` is.
    pub subject: Subject,
    /// Whether the worst value was not a finite number (overflow, or no valid
    /// answer of the model); `worst_value` is then ±`f64::MAX` on the breaking side.
    pub non_finite: bool,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let rel = match self.bound {
            Bound::Max => "above the maximum",
            Bound::Min => "below the minimum",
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

/// Checks samples against a scene's limits for one model.
#[derive(Clone, Debug)]
pub struct Checker {
    model: Model,
    /// One track per [`Rule`].
    tracks: RuleTracks,
    /// The clearance to each obstacle: its box and its track, in scene order.
    obstacles: Vec<Obstacle>,
    /// How many orienting cables the model has.
    n_oc: usize,
    room_min: [f64; 3],
    room_max: [f64; 3],
    plate_r: f64,
    plate_half_t: f64,
    reach: Reach,
    tan_swing_max: f64,
}

/// An obstacle's box and the track of the SU's clearance to it.
#[derive(Clone, Debug)]
struct Obstacle {
    min_m: [f64; 3],
    max_m: [f64; 3],
    track: Track,
}

impl Checker {
    /// Every limit of `scene` that applies to `model`, nothing seen yet.
    pub fn new(scene: &Scene, model: Model) -> Checker {
        let l = &scene.limits;
        let (room_min, room_max) = scene.room_bounds_m();
        Checker {
            model,
            tracks: RuleTracks::new(|rule| rule.track(l)),
            obstacles: scene
                .obstacles
                .iter()
                .map(|o| Obstacle {
                    min_m: o.min_m,
                    max_m: o.max_m,
                    track: Track::new(
                        &format!("obstacle:{}", o.name),
                        &format!("SU clearance to obstacle `{}`", o.name),
                        l.clearance_min_m,
                        Bound::Min,
                        "m",
                        false,
                    ),
                })
                .collect(),
            n_oc: model.orienting_cables(),
            room_min,
            room_max,
            plate_r: scene.su.plate_radius_m,
            plate_half_t: 0.5 * scene.su.plate_thickness_m,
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
        tr[Rule::TensionMargin].see(t, s.tension_margin_mps2, su);
        tr[Rule::McTension].see(t, s.mc_tension_n, su);
        // Swing: compare tangents (no atan2 unless broken; NaN counts as broken).
        let a = s.su_acc_mps2;
        if !at_most(
            norm2(a[0], a[1]),
            s.tension_margin_mps2 * self.tan_swing_max,
        ) {
            tr[Rule::Swing].see(t, s.swing_rad(), su);
        }
        let f = s.mc_force_on_cu_n;
        if !at_most(norm2(f[0], f[1]), -f[2] * self.tan_swing_max) {
            tr[Rule::McSwing].see(t, s.mc_swing_rad(), su);
        }
        tr[Rule::CuSpeed].see(t, norm2(s.cu_vel_mps[0], s.cu_vel_mps[1]), su);
        tr[Rule::CuAccel].see(t, norm2(s.cu_acc_mps2[0], s.cu_acc_mps2[1]), su);
        tr[Rule::WinchSpeed].see(t, s.mc_rate_mps.abs(), su);
        tr[Rule::McLengthMin].see(t, s.mc_length_m, su);
        tr[Rule::McLengthMax].see(t, s.mc_length_m, su);
        tr[Rule::CuReach].see(t, self.reach.deficit_m(s.cu_m[0], s.cu_m[1]), su);
        // Room: the SU cylinder inside the box.
        let r = self.plate_r;
        let ht = self.plate_half_t;
        let room = (su[0] - r - self.room_min[0])
            .min(self.room_max[0] - su[0] - r)
            .min(su[1] - r - self.room_min[1])
            .min(self.room_max[1] - su[1] - r)
            .min(su[2] - ht - self.room_min[2])
            .min(self.room_max[2] - su[2] - ht);
        tr[Rule::RoomClearance].see(t, room, su);
        match (self.model, s.link_tension_n, s.planar_residual_n) {
            (Model::Double, Some(l), _) => tr[Rule::LinkTension].see(t, l, su),
            (Model::Planar, _, Some(r)) => tr[Rule::PlanarOutOfPlane].see(t, r.abs(), su),
            _ => {}
        }
        for (k, &rule) in Rule::OC_TENSION.iter().take(self.n_oc).enumerate() {
            tr[rule].see(t, s.oc_tension_n[k], su);
        }
        for o in &mut self.obstacles {
            let c = cylinder_box_distance_m(su, r, ht, &o.min_m, &o.max_m);
            o.track.see(t, c, su);
        }
    }

    /// The time-scalable rules `s` breaks, as bits ([`Rule::bit`]; the same
    /// tests as [`Checker::see`]; nothing is recorded).
    #[inline]
    pub(crate) fn scalable_broken(&self, s: &Sample) -> u32 {
        let tr = &self.tracks;
        let mut bits = 0u32;
        let mut flag = |rule: Rule, broken: bool| bits |= u32::from(broken) * rule.bit();
        flag(
            Rule::TensionMargin,
            tr[Rule::TensionMargin].breaks(s.tension_margin_mps2),
        );
        flag(Rule::McTension, tr[Rule::McTension].breaks(s.mc_tension_n));
        let a = s.su_acc_mps2;
        flag(
            Rule::Swing,
            !at_most(
                norm2(a[0], a[1]),
                s.tension_margin_mps2 * self.tan_swing_max,
            ) && tr[Rule::Swing].breaks(s.swing_rad()),
        );
        let f = s.mc_force_on_cu_n;
        flag(
            Rule::McSwing,
            !at_most(norm2(f[0], f[1]), -f[2] * self.tan_swing_max)
                && tr[Rule::McSwing].breaks(s.mc_swing_rad()),
        );
        flag(
            Rule::CuSpeed,
            tr[Rule::CuSpeed].breaks(norm2(s.cu_vel_mps[0], s.cu_vel_mps[1])),
        );
        flag(
            Rule::CuAccel,
            tr[Rule::CuAccel].breaks(norm2(s.cu_acc_mps2[0], s.cu_acc_mps2[1])),
        );
        flag(
            Rule::WinchSpeed,
            tr[Rule::WinchSpeed].breaks(s.mc_rate_mps.abs()),
        );
        match self.model {
            Model::Double => flag(
                Rule::LinkTension,
                s.link_tension_n
                    .is_some_and(|l| tr[Rule::LinkTension].breaks(l)),
            ),
            Model::Planar => flag(
                Rule::PlanarOutOfPlane,
                s.planar_residual_n
                    .is_some_and(|r| tr[Rule::PlanarOutOfPlane].breaks(r.abs())),
            ),
            _ => {}
        }
        for (k, &rule) in Rule::OC_TENSION.iter().take(self.n_oc).enumerate() {
            flag(rule, tr[rule].breaks(s.oc_tension_n[k]));
        }
        bits
    }

    /// The id of the first rule, in rule order, among `bits` (see
    /// [`Checker::scalable_broken`]).
    pub(crate) fn rule_of(&self, bits: u32) -> Option<String> {
        RuleTracks::first(bits).map(|rule| self.tracks[rule].rule().to_string())
    }

    /// Fold in the findings of a checker that saw the samples right after this one's.
    pub fn merge_later(&mut self, later: Checker) {
        self.tracks.merge_later(later.tracks);
        for (mine, theirs) in self.obstacles.iter_mut().zip(later.obstacles) {
            mine.track.merge_later(theirs.track);
        }
    }

    /// Every track: the rules' in rule order, then the obstacles'.
    fn all_tracks(&self) -> impl Iterator<Item = &Track> {
        self.tracks
            .iter()
            .chain(self.obstacles.iter().map(|o| &o.track))
    }

    /// The violations found so far, in rule order.
    pub fn violations(&self) -> Vec<Violation> {
        self.all_tracks().filter_map(Track::violation).collect()
    }

    /// Whether any rule is broken.
    pub fn any(&self) -> bool {
        self.all_tracks().any(Track::is_broken)
    }

    /// Whether any time-scalable rule is broken.
    pub fn any_time_scalable(&self) -> bool {
        self.all_tracks()
            .any(|t| t.time_scalable() && t.is_broken())
    }
}

/// `v ≤ limit`, false for NaN.
#[inline(always)]
fn at_most(v: f64, limit: f64) -> bool {
    v <= limit
}
