//! A broken rule, as every input format reports it: the field's path, its
//! value as the message shows it, the rule; and the one way numbers are
//! written in messages.

use std::fmt;

/// A rule broken: the field's path, its value as messages show it, the rule.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Bad {
    /// The field's path (`moves[2].target_m`).
    pub field: String,
    /// The value as the message shows it.
    pub value: String,
    /// The rule it breaks.
    pub rule: String,
}

/// A number for messages: its shortest round-trip form, in exponent form when
/// that is long (`1e308`, not 309 digits; `1e-9`, not `0.000000001`).
pub fn fmt_num(v: f64) -> String {
    let plain = format!("{v}");
    if v.is_finite() && v != 0.0 && plain.len() > 12 {
        let exp = format!("{v:e}");
        if exp.len() < plain.len() {
            return exp;
        }
    }
    plain
}

/// A [`Bad`] from its parts.
pub fn bad(field: impl Into<String>, value: impl fmt::Display, rule: impl Into<String>) -> Bad {
    Bad {
        field: field.into(),
        value: value.to_string(),
        rule: rule.into(),
    }
}
