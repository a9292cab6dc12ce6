//! Time-domain runs in phasor fidelity and the exponential fits that confirm the eigenvalues.
//!
//! Both runs are the one simulation driver ([`sim::drive`]) over the project's own closed loop
//! ([`sim::Loop`]: the laws and the network, in the co-simulation master's order), sampled
//! into a [`Trajectory`] by an observer: [`run_native`] with the core law, [`run_extended`]
//! with each DG's [`ExtendedLaw`] (this module makes it a [`sim::Law`]); with the extension
//! off the latter reproduces the former.

use controller::{Curves, DgState, FrontEndState, Measurement, Output};
use design::Config;
use network::{Fidelity, Load};
use serde::Serialize;
use sim::scenario::{LoadSpec, RunSpec};
use sim::{drive, Law, Loop, Observer, Plant, Scenario};

use crate::analysis::{analyse, AnalysisOptions, Model};
use crate::extended::{wrap_pi, ExtState, ExtendedLaw};
use crate::system::Microgrid;
use crate::{Error, SchemeKind};

/// A recorded run.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Trajectory {
    pub t_s: Vec<f64>,
    /// Per sample, per DG: frequency (Hz), `P_f` (W), measured `P` (W), phase relative to
    /// DG 1 wrapped to `(−π, π]` (rad).
    pub f_hz: Vec<Vec<f64>>,
    pub p_f_w: Vec<Vec<f64>>,
    pub p_w: Vec<Vec<f64>>,
    pub delta_rel_rad: Vec<Vec<f64>>,
}

impl Trajectory {
    fn push(&mut self, t: f64, f: Vec<f64>, p_f: Vec<f64>, p: Vec<f64>, theta_turns: &[f64]) {
        let d0 = theta_turns[0];
        self.t_s.push(t);
        self.f_hz.push(f);
        self.p_f_w.push(p_f);
        self.p_w.push(p);
        self.delta_rel_rad.push(
            theta_turns
                .iter()
                .map(|t| wrap_pi(std::f64::consts::TAU * (t - d0)))
                .collect(),
        );
    }

    /// `max_i f_i − min_i f_i` at every sample, Hz.
    pub fn frequency_spread(&self) -> Vec<f64> {
        self.f_hz
            .iter()
            .map(|f| {
                let (lo, hi) = f
                    .iter()
                    .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
                hi - lo
            })
            .collect()
    }

    /// `wᵀ(x(t) − x_eq)` over the states `[P_f(n), δ(n)]` (δ relative to DG 1): the modal
    /// coordinate of a mode whose left eigenvector restricted to those states is `w`.
    pub fn modal_coordinate(
        &self,
        w_p: &[f64],
        w_delta: &[f64],
        p_eq: &[f64],
        delta_eq: &[f64],
    ) -> Vec<f64> {
        (0..self.t_s.len())
            .map(|k| {
                let a: f64 = (0..w_p.len())
                    .map(|i| (self.p_f_w[k][i] - p_eq[i]) * w_p[i])
                    .sum();
                let b: f64 = (0..w_delta.len())
                    .map(|i| wrap_pi(self.delta_rel_rad[k][i] - delta_eq[i]) * w_delta[i])
                    .sum();
                a + b
            })
            .collect()
    }
}

fn scenario(loads: &[(f64, Load)], t_end_s: f64, dt_s: f64, theta0: &[f64]) -> Scenario {
    Scenario {
        run: RunSpec {
            t_end_s,
            dt_s,
            theta0_turns: Some(theta0.to_vec()),
            record_dt_s: None,
        },
        load: loads
            .iter()
            .map(|(t, l)| LoadSpec {
                t_start_s: *t,
                r_ohm: Some(l.r_ohm),
                l_h: Some(l.l_h),
                p_w: None,
                q_var: None,
            })
            .collect(),
    }
}

fn check_run(
    loads: &[(f64, Load)],
    t_end_s: f64,
    dt_s: f64,
    record_dt_s: f64,
) -> Result<(), Error> {
    if loads.is_empty() || loads[0].0 != 0.0 {
        return Err(Error::Request("the first load must start at 0 s".into()));
    }
    if !(t_end_s > 0.0 && dt_s > 0.0 && dt_s <= t_end_s && record_dt_s >= dt_s) {
        return Err(Error::Request(format!(
            "need 0 < dt_s ({dt_s}) ≤ record_dt_s ({record_dt_s}) and dt_s ≤ t_end_s ({t_end_s})"
        )));
    }
    Ok(())
}

