//! The recorded time series (`results.csv`, a [`Trace`]): its columns, one row of a
//! snapshot, and the [`TraceRecorder`] observer that records a run — every `record_dt_s`, and
//! in EMT fidelity at every step within ±40 ms of each load change (the dense windows of the
//! paper's Fig. 7), whichever stepper runs it.

use crate::driver::{Observer, Snapshot, Stepper};
use crate::native::{Fidelity, Plant};
use crate::scenario::Scenario;
use trace::Trace;

/// Column names of a trace of `n` DGs.
pub fn trace_names(n: usize, fidelity: Fidelity) -> Vec<String> {
    let mut names = vec!["t_s".to_string()];
    for key in [
        "f_hz",
        "p_w",
        "q_var",
        "v_ref_rms_v",
        "phi",
        "p_f_w",
        "theta_rad",
    ] {
        for i in 1..=n {
            names.push(format!("{key}_{i}"));
        }
    }
    names.extend(
        ["i_rms_a", "p_load_w", "q_load_var", "v_pcc_v", "tagc"]
            .iter()
            .map(|s| s.to_string()),
    );
    if fidelity == Fidelity::Emt {
        names.push("i_a".into());
    }
    names
}

/// Total active generation cost of the powers `p` (W) under the configured costs.
pub fn tagc(plant: &Plant, p: &[f64]) -> f64 {
    plant
        .cfg
        .units()
        .map(|u| u.iter().zip(p).map(|(u, p)| u.cost.eval(*p)).sum())
        .unwrap_or(f64::NAN)
}

/// One trace row (columns of [`trace_names`]) of a snapshot.
pub fn trace_row(plant: &Plant, s: &Snapshot, fidelity: Fidelity) -> Vec<f64> {
    let mut r = vec![s.t_s];
    r.extend(s.out.iter().map(|o| o.f_hz));
    r.extend(&s.p_w);
    r.extend(&s.q_var);
    r.extend(s.out.iter().map(|o| o.v_ref_rms_v));
    r.extend(s.out.iter().map(|o| o.phi));
    r.extend(s.out.iter().map(|o| o.p_f_w));
    r.extend(s.out.iter().map(|o| o.theta_rad));
    r.extend([
        s.i_rms_a,
        s.p_load_w,
        s.q_load_var,
        s.v_pcc_v,
        tagc(plant, &s.p_w),
    ]);
    if fidelity == Fidelity::Emt {
        r.push(s.i_inst_a);
    }
    r
}

/// Half the width of a dense recording window around a load change, s.
pub const DENSE_HALF_WIDTH_S: f64 = 0.04;

/// Records a [`Trace`] of a scenario's run: the initial state, every `record_dt_s` (default
/// 1 ms), the last step, and in EMT fidelity every step within [`DENSE_HALF_WIDTH_S`] of each
/// load change.
pub struct TraceRecorder<'a> {
    plant: &'a Plant,
    fidelity: Fidelity,
    steps: u64,
    record_every: u64,
    /// The step ranges `[a, b]` recorded at every step.
    dense: Vec<(u64, u64)>,
    trace: Trace,
}

impl<'a> TraceRecorder<'a> {
    pub fn new(plant: &'a Plant, scenario: &Scenario, fidelity: Fidelity) -> TraceRecorder<'a> {
        let dt = scenario.run.dt_s;
        let dense = if fidelity == Fidelity::Emt {
            scenario
                .load
                .iter()
                .skip(1)
                .map(|l| {
                    let a = ((l.t_start_s - DENSE_HALF_WIDTH_S) / dt).round().max(0.0) as u64;
                    (a, ((l.t_start_s + DENSE_HALF_WIDTH_S) / dt).round() as u64)
                })
                .collect()
        } else {
            Vec::new()
        };
        TraceRecorder {
            plant,
            fidelity,
            steps: scenario.steps(),
            record_every: scenario
                .step_index(scenario.run.record_dt_s.unwrap_or(1e-3))
                .max(1),
            dense,
            trace: Trace::new(trace_names(plant.n(), fidelity)),
        }
    }

    pub fn into_trace(self) -> Trace {
        self.trace
    }
}

impl<S: Stepper + ?Sized> Observer<S> for TraceRecorder<'_> {
    fn wants(&self, k: u64) -> bool {
        k.is_multiple_of(self.record_every)
            || k == self.steps
            || self.dense.iter().any(|&(a, b)| k >= a && k <= b)
    }

    fn observe(&mut self, _: u64, stepper: &mut S) -> Result<(), String> {
        let row = trace_row(self.plant, stepper.snapshot()?, self.fidelity);
        self.trace.push(&row);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::native::Loop;

    fn plant_and_scenario() -> (Plant, Scenario) {
        let cfg = design::Config::from_toml_str(include_str!("../../examples/paper.toml")).unwrap();
        let sc = Scenario::from_toml_str(
            "[run]\nt_end_s = 0.2\n[[load]]\nt_start_s = 0.0\nr_ohm = 12.0\n\
             [[load]]\nt_start_s = 0.1\nr_ohm = 8.0\n",
        )
        .unwrap();
        (Plant::new(cfg).unwrap(), sc)
    }

    /// Every `record_dt_s` (1 ms: 13 steps of 1/12800 s), the last step, and in EMT every step
    /// within 40 ms of the load change at 0.1 s (steps 768..=1792).
    #[test]
    fn the_trace_wants_the_record_interval_the_end_and_the_emt_windows() {
        let (plant, sc) = plant_and_scenario();
        let emt = TraceRecorder::new(&plant, &sc, Fidelity::Emt);
        let phasor = TraceRecorder::new(&plant, &sc, Fidelity::Phasor);
        let wants = |r: &TraceRecorder<'_>, k| Observer::<Loop<'static>>::wants(r, k);
        for k in [0, 13, 26, 2560, 768, 1000, 1792] {
            assert!(wants(&emt, k), "{k}");
        }
        for k in [1, 766, 1793, 2559] {
            assert!(!wants(&emt, k), "{k}");
        }
        for k in [768, 1000, 1792] {
            assert!(!wants(&phasor, k), "{k}");
        }
        assert!(wants(&phasor, 2560) && wants(&phasor, 13));
    }
}
