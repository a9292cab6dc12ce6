//! The EMT test case of the DG unit (issue 16): the law with its front end, line-drop
//! compensation and double loop at every sample, as firmware runs it.
//!
//! The sequence is recorded from a closed loop on the host, in f64: the paper's three DGs
//! (`examples/paper.toml`, Table 1: `L_f` = 1.5 mH, `R_f` = 0.4 Ω, `C_f` = 20 µF,
//! `R_d` = 3.3 Ω, the DGs' lines) in the EMT string of crate `network` (`network::emt::Emt`,
//! trapezoidal, substeps of ≤ 5 µs) with the series R–L loads of Case 1
//! (`cascade_testkit::CASE1_LOADS`, drawn at V_PCC and the nominal frequency), each DG running
//! `DgLaw::step_instantaneous` then `DgUnit::emt` (in one call, `DgUnit::step_emt`) with the gains of [`gains`] (the design
//! procedure `design::inner` for Table 1 at 12.8 kHz) and its own line's compensation, one
//! sample of 1/12 800 s per step. The bridge voltage each DG commands is held
//! over the next sample. Recorded per sample and DG: the samples the DG takes, `v_o`, `i_f`,
//! `i_o` (= the string current).
//!
//! The firmware and the C ABI replay that sequence in f32 (open loop: their commands do not
//! drive the plant); the host's f32 replay of the same code on the same inputs is the reference
//! they must match bit for bit. The f64 replay reproduces the closed loop's commands exactly
//! (checked by `gen`), so f32 − f64 is the precision of the f32 unit along the f64 trajectory.

use cascade_testkit::CASE1_LOADS;
use controller::{
    Curves, DgLaw, DgUnit, FrontEndState, InnerGains, InnerLoop, InnerSamples, InnerState,
    LineDrop, Output, Real, SAMPLE_PERIOD_S, SAMPLE_RATE_HZ,
};
use design::inner::{self, InnerSpec, LcFilter};
use network::emt::Emt;
use network::{Branch, Circuit, Load};

use crate::case::Case;
use crate::record::{f32_words, WORDS};

/// The double loop's gains: `design::inner::design` for the DGs' filter (Table 1 in
/// `examples/paper.toml`: 1.5 mH, 0.4 Ω, 20 µF, 3.3 Ω) at 12.8 kHz with the default targets
/// (`InnerSpec::default()`: current-loop phase margin 60°, delay 1.5 samples, bandwidth ratio
/// 4, τ_r one cycle, w_r = 0, feed-forwards 1, no limit). One set for all DGs (the firmware's
/// vector carries one), so the DGs' filters must be the same.
pub fn gains(case: &Case) -> Result<InnerGains<f64>, String> {
    let cfg = &case.cfg;
    let mut filters = (0..cfg.dg.len()).map(|i| {
        cfg.filter(i).map(|f| LcFilter {
            l_f_h: f.l_f_h,
            r_f_ohm: f.r_f_ohm,
            c_f_f: f.c_f_f,
            r_d_ohm: f.r_d_ohm,
        })
    });
    let first = filters.next().ok_or("no DG")?.map_err(|e| e.to_string())?;
    for f in filters {
        if f.map_err(|e| e.to_string())? != first {
            return Err("the DGs' LC filters differ: the EMT vector has one set of gains".into());
        }
    }
    let d = inner::design(&first, SAMPLE_RATE_HZ, &InnerSpec::default())
        .map_err(|e| format!("design::inner: {e}"))?;
    Ok(d.gains)
}

/// The EMT string's largest internal step, s (the native simulation's default).
const H_MAX_S: f64 = 5e-6;

/// Per DG, per sample: the law's outputs and the bridge voltage command, V.
pub type Replay = Vec<Vec<(Output<f64>, f64)>>;

/// Words of one EMT record: the law's [`WORDS`] and the bridge voltage command's bits.
pub const EMT_WORDS: usize = WORDS + 1;

