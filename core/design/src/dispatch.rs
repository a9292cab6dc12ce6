//! Economic dispatch (eq. 1 of the paper): `min Σ C_i(P_i)` s.t. `Σ P_i = P_L`,
//! `P_i ∈ [P_i,min, P_i,max]`, for convex costs.
//!
//! The solution is found on the λ (incremental cost) axis. Each unit's optimal response to a
//! price λ, `argmin C_i(P) − λP` over its box, is monotone in λ and changes regime only at
//! a finite set of *kinks* (the marginal cost at its limits, the slopes of a piecewise-linear
//! cost). At a kink the total response is an interval `[S⁻, S⁺]`; between kinks it is
//! single-valued, linear for quadratic and piecewise-linear costs (solved exactly) and
//! monotone for higher polynomials (solved by bisection). So the optimal share curves
//! `ξ_i(P_L)` are piecewise linear for quadratic costs, with breakpoints at the `S⁻`, `S⁺` of
//! the kinks — which [`Problem::breakpoints_w`] lists.

use crate::cost::{Cost, CostError};
use std::fmt;

/// One dispatchable unit.
#[derive(Clone, Debug, PartialEq)]
pub struct Unit {
    pub name: String,
    pub cost: Cost,
    pub p_min_w: f64,
    pub p_max_w: f64,
}

/// The optimal dispatch at one load.
#[derive(Clone, Debug, PartialEq)]
pub struct Dispatch {
    /// The load that was dispatched, W.
    pub p_load_w: f64,
    /// The common incremental cost λ (cost units per W·h) of the units inside their limits.
    pub lambda: f64,
    /// Output of every unit, W, in unit order.
    pub p_w: Vec<f64>,
    /// `Σ C_i(P_i)`.
    pub total_cost: f64,
}

/// Why a dispatch problem could not be solved.
#[derive(Clone, Debug, PartialEq)]
pub enum DispatchError {
    NoUnits,
    /// A unit's limits are not finite or inverted.
    BadLimits {
        unit: String,
        why: String,
    },
    /// A unit's cost function is not finite or not convex.
    BadCost {
        unit: String,
        why: String,
    },
    /// The load is not finite or outside `[Σ P_min, Σ P_max]`.
    LoadOutOfRange {
        p_load_w: f64,
        min_w: f64,
        max_w: f64,
    },
}

impl fmt::Display for DispatchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DispatchError::NoUnits => write!(f, "no units to dispatch"),
            DispatchError::BadLimits { unit, why } => write!(f, "unit {unit}: {why}"),
            DispatchError::BadCost { unit, why } => write!(f, "unit {unit}: cost: {why}"),
            DispatchError::LoadOutOfRange {
                p_load_w,
                min_w,
                max_w,
            } => write!(
                f,
                "load {p_load_w} W is outside the feasible range [{min_w}, {max_w}] W \
                 (sum of the units' limits)"
            ),
        }
    }
}

impl std::error::Error for DispatchError {}

/// A kink of the total response: price λ and the range `[S⁻, S⁺]` of total output there.
#[derive(Clone, Copy, Debug)]
struct Kink {
    lambda: f64,
    s_lo: f64,
    s_hi: f64,
}

/// A validated set of units, ready to dispatch any feasible load.
#[derive(Clone, Debug)]
pub struct Problem {
    units: Vec<Unit>,
    kinks: Vec<Kink>,
    p_min_w: f64,
    p_max_w: f64,
}

/// Relative tolerance by which a load may exceed the feasible range (rounding of sums).
const RANGE_TOL: f64 = 1e-12;

