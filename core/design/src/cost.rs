//! Convex generation cost functions `C(P)` (P in W, C in cost units per hour).

use std::fmt;

/// A generation cost function of one unit.
#[derive(Clone, Debug, PartialEq)]
pub enum Cost {
    /// `C(P) = a·P² + b·P + c`, convex for `a ≥ 0` (`a = 0` is a linear cost).
    Quadratic { a: f64, b: f64, c: f64 },
    /// Linear between the points `(P_k, C_k)`, P strictly increasing; convex when the slopes
    /// do not decrease. Must cover the unit's `[P_min, P_max]`.
    PiecewiseLinear { points: Vec<(f64, f64)> },
    /// `C(P) = Σ_k coeffs[k]·P^k`; must be convex on `[P_min, P_max]`.
    Polynomial { coeffs: Vec<f64> },
}

/// Why a cost function was refused.
#[derive(Clone, Debug, PartialEq)]
pub struct CostError(pub String);

impl fmt::Display for CostError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// Convexity of a polynomial is checked at this many evenly spaced points of `[P_min, P_max]`
/// (the second derivative must not be negative beyond rounding at any of them).
pub const CONVEXITY_SAMPLES: usize = 2001;

fn err<T>(msg: String) -> Result<T, CostError> {
    Err(CostError(msg))
}

