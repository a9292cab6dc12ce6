//! The EMT fidelity in continuous time, for Model Exchange: `dx/dt = f(x, u)`, `y = h(x, u)`,
//! with analytic directional derivatives, Jacobians and their exact sparsity
//! (`docs/design.md` §3.7). Pure physics: no FMI.
//!
//! The circuit is the one [`crate::emt`] integrates (the same functions:
//! [`emt::filter_rates`], [`emt::terminal_voltage`], [`emt::series_totals`], …); the meters of
//! [`crate::StringModel`] become continuous SOGIs ([`controller::sogi_rates`], the system the
//! sampled front end discretises), one per distinct signal.
//!
//! ## States
//!
//! Their number and order depend on the parameters only: `n` and which DGs have a filter
//! capacitor (`C_f > 0`, `n_cap` of them), `2·n_cap + 1 + 2·n + 4` in all:
//!
//! | index | state | unit |
//! |---|---|---|
//! | `2j`, `2j + 1` | `i_f_k`, `v_c_k` of the j-th DG with `C_f > 0` (k its 1-based number) | A, V |
//! | `2·n_cap` | `i_s`, the string current | A |
//! | `p + 2(k − 1)`, `+ 1` | `v_alpha_k`, `v_beta_k`: the SOGI of DG k's terminal voltage `v_k` | V |
//! | `p + 2n`, `+ 1` | `i_alpha`, `i_beta`: the SOGI of the string current | A |
//! | `p + 2n + 2`, `+ 3` | `v_pcc_alpha`, `v_pcc_beta`: the SOGI of the PCC voltage | V |
//!
//! with `p = 2·n_cap + 1` (the circuit's part: the reduced state of the EMT's composite map).
//! A DG without a capacitor has no state of its own: its `L_f`, `R_f` carry the string current
//! and are part of `L_tot`, `R_tot`. The CS network keeps one current SOGI in every DG's meter
//! and in the load's, and a PCC SOGI in the load's meter and in its voltage meter: they are fed
//! the same signal at the same tuning and so are equal; here each signal has one.
//!
//! ## Inputs and outputs
//!
//! Inputs `u = [v_ref_1 … v_ref_n, omega_1 … omega_n, R_load, L_load]` (V, rad/s, Ω, H): the
//! CascadedNetwork FMU's EMT inputs (`v_ref_k` is the bridge voltage whatever `source_k`).
//! Outputs `y = [I, i, V_pcc, v_pcc, P_load, Q_load, then per DG P_k, Q_k, v_k, i_f_k]`, the
//! FMU's EMT outputs with the formulas of [`crate::StringModel`]. See [`Input`], [`Output`].
//!
//! ## What Model Exchange cannot take over from the CS network
//!
//! * **Open load** (`R_load = +∞`): `L_tot di_s/dt = … − ∞·i_s` is no ODE. The CS network
//!   interrupts the current at once, as an ideal switch; here that switch is [`Ode::interrupt`]
//!   (`i_s := 0`), a jump of a state that an FMU makes at an event. With `i_s = 0` the open
//!   string is an ODE again: `di_s/dt = 0`, the filters see no current, `v_pcc = Σ v_k`. An
//!   open load with `i_s ≠ 0` is [`OdeError::OpenWithCurrent`]. Its Jacobian is that of the
//!   ODE on `i_s ≡ 0`: the row and column of `i_s` and the columns of `R_load`, `L_load` are
//!   zero (within the declared sparsity).
//! * **No series inductance** (`L_tot = 0`: lines without inductance, every DG with a
//!   capacitor and `L_load = 0`): `i_s` is then algebraic, so the state count would depend on an
//!   input. [`OdeError::NoInductance`]; the CS network solves the algebraic current.
//! * **`C_f = 0`** is no obstacle: such a DG has no state, as in the CS network.
//! * The meters' sample guards (±1e6 clamp, reset of a non-finite state) are a sampled
//!   controller's; the continuous SOGIs have none (a non-finite state or input is an error).
//!
//! ## Derivatives
//!
//! For fixed `(omega, R_load, L_load)`, `f` and the circuit's outputs are linear in
//! `(x, v_ref)`; `f` is bilinear in `omega` and the meter states and rational in `R_load`,
//! `L_load`; the meter outputs are bilinear (P, Q) or square roots (I, V_pcc) of meter states.
//! [`Ode::tangent`] differentiates each step of the evaluation by the same functions (the
//! linear ones applied to the seed, the bilinear ones by the product rule): one directional
//! derivative costs about one evaluation, O(n). [`Ode::jacobians`] builds the dense matrices
//! from unit seeds; [`Ode::sparsity`] gives which derivative and output depends on which state
//! and input.

use crate::emt::{self, bare_terminal_voltage, filter_rates, pcc_voltage, series_totals};
use crate::string::network_omega;
use crate::{check_load, Circuit, CircuitError, Load, NetOutputs};
use controller::{sogi_rates, FrontEndState};

/// The two components of a SOGI.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Axis {
    /// `x_α`: the signal itself (in phase).
    Alpha,
    /// `x_β`: its 90°-lagging copy.
    Beta,
}

/// A state, by what it is. DG indices `k` are 0-based (names 1-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum StateVar {
    /// `i_f_k`: DG k's inverter-side filter inductor current, A (DGs with `C_f > 0` only).
    FilterCurrent(usize),
    /// `v_c_k`: DG k's filter capacitor voltage, V (DGs with `C_f > 0` only).
    CapacitorVoltage(usize),
    /// `i_s`: the string current, A.
    StringCurrent,
    /// `v_alpha_k`, `v_beta_k`: the SOGI of DG k's terminal voltage, V.
    TerminalSogi(usize, Axis),
    /// `i_alpha`, `i_beta`: the SOGI of the string current, A.
    CurrentSogi(Axis),
    /// `v_pcc_alpha`, `v_pcc_beta`: the SOGI of the PCC voltage, V.
    PccSogi(Axis),
}

/// An input, in the order of `u`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Input {
    /// `v_ref_k`: DG k's instantaneous source (bridge) voltage, V.
    VRef(usize),
    /// `omega_k`: DG k's angular frequency, rad/s (the meters are tuned to the mean).
    Omega(usize),
    /// `R_load`: load resistance, Ω (`+∞`: open).
    RLoad,
    /// `L_load`: load inductance, H.
    LLoad,
}

/// An output, in the order of `y`: the CascadedNetwork FMU's EMT outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Output {
    /// `I`: string current, A RMS (metered).
    CurrentRms,
    /// `i`: instantaneous string current, A.
    Current,
    /// `V_pcc`: load voltage, V RMS (metered).
    PccVoltageRms,
    /// `v_pcc`: instantaneous load voltage, V.
    PccVoltage,
    /// `P_load`: active power of the load, W (metered).
    LoadActivePower,
    /// `Q_load`: reactive power of the load, var (metered).
    LoadReactivePower,
    /// `P_k`: DG k's active power at its terminals, W (metered).
    ActivePower(usize),
    /// `Q_k`: DG k's reactive power at its terminals, var (metered).
    ReactivePower(usize),
    /// `v_k`: DG k's instantaneous terminal voltage, V.
    TerminalVoltage(usize),
    /// `i_f_k`: DG k's instantaneous filter inductor current, A (`i_s` without `C_f`).
    FilterCurrent(usize),
}

/// Outputs before the per-DG ones.
const GLOBAL_OUTPUTS: usize = 6;
/// Outputs per DG.
const DG_OUTPUTS: usize = 4;

impl Output {
    /// The FMU's name of the output (`"P_load"`, `"P_2"`, …).
    pub fn name(self) -> String {
        match self {
            Output::CurrentRms => "I".into(),
            Output::Current => "i".into(),
            Output::PccVoltageRms => "V_pcc".into(),
            Output::PccVoltage => "v_pcc".into(),
            Output::LoadActivePower => "P_load".into(),
            Output::LoadReactivePower => "Q_load".into(),
            Output::ActivePower(k) => format!("P_{}", k + 1),
            Output::ReactivePower(k) => format!("Q_{}", k + 1),
            Output::TerminalVoltage(k) => format!("v_{}", k + 1),
            Output::FilterCurrent(k) => format!("i_f_{}", k + 1),
        }
    }

