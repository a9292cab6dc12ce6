//! Scenarios, the native closed-loop simulation and its summaries.
//!
//! The native simulation ([`native::Loop`]) runs the controller core and the network
//! physics directly, in the order of a Gauss–Seidel co-simulation master with the
//! controllers first; the FMU co-simulation of the same system must give the same numbers.

pub mod csv;
pub mod native;
pub mod scenario;
pub mod summary;

pub use native::{Fidelity, Loop, Plant, SchemeKind, Snapshot, Trace};
pub use scenario::Scenario;
pub use summary::IntervalSummary;

/// The result of a run.
#[derive(Clone, Debug)]
pub struct RunResult {
    pub trace: Trace,
    pub summary: Vec<IntervalSummary>,
}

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

/// The steady state at the end of an interval from a snapshot there.
pub fn summarise(plant: &Plant, t_start: f64, t_end: f64, s: &Snapshot) -> IntervalSummary {
    let total: f64 = s.p_w.iter().sum();
    let tagc_now = tagc(plant, &s.p_w);
    let optimal = plant
        .cfg
        .problem()
        .ok()
        .and_then(|pb| pb.solve(total).ok())
        .map_or(f64::NAN, |d| d.total_cost);
    let f: Vec<f64> = s.out.iter().map(|o| o.f_hz).collect();
    let f_max = f.iter().cloned().fold(f64::MIN, f64::max);
    let f_min = f.iter().cloned().fold(f64::MAX, f64::min);
    // Undefined (NaN, `null` in summary.json) when no net active power flows: an open circuit
    // (all 0), or a short circuit at the PCC without line resistance (ΣP is rounding noise).
    let apparent: f64 = s.p_w.iter().zip(&s.q_var).map(|(p, q)| p.hypot(*q)).sum();
    let share_error = if total.abs() > 1e-6 * apparent {
        s.p_w
            .iter()
            .zip(&s.out)
            .map(|(p, o)| (p / total - o.phi).abs())
            .fold(0.0, f64::max)
    } else {
        f64::NAN
    };
    IntervalSummary {
        t_start,
        t_end,
        p: s.p_w.clone(),
        q: s.q_var.clone(),
        f,
        phi: s.out.iter().map(|o| o.phi).collect(),
        p_load: s.p_load_w,
        q_load: s.q_load_var,
        tagc: tagc_now,
        tagc_optimal: optimal,
        tagc_gap: tagc_now - optimal,
        f_spread_hz: f_max - f_min,
        share_error,
        synchronised: f_max - f_min <= 1e-6,
    }
}

/// Runs a scenario natively; `progress` is called with the fraction done.
pub fn run(
    plant: &Plant,
    scenario: &Scenario,
    scheme: SchemeKind,
    fidelity: Fidelity,
    progress: &mut dyn FnMut(f64),
) -> Result<RunResult, String> {
    let flat = plant.table.flat::<f64>();
    let mut lp = Loop::new(plant, scenario, &flat, scheme, fidelity)?;
    let dt = scenario.run.dt_s;
    let steps = (scenario.run.t_end_s / dt).round() as u64;
    let record_every = ((scenario.run.record_dt_s.unwrap_or(1e-3) / dt).round() as u64).max(1);
    let intervals = scenario.intervals();
    // The step index at which each interval ends (its last sample is its steady state).
    let ends: Vec<u64> = intervals
        .iter()
        .map(|(_, e, _)| ((e / dt).round() as u64).min(steps))
        .collect();
    let mut trace = Trace {
        names: trace_names(plant.n(), fidelity),
        rows: vec![trace_row(plant, lp.snapshot(), fidelity)],
    };
    let mut summary = Vec::new();
    let report_every = (steps / 100).max(1);
    // EMT waveforms are recorded at every step for 40 ms around each load change (the
    // paper's Fig. 7), elsewhere at the record interval.
    let dense: Vec<(u64, u64)> = if fidelity == Fidelity::Emt {
        scenario
            .load
            .iter()
            .skip(1)
            .map(|l| {
                let a = ((l.t_start_s - 0.04) / dt).round().max(0.0) as u64;
                (a, ((l.t_start_s + 0.04) / dt).round() as u64)
            })
            .collect()
    } else {
        Vec::new()
    };
    for k in 1..=steps {
        lp.advance()?;
        let in_window = dense.iter().any(|&(a, b)| k >= a && k <= b);
        if in_window || k % record_every == 0 || k == steps {
            trace.rows.push(trace_row(plant, lp.snapshot(), fidelity));
        }
        for (j, &e) in ends.iter().enumerate() {
            if e == k {
                summary.push(summarise(
                    plant,
                    intervals[j].0,
                    intervals[j].1,
                    lp.snapshot(),
                ));
            }
        }
        if k % report_every == 0 {
            progress(k as f64 / steps as f64);
        }
    }
    Ok(RunResult { trace, summary })
}
