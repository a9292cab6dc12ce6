//! `cascade-fmu bench`: measured costs (DESIGN.md §4) and the references they are measured
//! against, in one run: the controller step in f32 and f64; the network step per fidelity for
//! n = 3, 10, 100, 1000; `fmi2DoStep` + `fmi2GetReal` of each FMU through our importer, side by
//! side with a reference FMU in plain C as trivial as the FMI Reference FMU `Dahlquist`
//! (built here with the C compiler); the paper's Case 1 by co-simulation and natively as
//! real-time factors; the same closed loop written in Python with NumPy/SciPy (with
//! `--python`); the eigenvalues of strings of 3, 100 and 1000 DGs. Wall-clock figures of this
//! machine (each the best of a few repetitions), checked against the targets of issue 9 in
//! `targets`; nothing here asserts anything.

use controller::{Curves, DgLaw, FrontEndState, Measurement};
use importer::master::Value as MValue;
use network::emt::StepMethod;
use network::{Branch, Circuit, Fidelity, Load, NetInputs, StringModel};
use plot::{Corner, Guide, LineChart, Scale, Series};
use serde_json::{json, Value};
use sim::{Loop, Plant, Scenario, SchemeKind};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The C reference FMU and its model description (the importer's test FMU: `x' = -k·x + u`,
/// one explicit Euler step per `fmi2DoStep`).
const DAHLQUIST_C: &str = include_str!("../../importer/tests/c-fmu/dahlquist.c");
const DAHLQUIST_XML: &str = include_str!("../../importer/tests/c-fmu/modelDescription.xml");
/// The Python/SciPy closed loop (`benches/python/phasor_closed_loop.py`).
const PYTHON_LOOP: &str = include_str!("../../benches/python/phasor_closed_loop.py");

/// Parts of the benchmark (`--only`).
pub const SECTIONS: [&str; 6] = [
    "controller",
    "network",
    "fmu",
    "cosim",
    "python",
    "stability",
];

/// What to run.
#[derive(Clone, Debug)]
pub struct Options {
    /// A smoke run: shorter loops, Case 1 over 0.3 s, strings up to 100 DGs for eigenvalues.
    pub quick: bool,
    /// Folder with DgController.fmu and CascadedNetwork.fmu.
    pub fmus: PathBuf,
    /// A Python with NumPy and SciPy for the reference closed loop.
    pub python: Option<PathBuf>,
    /// Where to write the scaling plot (SVG).
    pub plot: Option<PathBuf>,
    /// Sections to run (empty: all).
    pub only: Vec<String>,
    /// Scratch folder (the C reference FMU, the Python script).
    pub work: PathBuf,
    /// The command line, for the record.
    pub command: String,
}

impl Options {
    fn wants(&self, s: &str) -> bool {
        self.only.is_empty() || self.only.iter().any(|o| o == s)
    }
}

/// Best (smallest) of `reps` measurements.
fn best_of(reps: usize, mut f: impl FnMut() -> Result<f64, String>) -> Result<f64, String> {
    let mut best = f64::INFINITY;
    for _ in 0..reps.max(1) {
        best = best.min(f()?);
    }
    Ok(best)
}

// ----- controller ------------------------------------------------------------------------------

fn law_ns_per_step<R: controller::Real>(
    cfg: &design::Config,
    steps: usize,
    instantaneous: bool,
) -> Result<f64, String> {
    let table = cfg.table().map_err(|e| e.to_string())?;
    let (x, g, s) = table.flat::<R>();
    let curves = Curves::new(&x, &g, &s).map_err(|e| format!("{e:?}"))?;
    let params = cfg.params(1, false).convert::<R>();
    let law = DgLaw::new(params, R::from_f64(1.0 / 12_800.0)).map_err(|e| format!("{e:?}"))?;
    let mut st = law.initial_state(&curves, R::ZERO);
    let mut fe = FrontEndState::<R>::default();
    let w = std::f64::consts::TAU * 50.0 / 12_800.0;
    let t0 = Instant::now();
    let mut acc = R::ZERO;
    for k in 0..steps {
        // A slowly varying measurement, so that nothing is constant-folded.
        let o = if instantaneous {
            let ph = w * (k % 12_800) as f64;
            let v = R::from_f64(50.0 * ph.sin());
            let i = R::from_f64(8.0 * (ph - 0.3).sin());
            law.step_instantaneous(&curves, &mut st, &mut fe, v, i)
        } else {
            let i = R::from_f64(6.0 + 0.000_01 * (k % 1000) as f64);
            let m = Measurement {
                i_rms_a: i,
                p_w: R::from_f64(177.0),
                q_var: R::from_f64(60.0),
            };
            law.step(&curves, &mut st, &m)
        };
        acc += o.v_ref_v;
    }
    let ns = t0.elapsed().as_secs_f64() * 1e9 / steps as f64;
    std::hint::black_box(acc);
    Ok(ns)
}

fn controller_section(cfg: &design::Config, quick: bool) -> Result<Value, String> {
    let steps = if quick { 20_000 } else { 400_000 };
    let reps = if quick { 1 } else { 5 };
    Ok(json!({
        "ns_per_step": {
            "f32": best_of(reps, || law_ns_per_step::<f32>(cfg, steps, false))?,
            "f64": best_of(reps, || law_ns_per_step::<f64>(cfg, steps, false))?,
            "f32_instantaneous": best_of(reps, || law_ns_per_step::<f32>(cfg, steps, true))?,
            "f64_instantaneous": best_of(reps, || law_ns_per_step::<f64>(cfg, steps, true))?,
        },
        "notes": "DgLaw::step with (I, P, Q) (phasor fidelity), and step_instantaneous with (v, i) through the SOGI front end (EMT fidelity); 1/12800 s steps",
    }))
}

// ----- network ---------------------------------------------------------------------------------

/// A string of `n` DGs with Table 1's filters and lines, loaded for about 2/3 of its rating.
pub fn string_model(n: usize, fidelity: Fidelity) -> Result<(StringModel, Load), String> {
    let branch = |k: usize| Branch {
        l_f_h: 1.5e-3,
        r_f_ohm: 0.4,
        c_f_f: 20e-6,
        r_d_ohm: 3.3,
        l_line_h: [1.5e-3, 1.6e-3, 1.2e-3][k % 3],
        r_line_ohm: 0.0,
    };
    let circuit = Circuit::new((0..n).map(branch).collect()).map_err(|e| e.to_string())?;
    let w = std::f64::consts::TAU * 50.0;
    let m = StringModel::new(circuit, fidelity, 5e-6, w).map_err(|e| e.to_string())?;
    let load = Load {
        r_ohm: 12.0 * (n as f64 / 3.0),
        l_h: 2e-3,
    };
    Ok((m, load))
}

/// ns per `StringModel::step`; `method`: how EMT advances a held step (default `Auto`).
fn network_ns_per_step(
    n: usize,
    fidelity: Fidelity,
    method: Option<StepMethod>,
    steps: usize,
) -> Result<f64, String> {
    let (mut m, load) = string_model(n, fidelity)?;
    if let (Some(method), Some(emt)) = (method, m.emt_mut()) {
        emt.set_method(method);
    }
    let w = std::f64::consts::TAU * 50.0;
    let v = vec![110.0 / n as f64; n];
    let th = vec![0.0; n];
    let om = vec![w; n];
    let mut vi = vec![0.0; n];
    let dt = 1.0 / 12_800.0;
    let t0 = Instant::now();
    for k in 0..steps {
        let s = (w * k as f64 * dt).sin();
        for x in vi.iter_mut() {
            *x = std::f64::consts::SQRT_2 * 110.0 / n as f64 * s;
        }
        let inp = NetInputs {
            v_rms: &v,
            theta_rad: &th,
            omega_rad_s: &om,
            v_inst: &vi,
            load,
        };
        m.step(dt, &inp).map_err(|e| e.to_string())?;
    }
    Ok(t0.elapsed().as_secs_f64() * 1e9 / steps as f64)
}

pub const STRING_LENGTHS: [usize; 4] = [3, 10, 100, 1000];

fn network_section(quick: bool) -> Result<Value, String> {
    let reps = if quick { 1 } else { 5 };
    let mut out = Vec::new();
    // EMT twice: as users get it (the composite map of the substeps where cheaper, for small
    // strings), and by the substeps alone (the O(n) method, what long strings use).
    let cases = [
        (Fidelity::Phasor, None, "phasor"),
        (Fidelity::Emt, None, "emt"),
        (Fidelity::Emt, Some(StepMethod::Substeps), "emt_substeps"),
    ];
    for (fid, method, label) in cases {
        let mut per_n = serde_json::Map::new();
        let mut per_dg = serde_json::Map::new();
        let mut t = [0.0; 4];
        for (j, n) in STRING_LENGTHS.into_iter().enumerate() {
            // About the same work per measurement for every n.
            let budget = if quick { 100_000 } else { 4_000_000 };
            let steps = (budget / (n * if fid == Fidelity::Emt { 16 } else { 1 })).max(20);
            t[j] = best_of(reps, || network_ns_per_step(n, fid, method, steps))?;
            per_n.insert(n.to_string(), json!(t[j]));
            per_dg.insert(n.to_string(), json!(t[j] / n as f64));
        }
        out.push(json!({
            "fidelity": label,
            "ns_per_step": per_n,
            "ns_per_step_per_dg": per_dg,
            "ratio_1000_over_10": t[3] / t[1],
        }));
    }
    Ok(json!({
        "strings": out,
        "notes": "StringModel::step of 1/12800 s; EMT integrates in substeps of at most 5 µs (16 per step) and meters P, Q, I with SOGIs; emt: network::emt's default method (the composite map of the 16 substeps where its cost model says it is cheaper, built once the load has been constant for 2(p+n) steps, included in the timing), emt_substeps: the substeps alone; Table 1's filters, lines cycling 1.5/1.6/1.2 mH",
    }))
}

// ----- FMU calls through the importer ----------------------------------------------------------

/// Compiles the C reference FMU into `dir` and packs `dir/Dahlquist.fmu`.
pub fn build_dahlquist(dir: &Path) -> Result<PathBuf, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let src = dir.join("dahlquist.c");
    std::fs::write(&src, DAHLQUIST_C).map_err(|e| format!("{}: {e}", src.display()))?;
    let so = dir.join("dahlquist.so");
    let cc = std::env::var("CC").unwrap_or_else(|_| "gcc".into());
    let status = Command::new(&cc)
        .args(["-shared", "-fPIC", "-O2", "-fvisibility=hidden", "-o"])
        .arg(&so)
        .arg(&src)
        .status()
        .map_err(|e| format!("cannot run the C compiler `{cc}` (set CC): {e}"))?;
    if !status.success() {
        return Err(format!("`{cc}` could not build the reference FMU"));
    }
    let bytes = std::fs::read(&so).map_err(|e| format!("{}: {e}", so.display()))?;
    let zip = cascade_package::fmu::zip_bytes(vec![
        (
            "modelDescription.xml".into(),
            DAHLQUIST_XML.as_bytes().to_vec(),
        ),
        ("binaries/linux64/dahlquist.so".into(), bytes),
    ])?;
    let fmu = dir.join("Dahlquist.fmu");
    std::fs::write(&fmu, zip).map_err(|e| format!("{}: {e}", fmu.display()))?;
    Ok(fmu)
}

/// The loop a master runs on one FMU, the same for every FMU: `fmi2DoStep(t, 1/12800 s)`
/// followed by `fmi2GetReal` of one output. Parameters are set before initialisation, inputs
/// once after it.
pub struct CallLoop {
    inst: importer::Instance,
    out_vr: [u32; 1],
    out: [f64; 1],
    t: f64,
    dt: f64,
}

impl CallLoop {
    pub fn new(
        fmu_path: &Path,
        params: &[(&str, MValue)],
        inputs: &[(&str, f64)],
        output: &str,
    ) -> Result<CallLoop, String> {
        let e = |x: &dyn std::fmt::Display| format!("{}: {x}", fmu_path.display());
        let fmu = importer::Fmu::open(fmu_path).map_err(|x| e(&x))?;
        let inst = fmu.instantiate("bench", false, false).map_err(|x| e(&x))?;
        for (name, v) in params {
            let vr = fmu.vr(name).map_err(|x| e(&x))?.value_reference;
            match v {
                MValue::Real(x) => inst.set_real(&[vr], &[*x]).map(|_| ()),
                MValue::Integer(x) => inst.set_integer(&[vr], &[*x]).map(|_| ()),
                _ => Ok(()),
            }
            .map_err(|x| e(&x))?;
        }
        inst.setup_experiment(None, 0.0, None).map_err(|x| e(&x))?;
        inst.enter_initialization_mode().map_err(|x| e(&x))?;
        inst.exit_initialization_mode().map_err(|x| e(&x))?;
        for (name, v) in inputs {
            let vr = fmu.real_vr(name).map_err(|x| e(&x))?;
            inst.set_real(&[vr], &[*v]).map_err(|x| e(&x))?;
        }
        let out_vr = [fmu.real_vr(output).map_err(|x| e(&x))?];
        Ok(CallLoop {
            inst,
            out_vr,
            out: [0.0],
            t: 0.0,
            dt: 1.0 / 12_800.0,
        })
    }

    /// One `fmi2DoStep` + `fmi2GetReal`; the output's value.
    #[inline]
    pub fn call(&mut self) -> Result<f64, String> {
        let e = |x: importer::FmiError| x.to_string();
        self.inst.do_step(self.t, self.dt, true).map_err(e)?;
        self.inst
            .get_real_into(&self.out_vr, &mut self.out)
            .map_err(e)?;
        self.t += self.dt;
        Ok(self.out[0])
    }

    /// ns per call over `steps` calls.
    pub fn ns_per_call(&mut self, steps: usize) -> Result<f64, String> {
        let t0 = Instant::now();
        let mut acc = 0.0;
        for _ in 0..steps {
            acc += self.call()?;
        }
        std::hint::black_box(acc);
        Ok(t0.elapsed().as_secs_f64() * 1e9 / steps as f64)
    }
}

/// The FMUs' [`CallLoop`]s by name, and the C reference's (or why it could not be built).
pub type CallLoops = (Vec<(&'static str, CallLoop)>, Result<CallLoop, String>);

/// The FMUs of `fmus` and the reference (built into `work`) as [`CallLoop`]s, named: the
/// controller in both fidelities at an operating point of the paper's system, the network in
/// both, and `Dahlquist_c_reference` (or the reason it could not be built).
pub fn call_loops(fmus: &Path, work: &Path) -> Result<CallLoops, String> {
    let dg = fmus.join("DgController.fmu");
    let net = fmus.join("CascadedNetwork.fmu");
    let dg_params = |fid: i32| {
        vec![
            ("dg_index", MValue::Integer(2)),
            ("fidelity", MValue::Integer(fid)),
        ]
    };
    let net_in: Vec<(String, f64)> = (1..=3)
        .flat_map(|k| {
            [
                (format!("V_ref_{k}"), 36.7),
                (format!("theta_{k}"), 0.1 * k as f64),
                (format!("omega_{k}"), 314.0),
                (format!("v_ref_{k}"), 50.0),
            ]
        })
        .collect();
    let net_in: Vec<(&str, f64)> = net_in.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let net_params = |fid: i32| vec![("fidelity", MValue::Integer(fid))];
    let phasor_in = [("I", 6.0), ("P", 177.0), ("Q", 60.0)];
    let emt_in = [("v", 50.0), ("i", 8.0)];
    let loops = vec![
        (
            "DgController_phasor",
            CallLoop::new(&dg, &dg_params(1), &phasor_in, "f")?,
        ),
        (
            "DgController_emt",
            CallLoop::new(&dg, &dg_params(2), &emt_in, "f")?,
        ),
        (
            "CascadedNetwork_phasor",
            CallLoop::new(&net, &net_params(1), &net_in, "I")?,
        ),
        (
            "CascadedNetwork_emt",
            CallLoop::new(&net, &net_params(2), &net_in, "I")?,
        ),
    ];
    // u = k: x tends to 1 instead of decaying into subnormal numbers (whose arithmetic is slow)
    // over the many millions of calls criterion makes.
    let reference = build_dahlquist(&work.join("dahlquist"))
        .and_then(|p| CallLoop::new(&p, &[("k", MValue::Real(1.0))], &[("u", 1.0)], "x"));
    Ok((loops, reference))
}

fn fmu_section(opts: &Options) -> Result<Value, String> {
    let (steps, reps) = if opts.quick {
        (20_000, 1)
    } else {
        (200_000, 5)
    };
    let (loops, reference) = call_loops(&opts.fmus, &opts.work)?;
    let mut per_call = serde_json::Map::new();
    for (name, mut l) in loops {
        // The EMT network integrates 16 substeps per call: fewer calls for the same time.
        let n = if name == "CascadedNetwork_emt" {
            steps / 4
        } else {
            steps
        };
        per_call.insert(name.into(), json!(best_of(reps, || l.ns_per_call(n))?));
    }
    let dg = per_call["DgController_phasor"].as_f64().unwrap_or(f64::NAN);
    let mut v = json!({
        "ns_per_call": per_call,
        "notes": "fmi2DoStep(t, 1/12800 s) + fmi2GetReal of one output (f, I, x) per call, through importer::Instance, inputs set once; Dahlquist: the C reference FMU (importer/tests/c-fmu/dahlquist.c, x' = -k x + u with k = u = 1, one explicit Euler step), compiled with `$CC -O2` here",
    });
    match reference {
        Ok(mut r) => {
            let ns = best_of(reps, || r.ns_per_call(steps))?;
            v["ns_per_call"]["Dahlquist_c_reference"] = json!(ns);
            v["ratio_dg_controller_over_dahlquist"] = json!(dg / ns);
        }
        Err(e) => v["reference_error"] = json!(e),
    }
    Ok(v)
}

// ----- Case 1 ----------------------------------------------------------------------------------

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
fn cosim_seconds(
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
fn native_seconds(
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
            1.0 / 12_800.0,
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
            1.0 / 12_800.0,
            "the controller's sampling, as EMT fidelity needs",
        ),
    ]
}

fn cosim_section(cfg: &design::Config, opts: &Options) -> Result<Value, String> {
    let plant = Plant::new(cfg.clone())?;
    let t_end = if opts.quick { 0.3 } else { 3.0 };
    let reps = if opts.quick { 1 } else { 3 };
    let fine = case1(1.0 / 12_800.0, t_end)?;
    // The 1/12800 s reference of each fidelity, run once (not timed) for all coarser steps.
    let mut references: Vec<(Fidelity, Samples)> = Vec::new();
    let mut runs = Vec::new();
    for (fid, dt, why) in case1_runs() {
        let sc = case1(dt, t_end)?;
        let fmu_s = cosim_seconds(&opts.fmus, &plant, &sc, fid, reps)?;
        let (native_s, _) = native_seconds(&plant, &sc, fid, reps)?;
        let steps = (t_end / dt).round();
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
            "deviation_from_fine": deviation,
        }));
    }
    Ok(json!({
        "runs": runs,
        "notes": "Case 1 (examples/paper-case1.toml), optimal scheme. fmu: 3 × DgController.fmu + CascadedNetwork.fmu stepped by importer::master::System (Gauss-Seidel), instantiation and initialisation not timed; native: sim::Loop (the same code without FMI). Real-time factor = simulated time / wall-clock time; deviation_from_fine: the native run at this step against the native run at 1/12800 s, at every time both reach (not timed)",
    }))
}

// ----- Python / SciPy reference ----------------------------------------------------------------

fn python_section(cfg: &design::Config, opts: &Options, python: &Path) -> Result<Value, String> {
    let dir = opts.work.join("python");
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let script = dir.join("phasor_closed_loop.py");
    let config = dir.join("paper.toml");
    let scenario = dir.join("paper-case1.toml");
    for (p, text) in [
        (&script, PYTHON_LOOP),
        (&config, crate::simulate::PAPER_CONFIG),
        (&scenario, crate::simulate::PAPER_CASE1),
    ] {
        std::fs::write(p, text).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    let t_end = if opts.quick { 0.3 } else { 3.0 };
    let dt = 1.0 / 12_800.0;
    let out = Command::new(python)
        .arg(&script)
        .arg("--config")
        .arg(&config)
        .arg("--scenario")
        .arg(&scenario)
        .args(["--dt", &format!("{dt:e}"), "--t-end", &format!("{t_end}")])
        .output()
        .map_err(|e| format!("cannot run {}: {e}", python.display()))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(format!(
            "{} {}: {}",
            python.display(),
            script.display(),
            err.lines().last().unwrap_or("failed")
        ));
    }
    let py: Value = serde_json::from_slice(&out.stdout)
        .map_err(|e| format!("the Python reference printed no JSON: {e}"))?;
    let loop_s = py["loop_s"].as_f64().ok_or("no loop_s from Python")?;
    // Ours on the same scenario: natively (and its end state, to compare) and by FMUs.
    let plant = Plant::new(cfg.clone())?;
    let sc = case1(dt, t_end)?;
    let (native_s, snap) = native_seconds(&plant, &sc, Fidelity::Phasor, 1)?;
    let fmu_s = cosim_seconds(&opts.fmus, &plant, &sc, Fidelity::Phasor, 1)?;
    let nums = |k: &str| -> Vec<f64> {
        py[k]
            .as_array()
            .map(|a| a.iter().filter_map(Value::as_f64).collect())
            .unwrap_or_default()
    };
    let (f_py, p_py) = (nums("f_hz"), nums("p_w"));
    let ok = f_py.len() == plant.n() && p_py.len() == plant.n();
    let df = (0..plant.n())
        .map(|k| (f_py.get(k).copied().unwrap_or(f64::NAN) - snap.out[k].f_hz).abs())
        .fold(0.0, f64::max);
    let dp = (0..plant.n())
        .map(|k| (p_py.get(k).copied().unwrap_or(f64::NAN) - snap.p_w[k]).abs() / snap.p_w[k].abs())
        .fold(0.0, f64::max);
    Ok(json!({
        "python": py,
        "t_end_s": t_end,
        "dt_s": dt,
        "loop_s": loop_s,
        "real_time_factor": t_end / loop_s,
        "ours_native_s": native_s,
        "ours_fmu_s": fmu_s,
        "python_over_native": loop_s / native_s,
        "python_over_fmu": loop_s / fmu_s,
        "agreement": {
            "max_abs_f_difference_hz": if ok { json!(df) } else { Value::Null },
            "max_rel_p_difference": if ok { json!(dp) } else { Value::Null },
            "tolerance": "1e-9 Hz and 1e-9 relative",
            "agrees": ok && df <= 1e-9 && dp <= 1e-9,
        },
        "notes": "benches/python/phasor_closed_loop.py: Case 1, phasor fidelity, the same model written with NumPy (network, law) and SciPy (brentq economic dispatch behind the curves); loop_s is its time loop only (the curves take setup_s); compared with our native simulation at the end of the run",
    }))
}

// ----- eigenvalues -----------------------------------------------------------------------------

fn stability_section(cfg: &design::Config, quick: bool) -> Result<Value, String> {
    let load = stability::tradeoff::case1_loads(cfg)
        .first()
        .map(|c| c.load())
        .ok_or("no Case 1 load")?;
    let ns: &[usize] = if quick { &[3, 100] } else { &[3, 100, 1000] };
    let mut runs = Vec::new();
    for &n in ns {
        for model in [stability::Model::Paper, stability::Model::Full] {
            let t0 = Instant::now();
            let r = stability::string_scaling(cfg, n, model, &load, false)
                .map_err(|e| format!("eigenvalues of {n} DGs ({}): {e}", model.name()))?;
            let total = t0.elapsed().as_secs_f64();
            let mut v = serde_json::to_value(&r).map_err(|e| e.to_string())?;
            v["total_s"] = json!(total);
            runs.push(v);
        }
    }
    Ok(json!({
        "runs": runs,
        "notes": "stability::string_scaling: a string of n DGs (Table 1 scaled so the total stays the same) at Case 1's first load, with its filters' resistance; all 3n eigenvalues of [ΔP_f, ΔQ_f, Δδ]. paper: eqs. 21-26 corrected, via the n × n reduced matrix above 30 DGs; full: numerical linearisation of the whole closed loop. total_s includes the equilibrium and the matrix",
    }))
}

// ----- targets, machine, plot ------------------------------------------------------------------

fn target(what: &str, goal: &str, measured: Option<f64>, met: Option<bool>) -> Value {
    json!({"what": what, "target": goal, "measured": measured, "met": met})
}

fn targets(v: &Value) -> Vec<Value> {
    let mut t = Vec::new();
    let f = |p: &str| v.pointer(p).and_then(Value::as_f64);
    let r = f("/fmu/ratio_dg_controller_over_dahlquist");
    t.push(target(
        "DgController fmi2DoStep+fmi2GetReal / Dahlquist (C) per call",
        "<= 1.0",
        r,
        r.map(|x| x <= 1.0),
    ));
    if let Some(strings) = v.pointer("/network/strings").and_then(Value::as_array) {
        for s in strings {
            let x = s["ratio_1000_over_10"].as_f64();
            let name = match s["fidelity"].as_str().unwrap_or("?") {
                "emt_substeps" => "emt, by the substep method alone",
                other => other,
            };
            t.push(target(
                &format!("network step t(1000)/t(10), {name}"),
                "<= 110",
                x,
                x.map(|x| x <= 110.0),
            ));
        }
    }
    if let Some(runs) = v.pointer("/cosim/runs").and_then(Value::as_array) {
        for r in runs {
            let x = r.pointer("/fmu/real_time_factor").and_then(Value::as_f64);
            let fid = r["fidelity"].as_str().unwrap_or("?");
            let goal = if fid == "emt" { 100.0 } else { 10_000.0 };
            t.push(target(
                &format!(
                    "Case 1 co-simulation real-time factor, {fid}, step {} s",
                    r["dt_s"]
                ),
                &format!(">= {goal}"),
                x,
                x.map(|x| x >= goal),
            ));
        }
    }
    if let Some(runs) = v.pointer("/stability/runs").and_then(Value::as_array) {
        for r in runs.iter().filter(|r| r["n"] == 1000) {
            let x = r["total_s"].as_f64();
            t.push(target(
                &format!(
                    "eigenvalues of the 1000-DG string ({} states), {} model, s",
                    r["states"], r["model"]
                ),
                "<= 30",
                x,
                x.map(|x| x <= 30.0),
            ));
        }
    }
    t
}

fn machine() -> Value {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, m)| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into());
    let kernel = std::fs::read_to_string("/proc/sys/kernel/osrelease")
        .map(|s| s.trim().to_string())
        .unwrap_or_default();
    json!({
        "cpu": cpu,
        "cores": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        "os": format!("{} {kernel}", std::env::consts::OS),
        "rustc": env!("CASCADE_RUSTC_VERSION"),
        "profile": if cfg!(debug_assertions) { "debug" } else { "release" },
    })
}

/// Log-log plot of the network step cost against n (the `network` part of the bench's JSON),
/// every fidelity, with a line ∝ n.
pub fn scaling_plot(path: &Path, network: &Value) -> Result<(), String> {
    let mut lines: Vec<Series> = Vec::new();
    let mut guides: Vec<Guide> = Vec::new();
    for s in network["strings"].as_array().into_iter().flatten() {
        let name = s["fidelity"].as_str().unwrap_or("?").to_string();
        let pts: Vec<(f64, f64)> = STRING_LENGTHS
            .iter()
            .filter_map(|n| Some((*n as f64, s["ns_per_step"][n.to_string()].as_f64()?)))
            .collect();
        // The linear-cost line through the n = 10 point.
        if let Some(&(n10, t10)) = pts.iter().find(|p| p.0 == 10.0) {
            guides.push(Guide {
                line: lines.len(),
                series: (
                    format!("{name}: ∝ n through n = 10"),
                    vec![(3.0, t10 * 3.0 / n10), (1000.0, t10 * 100.0)],
                ),
            });
        }
        lines.push((name, pts));
    }
    if lines.iter().all(|l| l.1.is_empty()) {
        return Err("no network figures to plot".into());
    }
    plot::lines_svg(
        path,
        &LineChart {
            title: "network step cost against string length (1/12800 s step)",
            x_label: "DGs in the string, n",
            y_label: "ns per step",
            x_scale: Scale::Log,
            y_scale: Scale::Log,
            x_range: Some((2.0, 1500.0)),
            lines: &lines,
            guides: &guides,
            legend: Corner::UpperLeft,
        },
    )
    .map_err(String::from)
}

/// Runs the benchmarks (see the module docs).
pub fn bench(cfg: &design::Config, opts: &Options) -> Result<Value, String> {
    let mut v = json!({
        "machine": machine(),
        "command": opts.command,
        "quick": opts.quick,
    });
    if opts.wants("controller") {
        v["controller"] = controller_section(cfg, opts.quick)?;
    }
    if opts.wants("network") {
        v["network"] = network_section(opts.quick)?;
    }
    if opts.wants("fmu") {
        v["fmu"] = fmu_section(opts)?;
    }
    if opts.wants("cosim") {
        v["cosim"] = cosim_section(cfg, opts)?;
    }
    if opts.wants("python") {
        v["python_reference"] = match &opts.python {
            Some(py) => python_section(cfg, opts, py).unwrap_or_else(|e| json!({"error": e})),
            None => json!({"skipped": "no --python given"}),
        };
    }
    if opts.wants("stability") {
        v["stability"] = stability_section(cfg, opts.quick)?;
    }
    v["targets"] = Value::Array(targets(&v));
    if let Some(p) = &opts.plot {
        scaling_plot(p, &v["network"])?;
        v["plot"] = json!(p.display().to_string());
    }
    Ok(v)
}
