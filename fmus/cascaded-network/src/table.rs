//! The variable table of `CascadedNetwork.fmu`: one row per global variable and one row
//! template per per-DG variable (repeated for DG `k = 1..=n` as `V_ref_k`, `theta_k`, …, at
//! value references `100·k + offset`), the only list of them. Value references,
//! `modelDescription.xml`, start values, the get/set dispatch and the state's blocks of
//! parameters and inputs all derive from these rows (see `fmu_common::variable_table!`);
//! below them, the numbering of the DGs and the checks the rows name.

use crate::{CascadedNetworkFmu, NetworkDefaults, H_MAX_DEFAULT_S};
use fmu_common::table::Copies;
use fmu_common::{GainsSpec, Range};
use std::f64::consts::TAU;

/// `h_max`: the EMT integration's smallest internal step and up.
const H_MAX_RANGE: Range = Range::at_least(network::emt::MIN_H_MAX_S, "must be at least 1e-9 s");

fmu_common::variable_table! {
    model CascadedNetworkFmu;
    defaults d: NetworkDefaults;
    initial outputs depend on fmu_common::table::parameters_and_inputs;

    /// Value references: globals below 100, DG `k` (1-based) at `100·k + offset`.
    pub mod vr {
        /// The value references of DG `k` are `DG_STRIDE·k + offset`.
        pub const DG_STRIDE: u32 = 100;

        /// The value reference of a per-DG variable.
        pub const fn dg(k: usize, offset: u32) -> u32 {
            DG_STRIDE * k as u32 + offset
        }
    }

    // The parameters and inputs of the whole string.
    {
        /// 1 = phasor (inputs V_ref_k, theta_k, omega_k), 2 = EMT (inputs v_ref_k; a double
        /// loop's bridge voltage with source_k = 2)
        FIDELITY = 0, "fidelity": parameter Integer { start: 1, min: 1, max: 2 }
            => fidelity, check fidelity_code;
        /// EMT: longest internal integration step (trapezoidal rule); at least 1e-9 s, at
        /// most 1e7 internal steps per communication step
        H_MAX = 1, "h_max": parameter Real { unit: "s", start: H_MAX_DEFAULT_S }
            => h_max_s, range H_MAX_RANGE;
        /// Load resistance (series R-L load at the PCC); inf = open circuit (no load), R_load =
        /// L_load = 0 = short circuit (both warned)
        R_LOAD = 2, "R_load": input Real { unit: "Ohm", start: d.r_load_ohm }
            => r_load, range Range::NON_NEGATIVE_OR_INF;
        /// Load inductance
        L_LOAD = 3, "L_load": input Real { unit: "H", start: d.l_load_h }
            => l_load, range Range::NON_NEGATIVE;
        /// Sample period of the DGs' double loops (source_k = 2, phasor: the closed loop's
        /// Thevenin equivalent)
        T_S = 10, "T_s": parameter Real { unit: "s", start: controller::SAMPLE_PERIOD_S }
            => t_s, range Range::between(1e-9, 1.0, "must be in [1e-9, 1] s");
    }

    // Each DG's circuit (a parameter must be finite and >= 0), its double loop (the gains'
    // ranges, checked when set) and inputs (finite).
    for k in Dg {
        /// line inductance
        L_LINE = 0, "L_line": parameter Real { unit: "H", start: d.branches[k - 1].l_line_h }
            => branches[k - 1].l_line_h, range Range::NON_NEGATIVE;
        /// line resistance
        R_LINE = 1, "R_line": parameter Real { unit: "Ohm", start: d.branches[k - 1].r_line_ohm }
            => branches[k - 1].r_line_ohm, range Range::NON_NEGATIVE;
        /// filter inductance
        L_F = 2, "L_f": parameter Real { unit: "H", start: d.branches[k - 1].l_f_h }
            => branches[k - 1].l_f_h, range Range::NON_NEGATIVE;
        /// filter inductor resistance
        R_F = 3, "R_f": parameter Real { unit: "Ohm", start: d.branches[k - 1].r_f_ohm }
            => branches[k - 1].r_f_ohm, range Range::NON_NEGATIVE;
        /// filter capacitance (0: no capacitor)
        C_F = 4, "C_f": parameter Real { unit: "F", start: d.branches[k - 1].c_f_f }
            => branches[k - 1].c_f_f, range Range::NON_NEGATIVE;
        /// damping resistance in series with C_f
        R_D = 5, "R_d": parameter Real { unit: "Ohm", start: d.branches[k - 1].r_d_ohm }
            => branches[k - 1].r_d_ohm, range Range::NON_NEGATIVE;
        /// what drives the filter: 1 = the command (V_ref_k, theta_k; v_ref_k), 2 = the DG's
        /// double loop (phasor: the closed loop's Thevenin equivalent G V_ref - Z_o I from
        /// kp_v_k ... u_max_k and T_s; EMT: v_ref_k is its bridge voltage); needs C_f > 0
        SOURCE = 30, "source": parameter Integer { start: d.sources[k - 1].kind, min: 1, max: 2 }
            => sources[k - 1], check source_code;
        /// double loop (source 2): outer loop's proportional gain
        KP_V = 31, "kp_v": parameter Real { unit: "A/V", start: d.sources[k - 1].inner.kp_v_a_per_v }
            => gains[k - 1].kp_v_a_per_v, range GainsSpec::KP_V;
        /// double loop: resonant gain
        KR_V = 32, "kr_v": parameter Real { unit: "A/(V.s)", start: d.sources[k - 1].inner.kr_v_a_per_vs }
            => gains[k - 1].kr_v_a_per_vs, range GainsSpec::KR_V;
        /// double loop: damping of the resonance
        W_R = 33, "w_r": parameter Real { unit: "rad/s", start: d.sources[k - 1].inner.w_r_rad_s }
            => gains[k - 1].w_r_rad_s, range GainsSpec::W_R;
        /// double loop: inner loop's proportional gain, > 0
        KP_I = 34, "kp_i": parameter Real { unit: "Ohm", start: d.sources[k - 1].inner.kp_i_v_per_a }
            => gains[k - 1].kp_i_v_per_a, range GainsSpec::KP_I;
        /// double loop: feed-forward of the string current, in [0, 1]
        K_FF_I = 35, "k_ff_i": parameter Real { unit: "1", start: d.sources[k - 1].inner.k_ff_i }
            => gains[k - 1].k_ff_i, range GainsSpec::K_FF_I;
        /// double loop: feed-forward of the output voltage, in [0, 1]
        K_FF_V = 36, "k_ff_v": parameter Real { unit: "1", start: d.sources[k - 1].inner.k_ff_v }
            => gains[k - 1].k_ff_v, range GainsSpec::K_FF_V;
        /// double loop: bridge voltage limit, peak (INF: none; not modelled in phasor)
        U_MAX = 37, "u_max": parameter Real {
            unit: "V", start: d.sources[k - 1].inner.u_max_v.unwrap_or(f64::INFINITY)
        } => gains[k - 1].u_max_v, range GainsSpec::U_MAX;
        /// phasor: RMS amplitude of the inverter voltage
        V_REF = 10, "V_ref": input Real { unit: "V", start: d.v_pcc_v / d.n() as f64 }
            => v_rms[k - 1], check finite;
        /// phasor: phase of the inverter voltage
        THETA = 11, "theta": input Real { unit: "rad", start: 0.0 }
            => theta[k - 1], check finite;
        /// angular frequency (phasor reactances and EMT meters use the mean over the DGs)
        OMEGA = 12, "omega": input Real { unit: "rad/s", start: TAU * d.f_nom_hz }
            => omega[k - 1], check finite;
        /// EMT: instantaneous inverter voltage
        V_REF_INST = 13, "v_ref": input Real { unit: "V", start: 0.0 }
            => v_inst[k - 1], check finite;
    }

    // The string's outputs.
    {
        /// String current, RMS (EMT: metered)
        I = 4, "I": output Real { unit: "A" } => out.i_rms_a;
        /// Instantaneous string current
        I_INST = 5, "i": output Real { unit: "A" } => out.i_inst_a;
        /// Load voltage, RMS (EMT: metered)
        V_PCC = 6, "V_pcc": output Real { unit: "V" } => out.v_pcc_rms_v;
        /// Instantaneous load voltage
        V_PCC_INST = 7, "v_pcc": output Real { unit: "V" } => out.v_pcc_inst_v;
        /// Active power drawn by the load
        P_LOAD = 8, "P_load": output Real { unit: "W" } => out.p_load_w;
        /// Reactive power drawn by the load
        Q_LOAD = 9, "Q_load": output Real { unit: "var" } => out.q_load_var;
    }

    // Each DG's outputs.
    for k in Dg {
        /// active power at the output terminals (EMT: metered)
        P = 20, "P": output Real { unit: "W" } => out.p_w[k - 1];
        /// reactive power at the output terminals (EMT: metered)
        Q = 21, "Q": output Real { unit: "var" } => out.q_var[k - 1];
        /// instantaneous terminal voltage
        V_OUT = 22, "v": output Real { unit: "V" } => out.v_out_inst_v[k - 1];
        /// instantaneous filter inductor current (the double loop's inner-loop measurement)
        I_F = 23, "i_f": output Real { unit: "A" } => out.i_f_inst_a[k - 1];
    }
}

