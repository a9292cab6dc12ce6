//! The variable table of `DgController.fmu`: one row per variable, the only list of them.
//! Value references, `modelDescription.xml`, start values, the get/set dispatch and the
//! state's parameter and input blocks all derive from these rows (see
//! `fmu_common::variable_table!`); below them, the checks and hooks the rows name.
//!
//! Outputs depend on the state only: an output read after `fmi2DoStep(t, h)` is the law's
//! output at `t + h`, computed from the inputs set before that step (held over it). In
//! Initialization Mode they are the law's initial outputs, which the parameters give and no
//! input changes (`initial outputs depend on` the parameters).

use crate::{ControllerDefaults, DgControllerFmu};
use fmu_common::{GainsSpec, Range};

/// `f_max > f_min > 0`: at least the double after the smallest positive one (the rest of the
/// order is checked when initialization ends).
const F_MAX: Range = Range::at_least(1e-323, "must be > f_min > 0");

/// A filter's cut-off `w_c`, `w_psi` (`> 0`): from 1e-300 rad/s, so that `w·dt` does not
/// underflow to 0 at any step size from 5e-24 s (a smaller positive value would be refused by
/// `fmi2ExitInitializationMode` at the default step, 1/12800 s).
const CUT_OFF: Range = Range::at_least(1e-300, "must be >= 1e-300 (w dt must not underflow)");

/// The line-drop compensation's `R_line_comp` and `L_line_comp` (`LineDrop::validate`).
const LINE_DROP: Range = Range::NON_NEGATIVE;

