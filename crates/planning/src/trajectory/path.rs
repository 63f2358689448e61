//! A trajectory as segments in sequence, and replanning it mid-move.
//!
//! How it works: each segment starts where and when the previous one ends; a
//! time finds its segment by bisection. Replanning keeps the path up to the
//! switch (the segment in progress restated over its shorter interval, the
//! same polynomial) and appends a from-state segment to the new target, so the
//! path stays `Cᵏ` across the switch.

use super::{Derivs, Segment, TrajectoryError, MAX_ORDER, NDERIV};

/// A sequence of segments, each starting where and when the previous ends.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    /// The segments, in time order.
    pub segments: Vec<Segment>,
}

impl Path {
    /// An empty path (segments are added with [`Path::push`]).
    pub fn new() -> Path {
        Path {
            segments: Vec::new(),
        }
    }

    /// Append a segment; its start time must equal the path's end time.
    pub fn push(&mut self, seg: Segment) {
        debug_assert!((seg.t0_s - self.duration_s()).abs() < 1e-9);
        self.segments.push(seg);
    }

    /// Total duration, s.
    pub fn duration_s(&self) -> f64 {
        self.segments.last().map_or(0.0, |s| s.t1_s())
    }

    /// Index of the segment that holds `t` (the later one at a join).
    pub fn segment_index(&self, t_s: f64) -> usize {
        let idx = self.segments.partition_point(|s| s.t0_s <= t_s);
        idx.saturating_sub(1)
            .min(self.segments.len().saturating_sub(1))
    }

    /// Index of the segment that holds `t`, the earlier one at a join (so a sample
    /// at a segment's end time is evaluated on that segment).
    #[inline]
    pub fn segment_index_before(&self, t_s: f64) -> usize {
        let idx = self.segments.partition_point(|s| s.t1_s() < t_s);
        idx.min(self.segments.len().saturating_sub(1))
    }

    /// Position and derivatives at `t`; before the start and after the end the SU is at rest there.
    pub fn eval(&self, t_s: f64) -> Derivs {
        self.eval_upto(t_s, MAX_ORDER)
    }

    /// [`Path::eval`] for orders `0..=max_order` only (higher ones are zero).
    pub fn eval_upto(&self, t_s: f64, max_order: usize) -> Derivs {
        if self.segments.is_empty() {
            return [[0.0; NDERIV]; 3];
        }
        let i = self.segment_index(t_s);
        let seg = &self.segments[i];
        if t_s > seg.t1_s() || t_s < seg.t0_s {
            let mut d = seg.eval_upto(t_s.clamp(seg.t0_s, seg.t1_s()), max_order);
            for axis in d.iter_mut() {
                for v in axis.iter_mut().skip(1) {
                    *v = 0.0;
                }
            }
            return d;
        }
        seg.eval_upto(t_s, max_order)
    }

    /// Start time of each join between segments, s.
    pub fn join_times_s(&self) -> Vec<f64> {
        self.segments.iter().skip(1).map(|s| s.t0_s).collect()
    }

    /// Derivatives just before (from the earlier segment) and just after a join.
    pub fn eval_at_join(&self, join: usize) -> (Derivs, Derivs) {
        let before = &self.segments[join];
        let after = &self.segments[join + 1];
        (before.eval(before.t1_s()), after.eval(after.t0_s))
    }

    /// The path up to `t_switch_s`, then from the motion there to rest at `target`
    /// over `duration_s`, continuous up to order `k` at the switch.
    pub fn replanned(
        &self,
        t_switch_s: f64,
        target: [f64; 3],
        duration_s: f64,
        k: usize,
    ) -> Result<Path, TrajectoryError> {
        if !(duration_s.is_finite() && duration_s > 0.0) {
            return Err(TrajectoryError::Duration {
                index: self.segments.len(),
                duration_s,
            });
        }
        let state = self.eval(t_switch_s);
        let mut kept: Vec<Segment> = Vec::new();
        for seg in &self.segments {
            if seg.t0_s >= t_switch_s {
                break;
            }
            let mut s = seg.clone();
            if s.t1_s() > t_switch_s {
                // Keep the polynomial (normalised by its own duration) but cut it short:
                // re-express it as a from-state segment would lose nothing, but keeping the
                // original table is exact; only the reported end changes.
                s = s.cut_at(t_switch_s);
            }
            kept.push(s);
        }
        let seg = Segment::from_state(t_switch_s, duration_s, &state, target, k)?;
        kept.push(seg);
        Ok(Path { segments: kept })
    }
}

impl Default for Path {
    fn default() -> Self {
        Path::new()
    }
}