    /// The unit of the output.
    pub fn unit(self) -> &'static str {
        match self {
            Output::CurrentRms | Output::Current | Output::FilterCurrent(_) => "A",
            Output::PccVoltageRms | Output::PccVoltage | Output::TerminalVoltage(_) => "V",
            Output::LoadActivePower | Output::ActivePower(_) => "W",
            Output::LoadReactivePower | Output::ReactivePower(_) => "var",
        }
    }

    /// Its index in `y` for a string of `n` DGs (`k < n`).
    pub fn index(self) -> usize {
        let dg = |k: usize, j: usize| GLOBAL_OUTPUTS + DG_OUTPUTS * k + j;
        match self {
            Output::CurrentRms => 0,
            Output::Current => 1,
            Output::PccVoltageRms => 2,
            Output::PccVoltage => 3,
            Output::LoadActivePower => 4,
            Output::LoadReactivePower => 5,
            Output::ActivePower(k) => dg(k, 0),
            Output::ReactivePower(k) => dg(k, 1),
            Output::TerminalVoltage(k) => dg(k, 2),
            Output::FilterCurrent(k) => dg(k, 3),
        }
    }

    /// Every output of a string of `n` DGs, in the order of `y`.
    pub fn all(n: usize) -> Vec<Output> {
        let mut v = vec![
            Output::CurrentRms,
            Output::Current,
            Output::PccVoltageRms,
            Output::PccVoltage,
            Output::LoadActivePower,
            Output::LoadReactivePower,
        ];
        for k in 0..n {
            v.extend([
                Output::ActivePower(k),
                Output::ReactivePower(k),
                Output::TerminalVoltage(k),
                Output::FilterCurrent(k),
            ]);
        }
        v
    }
}

impl Input {
    /// The FMU's name of the input (`"v_ref_1"`, `"R_load"`, …).
    pub fn name(self) -> String {
        match self {
            Input::VRef(k) => format!("v_ref_{}", k + 1),
            Input::Omega(k) => format!("omega_{}", k + 1),
            Input::RLoad => "R_load".into(),
            Input::LLoad => "L_load".into(),
        }
    }

    /// The unit of the input.
    pub fn unit(self) -> &'static str {
        match self {
            Input::VRef(_) => "V",
            Input::Omega(_) => "rad/s",
            Input::RLoad => "Ohm",
            Input::LLoad => "H",
        }
    }

    /// Its index in `u` for a string of `n` DGs (`k < n`).
    pub fn index(self, n: usize) -> usize {
        match self {
            Input::VRef(k) => k,
            Input::Omega(k) => n + k,
            Input::RLoad => 2 * n,
            Input::LLoad => 2 * n + 1,
        }
    }

    /// Every input of a string of `n` DGs, in the order of `u`.
    pub fn all(n: usize) -> Vec<Input> {
        let mut v: Vec<Input> = (0..n).map(Input::VRef).collect();
        v.extend((0..n).map(Input::Omega));
        v.extend([Input::RLoad, Input::LLoad]);
        v
    }
}

/// What a state is, for a model description.
#[derive(Clone, Debug, PartialEq)]
pub struct StateInfo {
    pub var: StateVar,
    /// `i_f_1`, `v_c_1`, `i_s`, `v_alpha_1`, `i_beta`, `v_pcc_alpha`, …
    pub name: String,
    pub unit: &'static str,
    pub description: String,
    /// The output that equals this state at all times, if any (`i_f_k` of a DG with a
    /// capacitor, `i` for `i_s`): an FMU may declare that output as the state itself.
    pub output: Option<Output>,
}

/// A known of a directional derivative: a state or an input, by index in `x` or `u`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Known {
    State(usize),
    Input(usize),
}

/// An unknown of a directional derivative: a state derivative or an output, by index in
/// `dx/dt` (the states' order) or `y`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Unknown {
    Derivative(usize),
    Output(usize),
}

/// Why the ODE has no value at a point.
#[derive(Clone, Debug, PartialEq)]
pub enum OdeError {
    /// A vector of the wrong length.
    Length {
        what: &'static str,
        len: usize,
        expected: usize,
    },
    /// A state or input that is not a finite number (only `R_load` may be `+∞`).
    NotFinite { what: String, value: f64 },
    /// A load the circuit refuses (negative or NaN resistance, bad inductance).
    Load(CircuitError),
    /// An open load (`R_load = +∞`) while the string carries current: no ODE holds there. The
    /// CS network interrupts the current at once; in Model Exchange that is a jump of `i_s` to
    /// 0 at an event ([`Ode::interrupt`]).
    OpenWithCurrent { i_s_a: f64 },
    /// No series inductance (`L_tot = 0`): the string current is algebraic, not a state.
    NoInductance,
    /// The nominal angular frequency is not positive.
    OmegaNominal(f64),
    /// An index out of range in a directional derivative's knowns or unknowns.
    Index(String),
}

impl std::fmt::Display for OdeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OdeError::Length {
                what,
                len,
                expected,
            } => {
                write!(f, "{what} has {len} entries, {expected} expected")
            }
            OdeError::NotFinite { what, value } => write!(f, "{what} = {value} is not finite"),
            OdeError::Load(e) => write!(f, "{e}"),
            OdeError::OpenWithCurrent { i_s_a } => write!(
                f,
                "R_load = inf (open circuit) while the string current i_s = {i_s_a} A: the \
                 current must first be interrupted (i_s = 0) at an event"
            ),
            OdeError::NoInductance => f.write_str(
                "the string has no series inductance (L_tot = 0): its current is algebraic, \
                 not a continuous state; Model Exchange needs L_load > 0 or line or filter \
                 inductance in series",
            ),
            OdeError::OmegaNominal(w) => {
                write!(f, "nominal angular frequency {w} rad/s must be positive")
            }
            OdeError::Index(what) => f.write_str(what),
        }
    }
}

impl std::error::Error for OdeError {}

impl From<OdeError> for CircuitError {
    fn from(e: OdeError) -> Self {
        CircuitError(e.to_string())
    }
}

/// A dense matrix, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Matrix {
    pub rows: usize,
    pub cols: usize,
    /// `rows·cols` entries, row by row.
    pub data: Vec<f64>,
}

impl Matrix {
    fn zeros(rows: usize, cols: usize) -> Matrix {
        Matrix {
            rows,
            cols,
            data: vec![0.0; rows * cols],
        }
    }

    /// Entry `(i, j)`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.data[i * self.cols + j]
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.cols..(i + 1) * self.cols]
    }
}

/// The four Jacobians at a point: `∂f/∂x` (states × states), `∂f/∂u` (states × inputs),
/// `∂y/∂x` (outputs × states), `∂y/∂u` (outputs × inputs). Units: those of the rows over those
/// of the columns (`∂(di_f/dt)/∂v_c` in A/(V·s), …).
#[derive(Clone, Debug, PartialEq)]
pub struct Jacobians {
    pub dfdx: Matrix,
    pub dfdu: Matrix,
    pub dydx: Matrix,
    pub dydu: Matrix,
}

/// Which derivative and which output depends on which state and input: the knowns each
/// unknown depends on, sorted (states first), for every state derivative (in the states'
/// order) and every output (in the outputs' order).
///
/// It depends on `n` and which DGs have a capacitor only, like the states, and is exact for
/// generic values: with every parameter positive, every listed entry of the Jacobians is
/// nonzero for almost all states and inputs, and every other entry is exactly zero at all of
/// them. A parameter that is exactly zero (`R_d = 0`, a lossless filter, `R_line = 0`, no line
/// inductance) or a special point (the state at rest, the open load, the nominal-frequency
/// fallback) can make a listed entry vanish, never the reverse.
#[derive(Clone, Debug, PartialEq)]
pub struct Sparsity {
    pub derivatives: Vec<Vec<Known>>,
    pub outputs: Vec<Vec<Known>>,
}

