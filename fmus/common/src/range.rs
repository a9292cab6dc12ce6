//! The values a Real parameter or input accepts ([`Range`]): one declaration per row of a
//! variable table, which becomes both the variable's `min`/`max` in `modelDescription.xml` and
//! the check `fmi2SetReal` runs, so that the declared range is the accepted one.
//!
//! A strict bound (`> 0`, `< 1`) is written as the nearest double inside it: `min =
//! 5e-324` (the smallest positive double) is exactly `> 0` for an `f64`, `max =
//! 0.9999999999999999` exactly `< 1`. What one value cannot say — an order between two
//! parameters (`f_max > f_min`), a product that overflows — is checked by
//! `fmi2ExitInitializationMode`.

/// A closed interval of finite values, optionally with `+inf` (a limit that is off).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// The smallest accepted value (`None`: any finite value below `max`).
    pub min: Option<f64>,
    /// The largest accepted finite value (`None`: any finite value above `min`).
    pub max: Option<f64>,
    /// Whether `+inf` is accepted too (it is then inside the declared range: no `max`).
    pub infinity: bool,
    /// The rule in words, as refusals name it ("must be > 0").
    pub what: &'static str,
}

/// The smallest positive double: `x >= SMALLEST_POSITIVE` is `x > 0`.
pub const SMALLEST_POSITIVE: f64 = 5e-324;
/// The largest double below 1: `x <= BELOW_ONE` is `x < 1`.
pub const BELOW_ONE: f64 = 0.9999999999999999;

impl Range {
    /// Any finite value (no `min`, no `max`).
    pub const FINITE: Range = Range {
        min: None,
        max: None,
        infinity: false,
        what: "must be finite",
    };
    /// Finite and `>= 0`.
    pub const NON_NEGATIVE: Range = Range {
        min: Some(0.0),
        max: None,
        infinity: false,
        what: "must be finite and >= 0",
    };
    /// `>= 0`, or `+inf`.
    pub const NON_NEGATIVE_OR_INF: Range = Range {
        min: Some(0.0),
        max: None,
        infinity: true,
        what: "must be >= 0 (inf: open circuit)",
    };
    /// Finite and `> 0`.
    pub const POSITIVE: Range = Range {
        min: Some(SMALLEST_POSITIVE),
        max: None,
        infinity: false,
        what: "must be > 0",
    };
    /// `> 0`, or `+inf` (no limit).
    pub const POSITIVE_OR_INF: Range = Range {
        min: Some(SMALLEST_POSITIVE),
        max: None,
        infinity: true,
        what: "must be > 0 (INF: no limit)",
    };
    /// In `[0, 1]`.
    pub const UNIT: Range = Range {
        min: Some(0.0),
        max: Some(1.0),
        infinity: false,
        what: "must be in [0, 1]",
    };
    /// In `[0, 1)`.
    pub const UNIT_BELOW_ONE: Range = Range {
        min: Some(0.0),
        max: Some(BELOW_ONE),
        infinity: false,
        what: "must be in [0, 1)",
    };
    /// In `(0, 1]`.
    pub const UNIT_ABOVE_ZERO: Range = Range {
        min: Some(SMALLEST_POSITIVE),
        max: Some(1.0),
        infinity: false,
        what: "must be in (0, 1]",
    };

    /// Finite and `>= min`.
    /// `[min, max]`, finite.
    pub const fn between(min: f64, max: f64, what: &'static str) -> Range {
        Range {
            min: Some(min),
            max: Some(max),
            infinity: false,
            what,
        }
    }

    pub const fn at_least(min: f64, what: &'static str) -> Range {
        Range {
            min: Some(min),
            max: None,
            infinity: false,
            what,
        }
    }

    /// Whether `x` is accepted.
    #[inline]
    pub fn contains(&self, x: f64) -> bool {
        let finite_or_allowed = x.is_finite() || (self.infinity && x == f64::INFINITY);
        // NaN fails every comparison.
        finite_or_allowed && self.min.is_none_or(|m| x >= m) && self.max.is_none_or(|m| x <= m)
    }

    /// `Ok` if `x` is accepted, else the refusal with the rule.
    #[inline]
    pub fn check(&self, x: f64) -> Result<(), String> {
        if self.contains(x) {
            Ok(())
        } else {
            Err(self.refusal())
        }
    }

    #[cold]
    #[inline(never)]
    fn refusal(&self) -> String {
        format!("out of range ({})", self.what)
    }

    /// The largest double below the declared `min` and the smallest above the declared `max`
    /// (refused), and `+inf` when it is not accepted: the values just outside.
    pub fn just_outside(&self) -> Vec<f64> {
        let mut v = Vec::new();
        if let Some(m) = self.min {
            v.push(m.next_down());
        }
        if let Some(m) = self.max {
            v.push(m.next_up());
        }
        if !self.infinity {
            v.push(f64::INFINITY);
        }
        v.push(f64::NAN);
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strict_bounds_are_the_nearest_doubles_inside() {
        assert_eq!(SMALLEST_POSITIVE, f64::from_bits(1));
        assert_eq!(SMALLEST_POSITIVE.next_down(), 0.0);
        assert_eq!(BELOW_ONE, 1.0f64.next_down());
        assert!(Range::POSITIVE.contains(SMALLEST_POSITIVE));
        assert!(!Range::POSITIVE.contains(0.0));
        assert!(!Range::POSITIVE.contains(f64::INFINITY));
        assert!(Range::POSITIVE_OR_INF.contains(f64::INFINITY));
        assert!(!Range::POSITIVE_OR_INF.contains(f64::NEG_INFINITY));
        assert!(!Range::UNIT_BELOW_ONE.contains(1.0));
        assert!(Range::UNIT.contains(1.0));
        for r in [Range::FINITE, Range::NON_NEGATIVE_OR_INF, Range::UNIT] {
            assert!(!r.contains(f64::NAN));
            for x in r.just_outside() {
                assert!(!r.contains(x), "{r:?}: {x}");
            }
        }
        assert_eq!(
            Range::POSITIVE.check(0.0).unwrap_err(),
            "out of range (must be > 0)"
        );
    }
}