pub struct EmtCase {
    /// The double loop's gains ([`gains`]).
    pub gains: InnerGains<f64>,
    /// Per DG, per sample: what the DG samples at `t_k` (f64, as recorded).
    pub samples: Vec<Vec<InnerSamples<f64>>>,
    /// Per DG: its line-drop compensation (its own line).
    pub line: Vec<LineDrop<f64>>,
    /// Per DG, per sample: the bridge voltage the closed loop applied over `[t_k, t_{k+1})`.
    pub u_closed: Vec<Vec<f64>>,
    /// Per DG, per sample: the reference the double loop tracks, `v_ref` plus the line's drop,
    /// V (for the tracking report).
    pub v_ref: Vec<Vec<f64>>,
}

fn load_at(t: f64, v_pcc: f64, omega: f64) -> Load {
    let &(_, p, q) = CASE1_LOADS
        .iter()
        .rev()
        .find(|l| t >= l.0)
        .unwrap_or(&CASE1_LOADS[0]);
    Load::from_power(p, q, v_pcc, omega)
}

impl EmtCase {
    /// The closed loop in f64 over `case.n_steps()` samples.
    pub fn new(case: &Case) -> Result<EmtCase, String> {
        EmtCase::closed_loop::<f64>(case)
    }

    /// The closed loop with the controllers in `R` (the plant in f64; samples are converted
    /// with `R::from_f64`, commands back with `to_f64`): `R = f64` is the recorded sequence,
    /// `R = f32` shows what f32 firmware does in the loop.
    pub fn closed_loop<R: Real>(case: &Case) -> Result<EmtCase, String> {
        let cfg = &case.cfg;
        let n = case.n_dg();
        let dt = SAMPLE_PERIOD_S;
        let gains = gains(case)?;
        let mut branches = Vec::with_capacity(n);
        let mut line = Vec::with_capacity(n);
        for (i, d) in cfg.dg.iter().enumerate() {
            let f = cfg.filter(i).map_err(|e| e.to_string())?;
            branches.push(Branch {
                l_f_h: f.l_f_h,
                r_f_ohm: f.r_f_ohm,
                c_f_f: f.c_f_f,
                r_d_ohm: f.r_d_ohm,
                l_line_h: d.l_line_h,
                r_line_ohm: d.r_line_ohm,
            });
            line.push(LineDrop {
                r_ohm: d.r_line_ohm,
                l_h: d.l_line_h,
            });
        }
        let circuit = Circuit::new(branches).map_err(|e| e.to_string())?;
        let mut net = Emt::new(circuit, H_MAX_S).map_err(|e| e.to_string())?;
        let (x, g, s) = case.table.flat::<R>();
        let curves = Curves::new(&x, &g, &s).map_err(|e| format!("{e:?}"))?;
        let c = |x: f64| R::from_f64(x);
        let mut dg: Vec<Dg<R>> = line
            .iter()
            .enumerate()
            .map(|(i, l)| {
                let l = LineDrop {
                    r_ohm: c(l.r_ohm),
                    l_h: c(l.l_h),
                };
                Dg::new(case, i, &curves, l, &gains)
            })
            .collect::<Result<_, _>>()?;
        let (v_pcc, omega) = (cfg.grid.v_pcc_v, std::f64::consts::TAU * cfg.f_nom_hz());
        let steps = case.n_steps();
        let mut now = vec![InnerSamples::<f64>::default(); n];
        let mut samples = vec![Vec::with_capacity(steps); n];
        let mut u_closed = vec![Vec::with_capacity(steps); n];
        let mut v_ref = vec![Vec::with_capacity(steps); n];
        let mut u = vec![0.0; n];
        for k in 0..steps {
            for i in 0..n {
                samples[i].push(now[i]);
                let si = InnerSamples {
                    v_o_v: c(now[i].v_o_v),
                    i_f_a: c(now[i].i_f_a),
                    i_o_a: c(now[i].i_o_a),
                };
                let (o, ui) = dg[i].step(&curves, &si);
                u[i] = ui.to_f64();
                u_closed[i].push(u[i]);
                let d = &dg[i];
                let r = o.v_ref_v + d.unit.line_drop.instantaneous(&d.fe, o.omega_rad_s);
                v_ref[i].push(r.to_f64());
            }
            let load = load_at(k as f64 * dt, v_pcc, omega);
            let out = net.step(dt, &load, &u).map_err(|e| e.to_string())?;
            for (i, s) in now.iter_mut().enumerate() {
                *s = InnerSamples {
                    v_o_v: out.v_out_v[i],
                    i_f_a: net.state().i_f_a[i],
                    i_o_a: out.i_s_a,
                };
            }
        }
        Ok(EmtCase {
            gains,
            samples,
            line,
            u_closed,
            v_ref,
        })
    }