impl Problem {
    pub fn new(units: Vec<Unit>) -> Result<Self, DispatchError> {
        if units.is_empty() {
            return Err(DispatchError::NoUnits);
        }
        for u in &units {
            let bad = |why: String| DispatchError::BadLimits {
                unit: u.name.clone(),
                why,
            };
            if !(u.p_min_w.is_finite() && u.p_max_w.is_finite()) {
                return Err(bad("limits must be finite".into()));
            }
            if u.p_min_w > u.p_max_w {
                return Err(bad(format!(
                    "inverted limits: p_min_w = {} W > p_max_w = {} W",
                    u.p_min_w, u.p_max_w
                )));
            }
            u.cost
                .validate(u.p_min_w, u.p_max_w)
                .map_err(|CostError(why)| DispatchError::BadCost {
                    unit: u.name.clone(),
                    why,
                })?;
        }
        let mut lambdas: Vec<f64> = units
            .iter()
            .flat_map(|u| u.cost.kinks(u.p_min_w, u.p_max_w))
            .collect();
        lambdas.sort_by(f64::total_cmp);
        lambdas.dedup();
        let mut pb = Problem {
            p_min_w: units.iter().map(|u| u.p_min_w).sum(),
            p_max_w: units.iter().map(|u| u.p_max_w).sum(),
            units,
            kinks: Vec::new(),
        };
        pb.kinks = lambdas
            .into_iter()
            .map(|lambda| {
                let (s_lo, s_hi) = pb.total(lambda);
                Kink { lambda, s_lo, s_hi }
            })
            .collect();
        Ok(pb)
    }

    pub fn units(&self) -> &[Unit] {
        &self.units
    }

    /// `[Σ P_min, Σ P_max]`, W.
    pub fn range_w(&self) -> (f64, f64) {
        (self.p_min_w, self.p_max_w)
    }

    fn total(&self, lambda: f64) -> (f64, f64) {
        self.units.iter().fold((0.0, 0.0), |(lo, hi), u| {
            let (a, b) = u.cost.response(lambda, u.p_min_w, u.p_max_w);
            (lo + a, hi + b)
        })
    }

    /// The loads (W) at which some `ξ_i` changes slope, with both ends of the range, sorted.
    pub fn breakpoints_w(&self) -> Vec<f64> {
        let mut b = vec![self.p_min_w, self.p_max_w];
        for k in &self.kinks {
            b.push(k.s_lo.clamp(self.p_min_w, self.p_max_w));
            b.push(k.s_hi.clamp(self.p_min_w, self.p_max_w));
        }
        b.sort_by(f64::total_cmp);
        b.dedup_by(|x, y| (*x - *y).abs() <= 1e-12 * y.abs().max(1.0));
        b
    }

    /// The optimal dispatch of `p_load_w` (W).
    pub fn solve(&self, p_load_w: f64) -> Result<Dispatch, DispatchError> {
        let tol = RANGE_TOL * self.p_max_w.abs().max(1.0);
        if !(p_load_w.is_finite()
            && p_load_w >= self.p_min_w - tol
            && p_load_w <= self.p_max_w + tol)
        {
            return Err(DispatchError::LoadOutOfRange {
                p_load_w,
                min_w: self.p_min_w,
                max_w: self.p_max_w,
            });
        }
        let pl = p_load_w.clamp(self.p_min_w, self.p_max_w);
        let (lambda, p_w) = self.solve_lambda(pl);
        let total_cost = self
            .units
            .iter()
            .zip(&p_w)
            .map(|(u, p)| u.cost.eval(*p))
            .sum();
        Ok(Dispatch {
            p_load_w: pl,
            lambda,
            p_w,
            total_cost,
        })
    }

    fn solve_lambda(&self, pl: f64) -> (f64, Vec<f64>) {
        let mut prev: Option<Kink> = None;
        for k in &self.kinks {
            if pl <= k.s_hi {
                if pl >= k.s_lo {
                    return (k.lambda, self.fill_at_kink(k.lambda, pl));
                }
                // Strictly between the previous kink's S⁺ and this one's S⁻.
                let lo = prev.map_or(k.lambda - 1.0, |p| p.lambda);
                return self.solve_between(lo, k.lambda, pl);
            }
            prev = Some(*k);
        }
        // Only reachable through rounding at Σ P_max: every unit at its maximum.
        let last = self.kinks.last().map_or(0.0, |k| k.lambda);
        (last, self.units.iter().map(|u| u.p_max_w).collect())
    }