impl Sparsity {
    /// Whether `unknown` depends on `known`.
    pub fn contains(&self, unknown: Unknown, known: Known) -> bool {
        let row = match unknown {
            Unknown::Derivative(i) => &self.derivatives[i],
            Unknown::Output(i) => &self.outputs[i],
        };
        row.binary_search(&known).is_ok()
    }
}

/// Seeds and results of [`Ode::directional`], kept by the caller so that a call allocates
/// nothing.
#[derive(Clone, Debug)]
pub struct Workspace {
    sx: Vec<f64>,
    su: Vec<f64>,
    df: Vec<f64>,
    dy: Vec<f64>,
}

/// The string's EMT fidelity as an ODE (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Ode {
    circuit: Circuit,
    omega_nom: f64,
    /// Per DG: the index of its `i_f` (its `v_c` follows) if it has a capacitor.
    cap: Vec<Option<usize>>,
    /// Index of `i_s`; `i_s + 1` is the first meter state (`v_alpha_1`).
    i_s: usize,
    n_states: usize,
}

/// The quantities at a point that several derivatives and outputs share.
struct Point {
    /// The meters' tuning, rad/s, and whether it is the nominal fallback.
    omega: f64,
    nominal: bool,
    load: Load,
    open: bool,
    /// `L_tot` (H), `R_tot` (Ω), `i_s` (A), `di_s/dt` (A/s).
    l_tot: f64,
    r_tot: f64,
    i_s: f64,
    di_s: f64,
}

impl Ode {
    /// The ODE of `circuit` (its sources do not matter: in EMT fidelity `v_ref_k` is the
    /// bridge voltage). `omega_nom_rad_s` stands in for the DGs' mean angular frequency while
    /// that is not positive, as in [`crate::StringModel::new`].
    pub fn new(circuit: Circuit, omega_nom_rad_s: f64) -> Result<Ode, OdeError> {
        if !(omega_nom_rad_s.is_finite() && omega_nom_rad_s > 0.0) {
            return Err(OdeError::OmegaNominal(omega_nom_rad_s));
        }
        let mut cap = Vec::with_capacity(circuit.n());
        let mut j = 0;
        for b in &circuit.branches {
            if b.has_capacitor() {
                cap.push(Some(j));
                j += 2;
            } else {
                cap.push(None);
            }
        }
        let n = circuit.n();
        Ok(Ode {
            circuit,
            omega_nom: omega_nom_rad_s,
            cap,
            i_s: j,
            n_states: j + 1 + 2 * n + 4,
        })
    }

    pub fn circuit(&self) -> &Circuit {
        &self.circuit
    }

    /// The number of DGs.
    pub fn n(&self) -> usize {
        self.circuit.n()
    }

    /// The number of states, `2·n_cap + 1 + 2·n + 4`.
    pub fn n_states(&self) -> usize {
        self.n_states
    }

    /// The number of inputs, `2·n + 2`.
    pub fn n_inputs(&self) -> usize {
        2 * self.n() + 2
    }

    /// The number of outputs, `6 + 4·n`.
    pub fn n_outputs(&self) -> usize {
        GLOBAL_OUTPUTS + DG_OUTPUTS * self.n()
    }

    /// Length of the circuit's part of the state, `p = 2·n_cap + 1` (it comes first).
    pub fn n_circuit_states(&self) -> usize {
        self.i_s + 1
    }

    /// The index of a state in `x`, or `None` (`i_f`, `v_c` of a DG without a capacitor, a DG
    /// index out of range).
    pub fn state_index(&self, s: StateVar) -> Option<usize> {
        let n = self.n();
        let m = self.i_s + 1;
        let ax = |a: Axis| match a {
            Axis::Alpha => 0,
            Axis::Beta => 1,
        };
        match s {
            StateVar::FilterCurrent(k) => self.cap.get(k).copied().flatten(),
            StateVar::CapacitorVoltage(k) => self.cap.get(k).copied().flatten().map(|j| j + 1),
            StateVar::StringCurrent => Some(self.i_s),
            StateVar::TerminalSogi(k, a) => (k < n).then(|| m + 2 * k + ax(a)),
            StateVar::CurrentSogi(a) => Some(m + 2 * n + ax(a)),
            StateVar::PccSogi(a) => Some(m + 2 * n + 2 + ax(a)),
        }
    }

    /// Every state in the order of `x`, with names, units and descriptions.
    pub fn states(&self) -> Vec<StateInfo> {
        let n = self.n();
        let mut v = Vec::with_capacity(self.n_states);
        let info = |var, name: String, unit, description: String, output| StateInfo {
            var,
            name,
            unit,
            description,
            output,
        };
        for k in (0..n).filter(|&k| self.cap[k].is_some()) {
            v.push(info(
                StateVar::FilterCurrent(k),
                format!("i_f_{}", k + 1),
                "A",
                format!("DG {}: inverter-side filter inductor current", k + 1),
                Some(Output::FilterCurrent(k)),
            ));
            v.push(info(
                StateVar::CapacitorVoltage(k),
                format!("v_c_{}", k + 1),
                "V",
                format!("DG {}: filter capacitor voltage", k + 1),
                None,
            ));
        }
        v.push(info(
            StateVar::StringCurrent,
            "i_s".into(),
            "A",
            "string current".into(),
            Some(Output::Current),
        ));
        let axes = [
            (Axis::Alpha, "alpha", ""),
            (Axis::Beta, "beta", ", 90° lagging"),
        ];
        for k in 0..n {
            for (a, s, lag) in axes {
                v.push(info(
                    StateVar::TerminalSogi(k, a),
                    format!("v_{s}_{}", k + 1),
                    "V",
                    format!("DG {}: meter SOGI of the terminal voltage{lag}", k + 1),
                    None,
                ));
            }
        }
        for (a, s, lag) in axes {
            v.push(info(
                StateVar::CurrentSogi(a),
                format!("i_{s}"),
                "A",
                format!("meter SOGI of the string current{lag}"),
                None,
            ));
        }
        for (a, s, lag) in axes {
            v.push(info(
                StateVar::PccSogi(a),
                format!("v_pcc_{s}"),
                "V",
                format!("meter SOGI of the PCC voltage{lag}"),
                None,
            ));
        }
        v
    }

    /// The index of an input in `u`.
    pub fn input_index(&self, i: Input) -> usize {
        i.index(self.n())
    }

    /// The index of an output in `y`.
    pub fn output_index(&self, o: Output) -> usize {
        o.index()
    }

    /// The state at rest (all zero): where the CS network starts.
    pub fn rest(&self) -> Vec<f64> {
        vec![0.0; self.n_states]
    }

    /// `u` from the inputs' values (slices of length n).
    pub fn pack_inputs(
        &self,
        v_ref_v: &[f64],
        omega_rad_s: &[f64],
        load: &Load,
    ) -> Result<Vec<f64>, OdeError> {
        let mut u = Vec::with_capacity(2 * self.n() + 2);
        self.pack_inputs_into(v_ref_v, omega_rad_s, load, &mut u)?;
        Ok(u)
    }

    /// [`pack_inputs`](Self::pack_inputs) into `u` (its allocation reused).
    pub fn pack_inputs_into(
        &self,
        v_ref_v: &[f64],
        omega_rad_s: &[f64],
        load: &Load,
        u: &mut Vec<f64>,
    ) -> Result<(), OdeError> {
        let n = self.n();
        expect_len("v_ref", v_ref_v.len(), n)?;
        expect_len("omega", omega_rad_s.len(), n)?;
        u.clear();
        u.extend_from_slice(v_ref_v);
        u.extend_from_slice(omega_rad_s);
        u.extend([load.r_ohm, load.l_h]);
        Ok(())
    }