    /// Replays every DG's unit in `R` over the recorded samples (converted with
    /// `R::from_f64`, as the vector's f32 are): per DG and sample, the law's outputs and the
    /// bridge voltage command.
    pub fn run<R: Real>(&self, case: &Case) -> Result<Replay, String> {
        self.run_on::<R>(case, &self.samples)
    }

    /// [`run`](Self::run) over other samples per DG (the stress vector), with this case's
    /// gains and lines.
    pub fn run_on<R: Real>(
        &self,
        case: &Case,
        samples: &[Vec<InnerSamples<f64>>],
    ) -> Result<Replay, String> {
        let (x, g, s) = case.table.flat::<R>();
        let curves = Curves::new(&x, &g, &s).map_err(|e| format!("{e:?}"))?;
        let mut res = Vec::with_capacity(samples.len());
        for (i, seq) in samples.iter().enumerate() {
            let c = |x: f64| R::from_f64(x);
            let line = LineDrop {
                r_ohm: c(self.line[i].r_ohm),
                l_h: c(self.line[i].l_h),
            };
            let mut dg = Dg::<R>::new(case, i, &curves, line, &self.gains)?;
            res.push(
                seq.iter()
                    .map(|s| {
                        let s = InnerSamples {
                            v_o_v: c(s.v_o_v),
                            i_f_a: c(s.i_f_a),
                            i_o_a: c(s.i_o_a),
                        };
                        let (o, u) = dg.step(&curves, &s);
                        (to_f64(&o), u.to_f64())
                    })
                    .collect(),
            );
        }
        Ok(res)
    }

    /// The x86_64 f32 replay as the firmware writes it: per sample and DG the
    /// [`EMT_WORDS`] words, step-major.
    pub fn host_f32_words(&self, case: &Case) -> Result<Vec<u32>, String> {
        self.host_f32_words_on(case, &self.samples)
    }

    /// [`host_f32_words`](Self::host_f32_words) over other samples (the stress vector).
    pub fn host_f32_words_on(
        &self,
        case: &Case,
        samples: &[Vec<InnerSamples<f64>>],
    ) -> Result<Vec<u32>, String> {
        let r = self.run_on::<f32>(case, samples)?;
        let steps = r.first().map_or(0, |d| d.len());
        Ok((0..steps)
            .flat_map(|k| {
                r.iter().flat_map(move |d| {
                    let (o, u) = &d[k];
                    let mut w = [0u32; EMT_WORDS];
                    w[..WORDS].copy_from_slice(&f32_words(o));
                    w[WORDS] = (*u as f32).to_bits();
                    w
                })
            })
            .collect())
    }

