//! The per-DG control law of Li et al., "Optimal Decentralized Economical-sharing Scheme in
//! Islanded AC Microgrids with Cascaded Inverters" (eqs. 8–9, 17–19), in discrete time.
//!
//! `#![no_std]`, no heap, no panicking path in [`DgLaw::step`], generic over `f32` and `f64`
//! through [`Real`], and it builds with rustc 1.63. The same code runs in the FMUs, the native
//! simulation, the stability analysis and on the microcontroller.
//!
//! Each DG `i` of a cascaded (series) string measures the common string current `I` (RMS, A)
//! and its own active and reactive power, and sets
//!
//! ```text
//! φ_i = g_i(I) / Σ_j g_j(I)                        share, from the offline dispatch curves
//! V_i = φ_i · V_PCC                                RMS amplitude of the voltage reference
//! f_i = f_min + (h / φ_i) · P_i,f / S_base         Hz; h in Hz per unit of S_base
//! dθ_i/dt = f_i                                    θ in turns (one turn = 2π rad)
//! dP_i,f/dt = w_c (P_i − P_i,f),  dQ_i,f/dt = w_c (Q_i − Q_i,f)
//! v_ref = √2 · V_i · sin(2π θ_i)
//! ```
//!
//! The meaning of `h` and the 2π of eq. (8) versus eq. (17) are fixed as in `docs/design.md` §1.1:
//! `f` is in Hz, `h` in Hz per unit, `P / S_base` per unit, and `dδ/dt = 2π f`.
//!
//! Behaviour where the paper defines none (all reported in [`Flags`]):
//! * `I` below the minimum-current guard `i_min_a` (start-up, no load): `φ` is evaluated at
//!   `i_min_a`, so the shares stay those of a small positive load instead of `0/0`.
//! * `I` above the last table point (load beyond `Σ P_max`): the curves are held at their last
//!   point, i.e. every unit at its limit and `φ_i = P_max,i / Σ P_max`.
//! * A unit whose share `φ_i` is zero (at `P_min = 0` for the present load): its voltage is zero;
//!   the frequency law divides by `max(φ_i, phi_min)` instead of `φ_i`.
//! * `f` outside `[f_min, f_max]` (negative power, overload): clamped, and flagged.
//! * A non-finite or negative current measurement, or non-finite power measurements: the last
//!   valid value is held. Finite but absurd powers are clamped to `±MEAS_LIMIT_W`.
//!
//! An option beyond the paper, off by default ([`PhaseRate`]): a transient phase-rate term
//! `k_ψ·w_ψ/(2π)·wrap(ψ_i − ψ_i,f)` on the frequency, with `ψ_i = atan2(Q_i, P_i)`, that speeds
//! up synchronisation and vanishes in every steady state.
//!
//! The state ([`DgState`]) is plain `Copy` data: saving and restoring it is a copy.

#![no_std]
#![forbid(unsafe_code)]

mod curves;
mod frontend;
mod inner;
mod law;
mod linedrop;
mod real;
mod unit;

pub use curves::{CurveError, Curves};
pub use frontend::{sogi_rates, FrontEndState, LibmSqrt, SquareRoot, SAMPLE_LIMIT, SOGI_K};
pub use inner::{InnerError, InnerGains, InnerLoop, InnerSamples, InnerState};
pub use law::{
    advance_turns, wrap_pi, DgController, DgLaw, DgState, Flags, LawError, Measurement, Output,
    Params, PhaseRate, Rates, Scheme, MEAS_LIMIT_W, PSI_MIN_POWER_PU,
};
pub use linedrop::LineDrop;
pub use real::Real;
pub use unit::{Command, DgUnit};

/// The paper's control sampling rate, Hz: its DG units are sampled at 12.8 kHz by a
/// TMS320F28335 (Sec. 7). The default step of the controller FMU, the scenarios and the benches.
pub const SAMPLE_RATE_HZ: f64 = 12_800.0;

/// The sampling period `1 / SAMPLE_RATE_HZ`, s (the same bits as `1.0 / 12_800.0`).
pub const SAMPLE_PERIOD_S: f64 = 1.0 / SAMPLE_RATE_HZ;
