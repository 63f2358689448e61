//! The run budget: how much memory and time one run of a command may take,
//! checked before anything is allocated.
//!
//! How it works: every command works out, from its inputs, what it is about
//! to hold (plan samples, gait tables, simulated steps and recorded rows,
//! frames, anchor-grid cells, a session's history) and asks
//! [`Budget::check`] (memory: a count times the bytes of each) or
//! [`Budget::check_steps`] / [`Budget::check_frames`] (time: plant steps and
//! frames, which cost time more than memory) before it allocates or loops. A
//! count is a float so that one computed from a hostile input (`1e308 Hz`,
//! `1e-300 rad/s²`) is refused as what it is, never wrapped or saturated
//! into an allocation; [`count_of`] is the one float → `usize` conversion.
//!
//! The default is [`DEFAULT_BUDGET_MB`] MiB for any one run, with
//! [`DEFAULT_MAX_STEPS`] plant steps and [`DEFAULT_MAX_FRAMES`] frames; the
//! command line's `--budget-mb` scales all three in proportion.

/// The default memory budget of one run, MiB (1 GiB).
pub const DEFAULT_BUDGET_MB: f64 = 1024.0;

/// Plant steps one run may take at the default budget (5.5 h at 1 kHz; a few
/// minutes of wall time on the reference plants).
pub const DEFAULT_MAX_STEPS: f64 = 2e7;

/// Frames one run may draw at the default budget (55 min at 30 frames/s).
pub const DEFAULT_MAX_FRAMES: f64 = 1e5;

const MIB: f64 = 1024.0 * 1024.0;

/// How much one run may hold and do (see the module notes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    /// Bytes one run may hold.
    pub bytes: f64,
    /// Plant steps one run may take.
    pub steps: f64,
    /// Frames one run may draw.
    pub frames: f64,
}

impl Default for Budget {
    fn default() -> Self {
        Budget::DEFAULT
    }
}

/// A run that would go over its budget, or a count that is no number.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", self.message())]
pub struct BudgetError {
    /// What would be held or done, e.g. `plan`.
    pub what: String,
    /// How many (a float: it may be huge, infinite or NaN).
    pub count: f64,
    /// Of what, e.g. `samples`.
    pub unit: &'static str,
    /// Bytes of each (0 for a count of steps or frames).
    pub bytes_each: f64,
    /// The budget it is over: bytes, or the most steps or frames.
    pub budget: f64,
    /// What the user can do about it.
    pub hint: String,
}

impl BudgetError {
    fn message(&self) -> String {
        let count = show_count(self.count);
        if self.bytes_each > 0.0 {
            format!(
                "{}: {count} {} × {} = {}, over the run budget of {} ({}, or raise --budget-mb)",
                self.what,
                self.unit,
                show_bytes(self.bytes_each),
                show_bytes(self.count * self.bytes_each),
                show_bytes(self.budget),
                self.hint
            )
        } else {
            format!(
                "{}: {count} {}, over the run budget of {} {} ({}, or raise --budget-mb)",
                self.what,
                self.unit,
                show_count(self.budget),
                self.unit,
                self.hint
            )
        }
    }
}

/// A count for people: whole below 1e12, else in exponent form.
fn show_count(n: f64) -> String {
    if n.is_finite() && n.abs() < 1e12 {
        format!("{}", n.ceil())
    } else {
        format!("{n:e}")
    }
}

/// Bytes a rendered frame holds a pixel at once: the 4× multisampled colour
/// and depth attachments (16 B + 16 B), the resolved frame and its read-back
/// copy (4 B + 4 B), and up to six frames of RGBA on their way to PNG (24 B).
pub const FRAME_BYTES_PER_PX: usize = 64;

/// Bytes for people, in binary units (1.0 GiB = 2³⁰ B).
pub fn show_bytes(b: f64) -> String {
    if !b.is_finite() {
        return format!("{b} B");
    }
    for (unit, size) in [("TiB", MIB * MIB), ("GiB", MIB * 1024.0), ("MiB", MIB)] {
        if b >= size {
            let v = b / size;
            return if v >= 1e6 {
                format!("{v:.1e} {unit}")
            } else {
                format!("{v:.1} {unit}")
            };
        }
    }
    if b >= 1024.0 {
        format!("{:.1} KiB", b / 1024.0)
    } else {
        format!("{b:.0} B")
    }
}

/// `x` as a count, when it is a finite number in `0 ..= usize::MAX` (rounded down).
pub fn count_of(x: f64) -> Option<usize> {
    (x.is_finite() && x >= 0.0 && x < usize::MAX as f64).then(|| x.floor() as usize)
}

impl Budget {
    /// The default budget: [`DEFAULT_BUDGET_MB`], [`DEFAULT_MAX_STEPS`], [`DEFAULT_MAX_FRAMES`].
    pub const DEFAULT: Budget = Budget {
        bytes: DEFAULT_BUDGET_MB * MIB,
        steps: DEFAULT_MAX_STEPS,
        frames: DEFAULT_MAX_FRAMES,
    };

