//! The paper's Case 1 by co-simulation of the FMUs and natively, as real-time factors, at
//! several communication steps, with each coarse step's deviation from the 1/12800 s run.

use controller::SAMPLE_PERIOD_S;
use network::Fidelity;
use serde_json::{json, Value};
use sim::{Loop, Plant, Scenario, SchemeKind};
use std::path::Path;
use std::time::Instant;

use super::{best_of, Options};

/// Case 1 with another step and end time.
pub fn case1(dt: f64, t_end: f64) -> Result<Scenario, String> {
    let mut sc =
        Scenario::from_toml_str(crate::simulate::PAPER_CASE1).map_err(|e| e.to_string())?;
    sc.run.dt_s = dt;
    sc.run.t_end_s = t_end;
    Ok(sc)
}

/// Wall-clock seconds of `steps` communication steps of the FMUs under our Gauss–Seidel
/// master (instantiation and initialisation not included).
pub(super) fn cosim_seconds(
    fmus: &Path,
    plant: &Plant,
    sc: &Scenario,
    fid: Fidelity,
    reps: usize,
) -> Result<f64, String> {
    let steps = (sc.run.t_end_s / sc.run.dt_s).round() as u64;
    best_of(reps, || {
        let mut sys = crate::cosim::system(fmus, plant, sc, fid, SchemeKind::Optimal)?;
        sys.initialize(0.0, sc.run.t_end_s)
            .map_err(|e| e.to_string())?;
        let t0 = Instant::now();
        for _ in 0..steps {
            sys.step(sc.run.dt_s).map_err(|e| e.to_string())?;
        }
        let s = t0.elapsed().as_secs_f64();
        sys.terminate().map_err(|e| e.to_string())?;
        Ok(s)
    })
}

/// Wall-clock seconds of the native closed loop over the same steps, and its final state.
pub(super) fn native_seconds(
    plant: &Plant,
    sc: &Scenario,
    fid: Fidelity,
    reps: usize,
) -> Result<(f64, sim::Snapshot), String> {
    let steps = (sc.run.t_end_s / sc.run.dt_s).round() as u64;
    let flat = plant.table.flat::<f64>();
    let mut last = None;
    let s = best_of(reps, || {
        let mut lp = Loop::new(plant, sc, &flat, SchemeKind::Optimal, fid)?;
        let t0 = Instant::now();
        for _ in 0..steps {
            lp.advance()?;
        }
        let s = t0.elapsed().as_secs_f64();
        last = Some(lp.snapshot().clone());
        Ok(s)
    })?;
    Ok((s, last.expect("at least one repetition")))
}

/// A native run of Case 1, per step: time, each DG's frequency (Hz) and power (W).
type Samples = Vec<(f64, Vec<f64>, Vec<f64>)>;

fn native_samples(plant: &Plant, sc: &Scenario, fid: Fidelity) -> Result<Samples, String> {
    let flat = plant.table.flat::<f64>();
    let mut lp = Loop::new(plant, sc, &flat, SchemeKind::Optimal, fid)?;
    let steps = (sc.run.t_end_s / sc.run.dt_s).round() as u64;
    let mut v = Vec::with_capacity(steps as usize);
    for _ in 0..steps {
        lp.advance()?;
        let s = lp.snapshot();
        v.push((s.t_s, s.out.iter().map(|o| o.f_hz).collect(), s.p_w.clone()));
    }
    Ok(v)
}

/// How far a native run at a coarser communication step (`coarse`) is from the run at the
/// scenario's 1/12800 s (`reference`), over the whole run: the largest |Δf| (Hz) and
/// |ΔP|/max(|P|, 1 W) of any DG at every time both runs reach (the coarse step's multiples
/// that are also multiples of 1/12800 s to 1e-9 s), and the time of the largest |Δf|.
fn deviation_from_fine(reference: &Samples, reference_dt_s: f64, coarse: &Samples) -> Value {
    let (mut df, mut dp, mut at, mut compared) = (0.0f64, 0.0f64, 0.0, 0usize);
    let mut j = 0;
    for (t, f, p) in coarse {
        while j + 1 < reference.len() && reference[j].0 < t - 1e-9 {
            j += 1;
        }
        let (tr, fr, pr) = &reference[j];
        if (tr - t).abs() > 1e-9 {
            continue;
        }
        compared += 1;
        for k in 0..f.len() {
            let d = (f[k] - fr[k]).abs();
            if d > df {
                df = d;
                at = *t;
            }
            dp = dp.max((p[k] - pr[k]).abs() / pr[k].abs().max(1.0));
        }
    }
    json!({
        "compared_times": compared,
        "max_abs_df_hz": df,
        "at_t_s": at,
        "max_rel_dp": dp,
        "reference_dt_s": reference_dt_s,
    })
}

