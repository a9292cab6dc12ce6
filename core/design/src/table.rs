//! Dispatch tables: the share curves `ξ_i(P_L)` and `g_i(I) = ξ_i(V_PCC·I)` as the
//! piecewise-linear tables the controller core evaluates.

use crate::config::one_line;
use crate::dispatch::{DispatchError, Problem};
use controller::{CurveError, Curves, Real};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Interior points per segment at which a non-exact table is checked against the dispatch.
pub const CHECK_POINTS: usize = 16;
/// Most segments a table may have.
pub const MAX_SEGMENTS: usize = 65_536;

/// The dispatch curves of every DG of a string on a common grid of string current.
///
/// For quadratic, linear and piecewise-linear costs the curves are exact: `ξ_i` is piecewise
/// linear in `P_L` with its breakpoints where a unit reaches a limit (or a vertex of its
/// cost), and the table holds exactly those breakpoints. For other convex costs the builder
/// refines until the interpolation error, checked at [`CHECK_POINTS`] interior points of every
/// segment, is at most `tolerance_w`; `max_error_w` is the largest error seen there.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DispatchTable {
    /// Format tag, [`DispatchTable::FORMAT`].
    pub format: String,
    /// DG names, in string order.
    pub names: Vec<String>,
    /// The PCC voltage the curves were made for, V RMS: `P_L = V_PCC · I`.
    pub v_pcc_v: f64,
    /// String current at the breakpoints, A RMS, strictly increasing.
    pub i_a: Vec<f64>,
    /// `g_i(I_k)` in W: one row per DG.
    pub g_w: Vec<Vec<f64>>,
    /// `Σ_i g_i(I_k)`, W.
    pub g_sum_w: Vec<f64>,
    /// Whether the curves are exact (all costs at most quadratic or piecewise linear).
    pub exact: bool,
    /// Guaranteed bound of the builder on `|table − ξ_i|`, W (0 when exact).
    pub tolerance_w: f64,
    /// Largest interpolation error measured while building, W.
    pub max_error_w: f64,
}

/// Why a table could not be made or read.
#[derive(Clone, Debug, PartialEq)]
pub enum TableError {
    Dispatch(DispatchError),
    /// The range of loads to tabulate is empty or starts at zero power.
    EmptyRange(String),
    /// Refinement would need more than [`MAX_SEGMENTS`] segments.
    TooManySegments,
    /// A table read from a file is inconsistent.
    Invalid(String),
}

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TableError::Dispatch(e) => e.fmt(f),
            TableError::EmptyRange(s) | TableError::Invalid(s) => f.write_str(s),
            TableError::TooManySegments => write!(
                f,
                "the share curves need more than {MAX_SEGMENTS} segments at this tolerance"
            ),
        }
    }
}

impl std::error::Error for TableError {}

impl From<DispatchError> for TableError {
    fn from(e: DispatchError) -> Self {
        TableError::Dispatch(e)
    }
}

impl DispatchTable {
    pub const FORMAT: &'static str = "cascade-fmu dispatch table v1";

    /// Tabulates the optimal shares of `problem` for loads from
    /// `max(Σ P_min, V_PCC·i_min_a)` to `Σ P_max`, as functions of `I = P_L / V_PCC`.
    pub fn build(
        problem: &Problem,
        v_pcc_v: f64,
        i_min_a: f64,
        tolerance_w: f64,
    ) -> Result<Self, TableError> {
        let (p_min, p_max) = problem.range_w();
        if !(v_pcc_v.is_finite() && v_pcc_v > 0.0) {
            return Err(TableError::EmptyRange(format!(
                "v_pcc_v = {v_pcc_v} must be positive"
            )));
        }
        if !(tolerance_w.is_finite() && tolerance_w > 0.0) {
            return Err(TableError::EmptyRange(format!(
                "tolerance {tolerance_w} W must be positive"
            )));
        }
        if !(i_min_a.is_finite() && i_min_a >= 0.0) {
            return Err(TableError::EmptyRange(format!(
                "i_min_a = {i_min_a} must be a finite current >= 0"
            )));
        }
        let p_lo = p_min.max(v_pcc_v * i_min_a);
        if p_lo <= 0.0 {
            return Err(TableError::EmptyRange(
                "the table would start at zero power (all p_min_w = 0 and i_min_a = 0): \
                 the shares are undefined there; give i_min_a > 0"
                    .into(),
            ));
        }
        if p_lo >= p_max {
            return Err(TableError::EmptyRange(format!(
                "nothing to tabulate: the lowest load {p_lo} W (from i_min_a or Σ p_min_w) \
                 is not below Σ p_max_w = {p_max} W"
            )));
        }
        let exact = problem
            .units()
            .iter()
            .all(|u| u.cost.as_quadratic().is_some());
        let mut pts: Vec<f64> = vec![p_lo];
        pts.extend(
            problem
                .breakpoints_w()
                .into_iter()
                .filter(|&p| p > p_lo * (1.0 + 1e-12) && p < p_max),
        );
        pts.push(p_max);
        let mut max_error_w: f64 = 0.0;
        if !exact {
            let (refined, err) = refine(problem, &pts, tolerance_w)?;
            pts = refined;
            max_error_w = err;
        }
        // Breakpoints closer than 1e-9 relative are one kink seen through rounding; keeping
        // both would give a zero-width segment.
        let mut merged: Vec<f64> = Vec::with_capacity(pts.len());
        for &p in &pts {
            match merged.last_mut() {
                Some(last) if p - *last <= 1e-9 * p.abs().max(1.0) => *last = last.max(p),
                _ => merged.push(p),
            }
        }
        let pts = merged;
        let mut g_w = vec![Vec::with_capacity(pts.len()); problem.units().len()];
        let mut g_sum_w = Vec::with_capacity(pts.len());
        for &p in &pts {
            let d = problem.solve(p)?;
            for (row, x) in g_w.iter_mut().zip(&d.p_w) {
                row.push(*x);
            }
            g_sum_w.push(d.p_w.iter().sum());
        }
        let table = DispatchTable {
            format: Self::FORMAT.into(),
            names: problem.units().iter().map(|u| u.name.clone()).collect(),
            v_pcc_v,
            i_a: pts.iter().map(|p| p / v_pcc_v).collect(),
            g_w,
            g_sum_w,
            exact,
            tolerance_w: if exact { 0.0 } else { tolerance_w },
            max_error_w,
        };
        table.check()?;
        Ok(table)
    }

