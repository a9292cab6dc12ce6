//! The native closed-loop simulation: n controller laws and the network, in one process,
//! in the same order a Gauss–Seidel co-simulation master runs the FMUs (controllers first,
//! then the network), so that both give the same numbers. [`Loop`] is the native
//! [`Stepper`]; with a [`Law`] other than the core law it runs, e.g., the stability
//! analysis' extended law in the same loop.

use crate::driver::{Snapshot, Stepper};
use crate::law::Law;
use crate::scenario::Scenario;
use controller::{
    Command, Curves, DgLaw, DgState, DgUnit, FrontEndState, InnerLoop, InnerSamples, InnerState,
    LineDrop, Measurement, Output,
};
use design::{Config, DgModel, DispatchTable};
use network::{Branch, Circuit, NetInputs, Source, StringModel};
use std::f64::consts::TAU;

pub use network::Fidelity;

/// Which sharing scheme the controllers run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SchemeKind {
    Optimal,
    Proportional,
}

impl SchemeKind {
    pub fn name(self) -> &'static str {
        match self {
            SchemeKind::Optimal => "optimal",
            SchemeKind::Proportional => "proportional",
        }
    }
}

/// What each DG runs besides the law: its model's inner loops and its line-drop
/// compensation (`docs/design.md` §3.5, §3.6).
#[derive(Clone, Debug, PartialEq)]
pub struct Unit {
    pub model: DgModel,
    /// The double loop (`DgModel::DoubleLoop` only): its gains, designed for the DSP's sample
    /// period [`controller::SAMPLE_PERIOD_S`].
    pub inner: Option<controller::InnerGains<f64>>,
    /// Off unless `grid.line_drop_compensation`.
    pub line_drop: LineDrop<f64>,
}

/// A microgrid ready to simulate: configuration, dispatch table, circuit and the DG units.
#[derive(Clone, Debug)]
pub struct Plant {
    pub cfg: Config,
    pub table: DispatchTable,
    pub circuit: Circuit,
    pub units: Vec<Unit>,
    /// Internal step of the EMT integration, s.
    pub emt_h_max_s: f64,
}

impl Plant {
    pub fn new(cfg: Config) -> Result<Plant, String> {
        let table = cfg.table().map_err(|e| e.to_string())?;
        let mut branches = Vec::with_capacity(cfg.dg.len());
        let mut units = Vec::with_capacity(cfg.dg.len());
        let mut sources = Vec::with_capacity(cfg.dg.len());
        for (i, d) in cfg.dg.iter().enumerate() {
            let f = cfg.network_filter(i).map_err(|e| e.to_string())?;
            branches.push(Branch {
                l_f_h: f.l_f_h,
                r_f_ohm: f.r_f_ohm,
                c_f_f: f.c_f_f,
                r_d_ohm: f.r_d_ohm,
                l_line_h: d.l_line_h,
                r_line_ohm: d.r_line_ohm,
            });
            let model = cfg.dg_model(i);
            let inner = match model {
                DgModel::DoubleLoop => Some(cfg.inner_gains(i).map_err(|e| e.to_string())?),
                _ => None,
            };
            sources.push(match inner {
                Some(gains) => {
                    let filter = network::inverter::LcFilter::of(branches.last().expect("pushed"));
                    let inv = network::inverter::Inverter::new(
                        filter,
                        gains,
                        controller::SAMPLE_PERIOD_S,
                    )
                    .map_err(|e| format!("dg[{i}]: {e}"))?;
                    Source::DoubleLoop(inv)
                }
                None => Source::Reference,
            });
            let line_drop = if cfg.grid.line_drop_compensation {
                LineDrop {
                    r_ohm: d.r_line_ohm,
                    l_h: d.l_line_h,
                }
            } else {
                LineDrop::off()
            };
            units.push(Unit {
                model,
                inner,
                line_drop,
            });
        }
        let circuit = Circuit::with_sources(branches, sources).map_err(|e| e.to_string())?;
        Ok(Plant {
            cfg,
            table,
            circuit,
            units,
            emt_h_max_s: 5e-6,
        })
    }

    pub fn n(&self) -> usize {
        self.cfg.dg.len()
    }

    /// Nominal angular frequency, rad/s (loads given as power are converted at it).
    pub fn omega_nom(&self) -> f64 {
        TAU * self.cfg.f_nom_hz()
    }

    /// Whether the DGs can run at a step `dt_s` in `fidelity`: a double loop in EMT fidelity
    /// runs at its sample period, one run step per sample ([`controller::SAMPLE_PERIOD_S`]).
    /// The native loop and the co-simulation of the FMUs both refuse other steps with this
    /// message before they start.
    pub fn check_step(&self, fidelity: Fidelity, dt: f64) -> Result<(), String> {
        let ts = controller::SAMPLE_PERIOD_S;
        for (i, u) in self.units.iter().enumerate() {
            if u.inner.is_some() && fidelity == Fidelity::Emt && (dt - ts).abs() > 1e-9 * ts {
                return Err(format!(
                    "dg[{i}]: dg_model = \"double-loop\" in EMT fidelity runs the inner \
                     loops at their sample period: run.dt_s must be {ts} s (1/{} Hz), \
                     not {dt} s (or use the phasor fidelity, or dg_model = \"ideal\")",
                    controller::SAMPLE_RATE_HZ
                ));
            }
        }
        Ok(())
    }