/// The DGs of the string, `k = 1..=n`: `V_ref_k` at `vr::dg(k, vr::V_REF)`, described as
/// `DG k (name): …`.
pub struct Dg;

impl Copies for Dg {
    type Model = CascadedNetworkFmu;
    type Defaults = NetworkDefaults;

    fn count_in(d: &NetworkDefaults) -> usize {
        d.n()
    }

    fn count(m: &CascadedNetworkFmu) -> usize {
        m.n
    }

    fn vr(k: usize, offset: u32) -> u32 {
        vr::dg(k, offset)
    }

    #[inline]
    fn split(m: &CascadedNetworkFmu, vr: u32) -> Option<(usize, u32)> {
        let k = (vr / vr::DG_STRIDE) as usize;
        (k >= 1 && k <= m.n).then_some((k, vr % vr::DG_STRIDE))
    }

    fn name(base: &str, k: usize) -> String {
        format!("{base}_{k}")
    }

    fn description(d: &NetworkDefaults, k: usize, what: &str) -> String {
        format!("DG {k} ({}): {what}", d.names[k - 1])
    }
}

/// `fidelity`: 1 (phasor) or 2 (EMT).
pub(crate) fn check_fidelity(value: i32) -> Result<(), String> {
    match value {
        1 | 2 => Ok(()),
        _ => Err(format!("fidelity = {value}: 1 (phasor) or 2 (EMT)")),
    }
}

#[cold]
#[inline(never)]
fn not_finite(value: f64) -> String {
    format!("value {value} is not finite (the network has no defined answer to it)")
}

/// The checks the rows name.
impl CascadedNetworkFmu {
    fn fidelity_code(&self, value: i32) -> Result<(), String> {
        check_fidelity(value)
    }

    fn source_code(&self, value: i32) -> Result<(), String> {
        match value {
            1 | 2 => Ok(()),
            _ => Err(format!(
                "source = {value}: 1 (the command) or 2 (the double loop)"
            )),
        }
    }

    /// Inlined into `fmi2SetReal` (every per-DG input names it); the message is built out of
    /// line.
    #[inline(always)]
    fn finite(&self, value: f64) -> Result<(), String> {
        if value.is_finite() {
            Ok(())
        } else {
            Err(not_finite(value))
        }
    }
}
