//! A broken rule, as every input format reports it, and the rules that moves
//! and programs share.
//!
//! How it works: a check returns [`Bad`] (the field's path, its value as the
//! message shows it, the rule); the format that ran it adds where the value
//! came from (the file, line and column, or the override) and wraps it in its
//! own error. The shared rules keep one wording for the same thing in every
//! file: an SU position hangs below the winch exit, a segment's duration is a
//! positive number of seconds or `Auto`, a dwell is a finite time ≥ 0.

pub(crate) use super::bad::{bad, fmt_num, Bad};
use super::ranges::{range_of, within};

/// An SU position, world frame, m: each coordinate within the range of
/// `position_m.#`, and below the winch exit (z < 0). Whether it lies in the
/// room is the scene's to say ([`crate::Scene::check_in_room`]).
pub(crate) fn check_position(field: &str, p: [f64; 3]) -> Result<(), Bad> {
    for (a, v) in p.iter().enumerate() {
        within("position_m.#", format!("{field}[{a}]"), *v)?;
    }
    if p[2] >= 0.0 {
        return Err(bad(
            format!("{field}[2]"),
            fmt_num(p[2]),
            "the SU hangs below the winch exit: z must be < 0 m",
        ));
    }
    Ok(())
}

/// A segment's duration, `Seconds(s)` with `s` within the range of
/// `move.duration_s`, or `Auto`, given as its seconds (`None`: `Auto`).
pub(crate) fn check_duration(field: String, seconds: Option<f64>) -> Result<(), Bad> {
    if let Some(s) = seconds {
        let r = range_of("move.duration_s").filter(|r| r.holds(s));
        if r.is_none() {
            return Err(bad(
                field,
                format!("Seconds({})", fmt_num(s)),
                format!(
                    "must be Auto or a number of seconds {}",
                    range_of("move.duration_s").map_or(String::new(), |r| r.to_string())
                ),
            ));
        }
    }
    Ok(())
}

/// A rest (a dwell, a settling time), s: within the range of `rest_s`.
pub(crate) fn check_rest(field: String, s: f64) -> Result<(), Bad> {
    within("rest_s", field, s)
}

/// A time on the session clock, s: within the range of `time_s`.
pub(crate) fn check_time(field: String, t: f64) -> Result<(), Bad> {
    within("time_s", field, t)
}

/// A force on the SU, world frame, N: each component within `force_n.#`.
pub(crate) fn check_force(field: String, f: [f64; 3]) -> Result<(), Bad> {
    for (a, v) in f.iter().enumerate() {
        within("force_n.#", format!("{field}[{a}]"), *v)?;
    }
    Ok(())
}
