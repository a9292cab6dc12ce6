//! Per-interval steady state (`summary.json`, DESIGN.md §4).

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
    /// Whether the interval ended synchronised (`f_spread_hz ≤ 1e-6`).
    pub synchronised: bool,
}
