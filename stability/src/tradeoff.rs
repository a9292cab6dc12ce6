//! The trade-off between the frequency band and the synchronisation speed, and the phase-rate
//! term that gets past it.
//!
//! In steady state `f = f_min + h·ΣP/S_base`, so the band `[f_min, f_max]` caps `h` at
//! `h_max = (f_max − f_min)·S_base / ΣP_max`. The phase modes' rates are proportional to `h`
//! (the gains `2π h/(φ_i S_base)` multiply `∂P/∂δ`), so their time constants are bounded
//! below by `τ(h_max)`. They also grow with the loop's impedance angle: `∂P_i/∂δ_j` goes
//! with the sine of that angle, so purely resistive loads synchronise slowest.
//!
//! [`extension_study`] evaluates the transient terms of [`crate::extended`] — the
//! phase-rate term `k_ψ` and a washout on `P` (`k_p`) — with the full model, and
//! [`extension_time_domain`] runs them.

use design::Config;
use network::Load;
use serde::Serialize;

use crate::analysis::{analyse, AnalysisOptions, Model};
use crate::extended::Extension;
use crate::system::Microgrid;
use crate::timedomain::{fit_decay, run_extended, DecayFit};
use crate::{Error, SchemeKind};

/// A named load.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoadCase {
    pub name: String,
    pub r_ohm: f64,
    pub l_h: f64,
}

impl LoadCase {
    pub fn resistive(r_ohm: f64) -> LoadCase {
        LoadCase {
            name: format!("{r_ohm} Ω"),
            r_ohm,
            l_h: 0.0,
        }
    }

    /// The series R–L load drawing `p_w + j·q_var` at the rated PCC voltage and nominal
    /// frequency (as scenario files convert loads given as power).
    pub fn power(cfg: &Config, p_w: f64, q_var: f64) -> LoadCase {
        let l = Load::from_power(
            p_w,
            q_var,
            cfg.grid.v_pcc_v,
            std::f64::consts::TAU * cfg.f_nom_hz(),
        );
        LoadCase {
            name: format!("{p_w} W + j{q_var} var"),
            r_ohm: l.r_ohm,
            l_h: l.l_h,
        }
    }

    pub fn load(&self) -> Load {
        Load {
            r_ohm: self.r_ohm,
            l_h: self.l_h,
        }
    }
}

/// The paper's Case 1 loads (0.683, 1.35, 2 p.u. with 0.185, 0.366, 0.541 p.u. reactive).
pub fn case1_loads(cfg: &Config) -> Vec<LoadCase> {
    [(683.0, 185.0), (1350.0, 366.0), (2000.0, 541.0)]
        .iter()
        .map(|&(p, q)| LoadCase::power(cfg, p, q))
        .collect()
}

