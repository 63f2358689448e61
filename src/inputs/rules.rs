//! A broken rule, as every input format reports it, and the rules that moves
//! and programs share.
//!
//! How it works: a check returns [`Bad`] (the field's path, its value as the
//! message shows it, the rule); the format that ran it adds where the value
//! came from (the file, line and column, or the override) and wraps it in its
//! own error. The shared rules keep one wording for the same thing in every
//! file: an SU position hangs below the winch exit, a segment's duration is a
//! positive number of seconds or `Auto`, a dwell is a finite time ≥ 0.

use std::fmt;

/// A rule broken: the field's path, its value as messages show it, the rule.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Bad {
    pub(crate) field: String,
    pub(crate) value: String,
    pub(crate) rule: String,
}

/// A [`Bad`] from its parts.
pub(crate) fn bad(
    field: impl Into<String>,
    value: impl fmt::Display,
    rule: impl Into<String>,
) -> Bad {
    Bad {
        field: field.into(),
        value: value.to_string(),
        rule: rule.into(),
    }
}

/// An SU position, world frame, m: finite, and below the winch exit (z < 0).
pub(crate) fn check_position(field: &str, p: [f64; 3]) -> Result<(), Bad> {
    for (a, v) in p.iter().enumerate() {
        if !v.is_finite() {
            return Err(bad(
                format!("{field}[{a}]"),
                v,
                "must be a finite number (m)",
            ));
        }
    }
    if p[2] >= 0.0 {
        return Err(bad(
            format!("{field}[2]"),
            p[2],
            "the SU hangs below the winch exit: z must be < 0 m",
        ));
    }
    Ok(())
}

/// A segment's duration, `Seconds(s)` with `s` finite and > 0 or `Auto`, given
/// as its seconds (`None`: `Auto`).
pub(crate) fn check_duration(field: String, seconds: Option<f64>) -> Result<(), Bad> {
    if let Some(s) = seconds {
        if !(s.is_finite() && s > 0.0) {
            return Err(bad(
                field,
                format!("Seconds({s})"),
                "must be a finite number of seconds > 0, or Auto",
            ));
        }
    }
    Ok(())
}

/// A rest (a dwell, a settling time), s: finite and ≥ 0.
pub(crate) fn check_rest(field: String, s: f64) -> Result<(), Bad> {
    if !(s.is_finite() && s >= 0.0) {
        return Err(bad(field, s, "must be a finite number of seconds ≥ 0"));
    }
    Ok(())
}