    /// How the closed loop's double loop tracks its reference (the law's `v_ref` plus the line's
    /// drop), per DG, with the error `|v_o − v_ref|` at the same sample (V):
    /// * `steady`: its worst over the 20 ms before each load change and the end (the resonator
    ///   removes the error at `ω_i`, the computation delay included);
    /// * `peak`: its worst after the load changes (at 1 s and 2 s);
    /// * `settle_ms`: the longest time after a load change until it stays below 1 % of the
    ///   reference's peak in that load's interval.
    pub fn tracking(&self) -> Vec<Tracking> {
        let dt = SAMPLE_PERIOD_S;
        let steps = self.samples.first().map_or(0, |s| s.len());
        let changes: Vec<usize> = CASE1_LOADS
            .iter()
            .map(|l| (l.0 / dt).round() as usize)
            .chain([steps])
            .filter(|&e| e <= steps)
            .collect();
        let win = (0.02 / dt).round() as usize;
        (0..self.samples.len())
            .map(|i| {
                let err = |k: usize| (self.samples[i][k].v_o_v - self.v_ref[i][k]).abs();
                let worst = |r: std::ops::Range<usize>| r.map(err).fold(0.0, f64::max);
                let mut t = Tracking {
                    steady_v: 0.0,
                    peak_v: 0.0,
                    settle_ms: 0.0,
                };
                for w in changes.windows(2) {
                    let (from, to) = (w[0], w[1]);
                    t.steady_v = t.steady_v.max(worst(to.saturating_sub(win)..to));
                    if from == 0 {
                        continue; // the start from rest is not a load change
                    }
                    t.peak_v = t.peak_v.max(worst(from..to));
                    let limit = 0.01
                        * (from..to)
                            .map(|k| self.v_ref[i][k].abs())
                            .fold(0.0, f64::max);
                    let last = (from..to).rev().find(|&k| err(k) > limit);
                    let settle = last.map_or(0, |k| k + 1 - from) as f64 * dt * 1e3;
                    t.settle_ms = t.settle_ms.max(settle);
                }
                t
            })
            .collect()
    }
}

/// See [`EmtCase::tracking`].
pub struct Tracking {
    pub steady_v: f64,
    pub peak_v: f64,
    pub settle_ms: f64,
}

/// One DG's law, front end, unit and their states.
struct Dg<R> {
    law: DgLaw<R>,
    st: controller::DgState<R>,
    fe: FrontEndState<R>,
    unit: DgUnit<R>,
    inner: InnerState<R>,
}

impl<R: Real> Dg<R> {
    fn new(
        case: &Case,
        i: usize,
        curves: &Curves<R>,
        line: LineDrop<R>,
        gains: &InnerGains<f64>,
    ) -> Result<Dg<R>, String> {
        let law = DgLaw::new(case.cfg.params(i, false).convert::<R>(), dt::<R>())
            .map_err(|e| format!("{e:?}"))?;
        let inner = InnerLoop::new(gains.convert::<R>(), dt::<R>()).map_err(|e| e.0.to_string())?;
        Ok(Dg {
            law,
            st: law.initial_state(curves, R::ZERO),
            fe: FrontEndState::default(),
            unit: DgUnit {
                line_drop: line,
                inner: Some(inner),
            },
            inner: InnerState::default(),
        })
    }

    fn step(&mut self, curves: &Curves<R>, s: &InnerSamples<R>) -> (Output<R>, R) {
        let (o, c) = self.unit.step_emt(
            &self.law,
            curves,
            &mut self.st,
            &mut self.fe,
            &mut self.inner,
            s,
        );
        (o, c.v_v)
    }
}

fn dt<R: Real>() -> R {
    R::from_f64(SAMPLE_PERIOD_S)
}

fn to_f64<R: Real>(o: &Output<R>) -> Output<f64> {
    Output {
        f_hz: o.f_hz.to_f64(),
        omega_rad_s: o.omega_rad_s.to_f64(),
        theta_turns: o.theta_turns.to_f64(),
        theta_rad: o.theta_rad.to_f64(),
        v_ref_rms_v: o.v_ref_rms_v.to_f64(),
        v_ref_v: o.v_ref_v.to_f64(),
        sin_theta: o.sin_theta.to_f64(),
        cos_theta: o.cos_theta.to_f64(),
        phi: o.phi.to_f64(),
        p_f_w: o.p_f_w.to_f64(),
        q_f_w: o.q_f_w.to_f64(),
        flags: o.flags,
    }
}