/// The [`Trajectory`] of a native loop (any law), sampled every `every` steps.
struct Sampler {
    every: u64,
    tr: Trajectory,
}

impl<L: Law> Observer<Loop<'_, L>> for Sampler {
    fn wants(&self, k: u64) -> bool {
        k.is_multiple_of(self.every)
    }

    fn observe(&mut self, _: u64, lp: &mut Loop<'_, L>) -> Result<(), String> {
        let n = lp.states().len();
        let th: Vec<f64> = (0..n)
            .map(|i| lp.core_state(i))
            .map(|st| st.theta_turns + st.theta_lo_turns)
            .collect();
        let p_f = (0..n).map(|i| lp.core_state(i).p_f_w).collect();
        let s = lp.snapshot();
        self.tr.push(
            s.t_s,
            s.out.iter().map(|o| o.f_hz).collect(),
            p_f,
            s.p_w.clone(),
            &th,
        );
        Ok(())
    }
}

/// Drives `lp` over `t_end_s` and samples it every `record_dt_s`.
fn sample<L: Law>(
    lp: &mut Loop<'_, L>,
    t_end_s: f64,
    dt_s: f64,
    record_dt_s: f64,
) -> Result<Trajectory, Error> {
    let mut sampler = Sampler {
        every: ((record_dt_s / dt_s).round() as u64).max(1),
        tr: Trajectory::default(),
    };
    let steps = (t_end_s / dt_s).round() as u64;
    drive(lp, steps, &mut [&mut sampler]).map_err(Error::Simulation)?;
    Ok(sampler.tr)
}

/// Runs the native closed loop ([`sim::Loop`], phasor fidelity) from start-up with the phases
/// `theta0_turns`, loads `(t_start, load)`, recording every `record_dt_s`.
pub fn run_native(
    cfg: &Config,
    scheme: SchemeKind,
    loads: &[(f64, Load)],
    theta0_turns: &[f64],
    t_end_s: f64,
    dt_s: f64,
    record_dt_s: f64,
) -> Result<Trajectory, Error> {
    check_run(loads, t_end_s, dt_s, record_dt_s)?;
    let plant = Plant::new(cfg.clone()).map_err(Error::Config)?;
    let sc = scenario(loads, t_end_s, dt_s, theta0_turns);
    sc.validate()?;
    let flat = plant.table.flat::<f64>();
    let mut lp =
        Loop::new(&plant, &sc, &flat, scheme, Fidelity::Phasor).map_err(Error::Simulation)?;
    sample(&mut lp, t_end_s, dt_s, record_dt_s)
}

/// The closed loop of [`run_native`] with the laws of `sys` (transient terms included): the
/// same [`sim::Loop`], each DG running its [`ExtendedLaw`].
pub fn run_extended(
    sys: &Microgrid,
    loads: &[(f64, Load)],
    theta0_turns: &[f64],
    t_end_s: f64,
    dt_s: f64,
    record_dt_s: f64,
) -> Result<Trajectory, Error> {
    check_run(loads, t_end_s, dt_s, record_dt_s)?;
    let n = sys.n();
    if theta0_turns.len() != n {
        return Err(Error::Request(format!(
            "{} initial phases for {n} DGs",
            theta0_turns.len()
        )));
    }
    let sc = scenario(loads, t_end_s, dt_s, theta0_turns);
    sc.validate()?;
    let laws: Vec<ExtendedLaw> = sys
        .laws()
        .iter()
        .map(|l| {
            let law = controller::DgLaw::new(*l.law.params(), dt_s)
                .map_err(|e| Error::Config(format!("{e:?}")))?;
            ExtendedLaw::new(law, l.ext)
        })
        .collect::<Result<_, _>>()?;
    let mut lp = Loop::with_laws(sys.plant(), &sc, sys.curves(), laws, Fidelity::Phasor)
        .map_err(Error::Simulation)?;
    sample(&mut lp, t_end_s, dt_s, record_dt_s)
}

/// The extended law in the native loop. In EMT fidelity the front end is tuned to the
/// frequency of the present output (the core law's own choice when the washout is off).
impl Law for ExtendedLaw {
    type State = ExtState;

    fn initial_state(&self, curves: &Curves<'_, f64>, theta0_turns: f64) -> ExtState {
        ExtendedLaw::initial_state(self, curves, theta0_turns)
    }