fmu_common::variable_table! {
    model DgControllerFmu;
    defaults d: ControllerDefaults;
    outputs depend on &[];
    initial outputs depend on fmu_common::table::parameters;

    /// Value references (unique over all types).
    pub mod vr {}

    // Parameters: a Real must be in its range (its min/max in the XML), checked when set; each
    // change rebuilds the provisional outputs (readable in initialization mode); a bad
    // combination (f_max <= f_min, say) is reported when initialization ends.
    {
        /// Position of this DG in the string, 1-based (row of the dispatch table)
        DG_INDEX = 0, "dg_index": parameter Integer { start: 1, min: 1, max: (d.n() as i32).max(1) }
            => settings.dg_index, check dg_index_in_table, then provisional;
        /// Rated PCC voltage (RMS): V_ref = phi * V_pcc
        V_PCC = 1, "V_pcc": parameter Real { unit: "V", start: d.v_pcc_v }
            => params.v_pcc_v, range Range::POSITIVE, then provisional;
        /// Lowest frequency; the frequency at no load
        F_MIN = 2, "f_min": parameter Real { unit: "Hz", start: d.f_min_hz }
            => params.f_min_hz, range Range::POSITIVE, then provisional;
        /// Highest frequency (the law is clamped to it)
        F_MAX = 3, "f_max": parameter Real { unit: "Hz", start: d.f_max_hz }
            => params.f_max_hz, range F_MAX, then provisional;
        /// Frequency gain h in Hz per unit of S_base: f = f_min + (h/phi) P_f / S_base
        H = 4, "h": parameter Real { unit: "Hz", start: d.h_hz_per_pu }
            => params.h_hz_per_pu, range Range::POSITIVE, then provisional;
        /// Base power of the per-unit frequency law
        S_BASE = 5, "S_base": parameter Real { unit: "VA", start: d.s_base_va }
            => params.s_base_va, range Range::POSITIVE, then provisional;
        /// Cut-off of the first-order P and Q filters
        W_C = 6, "w_c": parameter Real { unit: "rad/s", start: d.w_c_rad_s }
            => params.w_c_rad_s, range CUT_OFF, then provisional;
        /// Minimum-current guard: below it phi is evaluated at I_min (start-up, no load)
        I_MIN = 7, "I_min": parameter Real { unit: "A", start: d.i_min_a }
            => params.i_min_a, range Range::NON_NEGATIVE, then provisional;
        /// Floor of phi in the frequency law h/phi
        PHI_MIN = 8, "phi_min": parameter Real { unit: "1", start: d.phi_min }
            => params.phi_min, range Range::UNIT_ABOVE_ZERO, then provisional;
        /// Phase-rate term (option, 0 = off, the paper's law): adds k_psi w_psi/(2 pi)
        /// wrap(psi - psi_f) Hz to f, psi = atan2(Q, P); in [0, 1); zero in steady state,
        /// speeds up synchronisation (0.6 suggested)
        K_PSI = 13, "k_psi": parameter Real { unit: "1", start: d.k_psi }
            => params.phase_rate.k_psi, range Range::UNIT_BELOW_ONE, then provisional;
        /// Phase-rate term: cut-off of the first-order filter of the power angle psi
        W_PSI = 14, "w_psi": parameter Real { unit: "rad/s", start: d.w_psi_rad_s }
            => params.phase_rate.w_psi_rad_s, range CUT_OFF, then provisional;
        /// 1 = optimal economic sharing (the paper's scheme), 2 = proportional sharing by
        /// ratings
        SCHEME = 9, "scheme": parameter Integer { start: 1, min: 1, max: 2 }
            => settings.scheme, check scheme_code, then provisional;
        /// 1 = phasor (inputs I, P, Q), 2 = EMT (inputs v, i; P, Q, I measured by the FMU),
        /// 3 = EMT with the double loop (inputs v, i, i_f; v_cmd is the bridge voltage)
        FIDELITY = 10, "fidelity": parameter Integer { start: 1, min: 1, max: 3 }
            => settings.fidelity, check fidelity_code, then provisional;
        /// Initial phase of the voltage reference
        THETA0 = 11, "theta0": parameter Real { unit: "rad", start: 0.0 }
            => settings.theta0_rad, check finite, then provisional;
        /// Dispatch table JSON overriding resources/dispatch_table.json (empty: use
        /// resources; relative paths are relative to resources/)
        TABLE_FILE = 12, "table_file": parameter String { start: "" }
            => settings.table_file, then table_file_changed;
        /// Double loop (fidelity 3), outer loop: proportional gain of the voltage error
        KP_V = 40, "kp_v": parameter Real { unit: "A/V", start: d.start_unit().inner.kp_v_a_per_v }
            => gains.kp_v_a_per_v, range GainsSpec::KP_V, then provisional;
        /// Double loop: resonant gain, 2 kr_v s/(s^2 + 2 w_r s + omega^2) tuned to the DG's
        /// own omega
        KR_V = 41, "kr_v": parameter Real { unit: "A/(V.s)", start: d.start_unit().inner.kr_v_a_per_vs }
            => gains.kr_v_a_per_vs, range GainsSpec::KR_V, then provisional;
        /// Double loop: damping of the resonance (0: an ideal resonator)
        W_R = 42, "w_r": parameter Real { unit: "rad/s", start: d.start_unit().inner.w_r_rad_s }
            => gains.w_r_rad_s, range GainsSpec::W_R, then provisional;
        /// Double loop, inner loop: proportional gain on the filter inductor current, > 0
        KP_I = 43, "kp_i": parameter Real { unit: "Ohm", start: d.start_unit().inner.kp_i_v_per_a }
            => gains.kp_i_v_per_a, range GainsSpec::KP_I, then provisional;
        /// Double loop: feed-forward of the string current into the current reference, in
        /// [0, 1]
        K_FF_I = 44, "k_ff_i": parameter Real { unit: "1", start: d.start_unit().inner.k_ff_i }
            => gains.k_ff_i, range GainsSpec::K_FF_I, then provisional;
        /// Double loop: feed-forward of the output voltage into the bridge command, in [0, 1]
        K_FF_V = 45, "k_ff_v": parameter Real { unit: "1", start: d.start_unit().inner.k_ff_v }
            => gains.k_ff_v, range GainsSpec::K_FF_V, then provisional;
        /// Double loop: bridge voltage limit, peak, > 0 (INF: no limit)
        U_MAX = 46, "u_max": parameter Real {
            unit: "V", start: d.start_unit().inner.u_max_v.unwrap_or(f64::INFINITY)
        } => gains.u_max_v, range GainsSpec::U_MAX, then provisional;
        /// Line-drop compensation (every fidelity; 0 with L_line_comp = 0: off): the own
        /// line's resistance, whose drop R i is added to the voltage reference
        R_LINE_COMP = 47, "R_line_comp": parameter Real { unit: "Ohm", start: d.start_unit().r_line_comp_ohm }
            => line_drop.r_ohm, range LINE_DROP, then provisional;
        /// Line-drop compensation: the own line's inductance (drop L di/dt, EMT; j omega L I,
        /// phasor)
        L_LINE_COMP = 48, "L_line_comp": parameter Real { unit: "H", start: d.start_unit().l_line_comp_h }
            => line_drop.l_h, range LINE_DROP, then provisional;
    }

    // Inputs: any value; the law's guards define what NaN, ±Inf or absurd values do.
    {
        /// Phasor fidelity: measured string current, RMS
        I = 20, "I": input Real { unit: "A", start: 0.0 } => inputs.i_rms_a;
        /// Phasor fidelity: own active power at the output terminals
        P = 21, "P": input Real { unit: "W", start: 0.0 } => inputs.p_w;
        /// Phasor fidelity: own reactive power at the output terminals
        Q = 22, "Q": input Real { unit: "var", start: 0.0 } => inputs.q_var;
        /// EMT fidelity: own instantaneous output voltage
        V_INST = 23, "v": input Real { unit: "V", start: 0.0 } => inputs.v_v;
        /// EMT fidelity: instantaneous string current (out of the positive terminal)
        I_INST = 24, "i": input Real { unit: "A", start: 0.0 } => inputs.i_a;
        /// EMT with the double loop (fidelity 3): own filter inductor current (from the
        /// bridge towards the capacitor)
        I_F = 25, "i_f": input Real { unit: "A", start: 0.0 } => inputs.i_f_a;
    }

    // Outputs: the law's output after the last step.
    {
        /// Frequency of the voltage reference
        F = 30, "f": output Real { unit: "Hz" } => out.f_hz;
        /// 2 pi f
        OMEGA = 31, "omega": output Real { unit: "rad/s" } => out.omega_rad_s;
        /// Phase of the voltage reference, in [0, 2 pi)
        THETA = 32, "theta": output Real { unit: "rad" } => out.theta_rad;
        /// RMS amplitude of the voltage reference, phi * V_pcc
        V_REF = 33, "V_ref": output Real { unit: "V" } => out.v_ref_rms_v;
        /// Instantaneous voltage reference sqrt(2) V_ref sin(theta)
        V_REF_INST = 34, "v_ref": output Real { unit: "V" } => out.v_ref_v;
        /// Share phi = g_i(I) / sum_j g_j(I)
        PHI = 35, "phi": output Real { unit: "1" } => out.phi;
        /// Filtered active power
        P_F = 36, "P_f": output Real { unit: "W" } => out.p_f_w;
        /// Filtered reactive power
        Q_F = 37, "Q_f": output Real { unit: "var" } => out.q_f_w;
        /// Guards active in the last step (bit set): 1 low current, 2 load beyond the table,
        /// 4 bad current, 8 bad power, 16 power clamped, 32 phi floor, 64 f clamped at f_max,
        /// 128 f clamped at f_min
        FLAGS = 38, "flags": output Integer {} => out.flags.0 as i32;
        /// The string current the law used in the last step (last valid measurement)
        I_USED = 39, "I_used": output Real { unit: "A" } => state.i_a;
        /// The command to the network, phasor: RMS amplitude (V_ref plus the line-drop
        /// compensation)
        V_CMD = 50, "V_cmd": output Real { unit: "V" } => cmd.v_rms_v;
        /// The command to the network, phasor: phase (theta plus the compensation's lead)
        THETA_CMD = 51, "theta_cmd": output Real { unit: "rad" } => cmd.theta_rad;
        /// The command to the network, EMT: instantaneous voltage (v_ref plus the
        /// compensation; fidelity 3: the double loop's bridge voltage)
        V_CMD_INST = 52, "v_cmd": output Real { unit: "V" } => cmd.v_v;
    }
}