/// The slowest non-rotational mode at a load, or why there is none.
#[derive(Clone, Debug, Serialize)]
pub struct SlowMode {
    pub lambda: Option<[f64; 2]>,
    pub time_constant_s: Option<f64>,
    pub f_hz: Option<f64>,
    pub stable: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

fn slow_mode(sys: &Microgrid, load: &Load, model: Model) -> Result<SlowMode, Error> {
    let opts = AnalysisOptions {
        participation: Some(false),
        ..AnalysisOptions::default()
    };
    match analyse(sys, load, model, &opts) {
        Ok(a) => {
            let m = a.spectrum.slowest();
            Ok(SlowMode {
                lambda: m.map(|m| [m.re, m.im]),
                time_constant_s: m.and_then(|m| m.time_constant_s),
                f_hz: Some(a.op.f_hz),
                stable: a.spectrum.stable_but_rotation() && a.spectrum.zero_count(1e-9) == 1,
                error: None,
            })
        }
        Err(e @ Error::NoEquilibrium(_)) => Ok(SlowMode {
            lambda: None,
            time_constant_s: None,
            f_hz: None,
            stable: false,
            error: Some(e.to_string()),
        }),
        Err(e) => Err(e),
    }
}

/// One `h` of the trade-off.
#[derive(Clone, Debug, Serialize)]
pub struct HRow {
    pub h_hz_per_pu: f64,
    /// `f_min + h·ΣP_max/S_base`, Hz, and whether it is inside the band.
    pub f_rated_hz: f64,
    pub within_band: bool,
    /// Per load case.
    pub modes: Vec<SlowMode>,
}

/// The time constant of the slowest mode against `h`.
#[derive(Clone, Debug, Serialize)]
pub struct HTradeoff {
    pub model: Model,
    pub scheme: &'static str,
    pub lossless: bool,
    /// The largest `h` whose rated-load frequency stays in the band, Hz per unit.
    pub h_max_hz_per_pu: f64,
    pub loads: Vec<LoadCase>,
    pub rows: Vec<HRow>,
}

/// `h_max = (f_max − f_min)·S_base / ΣP_max`.
pub fn h_max(cfg: &Config) -> f64 {
    (cfg.grid.f_max_hz - cfg.grid.f_min_hz) * cfg.grid.s_base_va / cfg.rated_load_w()
}

/// Sweeps `h` over `hs` at each load of `loads` (the configuration's band check is skipped
/// for `h` above `h_max`: those rows show what the band forbids).
pub fn h_tradeoff(
    cfg: &Config,
    scheme: SchemeKind,
    model: Model,
    hs: &[f64],
    loads: &[LoadCase],
    lossless: bool,
) -> Result<HTradeoff, Error> {
    let base = if lossless {
        crate::configs::lossless(cfg)
    } else {
        cfg.clone()
    };
    let mut rows = Vec::with_capacity(hs.len());
    for &h in hs {
        if !(h.is_finite() && h > 0.0) {
            return Err(Error::Request(format!("h = {h} must be positive")));
        }
        let mut c = base.clone();
        c.grid.h_hz_per_pu = h;
        let sys = Microgrid::unchecked(&c, scheme, Extension::OFF)?;
        let f_rated = c.grid.f_min_hz + h * c.rated_load_w() / c.grid.s_base_va;
        let modes = loads
            .iter()
            .map(|l| slow_mode(&sys, &l.load(), model))
            .collect::<Result<Vec<_>, _>>()?;
        rows.push(HRow {
            h_hz_per_pu: h,
            f_rated_hz: f_rated,
            within_band: f_rated <= c.grid.f_max_hz,
            modes,
        });
    }
    Ok(HTradeoff {
        model,
        scheme: scheme.name(),
        lossless,
        h_max_hz_per_pu: h_max(cfg),
        loads: loads.to_vec(),
        rows,
    })
}

/// One power factor.
#[derive(Clone, Debug, Serialize)]
pub struct PfRow {
    pub power_factor: f64,
    pub load: LoadCase,
    pub mode: SlowMode,
}

/// The slowest mode against the load's power factor at a fixed apparent power.
#[derive(Clone, Debug, Serialize)]
pub struct PfTradeoff {
    pub model: Model,
    pub s_va: f64,
    pub h_hz_per_pu: f64,
    pub lossless: bool,
    pub rows: Vec<PfRow>,
}

/// Sweeps the load's power factor over `pfs` (lagging) at apparent power `s_va`.
pub fn pf_tradeoff(
    cfg: &Config,
    scheme: SchemeKind,
    model: Model,
    s_va: f64,
    pfs: &[f64],
    lossless: bool,
) -> Result<PfTradeoff, Error> {
    let c = if lossless {
        crate::configs::lossless(cfg)
    } else {
        cfg.clone()
    };
    let sys = Microgrid::new(&c, scheme)?;
    let mut rows = Vec::with_capacity(pfs.len());
    for &pf in pfs {
        if !(pf > 0.0 && pf <= 1.0) {
            return Err(Error::Request(format!(
                "power factor {pf} must be in (0, 1]"
            )));
        }
        let load = LoadCase::power(&c, s_va * pf, s_va * (1.0 - pf * pf).sqrt());
        rows.push(PfRow {
            power_factor: pf,
            mode: slow_mode(&sys, &load.load(), model)?,
            load,
        });
    }
    Ok(PfTradeoff {
        model,
        s_va,
        h_hz_per_pu: cfg.grid.h_hz_per_pu,
        lossless,
        rows,
    })
}

/// One set of transient gains.
#[derive(Clone, Debug, Serialize)]
pub struct ExtRow {
    pub extension: Extension,
    /// Per load case (full model).
    pub modes: Vec<SlowMode>,
    /// `τ(off) / τ(this)` per load.
    pub speedup: Vec<Option<f64>>,
}

/// The transient terms against the paper's law, by eigenvalues of the full model.
#[derive(Clone, Debug, Serialize)]
pub struct ExtensionStudy {
    pub scheme: &'static str,
    pub lossless: bool,
    pub loads: Vec<LoadCase>,
    pub base: Vec<SlowMode>,
    pub rows: Vec<ExtRow>,
}

/// Evaluates each extension of `exts` at each load (full model).
pub fn extension_study(
    cfg: &Config,
    scheme: SchemeKind,
    exts: &[Extension],
    loads: &[LoadCase],
    lossless: bool,
) -> Result<ExtensionStudy, Error> {
    let c = if lossless {
        crate::configs::lossless(cfg)
    } else {
        cfg.clone()
    };
    let base_sys = Microgrid::new(&c, scheme)?;
    let base = loads
        .iter()
        .map(|l| slow_mode(&base_sys, &l.load(), Model::Full))
        .collect::<Result<Vec<_>, _>>()?;
    let mut rows = Vec::new();
    for &e in exts {
        let sys = Microgrid::with_extension(&c, scheme, e)?;
        let modes = loads
            .iter()
            .map(|l| slow_mode(&sys, &l.load(), Model::Full))
            .collect::<Result<Vec<_>, _>>()?;
        let speedup = modes
            .iter()
            .zip(&base)
            .map(|(m, b)| match (m.time_constant_s, b.time_constant_s) {
                (Some(t), Some(t0)) if m.stable => Some(t0 / t),
                _ => None,
            })
            .collect();
        rows.push(ExtRow {
            extension: e,
            modes,
            speedup,
        });
    }
    Ok(ExtensionStudy {
        scheme: scheme.name(),
        lossless,
        loads: loads.to_vec(),
        base,
        rows,
    })
}

/// A phase disturbance and a load step, with and without the transient terms.
#[derive(Clone, Debug, Serialize)]
pub struct ExtTimeDomain {
    pub extension: Extension,
    pub load: LoadCase,
    pub step_to: LoadCase,
    pub delta0_rad: f64,
    /// Predicted slowest eigenvalue (full model) and the fit of the frequency spread's decay,
    /// without (`base`) and with (`ext`) the transient terms.
    pub predicted_base: [f64; 2],
    pub predicted_ext: [f64; 2],
    pub fit_base: DecayFit,
    pub fit_ext: DecayFit,
    /// Time after 1 s for the frequency spread to fall for good below 10 % of its value at
    /// 1 s, s.
    pub settle10_base_s: Option<f64>,
    pub settle10_ext_s: Option<f64>,
    /// The load step at `t_step_s` (DGs at the equilibrium before it): largest deviation of
    /// any DG's frequency from the final mean after the step, Hz; the largest frequency
    /// spread; the time after the step until the spread stays below 1 % of that peak, s.
    pub t_step_s: f64,
    pub step_excursion_base_hz: f64,
    pub step_excursion_ext_hz: f64,
    pub step_spread_base_hz: f64,
    pub step_spread_ext_hz: f64,
    pub step_settle_base_s: Option<f64>,
    pub step_settle_ext_s: Option<f64>,
    /// Steady state after the step: frequency (Hz) and powers (W), with and without.
    pub final_f_base_hz: f64,
    pub final_f_ext_hz: f64,
    pub final_p_base_w: Vec<f64>,
    pub final_p_ext_w: Vec<f64>,
}

/// What one load-step run shows.
struct StepRun {
    excursion_hz: f64,
    peak_spread_hz: f64,
    settle_s: Option<f64>,
    f_end_hz: f64,
    p_end_w: Vec<f64>,
}

fn settle_time(t: &[f64], y: &[f64], t_ref: f64) -> Option<f64> {
    let k0 = t.iter().position(|&x| x >= t_ref)?;
    let y0 = y[k0].abs();
    let last_above = (k0..y.len()).rev().find(|&k| y[k].abs() > 0.1 * y0)?;
    (last_above + 1 < y.len()).then(|| t[last_above + 1] - t_ref)
}

/// Runs both laws: DG 1 starts `delta0_rad` away from its equilibrium phase at `load` (the
/// others at theirs), the decay of the frequency spread is fitted over `[1 s, 1 s + 3τ]` of
/// each law's own slowest mode; then, from the equilibrium, the load steps to `step_to` at
/// 2 s and the frequency excursion and the re-synchronisation are measured.
pub fn extension_time_domain(
    cfg: &Config,
    scheme: SchemeKind,
    ext: Extension,
    load: &LoadCase,
    step_to: &LoadCase,
    delta0_rad: f64,
    dt_s: f64,
) -> Result<ExtTimeDomain, Error> {
    let base_sys = Microgrid::new(cfg, scheme)?;
    let ext_sys = Microgrid::with_extension(cfg, scheme, ext)?;
    let opts = AnalysisOptions {
        participation: Some(false),
        ..AnalysisOptions::default()
    };
    let pred = |sys: &Microgrid| -> Result<[f64; 2], Error> {
        let a = analyse(sys, &load.load(), Model::Full, &opts)?;
        a.spectrum
            .slowest()
            .map(|m| [m.re, m.im])
            .ok_or_else(|| Error::Numerical("no slow mode".into()))
    };
    let pb = pred(&base_sys)?;
    let pe = pred(&ext_sys)?;
    if pb[0] >= 0.0 || pe[0] >= 0.0 {
        return Err(Error::Numerical(format!(
            "the slowest modes {pb:?} (base) and {pe:?} (extended) must decay"
        )));
    }
    let n = base_sys.n();
    // Both runs start at the equilibrium's phases (the same for both laws) with DG 1 moved.
    let op = crate::equilibrium::equilibrium(&base_sys, &load.load())?;
    let theta_eq: Vec<f64> = op
        .delta_rad
        .iter()
        .map(|d| d / std::f64::consts::TAU)
        .collect();
    let mut theta0 = theta_eq.clone();
    theta0[0] += delta0_rad / std::f64::consts::TAU;
    let run = |sys: &Microgrid, lam: f64| -> Result<(DecayFit, Option<f64>), Error> {
        let tau = -1.0 / lam;
        let t_end = 1.0 + 3.3 * tau;
        let rec = (tau / 100.0).clamp(dt_s, 0.05);
        let tr = run_extended(sys, &[(0.0, load.load())], &theta0, t_end, dt_s, rec)?;
        let y = tr.frequency_spread();
        Ok((
            fit_decay(&tr.t_s, &y, 1.0, 1.0 + 3.0 * tau)?,
            settle_time(&tr.t_s, &y, 1.0),
        ))
    };
    let (fit_base, settle_base) = run(&base_sys, pb[0])?;
    let (fit_ext, settle_ext) = run(&ext_sys, pe[0])?;
    // Load step from synchronised operation: start at the equilibrium phases, step at 2 s.
    // With filter losses the equilibrium's phase differences depend on the load, so after
    // the step the DGs re-synchronise through the slow modes.
    let t_step = 2.0;
    let t_end = t_step + 5.0 / -pb[0];
    let step = |sys: &Microgrid| -> Result<StepRun, Error> {
        let rec = (1e-3f64).max(dt_s);
        let tr = run_extended(
            sys,
            &[(0.0, load.load()), (t_step, step_to.load())],
            &theta_eq,
            t_end,
            dt_s,
            rec,
        )?;
        let last = tr.f_hz.len() - 1;
        let f_end = tr.f_hz[last].iter().sum::<f64>() / n as f64;
        let k0 = tr.t_s.iter().position(|&t| t >= t_step).unwrap_or(last);
        let sp = tr.frequency_spread();
        let exc = tr.f_hz[k0..]
            .iter()
            .flatten()
            .fold(0.0f64, |m, f| m.max((f - f_end).abs()));
        let (k_peak, peak) = sp.iter().enumerate().skip(k0).fold(
            (k0, 0.0f64),
            |(kb, b), (k, &x)| if x > b { (k, x) } else { (kb, b) },
        );
        let settle = (k_peak..=last)
            .rev()
            .find(|&k| sp[k] > 0.01 * peak)
            .and_then(|k| (k < last).then(|| tr.t_s[k + 1] - t_step));
        Ok(StepRun {
            excursion_hz: exc,
            peak_spread_hz: peak,
            settle_s: settle,
            f_end_hz: f_end,
            p_end_w: tr.p_w[last].clone(),
        })
    };
    let b = step(&base_sys)?;
    let e = step(&ext_sys)?;
    Ok(ExtTimeDomain {
        extension: ext,
        load: load.clone(),
        step_to: step_to.clone(),
        delta0_rad,
        predicted_base: pb,
        predicted_ext: pe,
        fit_base,
        fit_ext,
        settle10_base_s: settle_base,
        settle10_ext_s: settle_ext,
        t_step_s: t_step,
        step_excursion_base_hz: b.excursion_hz,
        step_excursion_ext_hz: e.excursion_hz,
        step_spread_base_hz: b.peak_spread_hz,
        step_spread_ext_hz: e.peak_spread_hz,
        step_settle_base_s: b.settle_s,
        step_settle_ext_s: e.settle_s,
        final_f_base_hz: b.f_end_hz,
        final_f_ext_hz: e.f_end_hz,
        final_p_base_w: b.p_end_w,
        final_p_ext_w: e.p_end_w,
    })
}