    fn output(&self, st: &ExtState) -> Output<f64> {
        ExtendedLaw::output(self, st)
    }

    fn step(
        &self,
        curves: &Curves<'_, f64>,
        st: &mut ExtState,
        m: &Measurement<f64>,
    ) -> Output<f64> {
        ExtendedLaw::step(self, curves, st, m)
    }

    fn step_instantaneous(
        &self,
        curves: &Curves<'_, f64>,
        st: &mut ExtState,
        fe: &mut FrontEndState<f64>,
        v_v: f64,
        i_a: f64,
    ) -> Output<f64> {
        let omega = ExtendedLaw::output(self, st).omega_rad_s;
        let m = fe.measure(v_v, i_a, omega, self.law.dt_s());
        ExtendedLaw::step(self, curves, st, &m)
    }

    fn core_state(st: &ExtState) -> &DgState<f64> {
        &st.base
    }
}

/// A fitted exponential `|y| ≈ c·e^{rate·t}`.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct DecayFit {
    /// Fitted rate, 1/s (negative for a decay).
    pub rate_per_s: f64,
    pub t_from_s: f64,
    pub t_to_s: f64,
    pub samples: usize,
    /// Coefficient of determination of the fit of `ln|y|`.
    pub r2: f64,
}

/// Least-squares fit of `ln|y|` against `t` over `[t_from, t_to]`.
pub fn fit_decay(t: &[f64], y: &[f64], t_from: f64, t_to: f64) -> Result<DecayFit, Error> {
    let pts: Vec<(f64, f64)> = t
        .iter()
        .zip(y)
        .filter(|(t, y)| **t >= t_from && **t <= t_to && y.abs() > 0.0 && y.is_finite())
        .map(|(t, y)| (*t, y.abs().ln()))
        .collect();
    if pts.len() < 3 {
        return Err(Error::Request(format!(
            "{} samples in the fit window [{t_from}, {t_to}] s",
            pts.len()
        )));
    }
    let k = pts.len() as f64;
    let mt = pts.iter().map(|p| p.0).sum::<f64>() / k;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / k;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mt).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum();
    let syy: f64 = pts.iter().map(|p| (p.1 - my).powi(2)).sum();
    let slope = sxy / sxx;
    let r2 = if syy > 0.0 {
        sxy * sxy / (sxx * syy)
    } else {
        1.0
    };
    Ok(DecayFit {
        rate_per_s: slope,
        t_from_s: t_from,
        t_to_s: t_to,
        samples: pts.len(),
        r2,
    })
}

/// What a phase-disturbance run is fitted on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Observable {
    /// `max f − min f`: model-free; needs the slowest mode well separated (or repeated).
    FrequencySpread,
    /// The modal coordinate of the slowest mode (its left eigenvector over `P_f` and `δ`,
    /// from the full model): isolates that mode from the start.
    Modal,
}

/// The eigenvalue prediction of a phase disturbance's decay against the native simulation.
#[derive(Clone, Debug, Serialize)]
pub struct DecayCheck {
    pub load_r_ohm: f64,
    pub load_l_h: f64,
    pub delta0_rad: f64,
    pub observable: Observable,
    /// Slowest non-rotational eigenvalue `[re, im]` of each model, 1/s.
    pub predicted_full: [f64; 2],
    pub predicted_paper: [f64; 2],
    /// The next slowest (full model).
    pub second_full: [f64; 2],
    pub fit: DecayFit,
    /// `|fit − Re λ_full| / |Re λ_full|`, and against the paper model.
    pub rel_error_full: f64,
    pub rel_error_paper: f64,
}

/// One line: both models' prediction, the next mode, the fit and the errors.
impl std::fmt::Display for DecayCheck {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "predicted {:.6} (full) / {:.6} (paper), next {:.6}; simulated {:.6} over [{:.1}, {:.1}] s (R² = {:.6}); error {:.2} % / {:.2} %",
            self.predicted_full[0],
            self.predicted_paper[0],
            self.second_full[0],
            self.fit.rate_per_s,
            self.fit.t_from_s,
            self.fit.t_to_s,
            self.fit.r2,
            100.0 * self.rel_error_full,
            100.0 * self.rel_error_paper
        )
    }
}