    /// The ideal switch of an open load, the jump the CS network makes (`docs/design.md`
    /// §3.3): `i_s := 0`. Call it at the event at which `R_load` becomes `+∞`; the meters and
    /// the filters keep their states.
    pub fn interrupt(&self, x: &mut [f64]) {
        if let Some(i) = x.get_mut(self.i_s) {
            *i = 0.0;
        }
    }

    /// The state of a CS network in EMT fidelity: its circuit and its meters (each DG's voltage
    /// SOGI; the current SOGI of DG 1's meter; the PCC SOGI of the voltage meter).
    pub fn state_of(&self, model: &crate::StringModel) -> Result<Vec<f64>, OdeError> {
        let emt = model.emt().ok_or_else(|| {
            OdeError::Index("the model is in phasor fidelity: it has no EMT state".into())
        })?;
        let n = self.n();
        if model.circuit().n() != n {
            return Err(OdeError::Length {
                what: "the model's DGs",
                len: model.circuit().n(),
                expected: n,
            });
        }
        let s = emt.state();
        let (dg, _, pcc) = model.meters();
        let mut x = self.rest();
        for (k, j) in self.cap.iter().enumerate() {
            if let Some(j) = *j {
                x[j] = s.i_f_a[k];
                x[j + 1] = s.v_c_v[k];
            }
        }
        x[self.i_s] = s.i_s_a;
        let idx = |v| self.state_index(v).expect("in range");
        for (k, m) in dg.iter().enumerate() {
            x[idx(StateVar::TerminalSogi(k, Axis::Alpha))] = m.v_alpha;
            x[idx(StateVar::TerminalSogi(k, Axis::Beta))] = m.v_beta;
        }
        x[idx(StateVar::CurrentSogi(Axis::Alpha))] = dg[0].i_alpha;
        x[idx(StateVar::CurrentSogi(Axis::Beta))] = dg[0].i_beta;
        x[idx(StateVar::PccSogi(Axis::Alpha))] = pcc.v_alpha;
        x[idx(StateVar::PccSogi(Axis::Beta))] = pcc.v_beta;
        Ok(x)
    }

    /// Sets a CS network in EMT fidelity to the state `x` (the inverse of [`Ode::state_of`]:
    /// the shared SOGIs are copied into every meter that has one; a DG without a capacitor
    /// gets `i_f = i_s`, `v_c = 0`).
    pub fn apply_to(&self, x: &[f64], model: &mut crate::StringModel) -> Result<(), OdeError> {
        expect_len("x", x.len(), self.n_states)?;
        let n = self.n();
        let idx = |v| self.state_index(v).expect("in range");
        let i_s = x[self.i_s];
        let mut st = emt::State {
            i_f_a: vec![i_s; n],
            v_c_v: vec![0.0; n],
            i_s_a: i_s,
        };
        for (k, j) in self.cap.iter().enumerate() {
            if let Some(j) = *j {
                st.i_f_a[k] = x[j];
                st.v_c_v[k] = x[j + 1];
            }
        }
        let (ia, ib) = (
            x[idx(StateVar::CurrentSogi(Axis::Alpha))],
            x[idx(StateVar::CurrentSogi(Axis::Beta))],
        );
        let (pa, pb) = (
            x[idx(StateVar::PccSogi(Axis::Alpha))],
            x[idx(StateVar::PccSogi(Axis::Beta))],
        );
        let dg = (0..n)
            .map(|k| FrontEndState {
                v_alpha: x[idx(StateVar::TerminalSogi(k, Axis::Alpha))],
                v_beta: x[idx(StateVar::TerminalSogi(k, Axis::Beta))],
                i_alpha: ia,
                i_beta: ib,
            })
            .collect();
        let load = FrontEndState {
            v_alpha: pa,
            v_beta: pb,
            i_alpha: ia,
            i_beta: ib,
        };
        let pcc = FrontEndState {
            v_alpha: pa,
            v_beta: pb,
            i_alpha: pa,
            i_beta: pb,
        };
        let emt = model.emt_mut().ok_or_else(|| {
            OdeError::Index("the model is in phasor fidelity: it has no EMT state".into())
        })?;
        emt.set_state(st).map_err(OdeError::Load)?;
        model.set_meters(dg, load, pcc).map_err(OdeError::Load)
    }

    /// Checks `x` and `u` and evaluates what the derivatives and outputs share.
    fn point(&self, x: &[f64], u: &[f64]) -> Result<Point, OdeError> {
        let n = self.n();
        expect_len("x", x.len(), self.n_states)?;
        expect_len("u", u.len(), 2 * n + 2)?;
        if let Some(j) = x.iter().position(|v| !v.is_finite()) {
            return Err(OdeError::NotFinite {
                what: self.states()[j].name.clone(),
                value: x[j],
            });
        }
        if let Some(j) = u[..2 * n].iter().position(|v| !v.is_finite()) {
            return Err(OdeError::NotFinite {
                what: Input::all(n)[j].name(),
                value: u[j],
            });
        }
        let load = Load {
            r_ohm: u[2 * n],
            l_h: u[2 * n + 1],
        };
        check_load(&load).map_err(OdeError::Load)?;
        let (omega, nominal) = network_omega(&u[n..2 * n], self.omega_nom);
        let open = load.is_open();
        let (l_tot, r_tot) = series_totals(&self.circuit.branches, &load);
        let i_s = x[self.i_s];
        let di_s = if open {
            if i_s != 0.0 {
                return Err(OdeError::OpenWithCurrent { i_s_a: i_s });
            }
            0.0
        } else if l_tot > 0.0 {
            self.driving_voltage(r_tot, x, u, i_s) / l_tot
        } else {
            return Err(OdeError::NoInductance);
        };
        Ok(Point {
            omega,
            nominal,
            load,
            open,
            l_tot,
            r_tot,
            i_s,
            di_s,
        })
    }

    /// `g = Σ v_o − R_tot i_s` (V) of the circuit's states in `x`, the sources in `u[..n]` and
    /// the string current `i_s`: linear, so it serves the seeds too.
    fn driving_voltage(&self, r_tot: f64, x: &[f64], u: &[f64], i_s: f64) -> f64 {
        let terms = self
            .circuit
            .branches
            .iter()
            .zip(&self.cap)
            .enumerate()
            .map(|(k, (b, j))| match *j {
                Some(j) => emt::terminal_voltage(b.r_d_ohm, x[j], x[j + 1], i_s),
                None => u[k],
            });
        emt::driving_voltage(r_tot, i_s, terms)
    }

    /// DG k's terminal voltage (V) from the circuit's states in `x`, its source `u_k`, `i_s`
    /// and `di_s/dt`: linear in all of them, so it serves the seeds too.
    fn terminal_voltage(&self, k: usize, x: &[f64], u_k: f64, i_s: f64, di_s: f64) -> f64 {
        let b = &self.circuit.branches[k];
        match self.cap[k] {
            Some(j) => emt::terminal_voltage(b.r_d_ohm, x[j], x[j + 1], i_s),
            None => bare_terminal_voltage(b, u_k, i_s, di_s),
        }
    }

    /// The PCC voltage (V) at a point.
    fn pcc_voltage(&self, p: &Point, x: &[f64], u: &[f64]) -> f64 {
        if p.open {
            // No current, so no drop on the lines: the PCC sees the sum (as the CS network).
            (0..self.n())
                .map(|k| self.terminal_voltage(k, x, u[k], p.i_s, p.di_s))
                .sum()
        } else {
            pcc_voltage(&p.load, p.i_s, p.di_s)
        }
    }

    /// A SOGI's two states at index `j`.
    fn sogi(x: &[f64], j: usize) -> (f64, f64) {
        (x[j], x[j + 1])
    }