    /// Number of DGs.
    pub fn n(&self) -> usize {
        self.g_w.len()
    }

    /// The tables flattened for [`Curves`]: `(i_a, g_w row-major, g_sum_w)` in `R`.
    pub fn flat<R: Real>(&self) -> (Vec<R>, Vec<R>, Vec<R>) {
        let conv = |v: &[f64]| v.iter().map(|&x| R::from_f64(x)).collect::<Vec<R>>();
        let g: Vec<R> = self.g_w.iter().flat_map(|row| conv(row)).collect();
        (conv(&self.i_a), g, conv(&self.g_sum_w))
    }

    /// `g_i(I)` in W (f64), as the core evaluates it.
    pub fn g(&self, i: usize, i_a: f64) -> f64 {
        let (x, g, s) = self.flat::<f64>();
        Curves::new(&x, &g, &s).map_or(0.0, |c| c.g(i, i_a))
    }

    /// `ξ_i(P_L) = g_i(P_L / V_PCC)` in W.
    pub fn xi(&self, i: usize, p_load_w: f64) -> f64 {
        self.g(i, p_load_w / self.v_pcc_v)
    }

    /// Checks a table's consistency (also one read from a file).
    pub fn check(&self) -> Result<(), TableError> {
        let bad = |s: String| Err(TableError::Invalid(s));
        if self.format != Self::FORMAT {
            return bad(format!(
                "format `{}` is not `{}`",
                one_line(&self.format),
                Self::FORMAT
            ));
        }
        if self.names.len() != self.g_w.len() || self.g_w.is_empty() {
            return bad(format!(
                "{} names for {} rows of g_w",
                self.names.len(),
                self.g_w.len()
            ));
        }
        if !(self.v_pcc_v.is_finite() && self.v_pcc_v > 0.0) {
            return bad(format!("v_pcc_v = {} must be positive", self.v_pcc_v));
        }
        let k = self.i_a.len();
        if let Some(j) = self.g_w.iter().position(|r| r.len() != k) {
            return bad(format!(
                "row {j} of g_w has {} values, i_a has {k}",
                self.g_w[j].len()
            ));
        }
        let (x, g, s) = self.flat::<f64>();
        Curves::new(&x, &g, &s).map_err(|e| {
            TableError::Invalid(match e {
                CurveError::TooFewPoints => "fewer than two breakpoints".into(),
                CurveError::BadLength => "g_sum_w and i_a differ in length".into(),
                CurveError::CurrentNotIncreasing(k) => {
                    format!("i_a[{k}] is not finite, negative or not increasing")
                }
                CurveError::BadValue(f) => {
                    format!("g_w[{}][{}] is negative or not finite", f / k, f % k)
                }
                CurveError::BadSum(k) => {
                    format!("g_sum_w[{k}] is not positive or not the sum of the rows")
                }
            })
        })?;
        Ok(())
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a table always serialises")
    }

    pub fn from_json(s: &str) -> Result<Self, TableError> {
        let t: DispatchTable =
            serde_json::from_str(s).map_err(|e| TableError::Invalid(one_line(&e.to_string())))?;
        t.check()?;
        Ok(t)
    }
}

/// Splits segments of `pts` until linear interpolation of every `ξ_i` is within `tol` at
/// [`CHECK_POINTS`] interior points of each segment. Returns the points and the largest
/// error measured on the final segments.
fn refine(problem: &Problem, pts: &[f64], tol: f64) -> Result<(Vec<f64>, f64), TableError> {
    let mut out = vec![pts[0]];
    let mut worst: f64 = 0.0;
    let mut stack: Vec<(f64, f64)> = pts.windows(2).rev().map(|w| (w[0], w[1])).collect();
    while let Some((a, b)) = stack.pop() {
        let da = problem.solve(a)?;
        let db = problem.solve(b)?;
        let mut err: f64 = 0.0;
        for k in 1..=CHECK_POINTS {
            let p = a + (b - a) * k as f64 / (CHECK_POINTS + 1) as f64;
            let w = (p - a) / (b - a);
            let d = problem.solve(p)?;
            for i in 0..d.p_w.len() {
                let interp = da.p_w[i] + w * (db.p_w[i] - da.p_w[i]);
                err = err.max((interp - d.p_w[i]).abs());
            }
        }
        if err <= tol || b - a <= 1e-9 * b.abs().max(1.0) {
            worst = worst.max(err);
            out.push(b);
            if out.len() > MAX_SEGMENTS {
                return Err(TableError::TooManySegments);
            }
        } else {
            let m = 0.5 * (a + b);
            stack.push((m, b));
            stack.push((a, m));
        }
    }
    if worst > tol {
        return Err(TableError::Invalid(format!(
            "the share curves could not be tabulated within {tol} W (reached {worst} W)"
        )));
    }
    Ok((out, worst))
}
