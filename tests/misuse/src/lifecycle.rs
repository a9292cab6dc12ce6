//! The programs valgrind runs: many complete lifecycles of each FMU through the raw FMI
//! functions, and through the `importer` crate's safe API (open the archive, run, drop).

use std::path::Path;

use model_description::Causality;

use crate::cases::{run, Scenario};
use crate::harness::{Inst, Target, ERROR};

/// `count` × (instantiate, setup, inputs, initialise, `steps` steps with all outputs read, FMU
/// state get/serialise/deserialise/set/free, terminate, a refused call, free) on one FMU.
pub fn raw_lifecycles(path: &Path, count: usize, steps: usize) -> Result<String, String> {
    let t = Target::open(path)?;
    for k in 0..count {
        let inst = Inst::new(&t, &format!("life{k}"))?;
        let sc = Scenario::varied(&t, k as u32, steps);
        let trace = run(&inst, &sc)?;
        if t.cs.can_get_and_set_fmu_state && t.cs.can_serialize_fmu_state {
            let mut s = std::ptr::null_mut();
            let bytes = &trace.state;
            inst.ok(
                "fmi2DeSerializeFMUstate",
                inst.deserialize(Some(bytes), bytes.len(), &mut s),
            )?;
            inst.ok("fmi2SetFMUstate", inst.set_state(s))?;
            inst.ok("fmi2FreeFMUstate", inst.free_state(&mut s))?;
        }
        inst.ok("fmi2Terminate", inst.terminate())?;
        // A refused call (its message is allocated and logged), then free in *error*.
        inst.expect(
            "fmi2DoStep after fmi2Terminate",
            inst.do_step(0.0, t.step),
            &[ERROR],
        )?;
    }
    Ok(format!(
        "lifecycles {}: {count} x (instantiate, initialise, {steps} steps, FMU state round trip, terminate, refused call, free)",
        t.name
    ))
}

/// `opens` × (`importer::Fmu::open` of the archive, then `count / opens` × (instantiate,
/// initialise, `steps` steps, FMU state round trip, terminate, drop of the instance), then drop
/// of the FMU, which unloads the binary and removes the extracted files), with the safe API.
pub fn importer_lifecycles(
    path: &Path,
    opens: usize,
    count: usize,
    steps: usize,
) -> Result<String, String> {
    let opens = opens.max(1);
    let per_open = count.div_ceil(opens);
    let mut name = String::new();
    for o in 0..opens {
        let fmu = importer::Fmu::open(path).map_err(|e| e.to_string())?;
        name = fmu.model_identifier().to_string();
        for k in 0..per_open {
            safe_lifecycle(&fmu, &format!("importer{o}-{k}"), steps)?;
        }
    }
    Ok(format!(
        "importer {name}: {opens} x (open the archive, {per_open} x (instantiate, initialise, {steps} steps, FMU state round trip, terminate, drop), drop)"
    ))
}

fn safe_lifecycle(fmu: &importer::Fmu, instance: &str, steps: usize) -> Result<(), String> {
    let md = fmu.model_description();
    let pick = |c: Causality| -> Vec<u32> {
        md.variables()
            .iter()
            .filter(|v| {
                v.effective_causality() == c && v.type_kind() == model_description::TypeKind::Real
            })
            .map(|v| v.value_reference)
            .collect()
    };
    let (inputs, outputs) = (pick(Causality::Input), pick(Causality::Output));
    let h = md
        .default_experiment
        .as_ref()
        .and_then(|d| d.step_size)
        .unwrap_or(1e-4);
    let starts: Vec<f64> = inputs
        .iter()
        .map(|vr| {
            md.variables()
                .iter()
                .find(|v| v.value_reference == *vr)
                .and_then(|v| match &v.ty {
                    model_description::VariableType::Real(r) => r.start,
                    _ => None,
                })
                .filter(|x| *x != 0.0)
                .unwrap_or(1.0)
        })
        .collect();
    let inst = fmu
        .instantiate(instance, false, false)
        .map_err(|e| e.to_string())?;
    let e = |e: importer::FmiError| e.to_string();
    inst.setup_experiment(None, 0.0, None).map_err(e)?;
    inst.set_real(&inputs, &starts).map_err(e)?;
    inst.enter_initialization_mode().map_err(e)?;
    inst.exit_initialization_mode().map_err(e)?;
    let mut time = 0.0;
    for _ in 0..steps {
        inst.set_real(&inputs, &starts).map_err(e)?;
        inst.do_step(time, h, true).map_err(e)?;
        time += h;
        inst.get_real(&outputs).map_err(e)?;
    }
    if md
        .co_simulation
        .as_ref()
        .is_some_and(|c| c.can_get_and_set_fmu_state && c.can_serialize_fmu_state)
    {
        let state = inst.get_fmu_state().map_err(e)?;
        let bytes = inst.serialize_fmu_state(&state).map_err(e)?;
        let copy = inst.deserialize_fmu_state(&bytes).map_err(e)?;
        inst.set_fmu_state(&copy).map_err(e)?;
    }
    inst.terminate().map_err(e)?;
    Ok(())
}