    /// `dx/dt = f(x, u)` into `dxdt` (the states' order and units per second).
    pub fn derivatives(&self, x: &[f64], u: &[f64], dxdt: &mut [f64]) -> Result<(), OdeError> {
        let p = self.point(x, u)?;
        expect_len("dx/dt", dxdt.len(), self.n_states)?;
        let n = self.n();
        for (k, (b, j)) in self.circuit.branches.iter().zip(&self.cap).enumerate() {
            if let Some(j) = *j {
                let (di_f, dv_c) = filter_rates(b, u[k], x[j], x[j + 1], p.i_s);
                dxdt[j] = di_f;
                dxdt[j + 1] = dv_c;
            }
        }
        dxdt[self.i_s] = p.di_s;
        let m = self.i_s + 1;
        for k in 0..n {
            let v = self.terminal_voltage(k, x, u[k], p.i_s, p.di_s);
            let (a, b) = Self::sogi(x, m + 2 * k);
            (dxdt[m + 2 * k], dxdt[m + 2 * k + 1]) = sogi_rates(a, b, v, p.omega);
        }
        let ji = m + 2 * n;
        let (a, b) = Self::sogi(x, ji);
        (dxdt[ji], dxdt[ji + 1]) = sogi_rates(a, b, p.i_s, p.omega);
        let jp = ji + 2;
        let v_pcc = self.pcc_voltage(&p, x, u);
        let (a, b) = Self::sogi(x, jp);
        (dxdt[jp], dxdt[jp + 1]) = sogi_rates(a, b, v_pcc, p.omega);
        Ok(())
    }

    /// A meter's reading from a voltage SOGI at `jv` and a current SOGI at `ji` of `x`.
    fn meter(x: &[f64], jv: usize, ji: usize) -> controller::Measurement<f64> {
        FrontEndState {
            v_alpha: x[jv],
            v_beta: x[jv + 1],
            i_alpha: x[ji],
            i_beta: x[ji + 1],
        }
        .measurement()
    }

    /// The outputs at a point, each handed to `sink`.
    fn each_output(
        &self,
        x: &[f64],
        u: &[f64],
        mut sink: impl FnMut(Output, f64),
    ) -> Result<(), OdeError> {
        let p = self.point(x, u)?;
        let n = self.n();
        let m = self.i_s + 1;
        let (ji, jp) = (m + 2 * n, m + 2 * n + 2);
        let load = Self::meter(x, jp, ji);
        sink(Output::CurrentRms, Self::meter(x, ji, ji).i_rms_a);
        sink(Output::Current, p.i_s);
        sink(Output::PccVoltageRms, Self::meter(x, jp, jp).i_rms_a);
        sink(Output::PccVoltage, self.pcc_voltage(&p, x, u));
        sink(Output::LoadActivePower, load.p_w);
        sink(Output::LoadReactivePower, load.q_var);
        for (k, (&u_k, cap)) in u[..n].iter().zip(&self.cap).enumerate() {
            let dg = Self::meter(x, m + 2 * k, ji);
            sink(Output::ActivePower(k), dg.p_w);
            sink(Output::ReactivePower(k), dg.q_var);
            let v = self.terminal_voltage(k, x, u_k, p.i_s, p.di_s);
            sink(Output::TerminalVoltage(k), v);
            sink(Output::FilterCurrent(k), cap.map_or(p.i_s, |j| x[j]));
        }
        Ok(())
    }

    /// `y = h(x, u)` into `y` (the outputs' order).
    pub fn outputs(&self, x: &[f64], u: &[f64], y: &mut [f64]) -> Result<(), OdeError> {
        expect_len("y", y.len(), self.n_outputs())?;
        self.each_output(x, u, |o, v| y[o.index()] = v)
    }

    /// The outputs as the CS network gives them (so an FMU maps them to its variables as in
    /// Co-Simulation); `out`'s vectors are resized to n.
    pub fn net_outputs(&self, x: &[f64], u: &[f64], out: &mut NetOutputs) -> Result<(), OdeError> {
        let n = self.n();
        for v in [
            &mut out.p_w,
            &mut out.q_var,
            &mut out.v_out_inst_v,
            &mut out.i_f_inst_a,
        ] {
            v.resize(n, 0.0);
        }
        self.each_output(x, u, |o, v| match o {
            Output::CurrentRms => out.i_rms_a = v,
            Output::Current => out.i_inst_a = v,
            Output::PccVoltageRms => out.v_pcc_rms_v = v,
            Output::PccVoltage => out.v_pcc_inst_v = v,
            Output::LoadActivePower => out.p_load_w = v,
            Output::LoadReactivePower => out.q_load_var = v,
            Output::ActivePower(k) => out.p_w[k] = v,
            Output::ReactivePower(k) => out.q_var[k] = v,
            Output::TerminalVoltage(k) => out.v_out_inst_v[k] = v,
            Output::FilterCurrent(k) => out.i_f_inst_a[k] = v,
        })
    }

    /// The directional derivatives at `(x, u)` along the seed `(sx, su)`:
    /// `df = ∂f/∂x·sx + ∂f/∂u·su` and `dy = ∂y/∂x·sx + ∂y/∂u·su`, exact (to rounding), in
    /// about the work of one evaluation. With an open load, the derivative along `i_s`,
    /// `R_load` and `L_load` is zero (the ODE on `i_s ≡ 0`); at `I = 0` (`V_pcc = 0`) the RMS
    /// outputs' derivative, which does not exist there, is taken as 0; with the
    /// nominal-frequency fallback, the `omega_k` have none.
    pub fn tangent(
        &self,
        x: &[f64],
        u: &[f64],
        sx: &[f64],
        su: &[f64],
        df: &mut [f64],
        dy: &mut [f64],
    ) -> Result<(), OdeError> {
        let p = self.point(x, u)?;
        let n = self.n();
        expect_len("state seed", sx.len(), self.n_states)?;
        expect_len("input seed", su.len(), 2 * n + 2)?;
        expect_len("df", df.len(), self.n_states)?;
        expect_len("dy", dy.len(), self.n_outputs())?;
        // d(mean ω) = mean(dω); none at the fallback.
        let d_omega = if p.nominal {
            0.0
        } else {
            su[n..2 * n].iter().sum::<f64>() / n as f64
        };
        let (d_is, d_r, d_l) = if p.open {
            (0.0, 0.0, 0.0)
        } else {
            (sx[self.i_s], su[2 * n], su[2 * n + 1])
        };
        // L_tot di_s/dt = g(x, u; R_tot): dg = g(seed) − dR·i_s, d(di_s/dt) = (dg − dL·di_s/dt)/L_tot.
        let d_di_s = if p.open {
            0.0
        } else {
            let dg = self.driving_voltage(p.r_tot, sx, su, d_is) - d_r * p.i_s;
            (dg - d_l * p.di_s) / p.l_tot
        };
        // The circuit: linear in (x, v_ref), so its rates' tangent is the rates of the seed.
        for (k, (b, j)) in self.circuit.branches.iter().zip(&self.cap).enumerate() {
            if let Some(j) = *j {
                (df[j], df[j + 1]) = filter_rates(b, su[k], sx[j], sx[j + 1], d_is);
            }
        }
        df[self.i_s] = d_di_s;
        // A SOGI's rates are linear in its states and input at fixed ω, and linear in ω.
        let sogi = |df: &mut [f64], j: usize, w: f64, dw: f64| {
            let (a, b) = Self::sogi(x, j);
            let (sa, sb) = Self::sogi(sx, j);
            let (ra, rb) = sogi_rates(sa, sb, dw, p.omega);
            let (qa, qb) = sogi_rates(a, b, w, d_omega);
            df[j] = ra + qa;
            df[j + 1] = rb + qb;
        };
        let m = self.i_s + 1;
        let (ji, jp) = (m + 2 * n, m + 2 * n + 2);
        let mut d_vpcc_open = 0.0;
        for k in 0..n {
            let v = self.terminal_voltage(k, x, u[k], p.i_s, p.di_s);
            let dv = self.terminal_voltage(k, sx, su[k], d_is, d_di_s);
            sogi(df, m + 2 * k, v, dv);
            d_vpcc_open += dv;
            let dg = bilinear_meter(x, sx, m + 2 * k, ji);
            dy[Output::ActivePower(k).index()] = dg.p_w;
            dy[Output::ReactivePower(k).index()] = dg.q_var;
            dy[Output::TerminalVoltage(k).index()] = dv;
            dy[Output::FilterCurrent(k).index()] = self.cap[k].map_or(d_is, |j| sx[j]);
        }
        sogi(df, ji, p.i_s, d_is);
        let v_pcc = self.pcc_voltage(&p, x, u);
        let d_vpcc = if p.open {
            d_vpcc_open
        } else {
            pcc_voltage(&p.load, d_is, d_di_s) + d_r * p.i_s + d_l * p.di_s
        };
        sogi(df, jp, v_pcc, d_vpcc);
        let load = bilinear_meter(x, sx, jp, ji);
        dy[Output::CurrentRms.index()] = rms_tangent(x, sx, ji);
        dy[Output::Current.index()] = d_is;
        dy[Output::PccVoltageRms.index()] = rms_tangent(x, sx, jp);
        dy[Output::PccVoltage.index()] = d_vpcc;
        dy[Output::LoadActivePower.index()] = load.p_w;
        dy[Output::LoadReactivePower.index()] = load.q_var;
        Ok(())
    }

