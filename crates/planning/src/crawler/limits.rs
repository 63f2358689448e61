//! The joint limits, checked at every sample of a gait, or streamed at any
//! times in order ([`GaitCheck`]).
//!
//! How it works: a pass over the CU in time order advances the phase with the
//! times (a hold's sine and cosine computed once), takes the joints from the
//! bar's state and the winch's ([`arm_state`]) and feeds each limit's
//! [`JointRule`]'s [`Track`] (a table keyed by the rule): the arm's length range, then the speed and acceleration of the
//! bar, the arm's turn and its extension. The bar's limits get a relative
//! tolerance of 1e-9: its rotations are timed to meet them exactly. Checks of
//! consecutive stretches of time merge ([`GaitCheck::merge_later`]), so the
//! planner's dense check runs them in parallel blocks.

use super::gait::{CuPath, Gait};
use super::kinematics::arm_state;
use crate::{Bound, Subject, Track, TrackKey, Tracks, Violation};
use acroboter_inputs::{Crawler, Scene};
use rayon::prelude::*;

/// The joint limits of one gait fed CU states in time order.
#[derive(Clone, Debug)]
pub struct GaitCheck<'g> {
    gait: &'g Gait,
    tracks: JointTracks,
    /// Index of the phase the last time fell in.
    k: usize,
    /// A hold's sine and cosine of the bar angle (phase `k`).
    hold_sc: Option<(f64, f64)>,
}

impl<'g> GaitCheck<'g> {
    /// The scene's joint limits for `gait`, nothing seen yet.
    pub fn new(scene: &Scene, gait: &'g Gait) -> GaitCheck<'g> {
        GaitCheck {
            gait,
            tracks: JointTracks::new(|rule| rule.track(&scene.crawler)),
            k: 0,
            hold_sc: None,
        }
    }

    /// Check the CU at `p` with velocity `v` and acceleration `a` at `t`
    /// (times in order; a first time anywhere).
    #[inline]
    pub fn see(&mut self, t: f64, p: [f64; 2], v: [f64; 2], a: [f64; 2]) {
        let phases = &self.gait.phases;
        if phases.is_empty() {
            return;
        }
        if self.k == 0 && phases[0].t1_s < t {
            // a first time past the first phase: find it at once
            self.k = phases
                .partition_point(|ph| ph.t1_s < t)
                .min(phases.len() - 1);
            self.hold_sc = None;
        }
        while self.k + 1 < phases.len() && phases[self.k].t1_s < t {
            self.k += 1;
            self.hold_sc = None;
        }
        let phase = &phases[self.k];
        let bar = phase.bar(t);
        let sc = if phase.is_rotation() {
            bar[0].sin_cos()
        } else {
            *self.hold_sc.get_or_insert_with(|| bar[0].sin_cos())
        };
        let j = arm_state(self.gait.spacing_m, phase.anchor, bar, sc, p, v, a).state;
        let at = [p[0], p[1], 0.0];
        let tr = &mut self.tracks;
        tr[JointRule::ArmLengthMin].see(t, j.q[2], at);
        tr[JointRule::ArmLengthMax].see(t, j.q[2], at);
        tr[JointRule::BarSpeed].see(t, j.qd[0].abs(), at);
        tr[JointRule::BarAccel].see(t, j.qdd[0].abs(), at);
        tr[JointRule::ArmTurnSpeed].see(t, j.qd[1].abs(), at);
        tr[JointRule::ArmTurnAccel].see(t, j.qdd[1].abs(), at);
        tr[JointRule::ArmExtensionSpeed].see(t, j.qd[2].abs(), at);
        tr[JointRule::ArmExtensionAccel].see(t, j.qdd[2].abs(), at);
    }

    /// Fold in the findings of a check that saw the times right after this one's.
    pub fn merge_later(&mut self, later: GaitCheck<'_>) {
        self.tracks.merge_later(later.tracks);
    }

    /// The joint limits broken so far, in rule order.
    pub fn violations(&self) -> Vec<Violation> {
        self.tracks.violations().collect()
    }
}

impl Gait {
    /// Check every sample against the joint limits (in parallel blocks whose
    /// findings merge in time order, as one pass would find them).
    pub(super) fn check(&mut self, scene: &Scene, cu: &(impl CuPath + ?Sized)) {
        const BLOCK: usize = 1024;
        let gait = &*self;
        let n = cu.len();
        let found = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .map(|b| {
                let mut check = GaitCheck::new(scene, gait);
                for i in b * BLOCK..((b + 1) * BLOCK).min(n) {
                    check.see(cu.t_s(i), cu.p(i), cu.v(i), cu.a(i));
                }
                check
            })
            .reduce_with(|mut a, b| {
                a.merge_later(b);
                a
            })
            .map(|c| c.violations())
            .unwrap_or_default();
        self.violations.extend(found);
    }
}
/// A joint limit of the crawler; its track is at its position in a
/// [`GaitCheck`]'s table, and violations are reported in this order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum JointRule {
    /// The telescopic arm's shortest length (q3).
    ArmLengthMin,
    /// The telescopic arm's longest length (q3).
    ArmLengthMax,
    /// The bar's angular speed (q1).
    BarSpeed,
    /// The bar's angular acceleration (q1).
    BarAccel,
    /// The arm's angular speed (q2).
    ArmTurnSpeed,
    /// The arm's angular acceleration (q2).
    ArmTurnAccel,
    /// The telescopic arm's speed (q3).
    ArmExtensionSpeed,
    /// The telescopic arm's acceleration (q3).
    ArmExtensionAccel,
}

