//! One rule tracked over a time series ([`Track`]), and a fixed table of
//! tracks keyed by a rule enum ([`Tracks`]).
//!
//! How it works: a track keeps the first and last time its rule was broken,
//! the worst value and where; tracks of consecutive stretches of time merge.
//! A [`Tracks`] table holds one track per variant of its key ([`TrackKey`]),
//! at the variant's position, so a rule's track is found by indexing with the
//! rule and the rules' order is the enum's.

use super::{Bound, Subject, Violation};
use std::marker::PhantomData;
use std::ops::{Index, IndexMut};

/// One rule tracked over a time series: `see` each value in time order, then
/// `violation()` says whether, when and how badly it was broken.
#[derive(Clone, Debug)]
pub(crate) struct Track {
    rule: String,
    what: String,
    limit: f64,
    bound: Bound,
    unit: &'static str,
    time_scalable: bool,
    hit: Option<Violation>,
    /// Whose position is recorded with the worst value.
    subject: Subject,
}

impl Track {
    /// `bound`: whether the value must not exceed `limit` or not fall under it.
    /// `ts`: whether slowing the move down can cure it. The positions recorded
    /// are the SU's (see [`Track::of`]).
    pub(crate) fn new(
        rule: &str,
        what: &str,
        limit: f64,
        bound: Bound,
        unit: &'static str,
        ts: bool,
    ) -> Track {
        Track {
            rule: rule.into(),
            what: what.into(),
            limit,
            bound,
            unit,
            time_scalable: ts,
            hit: None,
            subject: Subject::Su,
        }
    }

    /// The track with the positions it records being `subject`'s.
    pub(crate) fn of(mut self, subject: Subject) -> Track {
        self.subject = subject;
        self
    }

    /// Record `value` at `t`; a value that is not finite counts as broken (NaN:
    /// the model has no valid answer there; ±∞: an overflow).
    #[inline(always)]
    pub(crate) fn see(&mut self, t: f64, value: f64, at: [f64; 3]) {
        if self.breaks(value) {
            self.broken(t, value, at);
        }
    }

    /// Whether `value` breaks the rule (what [`Track::see`] records).
    #[inline(always)]
    pub(crate) fn breaks(&self, value: f64) -> bool {
        !(match self.bound {
            Bound::Max => value <= self.limit,
            Bound::Min => value >= self.limit,
        } && value.is_finite())
    }

    /// The rule's machine-readable id.
    pub(crate) fn rule(&self) -> &str {
        &self.rule
    }

    /// Whether the rule was broken.
    pub(crate) fn is_broken(&self) -> bool {
        self.hit.is_some()
    }

    /// Whether slowing the move down can cure the rule.
    pub(crate) fn time_scalable(&self) -> bool {
        self.time_scalable
    }

    /// The violation, if the rule was broken (figures finite: see the
    /// feasibility module's notes).
    pub(crate) fn violation(&self) -> Option<Violation> {
        let mut v = self.hit.clone()?;
        if !v.worst_value.is_finite() {
            v.non_finite = true;
            v.worst_value = match self.bound {
                Bound::Max => f64::MAX,
                Bound::Min => -f64::MAX,
            };
        }
        Some(v)
    }

    /// Fold in the findings of the same rule's track over the times right after this one's.
    pub(crate) fn merge_later(&mut self, later: Track) {
        let Some(b) = later.hit else { return };
        let bound = self.bound;
        match &mut self.hit {
            None => self.hit = Some(b),
            Some(a) => {
                a.last_t_s = b.last_t_s;
                a.samples += b.samples;
                if worse_than(bound, b.worst_value, a.worst_value) {
                    a.worst_value = b.worst_value;
                    a.worst_t_s = b.worst_t_s;
                    a.su_at_worst_m = b.su_at_worst_m;
                }
            }
        }
    }

    #[cold]
    #[inline(never)]
    fn broken(&mut self, t: f64, value: f64, at: [f64; 3]) {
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
                    bound: self.bound,
                    unit: self.unit,
                    samples: 1,
                    time_scalable: self.time_scalable,
                    su_at_worst_m: at,
                    subject: self.subject,
                    non_finite: false,
                })
            }
            Some(v) => {
                v.last_t_s = t;
                v.samples += 1;
                if worse_than(self.bound, value, v.worst_value) {
                    v.worst_value = value;
                    v.worst_t_s = t;
                    v.su_at_worst_m = at;
                }
            }
        }
    }
}

/// Whether `value` is worse than `worst` for a rule bounded by `bound`: a
/// non-finite value is the worst of all, and stays.
#[inline]
fn worse_than(bound: Bound, value: f64, worst: f64) -> bool {
    worst.is_finite()
        && (!value.is_finite()
            || match bound {
                Bound::Max => value > worst,
                Bound::Min => value < worst,
            })
}

/// The key of a [`Tracks`] table: an enum of rules, each variant's position
/// (`variant as usize`) its track's.
pub(crate) trait TrackKey: Copy + 'static {
    /// Every key, in order (`ALL[k.index()] == k`).
    const ALL: &'static [Self];
    /// The key's position in the table.
    fn index(self) -> usize;
}

/// One [`Track`] per key of `K` (`N` of them), in the keys' order.
#[derive(Clone, Debug)]
pub(crate) struct Tracks<K, const N: usize> {
    tracks: [Track; N],
    key: PhantomData<fn() -> K>,
}

impl<K: TrackKey, const N: usize> Tracks<K, N> {
    /// The table of `track(key)` for every key.
    pub(crate) fn new(mut track: impl FnMut(K) -> Track) -> Self {
        const { assert!(N <= 32, "a rule is a bit of a u32 (see Tracks::first)") };
        assert_eq!(K::ALL.len(), N, "one track per key");
        Tracks {
            tracks: std::array::from_fn(|i| track(K::ALL[i])),
            key: PhantomData,
        }
    }

    /// The tracks, in the keys' order.
    pub(crate) fn iter(&self) -> std::slice::Iter<'_, Track> {
        self.tracks.iter()
    }

    /// The key of the lowest position among `bits` (bit `k.index()` for key
    /// `k`); `None` when no bit is set.
    pub(crate) fn first(bits: u32) -> Option<K> {
        (bits != 0).then(|| K::ALL[bits.trailing_zeros() as usize])
    }

    /// Fold in the findings of a table that saw the times right after this one's.
    pub(crate) fn merge_later(&mut self, later: Tracks<K, N>) {
        for (mine, theirs) in self.tracks.iter_mut().zip(later.tracks) {
            mine.merge_later(theirs);
        }
    }

    /// The violations found so far, in the keys' order.
    pub(crate) fn violations(&self) -> impl Iterator<Item = Violation> + '_ {
        self.tracks.iter().filter_map(Track::violation)
    }
}

impl<K: TrackKey, const N: usize> Index<K> for Tracks<K, N> {
    type Output = Track;
    #[inline(always)]
    fn index(&self, key: K) -> &Track {
        &self.tracks[key.index()]
    }
}

impl<K: TrackKey, const N: usize> IndexMut<K> for Tracks<K, N> {
    #[inline(always)]
    fn index_mut(&mut self, key: K) -> &mut Track {
        &mut self.tracks[key.index()]
    }
}