    /// The laws of all DGs for a step `dt_s`.
    pub fn laws(&self, scheme: SchemeKind, dt_s: f64) -> Result<Vec<DgLaw<f64>>, String> {
        (0..self.n())
            .map(|i| {
                DgLaw::new(self.cfg.params(i, scheme == SchemeKind::Proportional), dt_s)
                    .map_err(|e| format!("DG {i}: {e:?}"))
            })
            .collect()
    }
}

/// The closed loop, advanced one communication step at a time, each DG running a law `L`
/// (by default the core law).
pub struct Loop<'a, L: Law = DgLaw<f64>> {
    plant: &'a Plant,
    scenario: &'a Scenario,
    fidelity: Fidelity,
    laws: Vec<L>,
    curves: Curves<'a, f64>,
    states: Vec<L::State>,
    front: Vec<FrontEndState<f64>>,
    net: StringModel,
    /// Network outputs seen by the controllers at the present time.
    meas: Vec<Measurement<f64>>,
    inst_v: Vec<f64>,
    inst_i: f64,
    /// Each DG's filter inductor current, A (EMT).
    inst_i_f: Vec<f64>,
    /// Each DG's unit around its law (line-drop compensation; in EMT fidelity its double
    /// loop) and the double loop's state.
    units: Vec<DgUnit<f64>>,
    inner_st: Vec<InnerState<f64>>,
    /// Phasor fidelity: the angle each DG's line-drop compensation added to its last command.
    lead_rad: Vec<f64>,
    /// Each DG's command to the network after the last step.
    cmd: Vec<Command<f64>>,
    step: u64,
    dt: f64,
    last: Snapshot,
    /// Scratch of every step (so that a step allocates nothing): the controllers' outputs and
    /// the network's inputs taken from them.
    outs: Vec<Output<f64>>,
    net_in: [Vec<f64>; 4],
}

impl<'a> Loop<'a> {
    /// The loop of the core law of `scheme`, evaluating the dispatch curves `flat`
    /// ([`design::DispatchTable::flat`] of the plant's table).
    pub fn new(
        plant: &'a Plant,
        scenario: &'a Scenario,
        flat: &'a (Vec<f64>, Vec<f64>, Vec<f64>),
        scheme: SchemeKind,
        fidelity: Fidelity,
    ) -> Result<Loop<'a>, String> {
        let laws = plant.laws(scheme, scenario.run.dt_s)?;
        let curves = Curves::new(&flat.0, &flat.1, &flat.2).map_err(|e| format!("{e:?}"))?;
        Loop::with_laws(plant, scenario, curves, laws, fidelity)
    }
}