    /// A budget of `mb` MiB, the step and frame caps scaled in proportion
    /// (`mb` must be a finite number > 0).
    pub fn from_mb(mb: f64) -> Result<Budget, String> {
        if !(mb.is_finite() && mb > 0.0) {
            return Err(format!(
                "--budget-mb {mb}: must be a finite number of MiB > 0"
            ));
        }
        let scale = mb / DEFAULT_BUDGET_MB;
        Ok(Budget {
            bytes: mb * MIB,
            steps: DEFAULT_MAX_STEPS * scale,
            frames: DEFAULT_MAX_FRAMES * scale,
        })
    }

    /// `count` things of `bytes_each` bytes for `what` fit in the budget:
    /// returns the count (rounded up to a whole one); else why not, with
    /// `hint` saying what to lower.
    pub fn check(
        &self,
        what: &str,
        count: f64,
        unit: &'static str,
        bytes_each: usize,
        hint: &str,
    ) -> Result<usize, BudgetError> {
        let each = bytes_each.max(1) as f64;
        let total = count * each;
        match count_of(count.ceil()) {
            Some(n) if total <= self.bytes => Ok(n),
            _ => Err(BudgetError {
                what: what.to_string(),
                count,
                unit,
                bytes_each: each,
                budget: self.bytes,
                hint: hint.to_string(),
            }),
        }
    }

    /// `count` (of `unit`) within `limit`: returns the count.
    fn capped(
        &self,
        count: f64,
        limit: f64,
        what: &str,
        unit: &'static str,
        hint: &str,
    ) -> Result<usize, BudgetError> {
        match count_of(count.ceil()) {
            Some(n) if count <= limit => Ok(n),
            _ => Err(BudgetError {
                what: what.to_string(),
                count,
                unit,
                bytes_each: 0.0,
                budget: limit,
                hint: hint.to_string(),
            }),
        }
    }

    /// A rendered frame of `width_px` × `height_px` fits in the budget (its
    /// memory on the GPU and in the read-back, [`FRAME_BYTES_PER_PX`] a pixel).
    pub fn check_frame_size(
        &self,
        what: &str,
        (width_px, height_px): (u32, u32),
        hint: &str,
    ) -> Result<(), BudgetError> {
        let pixels = f64::from(width_px) * f64::from(height_px);
        self.check(what, pixels, "pixels a frame", FRAME_BYTES_PER_PX, hint)
            .map(|_| ())
    }

    /// `count` plant steps for `what` fit in the budget (time): returns the count.
    pub fn check_steps(&self, what: &str, count: f64, hint: &str) -> Result<usize, BudgetError> {
        self.capped(count, self.steps, what, "plant steps", hint)
    }

    /// `count` frames for `what` fit in the budget (time): returns the count.
    pub fn check_frames(&self, what: &str, count: f64, hint: &str) -> Result<usize, BudgetError> {
        self.capped(count, self.frames, what, "frames", hint)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_from_hostile_floats_are_errors() {
        let b = Budget::DEFAULT;
        for c in [1e308, f64::INFINITY, f64::NAN, -1.0, 1e19, 3e9] {
            assert!(
                b.check("plan", c, "samples", 480, "lower --rate").is_err(),
                "{c}"
            );
        }
        assert_eq!(b.check("plan", 1000.4, "samples", 480, "x"), Ok(1001));
        assert!(b.check_steps("sim", 1e300, "x").is_err());
        assert!(b.check_frames("render", 1e5 + 1.0, "x").is_err());
        assert_eq!(b.check_frames("render", 1e5, "x"), Ok(100_000));
    }

    #[test]
    fn the_message_names_the_count_the_size_and_the_budget() {
        let e = Budget::DEFAULT
            .check("plan", 12e6, "samples", 480, "lower --rate or the duration")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "plan: 12000000 samples × 480 B = 5.4 GiB, over the run budget of 1.0 GiB (lower --rate or the duration, or raise --budget-mb)"
        );
    }

    #[test]
    fn the_flag_scales_every_cap() {
        let b = Budget::from_mb(2048.0).unwrap();
        assert_eq!(b.steps, 2.0 * DEFAULT_MAX_STEPS);
        assert_eq!(b.frames, 2.0 * DEFAULT_MAX_FRAMES);
        assert!(Budget::from_mb(0.0).is_err());
        assert!(Budget::from_mb(f64::NAN).is_err());
    }

    #[test]
    fn a_frame_is_counted_by_its_pixels() {
        let b = Budget::DEFAULT;
        assert!(b.check_frame_size("render", (1280, 720), "").is_ok());
        let e = b
            .check_frame_size("render", (8192, 8192), "lower --size")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("render")
                && e.contains("67108864 pixels a frame")
                && e.contains("lower --size"),
            "{e}"
        );
    }
}