/// The co-simulation runs of Case 1: (fidelity, communication step).
fn case1_runs() -> [(Fidelity, f64, &'static str); 4] {
    [
        (
            Fidelity::Phasor,
            SAMPLE_PERIOD_S,
            "the scenario's step (the paper's 12.8 kHz sampling)",
        ),
        (
            Fidelity::Phasor,
            1e-3,
            "1 ms, the step docs/plant-cosimulation.md gives for phasor fidelity",
        ),
        (
            Fidelity::Phasor,
            1e-2,
            "10 ms: half a 50 Hz cycle, about the shortest time a phasor model resolves",
        ),
        (
            Fidelity::Emt,
            SAMPLE_PERIOD_S,
            "the controller's sampling, as EMT fidelity needs",
        ),
    ]
}

pub(super) fn section(cfg: &design::Config, opts: &Options) -> Result<Value, String> {
    let plant = Plant::new(cfg.clone())?;
    let t_end = if opts.quick { 0.3 } else { 3.0 };
    let reps = if opts.quick { 1 } else { 3 };
    let fine = case1(SAMPLE_PERIOD_S, t_end)?;
    // The 1/12800 s reference of each fidelity, run once (not timed) for all coarser steps.
    let mut references: Vec<(Fidelity, Samples)> = Vec::new();
    let mut runs = Vec::new();
    for (fid, dt, why) in case1_runs() {
        let sc = case1(dt, t_end)?;
        let fmu_s = cosim_seconds(&opts.fmus, &plant, &sc, fid, reps)?;
        let (native_s, _) = native_seconds(&plant, &sc, fid, reps)?;
        let steps = (t_end / dt).round();
        // The FMUs one communication step calls: one DgController per DG and the network.
        let fmus = plant.n() + 1;
        let deviation = if dt > fine.run.dt_s {
            if !references.iter().any(|(f, _)| *f == fid) {
                references.push((fid, native_samples(&plant, &fine, fid)?));
            }
            let reference = &references
                .iter()
                .find(|(f, _)| *f == fid)
                .expect("pushed")
                .1;
            deviation_from_fine(reference, fine.run.dt_s, &native_samples(&plant, &sc, fid)?)
        } else {
            Value::Null
        };
        runs.push(json!({
            "fidelity": fid.name(),
            "dt_s": dt,
            "step": why,
            "t_end_s": t_end,
            "steps": steps,
            "fmu": {"wall_s": fmu_s, "real_time_factor": t_end / fmu_s, "us_per_step": fmu_s * 1e6 / steps},
            "native": {"wall_s": native_s, "real_time_factor": t_end / native_s, "us_per_step": native_s * 1e6 / steps},
            "fmu_over_native": fmu_s / native_s,
            "fmu_steps_per_step": fmus,
            "overhead_ns_per_fmu_step": (fmu_s - native_s) * 1e9 / (steps * fmus as f64),
            "deviation_from_fine": deviation,
        }));
    }
    Ok(json!({
        "runs": runs,
        "notes": "Case 1 (examples/paper-case1.toml), optimal scheme. fmu: 3 × DgController.fmu + CascadedNetwork.fmu stepped by importer::master::System (Gauss-Seidel), instantiation and initialisation not timed; native: sim::Loop (the same code without FMI). Real-time factor = simulated time / wall-clock time; overhead_ns_per_fmu_step: (fmu - native wall time) / (steps x FMUs), what the master and the FMI layer add to each FMU's step (issue 19's target: <= 25 ns, i.e. fmu_over_native <= 1.25); deviation_from_fine: the native run at this step against the native run at 1/12800 s, at every time both reach (not timed)",
    }))
}
