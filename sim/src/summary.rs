//! Per-interval steady state (`summary.json`, `docs/design.md` §8.2): [`summarise`] of a snapshot, and
//! the [`Summaries`] observer that takes one at the end of each load interval of a run.

use crate::driver::{Observer, Snapshot, Stepper};
use crate::native::Plant;
use crate::scenario::Scenario;
use crate::trace::tagc;
use serde::Serialize;

/// The state at the end of one load interval.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IntervalSummary {
    pub t_start: f64,
    pub t_end: f64,
    /// Per DG active and reactive power, W and var; frequency, Hz; share φ.
    pub p: Vec<f64>,
    pub q: Vec<f64>,
    pub f: Vec<f64>,
    pub phi: Vec<f64>,
    /// Load power, W and var.
    pub p_load: f64,
    pub q_load: f64,
    /// RMS voltage at the PCC (EMT: from the meter), V.
    pub v_pcc_rms_v: f64,
    /// Total active generation cost `Σ C_i(P_i)` of the delivered powers.
    pub tagc: f64,
    /// The least possible TAGC for the same total delivered power `Σ P_i` (the true optimum).
    pub tagc_optimal: f64,
    /// `tagc − tagc_optimal` (≥ 0 up to rounding): what `P_L ≈ V_PCC·I` and the network cost.
    pub tagc_gap: f64,
    /// `max f − min f` over the DGs, Hz: the synchronisation error.
    pub f_spread_hz: f64,
    /// `max |P_i/ΣP − φ_i|`: how far the power shares are from the controllers' φ; NaN
    /// (`null` in JSON) when no net active power flows (`|ΣP| ≤ 1e-6 Σ|S_i|`: an open circuit,
    /// or a short circuit at the PCC with lossless lines).
    pub share_error: f64,
    /// Whether the interval ended synchronised (`f_spread_hz ≤` [`SYNC_TOL_HZ`]).
    pub synchronised: bool,
}

/// The synchronisation criterion at an interval's end: the DGs' frequencies within 1e-4 Hz
/// (a relative phase drift below 6.3e-4 rad/s), Hz. `summary.json`'s `synchronised` and the
/// claims table (`docs/paper-claims.md`) use it.
pub const SYNC_TOL_HZ: f64 = 1e-4;

/// The steady state at the end of an interval from a snapshot there.
pub fn summarise(plant: &Plant, t_start: f64, t_end: f64, s: &Snapshot) -> IntervalSummary {
    let total: f64 = s.p_w.iter().sum();
    let tagc_now = tagc(plant, &s.p_w);
    let optimal = plant
        .cfg
        .problem()
        .ok()
        .and_then(|pb| pb.solve(total).ok())
        .map_or(f64::NAN, |d| d.total_cost);
    let f: Vec<f64> = s.out.iter().map(|o| o.f_hz).collect();
    let f_max = f.iter().cloned().fold(f64::MIN, f64::max);
    let f_min = f.iter().cloned().fold(f64::MAX, f64::min);
    // Undefined (NaN, `null` in summary.json) when no net active power flows: an open circuit
    // (all 0), or a short circuit at the PCC without line resistance (ΣP is rounding noise).
    let apparent: f64 = s
        .p_w
        .iter()
        .zip(&s.q_var)
        .map(|(p, q)| network::math::hypot(*p, *q))
        .sum();
    let share_error = if total.abs() > 1e-6 * apparent {
        s.p_w
            .iter()
            .zip(&s.out)
            .map(|(p, o)| (p / total - o.phi).abs())
            .fold(0.0, f64::max)
    } else {
        f64::NAN
    };
    IntervalSummary {
        t_start,
        t_end,
        p: s.p_w.clone(),
        q: s.q_var.clone(),
        f,
        phi: s.out.iter().map(|o| o.phi).collect(),
        p_load: s.p_load_w,
        q_load: s.q_load_var,
        v_pcc_rms_v: s.v_pcc_rms_v,
        tagc: tagc_now,
        tagc_optimal: optimal,
        tagc_gap: tagc_now - optimal,
        f_spread_hz: f_max - f_min,
        share_error,
        synchronised: f_max - f_min <= SYNC_TOL_HZ,
    }
}

/// Takes the [`IntervalSummary`] of each load interval of a scenario at the step where the
/// interval ends (its last sample is its steady state).
pub struct Summaries<'a> {
    plant: &'a Plant,
    /// Per interval: start and end, s, and the step index at which it ends.
    intervals: Vec<(f64, f64, u64)>,
    summaries: Vec<IntervalSummary>,
}

impl<'a> Summaries<'a> {
    pub fn new(plant: &'a Plant, scenario: &Scenario) -> Summaries<'a> {
        let steps = scenario.steps();
        Summaries {
            plant,
            intervals: scenario
                .intervals()
                .iter()
                .map(|&(a, b, _)| (a, b, scenario.step_index(b).min(steps)))
                .collect(),
            summaries: Vec::new(),
        }
    }

    pub fn into_summaries(self) -> Vec<IntervalSummary> {
        self.summaries
    }
}

impl<S: Stepper + ?Sized> Observer<S> for Summaries<'_> {
    fn wants(&self, k: u64) -> bool {
        k > 0 && self.intervals.iter().any(|i| i.2 == k)
    }

    fn observe(&mut self, k: u64, stepper: &mut S) -> Result<(), String> {
        let s = stepper.snapshot()?;
        for &(a, b, _) in self.intervals.iter().filter(|i| i.2 == k) {
            self.summaries.push(summarise(self.plant, a, b, s));
        }
        Ok(())
    }
}