/// `scheme`: 1 (optimal) or 2 (proportional).
pub(crate) fn check_scheme(value: i32) -> Result<(), String> {
    match value {
        1 | 2 => Ok(()),
        _ => Err(format!("scheme = {value}: 1 (optimal) or 2 (proportional)")),
    }
}

/// `fidelity`: 1 (phasor), 2 (EMT) or 3 (EMT with the double loop).
pub(crate) fn check_fidelity(value: i32) -> Result<(), String> {
    match value {
        1..=3 => Ok(()),
        _ => Err(format!(
            "fidelity = {value}: 1 (phasor), 2 (EMT) or 3 (EMT with the double loop)"
        )),
    }
}

/// The checks and hooks the rows name.
impl DgControllerFmu {
    fn finite(&self, value: f64) -> Result<(), String> {
        if value.is_finite() {
            Ok(())
        } else {
            Err(format!("parameter value {value} is not finite"))
        }
    }

    fn dg_index_in_table(&self, value: i32) -> Result<(), String> {
        let n = self.table.n() as i32;
        if (1..=n).contains(&value) {
            Ok(())
        } else {
            Err(format!("dg_index = {value} is not in 1..={n}"))
        }
    }

    fn scheme_code(&self, value: i32) -> Result<(), String> {
        check_scheme(value)
    }

    fn fidelity_code(&self, value: i32) -> Result<(), String> {
        check_fidelity(value)
    }

    /// Provisional outputs follow the parameters during initialization; a bad value is
    /// reported when initialization ends.
    fn provisional(&mut self) {
        let _ = self.build_law(self.dt_s(), true);
    }

    /// Provisional outputs (readable in initialization mode, e.g. V_ref, phi) with the table
    /// named; one that cannot be read is reported by fmi2ExitInitializationMode.
    fn table_file_changed(&mut self) {
        if self.load_override_table().is_ok() {
            self.provisional();
        }
    }

    /// The FMI name of a law or double-loop parameter (`controller::LawError::BadParam` and
    /// `controller::InnerError` name the field; `LineDrop::validate` names the line's).
    pub(crate) fn fmi_name(field: &str) -> &str {
        match field {
            "r_line_ohm" => "R_line_comp",
            "l_line_h" => "L_line_comp",
            _ => Self::table_field_owner(field).unwrap_or(field),
        }
    }
}