impl Cost {
    /// Checks the coefficients and convexity on `[p_min, p_max]`.
    pub fn validate(&self, p_min: f64, p_max: f64) -> Result<(), CostError> {
        match self {
            Cost::Quadratic { a, b, c } => {
                if !(a.is_finite() && b.is_finite() && c.is_finite()) {
                    return err("coefficients must be finite numbers".into());
                }
                if *a < 0.0 {
                    return err(format!("a = {a} < 0: the cost is not convex"));
                }
            }
            Cost::PiecewiseLinear { points } => {
                if points.len() < 2 {
                    return err("a piecewise-linear cost needs at least two points".into());
                }
                if points
                    .iter()
                    .any(|(p, c)| !(p.is_finite() && c.is_finite()))
                {
                    return err("points must be finite numbers".into());
                }
                for (k, w) in points.windows(2).enumerate() {
                    if w[1].0 <= w[0].0 {
                        return err(format!(
                            "point {} has P = {} W, not above the previous point's {} W",
                            k + 1,
                            w[1].0,
                            w[0].0
                        ));
                    }
                }
                let s = pwl_slopes(points);
                for k in 1..s.len() {
                    let tol = 1e-12 * (s[k].abs().max(s[k - 1].abs())).max(1.0);
                    if s[k] < s[k - 1] - tol {
                        return err(format!(
                            "slope falls from {} to {} at P = {} W: the cost is not convex",
                            s[k - 1],
                            s[k],
                            points[k].0
                        ));
                    }
                }
                let (lo, hi) = (points[0].0, points[points.len() - 1].0);
                if p_min < lo || p_max > hi {
                    return err(format!(
                        "the points cover [{lo}, {hi}] W, not the unit's limits [{p_min}, {p_max}] W"
                    ));
                }
            }
            Cost::Polynomial { coeffs } => {
                if coeffs.is_empty() {
                    return err("a polynomial cost needs at least one coefficient".into());
                }
                if coeffs.iter().any(|c| !c.is_finite()) {
                    return err("coefficients must be finite numbers".into());
                }
                let n = CONVEXITY_SAMPLES;
                let scale = (0..=n)
                    .map(|k| poly_d2_abs(coeffs, lerp(p_min, p_max, k, n)))
                    .fold(0.0, f64::max);
                for k in 0..=n {
                    let p = lerp(p_min, p_max, k, n);
                    let d2 = poly_eval(&poly_derivative(&poly_derivative(coeffs)), p);
                    if d2 < -1e-12 * scale.max(f64::MIN_POSITIVE) {
                        return err(format!(
                            "C''({p} W) = {d2:e} < 0: the cost is not convex on [{p_min}, {p_max}] W"
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// `C(P)`.
    pub fn eval(&self, p: f64) -> f64 {
        match self {
            Cost::Quadratic { a, b, c } => (a * p + b) * p + c,
            Cost::PiecewiseLinear { points } => {
                let k = pwl_segment(points, p);
                let (p0, c0) = points[k];
                let (p1, c1) = points[k + 1];
                c0 + (c1 - c0) * (p - p0) / (p1 - p0)
            }
            Cost::Polynomial { coeffs } => poly_eval(coeffs, p),
        }
    }

    /// The subgradient `[C'₋(P), C'₊(P)]` (one value where C is differentiable).
    pub fn marginal(&self, p: f64) -> (f64, f64) {
        match self {
            Cost::Quadratic { a, b, .. } => {
                let m = 2.0 * a * p + b;
                (m, m)
            }
            Cost::PiecewiseLinear { points } => {
                let s = pwl_slopes(points);
                // Interior vertex: the slopes on either side.
                for (k, (pk, _)) in points.iter().enumerate().skip(1).take(points.len() - 2) {
                    if p == *pk {
                        return (s[k - 1], s[k]);
                    }
                }
                let k = pwl_segment(points, p);
                (s[k], s[k])
            }
            Cost::Polynomial { coeffs } => {
                let m = poly_eval(&poly_derivative(coeffs), p);
                (m, m)
            }
        }
    }

    /// The λ values at which the unit's optimal response on `[p_min, p_max]` changes regime.
    pub(crate) fn kinks(&self, p_min: f64, p_max: f64) -> Vec<f64> {
        let mut k = vec![self.marginal(p_min).1, self.marginal(p_max).0];
        if let Cost::PiecewiseLinear { points } = self {
            for (i, s) in pwl_slopes(points).into_iter().enumerate() {
                if points[i + 1].0 > p_min && points[i].0 < p_max {
                    k.push(s);
                }
            }
        }
        k
    }

    /// `(a, b)` of `a·P² + b·P + c` when the cost is at most quadratic (its response is then
    /// linear in λ between kinks); `None` when it needs iteration.
    pub(crate) fn as_quadratic(&self) -> Option<(f64, f64)> {
        match self {
            Cost::Quadratic { a, b, .. } => Some((*a, *b)),
            Cost::PiecewiseLinear { .. } => Some((0.0, 0.0)),
            Cost::Polynomial { coeffs } if coeffs.len() <= 3 => Some((
                coeffs.get(2).copied().unwrap_or(0.0),
                coeffs.get(1).copied().unwrap_or(0.0),
            )),
            Cost::Polynomial { .. } => None,
        }
    }

    /// The set `argmin_{P ∈ [p_min, p_max]} C(P) − λP` as `(lo, hi)`; `lo < hi` only where
    /// the cost is linear with slope exactly λ.
    pub(crate) fn response(&self, lambda: f64, p_min: f64, p_max: f64) -> (f64, f64) {
        match self {
            Cost::Quadratic { a, b, .. } => {
                if *a > 0.0 {
                    let p = ((lambda - b) / (2.0 * a)).clamp(p_min, p_max);
                    (p, p)
                } else if lambda < *b {
                    (p_min, p_min)
                } else if lambda > *b {
                    (p_max, p_max)
                } else {
                    (p_min, p_max)
                }
            }
            Cost::PiecewiseLinear { points } => {
                let s = pwl_slopes(points);
                // Vertices inside the box plus the box ends; the argmin is where λ lies
                // between the left and right slopes.
                let mut lo = p_min;
                let mut hi = p_min;
                for (k, &sk) in s.iter().enumerate() {
                    let (a, b) = (points[k].0.max(p_min), points[k + 1].0.min(p_max));
                    if a >= b {
                        continue;
                    }
                    if lambda > sk {
                        lo = b;
                        hi = b;
                    } else if lambda == sk {
                        hi = b;
                    } else {
                        break;
                    }
                }
                (lo, hi)
            }
            Cost::Polynomial { coeffs } => {
                let d = poly_derivative(coeffs);
                if poly_eval(&d, p_min) >= lambda {
                    return (p_min, p_min);
                }
                if poly_eval(&d, p_max) <= lambda {
                    return (p_max, p_max);
                }
                // C' is non-decreasing on the box: bisect C'(P) = λ.
                let (mut a, mut b) = (p_min, p_max);
                for _ in 0..200 {
                    let m = 0.5 * (a + b);
                    if m <= a || m >= b {
                        break;
                    }
                    if poly_eval(&d, m) < lambda {
                        a = m;
                    } else {
                        b = m;
                    }
                }
                let p = 0.5 * (a + b);
                (p, p)
            }
        }
    }
}

fn lerp(a: f64, b: f64, k: usize, n: usize) -> f64 {
    a + (b - a) * (k as f64) / (n as f64)
}

fn pwl_slopes(points: &[(f64, f64)]) -> Vec<f64> {
    points
        .windows(2)
        .map(|w| (w[1].1 - w[0].1) / (w[1].0 - w[0].0))
        .collect()
}

/// The segment `k` with `points[k].0 <= p <= points[k+1].0` (ends extrapolate).
fn pwl_segment(points: &[(f64, f64)], p: f64) -> usize {
    let last = points.len() - 2;
    (0..=last).find(|&k| p <= points[k + 1].0).unwrap_or(last)
}

fn poly_eval(coeffs: &[f64], p: f64) -> f64 {
    coeffs.iter().rev().fold(0.0, |acc, c| acc * p + c)
}

fn poly_derivative(coeffs: &[f64]) -> Vec<f64> {
    coeffs
        .iter()
        .enumerate()
        .skip(1)
        .map(|(k, c)| c * k as f64)
        .collect()
}

/// Σ |terms| of C''(p): the scale rounding errors of C'' are measured against.
fn poly_d2_abs(coeffs: &[f64], p: f64) -> f64 {
    let d2 = poly_derivative(&poly_derivative(coeffs));
    d2.iter()
        .enumerate()
        .map(|(k, c)| (c * p.powi(k as i32)).abs())
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_eval_marginal_response() {
        let c = Cost::Quadratic {
            a: 0.1,
            b: 0.01,
            c: 2.0,
        };
        assert!((c.eval(10.0) - 12.1).abs() < 1e-12);
        let (m, m2) = c.marginal(10.0);
        assert!((m - 2.01).abs() < 1e-12 && m == m2);
        let (p, q) = c.response(2.01, 0.0, 100.0);
        assert!((p - 10.0).abs() < 1e-12 && p == q);
        assert_eq!(c.response(-1.0, 0.0, 100.0), (0.0, 0.0));
        assert_eq!(c.response(1e9, 0.0, 100.0), (100.0, 100.0));
    }

    #[test]
    fn linear_cost_is_flat_at_its_slope() {
        let c = Cost::Quadratic {
            a: 0.0,
            b: 3.0,
            c: 0.0,
        };
        assert_eq!(c.response(3.0, 1.0, 5.0), (1.0, 5.0));
        assert_eq!(c.response(2.9, 1.0, 5.0), (1.0, 1.0));
        assert_eq!(c.response(3.1, 1.0, 5.0), (5.0, 5.0));
    }

    #[test]
    fn piecewise_linear_response_and_marginal() {
        let c = Cost::PiecewiseLinear {
            points: vec![(0.0, 0.0), (10.0, 10.0), (20.0, 30.0)],
        };
        c.validate(0.0, 20.0).unwrap();
        assert_eq!(c.marginal(10.0), (1.0, 2.0));
        assert_eq!(c.marginal(5.0), (1.0, 1.0));
        assert_eq!(c.response(1.5, 0.0, 20.0), (10.0, 10.0));
        assert_eq!(c.response(1.0, 0.0, 20.0), (0.0, 10.0));
        assert_eq!(c.response(2.0, 0.0, 20.0), (10.0, 20.0));
        assert_eq!(c.response(0.5, 0.0, 20.0), (0.0, 0.0));
        assert_eq!(c.response(0.5, 5.0, 20.0), (5.0, 5.0));
        assert_eq!(c.eval(15.0), 20.0);
    }

    #[test]
    fn rejects_non_convex_and_bad_costs() {
        let q = Cost::Quadratic {
            a: -0.1,
            b: 0.0,
            c: 0.0,
        };
        assert!(q.validate(0.0, 1.0).unwrap_err().0.contains("not convex"));
        let q = Cost::Quadratic {
            a: f64::NAN,
            b: 0.0,
            c: 0.0,
        };
        assert!(q.validate(0.0, 1.0).is_err());
        let p = Cost::PiecewiseLinear {
            points: vec![(0.0, 0.0), (10.0, 20.0), (20.0, 30.0)],
        };
        assert!(p.validate(0.0, 20.0).unwrap_err().0.contains("not convex"));
        let p = Cost::PiecewiseLinear {
            points: vec![(0.0, 0.0), (10.0, 20.0)],
        };
        assert!(p.validate(0.0, 20.0).unwrap_err().0.contains("cover"));
        let p = Cost::PiecewiseLinear {
            points: vec![(0.0, 0.0), (0.0, 20.0)],
        };
        assert!(p.validate(0.0, 0.0).is_err());
        // C = P³ − 30P²: C'' = 6P − 60 < 0 below 10 W.
        let c = Cost::Polynomial {
            coeffs: vec![0.0, 0.0, -30.0, 1.0],
        };
        assert!(c.validate(0.0, 20.0).unwrap_err().0.contains("not convex"));
        c.validate(10.0, 20.0).unwrap();
    }

    #[test]
    fn polynomial_response_solves_marginal() {
        let c = Cost::Polynomial {
            coeffs: vec![1.0, 2.0, 0.01, 1e-4],
        };
        c.validate(0.0, 100.0).unwrap();
        let (p, q) = c.response(3.0, 0.0, 100.0);
        assert_eq!(p, q);
        assert!((c.marginal(p).0 - 3.0).abs() < 1e-12);
    }
}