    /// At a kink the total output can be anything in `[S⁻, S⁺]`: units with a flat response
    /// interval take the excess over `S⁻` in proportion to their interval's width (any split
    /// is optimal; this one makes `ξ_i` continuous).
    fn fill_at_kink(&self, lambda: f64, pl: f64) -> Vec<f64> {
        let resp: Vec<(f64, f64)> = self
            .units
            .iter()
            .map(|u| u.cost.response(lambda, u.p_min_w, u.p_max_w))
            .collect();
        let s_lo: f64 = resp.iter().map(|r| r.0).sum();
        let width: f64 = resp.iter().map(|r| r.1 - r.0).sum();
        let excess = (pl - s_lo).max(0.0);
        resp.iter()
            .map(|&(lo, hi)| {
                if width > 0.0 {
                    (lo + excess * (hi - lo) / width).min(hi)
                } else {
                    lo
                }
            })
            .collect()
    }

    /// Between two kinks every response is single-valued: linear in λ for quadratic units
    /// strictly inside their limits, constant for the others, monotone for polynomials.
    fn solve_between(&self, lam_lo: f64, lam_hi: f64, pl: f64) -> (f64, Vec<f64>) {
        let mid = 0.5 * (lam_lo + lam_hi);
        let mut fixed = 0.0;
        let (mut sum_inv, mut sum_b) = (0.0, 0.0);
        let mut exact = true;
        // Units whose output moves with λ in this interval (they absorb rounding below).
        let mut responsive = vec![false; self.units.len()];
        for (u, r) in self.units.iter().zip(responsive.iter_mut()) {
            let (p, _) = u.cost.response(mid, u.p_min_w, u.p_max_w);
            let inside = p > u.p_min_w && p < u.p_max_w;
            match u.cost.as_quadratic() {
                Some((a, b)) if inside && a > 0.0 => {
                    sum_inv += 1.0 / (2.0 * a);
                    sum_b += b / (2.0 * a);
                    *r = true;
                }
                Some(_) => fixed += p,
                None => {
                    exact = false;
                    *r = inside;
                }
            }
        }
        let lambda = if exact && sum_inv > 0.0 {
            ((pl - fixed + sum_b) / sum_inv).clamp(lam_lo, lam_hi)
        } else {
            let (mut a, mut b) = (lam_lo, lam_hi);
            for _ in 0..300 {
                let m = 0.5 * (a + b);
                if m <= a || m >= b {
                    break;
                }
                if self.total(m).0 < pl {
                    a = m;
                } else {
                    b = m;
                }
            }
            0.5 * (a + b)
        };
        let mut p: Vec<f64> = self
            .units
            .iter()
            .map(|u| u.cost.response(lambda, u.p_min_w, u.p_max_w).0)
            .collect();
        // Put the rounding residual on the responsive units so that Σ P_i = P_L exactly
        // up to one rounding.
        let residual = pl - p.iter().sum::<f64>();
        let n_free = responsive.iter().filter(|&&r| r).count();
        if n_free > 0 {
            let share = residual / n_free as f64;
            for (i, u) in self.units.iter().enumerate() {
                if responsive[i] {
                    p[i] = (p[i] + share).clamp(u.p_min_w, u.p_max_w);
                }
            }
        }
        (lambda, p)
    }
}