    /// Scratch for [`Ode::directional`].
    pub fn workspace(&self) -> Workspace {
        Workspace {
            sx: vec![0.0; self.n_states],
            su: vec![0.0; self.n_inputs()],
            df: vec![0.0; self.n_states],
            dy: vec![0.0; self.n_outputs()],
        }
    }

    /// The directional derivative in the form of `fmi2GetDirectionalDerivative`: the
    /// derivatives of `unknowns` (state derivatives, outputs) along the seed `seed[i]` on
    /// `knowns[i]` (states, inputs; a known listed twice adds its seeds), into `out` (one per
    /// unknown). One [`Ode::tangent`], whatever the number of unknowns.
    #[allow(clippy::too_many_arguments)]
    pub fn directional(
        &self,
        ws: &mut Workspace,
        x: &[f64],
        u: &[f64],
        knowns: &[Known],
        seed: &[f64],
        unknowns: &[Unknown],
        out: &mut [f64],
    ) -> Result<(), OdeError> {
        expect_len("seed", seed.len(), knowns.len())?;
        expect_len("out", out.len(), unknowns.len())?;
        if ws.sx.len() != self.n_states || ws.su.len() != self.n_inputs() {
            *ws = self.workspace();
        }
        ws.sx.fill(0.0);
        ws.su.fill(0.0);
        for (k, s) in knowns.iter().zip(seed) {
            let slot = match *k {
                Known::State(j) => ws.sx.get_mut(j),
                Known::Input(j) => ws.su.get_mut(j),
            };
            *slot.ok_or_else(|| OdeError::Index(format!("no known {k:?}")))? += s;
        }
        self.tangent(x, u, &ws.sx, &ws.su, &mut ws.df, &mut ws.dy)?;
        for (o, k) in out.iter_mut().zip(unknowns) {
            *o = *match *k {
                Unknown::Derivative(j) => ws.df.get(j),
                Unknown::Output(j) => ws.dy.get(j),
            }
            .ok_or_else(|| OdeError::Index(format!("no unknown {k:?}")))?;
        }
        Ok(())
    }

    /// The four Jacobians at `(x, u)`, column by column from unit seeds
    /// (`n_states + n_inputs` tangents, O(n²) in all).
    pub fn jacobians(&self, x: &[f64], u: &[f64]) -> Result<Jacobians, OdeError> {
        let (ns, ni, no) = (self.n_states, self.n_inputs(), self.n_outputs());
        let mut j = Jacobians {
            dfdx: Matrix::zeros(ns, ns),
            dfdu: Matrix::zeros(ns, ni),
            dydx: Matrix::zeros(no, ns),
            dydu: Matrix::zeros(no, ni),
        };
        let mut sx = vec![0.0; ns];
        let mut su = vec![0.0; ni];
        let mut df = vec![0.0; ns];
        let mut dy = vec![0.0; no];
        let scatter = |m: &mut Matrix, col: usize, v: &[f64]| {
            for (i, vi) in v.iter().enumerate() {
                m.data[i * m.cols + col] = *vi;
            }
        };
        for c in 0..ns {
            sx[c] = 1.0;
            self.tangent(x, u, &sx, &su, &mut df, &mut dy)?;
            sx[c] = 0.0;
            scatter(&mut j.dfdx, c, &df);
            scatter(&mut j.dydx, c, &dy);
        }
        for c in 0..ni {
            su[c] = 1.0;
            self.tangent(x, u, &sx, &su, &mut df, &mut dy)?;
            su[c] = 0.0;
            scatter(&mut j.dfdu, c, &df);
            scatter(&mut j.dydu, c, &dy);
        }
        Ok(j)
    }

    /// The dependencies of every derivative and output (see [`Sparsity`]): from `n` and which
    /// DGs have a capacitor only.
    pub fn sparsity(&self) -> Sparsity {
        let n = self.n();
        let inp = |i: Input| Known::Input(i.index(n));
        let omegas: Vec<Known> = (0..n).map(|k| inp(Input::Omega(k))).collect();
        let is = Known::State(self.i_s);
        // di_s/dt = g/L_tot: every circuit state, the sources of the DGs without a capacitor,
        // R_load (through R_tot i_s) and L_load (through L_tot).
        let mut d_is: Vec<Known> = (0..=self.i_s).map(Known::State).collect();
        d_is.extend(
            (0..n)
                .filter(|&k| self.cap[k].is_none())
                .map(|k| inp(Input::VRef(k))),
        );
        d_is.extend([inp(Input::RLoad), inp(Input::LLoad)]);
        let v_o = |k: usize| -> Vec<Known> {
            match self.cap[k] {
                Some(j) => vec![Known::State(j), Known::State(j + 1), is],
                // u − R_f i_s − L_f di_s/dt.
                None => {
                    let mut v = d_is.clone();
                    v.push(inp(Input::VRef(k)));
                    v
                }
            }
        };
        // R i_s + L di_s/dt.
        let v_pcc = d_is.clone();
        let sogi = |j: usize, input: &[Known]| -> [Vec<Known>; 2] {
            let mut a = vec![Known::State(j), Known::State(j + 1)];
            a.extend_from_slice(input);
            a.extend_from_slice(&omegas);
            let mut b = vec![Known::State(j)];
            b.extend_from_slice(&omegas);
            [a, b]
        };
        let mut der = vec![Vec::new(); self.n_states];
        for (k, j) in self.cap.iter().enumerate() {
            if let Some(j) = *j {
                der[j] = vec![
                    Known::State(j),
                    Known::State(j + 1),
                    is,
                    inp(Input::VRef(k)),
                ];
                der[j + 1] = vec![Known::State(j), is];
            }
        }
        der[self.i_s] = d_is.clone();
        let m = self.i_s + 1;
        let (ji, jp) = (m + 2 * n, m + 2 * n + 2);
        for k in 0..n {
            let [a, b] = sogi(m + 2 * k, &v_o(k));
            der[m + 2 * k] = a;
            der[m + 2 * k + 1] = b;
        }
        let [a, b] = sogi(ji, &[is]);
        der[ji] = a;
        der[ji + 1] = b;
        let [a, b] = sogi(jp, &v_pcc);
        der[jp] = a;
        der[jp + 1] = b;

        let pair = |j: usize| vec![Known::State(j), Known::State(j + 1)];
        let two = |j1: usize, j2: usize| {
            let mut v = pair(j1);
            v.extend(pair(j2));
            v
        };
        let mut out = vec![Vec::new(); self.n_outputs()];
        out[Output::CurrentRms.index()] = pair(ji);
        out[Output::Current.index()] = vec![is];
        out[Output::PccVoltageRms.index()] = pair(jp);
        out[Output::PccVoltage.index()] = v_pcc.clone();
        out[Output::LoadActivePower.index()] = two(jp, ji);
        out[Output::LoadReactivePower.index()] = two(jp, ji);
        for k in 0..n {
            out[Output::ActivePower(k).index()] = two(m + 2 * k, ji);
            out[Output::ReactivePower(k).index()] = two(m + 2 * k, ji);
            out[Output::TerminalVoltage(k).index()] = v_o(k);
            out[Output::FilterCurrent(k).index()] = vec![self.cap[k].map_or(is, Known::State)];
        }
        for row in der.iter_mut().chain(out.iter_mut()) {
            row.sort_unstable();
            row.dedup();
        }
        Sparsity {
            derivatives: der,
            outputs: out,
        }
    }
}