impl<'a, L: Law> Loop<'a, L> {
    /// The loop of the laws `laws` (one per DG, each for the step `scenario.run.dt_s`).
    pub fn with_laws(
        plant: &'a Plant,
        scenario: &'a Scenario,
        curves: Curves<'a, f64>,
        laws: Vec<L>,
        fidelity: Fidelity,
    ) -> Result<Loop<'a, L>, String> {
        let n = plant.n();
        let dt = scenario.run.dt_s;
        let theta0 = scenario
            .run
            .theta0_turns
            .clone()
            .unwrap_or_else(|| vec![0.0; n]);
        if theta0.len() != n {
            return Err(format!(
                "run.theta0_turns has {} values for {n} DGs",
                theta0.len()
            ));
        }
        let states: Vec<L::State> = laws
            .iter()
            .zip(&theta0)
            .map(|(l, &t)| l.initial_state(&curves, t))
            .collect();
        let net = StringModel::new(
            plant.circuit.clone(),
            fidelity,
            plant.emt_h_max_s,
            plant.omega_nom(),
        )
        .map_err(|e| e.to_string())?;
        plant.check_step(fidelity, dt)?;
        let mut units = Vec::with_capacity(n);
        for (i, u) in plant.units.iter().enumerate() {
            let inner = match (u.inner, fidelity) {
                (Some(g), Fidelity::Emt) => {
                    Some(InnerLoop::new(g, dt).map_err(|e| format!("dg[{i}]: {}", e.0))?)
                }
                _ => None,
            };
            units.push(DgUnit {
                line_drop: u.line_drop,
                inner,
            });
        }
        let mut lp = Loop {
            plant,
            scenario,
            fidelity,
            laws,
            curves,
            states,
            front: vec![FrontEndState::default(); n],
            net,
            meas: vec![Measurement::default(); n],
            inst_v: vec![0.0; n],
            inst_i: 0.0,
            inst_i_f: vec![0.0; n],
            units,
            inner_st: vec![InnerState::default(); n],
            lead_rad: vec![0.0; n],
            cmd: Vec::with_capacity(n),
            step: 0,
            dt,
            last: Snapshot::zeros(n),
            outs: Vec::with_capacity(n),
            net_in: std::array::from_fn(|_| Vec::with_capacity(n)),
        };
        let mut outs = std::mem::take(&mut lp.outs);
        outs.extend(lp.laws.iter().zip(&lp.states).map(|(l, s)| l.output(s)));
        for (u, o) in lp.units.iter().zip(&outs) {
            lp.cmd.push(u.initial(o));
        }
        let r = lp.network(0.0, &outs, None);
        lp.outs = outs;
        r?;
        Ok(lp)
    }

    pub fn time(&self) -> f64 {
        self.step as f64 * self.dt
    }

    pub fn snapshot(&self) -> &Snapshot {
        &self.last
    }

    /// Each DG's law state.
    pub fn states(&self) -> &[L::State] {
        &self.states
    }

    pub fn states_mut(&mut self) -> &mut [L::State] {
        &mut self.states
    }

    /// DG `i`'s core law state.
    pub fn core_state(&self, i: usize) -> &DgState<f64> {
        L::core_state(&self.states[i])
    }

    /// Evaluates (phasor) or advances over `[t − dt, t]` (when `dt` is given) the network
    /// with the controllers' outputs, and stores what the controllers will measure.
    fn network(&mut self, t: f64, outs: &[Output<f64>], dt: Option<f64>) -> Result<(), String> {
        let p = self.plant;
        // The load in force over the step (its midpoint), as the co-simulation master sets it.
        let load = self.scenario.load_at(
            t.max(0.0) - 0.5 * dt.unwrap_or(0.0),
            p.cfg.grid.v_pcc_v,
            p.omega_nom(),
        );
        let [v, th, om, vi] = &mut self.net_in;
        let fill = |x: &mut Vec<f64>, it: &mut dyn Iterator<Item = f64>| {
            x.clear();
            x.extend(it);
        };
        let cmd = &self.cmd;
        fill(v, &mut cmd.iter().map(|c| c.v_rms_v));
        fill(th, &mut cmd.iter().map(|c| c.theta_rad));
        fill(om, &mut outs.iter().map(|o| o.omega_rad_s));
        fill(vi, &mut cmd.iter().map(|c| c.v_v));
        let inp = NetInputs {
            v_rms: v,
            theta_rad: th,
            omega_rad_s: om,
            v_inst: vi,
            load,
        };
        let o = match dt {
            None => self.net.initialize(&inp),
            Some(dt) => self.net.step(dt, &inp),
        }
        .map_err(|e| e.to_string())?;
        for k in 0..outs.len() {
            self.meas[k] = Measurement {
                i_rms_a: o.i_rms_a,
                p_w: o.p_w[k],
                q_var: o.q_var[k],
            };
        }
        self.inst_v.clone_from(&o.v_out_inst_v);
        self.inst_i = o.i_inst_a;
        self.inst_i_f.clone_from(&o.i_f_inst_a);
        // In place: the snapshot's vectors keep their allocations.
        let last = &mut self.last;
        last.t_s = t;
        last.out.clear();
        last.out.extend_from_slice(outs);
        last.p_w.clone_from(&o.p_w);
        last.q_var.clone_from(&o.q_var);
        last.i_rms_a = o.i_rms_a;
        last.p_load_w = o.p_load_w;
        last.q_load_var = o.q_load_var;
        last.i_inst_a = o.i_inst_a;
        last.v_pcc_rms_v = o.v_pcc_rms_v;
        last.v_pcc_v = match self.fidelity {
            Fidelity::Phasor => o.v_pcc_rms_v,
            Fidelity::Emt => o.v_pcc_inst_v,
        };
        Ok(())
    }

    /// One communication step: every controller steps with what it measures now, then the
    /// network follows the new references.
    pub fn advance(&mut self) -> Result<(), String> {
        let mut outs = std::mem::take(&mut self.outs);
        outs.clear();
        self.cmd.clear();
        for k in 0..self.laws.len() {
            let unit = &self.units[k];
            let (o, cmd) = match self.fidelity {
                Fidelity::Phasor => {
                    let m = &self.meas[k];
                    let o = self.laws[k].step(&self.curves, &mut self.states[k], m);
                    (o, unit.phasor(&mut self.lead_rad[k], &o, m))
                }
                Fidelity::Emt => {
                    let o = self.laws[k].step_instantaneous(
                        &self.curves,
                        &mut self.states[k],
                        &mut self.front[k],
                        self.inst_v[k],
                        self.inst_i,
                    );
                    let samples = InnerSamples {
                        v_o_v: self.inst_v[k],
                        i_f_a: self.inst_i_f[k],
                        i_o_a: self.inst_i,
                    };
                    let c = unit.emt(&mut self.inner_st[k], &self.front[k], &o, &samples);
                    (o, c)
                }
            };
            outs.push(o);
            self.cmd.push(cmd);
        }
        self.step += 1;
        let t = self.time();
        let r = self.network(t, &outs, Some(self.dt));
        self.outs = outs;
        r
    }
}

impl<L: Law> Stepper for Loop<'_, L> {
    fn advance(&mut self) -> Result<(), String> {
        Loop::advance(self)
    }

    fn snapshot(&mut self) -> Result<&Snapshot, String> {
        Ok(&self.last)
    }
}
