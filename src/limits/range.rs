//! The two kinds of limit, a physical range and a largest count, and how numbers are shown in
//! their messages.

/// The allowed range of one physical value, SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// The key or flag it applies to, e.g. `material.youngs_modulus`.
    pub key: &'static str,
    /// Unit, `1` for dimensionless.
    pub unit: &'static str,
    /// Lower bound.
    pub min: f64,
    /// True if `min` itself is excluded.
    pub min_open: bool,
    /// Upper bound.
    pub max: f64,
    /// True if `max` itself is excluded.
    pub max_open: bool,
    /// Why these bounds (shown in messages and in docs/limits.md).
    pub why: &'static str,
}

impl Range {
    /// A closed range `[min, max]`.
    pub(super) const fn closed(
        key: &'static str,
        unit: &'static str,
        min: f64,
        max: f64,
        why: &'static str,
    ) -> Range {
        Range { key, unit, min, min_open: false, max, max_open: false, why }
    }

    /// True if `value` is finite and inside the range.
    pub fn contains(&self, value: f64) -> bool {
        let above = if self.min_open { value > self.min } else { value >= self.min };
        let below = if self.max_open { value < self.max } else { value <= self.max };
        value.is_finite() && above && below
    }

    /// The range as a phrase, e.g. `must be >= 1e6 and <= 1e13 Pa (rubbers to diamond)`.
    pub fn allowed(&self) -> String {
        format!("must be {} ({})", self.bounds(), self.why)
    }

    /// The bounds with unit, e.g. `>= 1e6 and <= 1e13 Pa`.
    pub fn bounds(&self) -> String {
        match self.unit {
            "1" => self.bounds_without_unit(),
            unit => format!("{} {unit}", self.bounds_without_unit()),
        }
    }

    /// The bounds alone, e.g. `>= 1e6 and <= 1e13`.
    pub(super) fn bounds_without_unit(&self) -> String {
        let lo = if self.min_open { ">" } else { ">=" };
        let hi = if self.max_open { "<" } else { "<=" };
        format!("{lo} {} and {hi} {}", number(self.min), number(self.max))
    }

    /// `Ok` if `value` is inside, else the value with the range's key and [`Range::allowed`].
    pub fn check(&self, value: f64) -> Result<(), OutOfRange> {
        if self.contains(value) {
            Ok(())
        } else {
            Err(OutOfRange { key: self.key, value, allowed: self.allowed() })
        }
    }
}

/// A value outside its [`Range`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{key} = {}: {allowed}", number(*.value))]
pub struct OutOfRange {
    /// The range's key or flag.
    pub key: &'static str,
    /// The value given.
    pub value: f64,
    /// The range as a phrase ([`Range::allowed`]).
    pub allowed: String,
}

/// `text` as shown in a message: at most 60 characters, a longer one cut with its length.
pub fn shorten(text: &str) -> String {
    const SHOWN: usize = 60;
    match text.char_indices().nth(SHOWN) {
        Some((end, _)) => format!("{}… ({} bytes)", &text[..end], text.len()),
        None => text.to_string(),
    }
}

/// `text` with every space-separated word [`shorten`]ed (a parser's message that quotes a
/// 309-digit value).
pub fn shorten_words(text: &str) -> String {
    text.split(' ').map(shorten).collect::<Vec<_>>().join(" ")
}

/// A number as a person writes it: plain between 0.001 and 10 000, else `1e6` style.
pub fn number(v: f64) -> String {
    if v == 0.0 || (v.abs() >= 1e-3 && v.abs() < 1e4) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// An estimate to 3 significant digits, e.g. `3.21e10`, `1.03e6`, `0.5`.
pub fn approx(v: f64) -> String {
    match format!("{v:.2e}").parse::<f64>() {
        Ok(rounded) => number(rounded),
        Err(_) => number(v),
    }
}

/// The largest value one size or count from input may take.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Count {
    /// Where the count comes from (key, flag or file header).
    pub source: &'static str,
    /// The largest accepted value.
    pub max: u64,
    /// Why.
    pub why: &'static str,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A value outside a range is told by its key, value and the range; one inside passes, and
    /// the open bound itself is outside.
    #[test]
    fn check_carries_the_key_value_and_range() {
        let range = Range { min_open: true, ..Range::closed("a.b", "m", 0.0, 2.0, "a test") };
        assert_eq!(range.check(2.0), Ok(()));
        let err = range.check(0.0).unwrap_err();
        assert_eq!((err.key, err.value), ("a.b", 0.0));
        assert_eq!(err.allowed, "must be > 0 and <= 2 m (a test)");
        assert_eq!(err.to_string(), "a.b = 0: must be > 0 and <= 2 m (a test)");
    }
}