/// The tangent of a meter's `(P, Q)` (bilinear in the voltage SOGI at `jv` and the current
/// SOGI at `ji`) along the seed `sx`: `P(sv, i) + P(v, si)`, the same for `Q`.
fn bilinear_meter(x: &[f64], sx: &[f64], jv: usize, ji: usize) -> controller::Measurement<f64> {
    let mixed = |a: &[f64], b: &[f64]| {
        FrontEndState {
            v_alpha: a[jv],
            v_beta: a[jv + 1],
            i_alpha: b[ji],
            i_beta: b[ji + 1],
        }
        .measurement()
    };
    let (m1, m2) = (mixed(sx, x), mixed(x, sx));
    controller::Measurement {
        i_rms_a: 0.0,
        p_w: m1.p_w + m2.p_w,
        q_var: m1.q_var + m2.q_var,
    }
}

/// The tangent of a SOGI's RMS value `X = √((x_α² + x_β²)/2)` along `sx`:
/// `(x_α s_α + x_β s_β)/(2X)`, taken as 0 at `X = 0`.
fn rms_tangent(x: &[f64], sx: &[f64], j: usize) -> f64 {
    let own = FrontEndState {
        v_alpha: x[j],
        v_beta: x[j + 1],
        i_alpha: x[j],
        i_beta: x[j + 1],
    }
    .measurement();
    if own.i_rms_a > 0.0 {
        let cross = FrontEndState {
            v_alpha: x[j],
            v_beta: x[j + 1],
            i_alpha: sx[j],
            i_beta: sx[j + 1],
        }
        .measurement();
        cross.p_w / own.i_rms_a
    } else {
        0.0
    }
}