/// A gait check's table: one track per [`JointRule`].
type JointTracks = Tracks<JointRule, { JointRule::ALL.len() }>;

impl JointRule {
    /// Every joint rule, in order.
    const ALL: [JointRule; 8] = [
        JointRule::ArmLengthMin,
        JointRule::ArmLengthMax,
        JointRule::BarSpeed,
        JointRule::BarAccel,
        JointRule::ArmTurnSpeed,
        JointRule::ArmTurnAccel,
        JointRule::ArmExtensionSpeed,
        JointRule::ArmExtensionAccel,
    ];

    /// The rule's track under the crawler's limits `c`, nothing seen yet (the
    /// CU's positions recorded).
    fn track(self, c: &Crawler) -> Track {
        use Bound::{Max, Min};
        const ARM_LENGTH: &str =
            "telescopic arm length (q3): no gait keeps the winch on the CU path";
        let (id, what, limit, bound, unit, ts) = match self {
            JointRule::ArmLengthMin => ("arm_length_min", ARM_LENGTH, c.arm_min_m, Min, "m", false),
            JointRule::ArmLengthMax => ("arm_length_max", ARM_LENGTH, c.arm_max_m, Max, "m", false),
            JointRule::BarSpeed => (
                "bar_speed",
                "bar angular speed (q1)",
                c.bar_speed_max_radps * (1.0 + 1e-9),
                Max,
                "rad/s",
                true,
            ),
            JointRule::BarAccel => (
                "bar_accel",
                "bar angular acceleration (q1)",
                c.bar_accel_max_radps2 * (1.0 + 1e-9),
                Max,
                "rad/s²",
                true,
            ),
            JointRule::ArmTurnSpeed => (
                "arm_turn_speed",
                "arm angular speed (q2)",
                c.arm_turn_speed_max_radps,
                Max,
                "rad/s",
                true,
            ),
            JointRule::ArmTurnAccel => (
                "arm_turn_accel",
                "arm angular acceleration (q2)",
                c.arm_turn_accel_max_radps2,
                Max,
                "rad/s²",
                true,
            ),
            JointRule::ArmExtensionSpeed => (
                "arm_extension_speed",
                "telescopic arm speed (q3)",
                c.arm_extension_speed_max_mps,
                Max,
                "m/s",
                true,
            ),
            JointRule::ArmExtensionAccel => (
                "arm_extension_accel",
                "telescopic arm acceleration (q3)",
                c.arm_extension_accel_max_mps2,
                Max,
                "m/s²",
                true,
            ),
        };
        Track::new(id, what, limit, bound, unit, ts).of(Subject::Cu)
    }
}

// `ALL` lists every joint rule at its own position.
const _: () = {
    let mut i = 0;
    while i < JointRule::ALL.len() {
        assert!(JointRule::ALL[i] as usize == i);
        i += 1;
    }
    assert!(JointRule::ArmExtensionAccel as usize + 1 == JointRule::ALL.len());
};

impl TrackKey for JointRule {
    const ALL: &'static [JointRule] = &JointRule::ALL;
    #[inline(always)]
    fn index(self) -> usize {
        self as usize
    }
}
