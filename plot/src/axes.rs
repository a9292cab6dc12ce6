//! Axis ranges from the data (with the same padding in every figure) and tick labels.

use crate::Scale;

/// The range `(min, max)` of an axis that shows `values` on `scale`: non-finite values (and
/// on a log axis non-positive ones) are left out; a linear axis is padded by 5 % of the span
/// on each side (`pad: false`: not at all), a log axis by a factor 1.5. `None`: nothing to
/// show.
pub(crate) fn range(
    values: impl IntoIterator<Item = f64>,
    scale: Scale,
    pad: bool,
) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| visible(*v, scale))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return None;
    }
    Some(match scale {
        Scale::Log if pad => (lo / 1.5, hi * 1.5),
        Scale::Log if hi <= lo => (lo / 1.5, hi * 1.5),
        Scale::Log => (lo, hi),
        Scale::Linear if hi <= lo => (lo - 0.5 * lo.abs().max(1.0), hi + 0.5 * hi.abs().max(1.0)),
        Scale::Linear if pad => {
            let p = 0.05 * (hi - lo);
            (lo - p, hi + p)
        }
        Scale::Linear => (lo, hi),
    })
}

/// Whether a coordinate can be drawn on an axis of `scale`.
pub(crate) fn visible(v: f64, scale: Scale) -> bool {
    v.is_finite() && (scale == Scale::Linear || v > 0.0)
}

/// A number for a label: four significant digits below 1000, whole numbers above, no
/// trailing zeros (`0.1`, `12.57`, `376.99` → `377`, `1500`).
pub fn short_number(v: f64) -> String {
    let decimals = (3 - v.abs().max(1e-300).log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ranges_pad_and_widen_a_point() {
        assert_eq!(range([0.0, 10.0], Scale::Linear, true), Some((-0.5, 10.5)));
        assert_eq!(range([0.0, 10.0], Scale::Linear, false), Some((0.0, 10.0)));
        assert_eq!(range([4.0, 4.0], Scale::Linear, true), Some((2.0, 6.0)));
        assert_eq!(range([f64::NAN], Scale::Linear, true), None);
    }

    #[test]
    fn log_ranges_drop_what_they_cannot_show() {
        assert_eq!(
            range([-1.0, 0.0, 2.0, 6.0], Scale::Log, true),
            Some((2.0 / 1.5, 9.0))
        );
        assert_eq!(range([0.0, -3.0], Scale::Log, true), None);
    }

    #[test]
    fn short_numbers() {
        assert_eq!(short_number(18.0), "18");
        assert_eq!(short_number(0.1), "0.1");
        assert_eq!(short_number(80.0 * std::f64::consts::PI), "251.3");
        assert_eq!(short_number(1500.0), "1500");
        assert_eq!(short_number(0.0), "0");
    }
}