fn expect_len(what: &'static str, len: usize, expected: usize) -> Result<(), OdeError> {
    if len == expected {
        Ok(())
    } else {
        Err(OdeError::Length {
            what,
            len,
            expected,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Branch, Fidelity, NetInputs, StringModel};
    use std::f64::consts::TAU;

    const W: f64 = TAU * 50.0;

    /// Table 1's filter on DGs 1 and 3, none on DG 2.
    fn circuit() -> Circuit {
        Circuit::new(
            [1.5e-3, 1.6e-3, 1.2e-3]
                .iter()
                .enumerate()
                .map(|(k, &l)| Branch {
                    l_f_h: 1.5e-3,
                    r_f_ohm: 0.4,
                    c_f_f: if k == 1 { 0.0 } else { 20e-6 },
                    r_d_ohm: if k == 1 { 0.0 } else { 3.3 },
                    l_line_h: l,
                    r_line_ohm: 0.05,
                })
                .collect(),
        )
        .unwrap()
    }

    fn inputs(ode: &Ode, load: Load) -> Vec<f64> {
        ode.pack_inputs(&[40.0, -25.0, 60.0], &[W; 3], &load)
            .unwrap()
    }

    fn some_state(ode: &Ode) -> Vec<f64> {
        (0..ode.n_states())
            .map(|j| ((j * 7919) % 23) as f64 - 11.0)
            .collect()
    }

    #[test]
    fn the_states_follow_the_documented_order() {
        let ode = Ode::new(circuit(), W).unwrap();
        // 2 DGs with C_f: 2·2 + 1 + 2·3 + 4.
        assert_eq!(ode.n_states(), 15);
        assert_eq!(ode.n_circuit_states(), 5);
        assert_eq!((ode.n_inputs(), ode.n_outputs()), (8, 18));
        let names: Vec<String> = ode.states().into_iter().map(|s| s.name).collect();
        assert_eq!(
            names,
            [
                "i_f_1",
                "v_c_1",
                "i_f_3",
                "v_c_3",
                "i_s",
                "v_alpha_1",
                "v_beta_1",
                "v_alpha_2",
                "v_beta_2",
                "v_alpha_3",
                "v_beta_3",
                "i_alpha",
                "i_beta",
                "v_pcc_alpha",
                "v_pcc_beta"
            ]
        );
        for (j, s) in ode.states().iter().enumerate() {
            assert_eq!(ode.state_index(s.var), Some(j));
        }
        assert_eq!(ode.state_index(StateVar::FilterCurrent(1)), None);
        assert_eq!(
            ode.state_index(StateVar::TerminalSogi(3, Axis::Alpha)),
            None
        );
        for (j, o) in Output::all(3).into_iter().enumerate() {
            assert_eq!(o.index(), j);
        }
        for (j, i) in Input::all(3).into_iter().enumerate() {
            assert_eq!(ode.input_index(i), j);
        }
        assert_eq!(Output::FilterCurrent(2).name(), "i_f_3");
        assert_eq!(Input::Omega(0).name(), "omega_1");
    }

    #[test]
    fn at_rest_with_no_sources_nothing_moves() {
        let ode = Ode::new(circuit(), W).unwrap();
        let x = ode.rest();
        let u = ode
            .pack_inputs(
                &[0.0; 3],
                &[W; 3],
                &Load::from_power(683.0, 185.0, 110.0, W),
            )
            .unwrap();
        let mut f = vec![1.0; ode.n_states()];
        let mut y = vec![1.0; ode.n_outputs()];
        ode.derivatives(&x, &u, &mut f).unwrap();
        ode.outputs(&x, &u, &mut y).unwrap();
        assert!(f.iter().chain(&y).all(|v| *v == 0.0));
    }

    #[test]
    fn outputs_and_net_outputs_agree() {
        let ode = Ode::new(circuit(), W).unwrap();
        let (x, u) = (
            some_state(&ode),
            inputs(
                &ode,
                Load {
                    r_ohm: 12.0,
                    l_h: 5e-3,
                },
            ),
        );
        let mut y = vec![0.0; ode.n_outputs()];
        ode.outputs(&x, &u, &mut y).unwrap();
        let mut o = NetOutputs::default();
        ode.net_outputs(&x, &u, &mut o).unwrap();
        assert_eq!(
            y[0..6],
            [
                o.i_rms_a,
                o.i_inst_a,
                o.v_pcc_rms_v,
                o.v_pcc_inst_v,
                o.p_load_w,
                o.q_load_var
            ]
        );
        for k in 0..3 {
            assert_eq!(y[Output::ActivePower(k).index()], o.p_w[k]);
            assert_eq!(y[Output::ReactivePower(k).index()], o.q_var[k]);
            assert_eq!(y[Output::TerminalVoltage(k).index()], o.v_out_inst_v[k]);
            assert_eq!(y[Output::FilterCurrent(k).index()], o.i_f_inst_a[k]);
        }
        // i_f of the DG without a capacitor is the string current.
        assert_eq!(
            o.i_f_inst_a[1],
            x[ode.state_index(StateVar::StringCurrent).unwrap()]
        );
        assert!(o.first_non_finite().is_none());
    }

    /// The open load: refused while current flows, an ODE once it is interrupted, with the CS
    /// network's open-circuit physics (no current, the PCC sees the sum).
    #[test]
    fn the_open_load_needs_the_current_interrupted() {
        let ode = Ode::new(circuit(), W).unwrap();
        let mut x = some_state(&ode);
        let u = inputs(&ode, Load::OPEN);
        let mut f = vec![0.0; ode.n_states()];
        let e = ode.derivatives(&x, &u, &mut f).unwrap_err();
        assert!(matches!(e, OdeError::OpenWithCurrent { .. }), "{e}");
        assert!(e.to_string().contains("event"));
        ode.interrupt(&mut x);
        ode.derivatives(&x, &u, &mut f).unwrap();
        let i_s = ode.state_index(StateVar::StringCurrent).unwrap();
        assert_eq!(f[i_s], 0.0);
        let mut o = NetOutputs::default();
        ode.net_outputs(&x, &u, &mut o).unwrap();
        assert_eq!(o.i_inst_a, 0.0);
        assert_eq!(o.v_pcc_inst_v, o.v_out_inst_v.iter().sum::<f64>());
        // The DG without a capacitor shows its source.
        assert_eq!(o.v_out_inst_v[1], u[1]);
    }

    #[test]
    fn bad_points_are_errors_not_panics() {
        let ode = Ode::new(circuit(), W).unwrap();
        let x = some_state(&ode);
        let u = inputs(
            &ode,
            Load {
                r_ohm: 12.0,
                l_h: 5e-3,
            },
        );
        let mut f = vec![0.0; ode.n_states()];
        let mut y = vec![0.0; ode.n_outputs()];
        assert!(matches!(
            ode.derivatives(&x[1..], &u, &mut f),
            Err(OdeError::Length { .. })
        ));
        assert!(matches!(
            ode.outputs(&x, &u, &mut y[1..]),
            Err(OdeError::Length { .. })
        ));
        let mut bad = x.clone();
        bad[3] = f64::NAN;
        let e = ode.derivatives(&bad, &u, &mut f).unwrap_err();
        assert_eq!(e.to_string(), "v_c_3 = NaN is not finite");
        let mut bad = u.clone();
        bad[4] = f64::INFINITY;
        let e = ode.derivatives(&x, &bad, &mut f).unwrap_err();
        assert_eq!(e.to_string(), "omega_2 = inf is not finite");
        for (r, l) in [
            (-1.0, 0.0),
            (f64::NAN, 0.0),
            (1.0, -1e-3),
            (1.0, f64::INFINITY),
        ] {
            let mut bad = u.clone();
            bad[6] = r;
            bad[7] = l;
            assert!(matches!(
                ode.derivatives(&x, &bad, &mut f),
                Err(OdeError::Load(_))
            ));
        }
        assert!(matches!(
            Ode::new(circuit(), 0.0),
            Err(OdeError::OmegaNominal(_))
        ));
        let mut ws = ode.workspace();
        let mut out = [0.0];
        assert!(matches!(
            ode.directional(
                &mut ws,
                &x,
                &u,
                &[Known::State(99)],
                &[1.0],
                &[Unknown::Output(0)],
                &mut out
            ),
            Err(OdeError::Index(_))
        ));
        assert!(matches!(
            ode.directional(
                &mut ws,
                &x,
                &u,
                &[Known::State(0)],
                &[1.0],
                &[Unknown::Output(99)],
                &mut out
            ),
            Err(OdeError::Index(_))
        ));
    }

    /// Lines without inductance, every DG with a capacitor, no load inductance: the current is
    /// algebraic, which Model Exchange refuses (the CS network solves it).
    #[test]
    fn no_series_inductance_is_an_error() {
        let c = Circuit::new(vec![
            Branch {
                l_f_h: 1.5e-3,
                r_f_ohm: 0.4,
                c_f_f: 20e-6,
                r_d_ohm: 3.3,
                l_line_h: 0.0,
                r_line_ohm: 0.1,
            };
            2
        ])
        .unwrap();
        let ode = Ode::new(c, W).unwrap();
        let x = ode.rest();
        let mut f = vec![0.0; ode.n_states()];
        let resistive = ode
            .pack_inputs(
                &[1.0; 2],
                &[W; 2],
                &Load {
                    r_ohm: 10.0,
                    l_h: 0.0,
                },
            )
            .unwrap();
        assert_eq!(
            ode.derivatives(&x, &resistive, &mut f),
            Err(OdeError::NoInductance)
        );
        let inductive = ode
            .pack_inputs(
                &[1.0; 2],
                &[W; 2],
                &Load {
                    r_ohm: 10.0,
                    l_h: 1e-3,
                },
            )
            .unwrap();
        ode.derivatives(&x, &inductive, &mut f).unwrap();
        // Open, the string current is 0 and needs no inductance.
        let open = ode.pack_inputs(&[1.0; 2], &[W; 2], &Load::OPEN).unwrap();
        ode.derivatives(&x, &open, &mut f).unwrap();
    }

    /// The meters' frequency is the DGs' mean, or the nominal one when that is not positive
    /// (then the omega_k have no derivative).
    #[test]
    fn the_meters_follow_the_mean_frequency() {
        let ode = Ode::new(circuit(), W).unwrap();
        let x = some_state(&ode);
        let mut u = inputs(
            &ode,
            Load {
                r_ohm: 12.0,
                l_h: 5e-3,
            },
        );
        let j = ode.state_index(StateVar::CurrentSogi(Axis::Beta)).unwrap();
        let ia = x[ode.state_index(StateVar::CurrentSogi(Axis::Alpha)).unwrap()];
        let mut f = vec![0.0; ode.n_states()];
        u[3..6].copy_from_slice(&[300.0, 310.0, 326.0]);
        ode.derivatives(&x, &u, &mut f).unwrap();
        assert_eq!(f[j], 312.0 * ia);
        let jac = ode.jacobians(&x, &u).unwrap();
        assert_eq!(jac.dfdu.get(j, 3), ia / 3.0);
        u[3..6].copy_from_slice(&[0.0; 3]);
        ode.derivatives(&x, &u, &mut f).unwrap();
        assert_eq!(f[j], W * ia);
        let jac = ode.jacobians(&x, &u).unwrap();
        assert_eq!(jac.dfdu.get(j, 3), 0.0);
    }

    /// The CS network's state maps onto the ODE's and back (the meters' shared SOGIs are
    /// equal in the CS network: one signal, one tuning).
    #[test]
    fn the_cs_state_maps_both_ways() {
        let c = circuit();
        let ode = Ode::new(c.clone(), W).unwrap();
        let mut cs = StringModel::new(c.clone(), Fidelity::Emt, 5e-6, W).unwrap();
        let zero = [0.0; 3];
        for s in 0..300 {
            let t = s as f64 / 12_800.0;
            let v: Vec<f64> = (0..3)
                .map(|k| 50.0 * crate::math::sin(W * t + k as f64))
                .collect();
            cs.step(
                1.0 / 12_800.0,
                &NetInputs {
                    v_rms: &zero,
                    theta_rad: &zero,
                    omega_rad_s: &[W; 3],
                    v_inst: &v,
                    load: Load {
                        r_ohm: 12.0,
                        l_h: 5e-3,
                    },
                },
            )
            .unwrap();
        }
        let (dg, load, _) = cs.meters();
        assert!(dg
            .iter()
            .all(|m| m.i_alpha == load.i_alpha && m.i_beta == load.i_beta));
        let x = ode.state_of(&cs).unwrap();
        let mut back = StringModel::new(c, Fidelity::Emt, 5e-6, W).unwrap();
        ode.apply_to(&x, &mut back).unwrap();
        assert_eq!(back.emt().unwrap().state(), cs.emt().unwrap().state());
        assert_eq!(back.meters(), cs.meters());
        let phasor = StringModel::new(circuit(), Fidelity::Phasor, 5e-6, W).unwrap();
        assert!(ode.state_of(&phasor).is_err());
    }
}