/// Checks the KKT conditions of a dispatch: `Σ P_i = P_L`, limits, and `λ` in the
/// subgradient of every unit extended by its limits' normal cone. Returns the worst
/// violation found, scaled to be relative (0 for an exact optimum).
pub fn kkt_violation(units: &[Unit], d: &Dispatch) -> f64 {
    let sum: f64 = d.p_w.iter().sum();
    let scale_p = d.p_load_w.abs().max(1.0);
    let mut worst = (sum - d.p_load_w).abs() / scale_p;
    let scale_l = d.lambda.abs().max(1e-9);
    for (u, &p) in units.iter().zip(&d.p_w) {
        let span = (u.p_max_w - u.p_min_w).abs().max(1.0);
        worst = worst.max((u.p_min_w - p).max(p - u.p_max_w).max(0.0) / span);
        let (m_lo, m_hi) = u.cost.marginal(p);
        let at_min = p <= u.p_min_w + 1e-9 * span;
        let at_max = p >= u.p_max_w - 1e-9 * span;
        // λ must satisfy m_lo ≤ λ ≤ m_hi, relaxed to λ ≤ m_hi at P_min, λ ≥ m_lo at P_max.
        let low_bound = if at_min { f64::NEG_INFINITY } else { m_lo };
        let high_bound = if at_max { f64::INFINITY } else { m_hi };
        let v = (low_bound - d.lambda).max(d.lambda - high_bound).max(0.0);
        worst = worst.max(v / scale_l);
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(name: &str, a: f64, b: f64, lo: f64, hi: f64) -> Unit {
        Unit {
            name: name.into(),
            cost: Cost::Quadratic { a, b, c: 0.0 },
            p_min_w: lo,
            p_max_w: hi,
        }
    }

    #[test]
    fn two_equal_units_split_evenly() {
        let pb = Problem::new(vec![
            quad("a", 1.0, 0.0, 0.0, 10.0),
            quad("b", 1.0, 0.0, 0.0, 10.0),
        ])
        .unwrap();
        let d = pb.solve(8.0).unwrap();
        assert_eq!(d.p_w, vec![4.0, 4.0]);
        assert_eq!(d.lambda, 8.0);
        assert_eq!(d.total_cost, 32.0);
    }

    #[test]
    fn linear_costs_follow_merit_order() {
        let pb = Problem::new(vec![
            quad("dear", 0.0, 5.0, 0.0, 10.0),
            quad("cheap", 0.0, 1.0, 0.0, 10.0),
        ])
        .unwrap();
        let d = pb.solve(14.0).unwrap();
        assert_eq!(d.p_w, vec![4.0, 10.0]);
        assert_eq!(d.lambda, 5.0);
        assert!(kkt_violation(pb.units(), &d) < 1e-12);
        assert_eq!(pb.breakpoints_w(), vec![0.0, 10.0, 20.0]);
    }

    #[test]
    fn errors_are_specific() {
        assert_eq!(Problem::new(vec![]).unwrap_err(), DispatchError::NoUnits);
        let e = Problem::new(vec![quad("x", 1.0, 0.0, 5.0, 1.0)]).unwrap_err();
        assert!(e.to_string().contains("inverted limits"), "{e}");
        let e = Problem::new(vec![quad("x", -1.0, 0.0, 0.0, 1.0)]).unwrap_err();
        assert!(e.to_string().contains("not convex"), "{e}");
        let pb = Problem::new(vec![quad("x", 1.0, 0.0, 1.0, 2.0)]).unwrap();
        for bad in [0.5, 2.5, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                pb.solve(bad),
                Err(DispatchError::LoadOutOfRange { .. })
            ));
        }
        assert_eq!(pb.solve(1.0).unwrap().p_w, vec![1.0]);
        assert_eq!(pb.solve(2.0).unwrap().p_w, vec![2.0]);
    }

    #[test]
    fn fixed_unit_with_equal_limits() {
        let pb = Problem::new(vec![
            quad("fixed", 1.0, 0.0, 3.0, 3.0),
            quad("b", 1.0, 0.0, 0.0, 10.0),
        ])
        .unwrap();
        let d = pb.solve(7.0).unwrap();
        assert_eq!(d.p_w, vec![3.0, 4.0]);
        assert!(kkt_violation(pb.units(), &d) < 1e-12);
    }
}
