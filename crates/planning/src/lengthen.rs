//! Lengthening automatic durations until a plan stops breaking what slowing
//! down can mend.
//!
//! How it works: the automatic duration of a segment is the shortest one at
//! which the cables' time-scalable rules hold; the crawler's gait (and, for a
//! segment from a moving state, those rules themselves) may still break
//! there. [`lengthen_until_feasible`] makes the plan, asks the caller which
//! durations to lengthen for what the plan broke, and makes it again, at most
//! [`LENGTHEN_MAX_STEPS`] times; each lengthening multiplies a duration by
//! [`LENGTHEN_FACTOR`] ([`lengthened_s`]). Planning whole moves
//! ([`crate::plan`]) and a live session's moves use this one rule.
//! The loop knows no plan type (it is generic), so this file depends on
//! nothing else of the layer.

/// Each lengthening multiplies an automatic duration by this (then rounds it
/// up to the millisecond).
pub const LENGTHEN_FACTOR: f64 = 1.2;

/// At most this many lengthenings, so at most one plan more is made.
pub const LENGTHEN_MAX_STEPS: usize = 12;

/// `duration_s` lengthened once: times [`LENGTHEN_FACTOR`], rounded up to the
/// millisecond, at most `max_s` (s).
pub fn lengthened_s(duration_s: f64, max_s: f64) -> f64 {
    ((duration_s * LENGTHEN_FACTOR * 1000.0).ceil() / 1000.0).min(max_s)
}

/// Make a plan with `durations`, and while `lengthen` lengthens some of them
/// for what the plan broke (it returns whether it did) make it again, at most
/// [`LENGTHEN_MAX_STEPS`] times; returns the last plan. `make` gets the plan
/// it replaces (`None` the first time), to reuse its memory.
pub fn lengthen_until_feasible<D, P, E>(
    durations: &mut D,
    mut make: impl FnMut(&D, Option<P>) -> Result<P, E>,
    mut lengthen: impl FnMut(&mut D, &P) -> bool,
) -> Result<P, E> {
    let mut previous = None;
    let mut steps = 0;
    loop {
        let plan = make(durations, previous.take())?;
        if steps >= LENGTHEN_MAX_STEPS || !lengthen(durations, &plan) {
            return Ok(plan);
        }
        steps += 1;
        previous = Some(plan);
    }
}
