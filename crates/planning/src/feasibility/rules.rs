//! The rules a [`super::Checker`] tracks for every plan, one variant of
//! [`Rule`] each, in report order (the obstacles' rules, one per obstacle of
//! the scene, come after them).

use super::track::{Track, TrackKey, Tracks};
use super::Bound;
use acroboter_inputs::Limits;

/// A rule checked on every plan; its track is at its position in the
/// checker's table, and violations are reported in this order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Rule {
    /// The SU's `z̈ + g`, the main cable's tension margin.
    TensionMargin,
    /// The main cable's tension.
    McTension,
    /// The swing angle of the SU's load line.
    Swing,
    /// The swing angle of the main cable.
    McSwing,
    /// The CU's speed.
    CuSpeed,
    /// The CU's acceleration.
    CuAccel,
    /// The winch's speed.
    WinchSpeed,
    /// The main cable's shortest length.
    McLengthMin,
    /// The main cable's longest length.
    McLengthMax,
    /// The CU point's distance outside the crawler's reach.
    CuReach,
    /// The SU's clearance to the walls, floor and ceiling.
    RoomClearance,
    /// The CC–SU link's tension (the double model).
    LinkTension,
    /// The out-of-plane load the planar rod cannot carry (the planar model).
    PlanarOutOfPlane,
    /// Orienting cable 1's tension.
    Oc1Tension,
    /// Orienting cable 2's tension.
    Oc2Tension,
    /// Orienting cable 3's tension.
    Oc3Tension,
}

/// The checker's table: one track per [`Rule`].
pub(crate) type RuleTracks = Tracks<Rule, { Rule::COUNT }>;

impl Rule {
    /// Every rule, in order.
    pub(crate) const ALL: [Rule; 16] = [
        Rule::TensionMargin,
        Rule::McTension,
        Rule::Swing,
        Rule::McSwing,
        Rule::CuSpeed,
        Rule::CuAccel,
        Rule::WinchSpeed,
        Rule::McLengthMin,
        Rule::McLengthMax,
        Rule::CuReach,
        Rule::RoomClearance,
        Rule::LinkTension,
        Rule::PlanarOutOfPlane,
        Rule::Oc1Tension,
        Rule::Oc2Tension,
        Rule::Oc3Tension,
    ];

    /// How many rules there are.
    pub(crate) const COUNT: usize = Rule::ALL.len();

    /// The orienting cables' tension rules, cable 1 first.
    pub(crate) const OC_TENSION: [Rule; 3] = [Rule::Oc1Tension, Rule::Oc2Tension, Rule::Oc3Tension];

    /// The rule's bit in a set of rules (bit `rule as usize`).
    #[inline(always)]
    pub(crate) const fn bit(self) -> u32 {
        1 << self as u32
    }

    /// The rule's track under `l`, nothing seen yet.
    pub(crate) fn track(self, l: &Limits) -> Track {
        use Bound::{Max, Min};
        let (id, what, limit, bound, unit, ts) = match self {
            Rule::TensionMargin => (
                "tension_margin",
                "SU z̈ + g (MC tension margin)",
                l.tension_margin_min_mps2,
                Min,
                "m/s²",
                true,
            ),
            Rule::McTension => (
                "mc_tension",
                "MC tension",
                l.cable_tension_min_n,
                Min,
                "N",
                true,
            ),
            Rule::Swing => (
                "swing",
                "swing angle of the SU's load line",
                l.swing_max_rad,
                Max,
                "rad",
                true,
            ),
            Rule::McSwing => (
                "mc_swing",
                "swing angle of the MC",
                l.swing_max_rad,
                Max,
                "rad",
                true,
            ),
            Rule::CuSpeed => ("cu_speed", "CU speed", l.cu_speed_max_mps, Max, "m/s", true),
            Rule::CuAccel => (
                "cu_accel",
                "CU acceleration",
                l.cu_accel_max_mps2,
                Max,
                "m/s²",
                true,
            ),
            Rule::WinchSpeed => (
                "winch_speed",
                "winch speed |dl/dt|",
                l.winch_speed_max_mps,
                Max,
                "m/s",
                true,
            ),
            Rule::McLengthMin => (
                "mc_length_min",
                "MC length",
                l.mc_length_min_m,
                Min,
                "m",
                false,
            ),
            Rule::McLengthMax => (
                "mc_length_max",
                "MC length",
                l.mc_length_max_m,
                Max,
                "m",
                false,
            ),
            Rule::CuReach => (
                "cu_reach",
                "distance of the CU point outside the crawler's reach over the grid",
                0.0,
                Max,
                "m",
                false,
            ),
            Rule::RoomClearance => (
                "room_clearance",
                "SU clearance to the walls, floor and ceiling",
                l.clearance_min_m,
                Min,
                "m",
                false,
            ),
            Rule::LinkTension => (
                "link_tension",
                "CC–SU link tension",
                l.cable_tension_min_n,
                Min,
                "N",
                true,
            ),
            Rule::PlanarOutOfPlane => (
                "planar_out_of_plane",
                "out-of-plane load the planar rod cannot carry (|residual|)",
                1e-6,
                Max,
                "N",
                true,
            ),
            Rule::Oc1Tension => (
                "oc1_tension",
                "orienting cable 1 tension",
                l.cable_tension_min_n,
                Min,
                "N",
                true,
            ),
            Rule::Oc2Tension => (
                "oc2_tension",
                "orienting cable 2 tension",
                l.cable_tension_min_n,
                Min,
                "N",
                true,
            ),
            Rule::Oc3Tension => (
                "oc3_tension",
                "orienting cable 3 tension",
                l.cable_tension_min_n,
                Min,
                "N",
                true,
            ),
        };
        Track::new(id, what, limit, bound, unit, ts)
    }
}

// `ALL` lists every rule at its own position.
const _: () = {
    let mut i = 0;
    while i < Rule::COUNT {
        assert!(Rule::ALL[i] as usize == i);
        i += 1;
    }
    assert!(Rule::Oc3Tension as usize + 1 == Rule::COUNT);
};

impl TrackKey for Rule {
    const ALL: &'static [Rule] = &Rule::ALL;
    #[inline(always)]
    fn index(self) -> usize {
        self as usize
    }
}
