//! `fmi2DoStep` + `fmi2GetReal` of each FMU through our importer, beside a reference FMU in
//! plain C as trivial as the FMI Reference FMU `Dahlquist` (compiled here), ns per call.

use controller::SAMPLE_PERIOD_S;
use importer::master::Value as MValue;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use super::{best_of, Options};

/// The C reference FMU and its model description (the importer's test FMU: `x' = -k·x + u`,
/// one explicit Euler step per `fmi2DoStep`).
const DAHLQUIST_C: &str = include_str!("../../../fmi/importer/tests/c-fmu/dahlquist.c");
const DAHLQUIST_XML: &str = include_str!("../../../fmi/importer/tests/c-fmu/modelDescription.xml");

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
            dt: SAMPLE_PERIOD_S,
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

pub(super) fn section(opts: &Options) -> Result<Value, String> {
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
        "notes": "fmi2DoStep(t, 1/12800 s) + fmi2GetReal of one output (f, I, x) per call, through importer::Instance, inputs set once; Dahlquist: the C reference FMU (fmi/importer/tests/c-fmu/dahlquist.c, x' = -k x + u with k = u = 1, one explicit Euler step), compiled with `$CC -O2` here",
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