/// Starts DG 1 `delta0_rad` out of phase at `load` (the others at their equilibrium phases,
/// filters empty as at any start-up), runs the native simulation (step `dt_s`)
/// and fits the decay of `obs` against the slowest eigenvalue. The window starts at
/// `t_from_s` and lasts three time constants of that mode.
pub fn decay_check(
    cfg: &Config,
    scheme: SchemeKind,
    load: &Load,
    delta0_rad: f64,
    obs: Observable,
    t_from_s: f64,
    dt_s: f64,
) -> Result<DecayCheck, Error> {
    let sys = Microgrid::new(cfg, scheme)?;
    let opts = AnalysisOptions {
        participation: Some(false),
        ..AnalysisOptions::default()
    };
    let full = analyse(&sys, load, Model::Full, &opts)?;
    let paper = crate::analysis::analyse_at(&sys, full.op.clone(), Model::Paper, &opts)?;
    let slow = |a: &crate::analysis::Analysis| {
        a.spectrum
            .slowest()
            .map(|m| [m.re, m.im])
            .ok_or_else(|| Error::Numerical("no non-rotational mode".into()))
    };
    let l_full = slow(&full)?;
    let l_paper = slow(&paper)?;
    let second = full
        .spectrum
        .modes
        .iter()
        .filter(|m| !m.rotational)
        .nth(1)
        .map_or([f64::NAN, f64::NAN], |m| [m.re, m.im]);
    if l_full[0] >= 0.0 {
        return Err(Error::Numerical(format!(
            "the slowest mode {} {:+}i is not decaying",
            l_full[0], l_full[1]
        )));
    }
    let tau = -1.0 / l_full[0];
    let t_to = t_from_s + 3.0 * tau;
    let n = sys.n();
    // Start at the equilibrium's phases (not zero: with filter losses they differ by tenths
    // of a radian) with DG 1 moved by delta0_rad.
    let mut theta0: Vec<f64> = full
        .op
        .delta_rad
        .iter()
        .map(|d| d / std::f64::consts::TAU)
        .collect();
    theta0[0] += delta0_rad / std::f64::consts::TAU;
    let record = (tau / 200.0).clamp(dt_s, 0.05);
    let tr = run_native(
        cfg,
        scheme,
        &[(0.0, *load)],
        &theta0,
        t_to + 0.1 * tau,
        dt_s,
        record,
    )?;
    let y = match obs {
        Observable::FrequencySpread => tr.frequency_spread(),
        Observable::Modal => {
            let w = left_vector(&full.a, num_complex::Complex64::new(l_full[0], l_full[1]))?;
            let d_eq: Vec<f64> = full
                .op
                .delta_rad
                .iter()
                .map(|d| d - full.op.delta_rad[0])
                .collect();
            tr.modal_coordinate(&w[..n], &w[2 * n..3 * n], &full.op.p_w, &d_eq)
        }
    };
    let fit = fit_decay(&tr.t_s, &y, t_from_s, t_to)?;
    let rel = |l: f64| (fit.rate_per_s - l).abs() / l.abs();
    Ok(DecayCheck {
        load_r_ohm: load.r_ohm,
        load_l_h: load.l_h,
        delta0_rad,
        observable: obs,
        predicted_full: l_full,
        predicted_paper: l_paper,
        second_full: second,
        rel_error_full: rel(l_full[0]),
        rel_error_paper: rel(l_paper[0]),
        fit,
    })
}

/// The real left eigenvector of a real eigenvalue `lambda` of `a` (null vector of
/// `(A − λI)ᵀ` from an SVD).
pub fn left_vector(
    a: &nalgebra::DMatrix<f64>,
    lambda: num_complex::Complex64,
) -> Result<Vec<f64>, Error> {
    if lambda.im.abs() > 1e-9 * lambda.norm().max(1e-300) {
        return Err(Error::Numerical(format!(
            "the slowest mode {lambda} is oscillatory: fit the spread instead"
        )));
    }
    let d = a.nrows();
    // Balance first (D⁻¹AD): the blocks differ by eight orders of magnitude.
    let mut ab = a.clone();
    let dv = nalgebra::linalg::balancing::balance_parlett_reinsch(&mut ab);
    let mut b = ab.transpose();
    for i in 0..d {
        b[(i, i)] -= lambda.re;
    }
    let svd = b.svd(false, true);
    let vt = svd
        .v_t
        .ok_or_else(|| Error::Numerical("SVD without vectors".into()))?;
    // Singular values are sorted in descending order: the last row of Vᵀ is the null vector
    // of the balanced matrix's transpose; the left eigenvector of A is D⁻¹ times it.
    Ok((0..d).map(|i| vt[(d - 1, i)] / dv[i]).collect())
}
