//! What the table tests of both FMUs share (the network's test includes this file): an
//! extracted FMU folder around the cdylib cargo built for the test, loaded by our importer
//! (dlopen, the real `fmi2*` functions), and the checks that the variable table, the
//! generated `modelDescription.xml` and the binary's get/set agree for every row.

use importer::{Fmu, Instance};
use model_description::builder::{VarDef, VarType};
use model_description::{Causality, TypeKind};
use std::path::{Path, PathBuf};

/// An extracted FMU in a fresh folder, removed on drop.
pub struct Folder(pub PathBuf);

impl Drop for Folder {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `modelDescription.xml`, `binaries/linux64/<id>.so` (the cdylib `lib<stem>.so` of cargo
/// package `package`, built here in the profile of this test: cargo builds no cdylib for an
/// integration test) and `resources/` with `files` (name, text).
pub fn folder(id: &str, package: &str, stem: &str, xml: &str, files: &[(&str, String)]) -> Folder {
    let exe = std::env::current_exe().unwrap();
    let profile = exe.parent().and_then(Path::parent).unwrap();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut build = std::process::Command::new(cargo);
    build.args(["build", "--quiet", "-p", package, "--manifest-path"]);
    build.arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../Cargo.toml"));
    if profile.ends_with("release") {
        build.arg("--release");
    }
    assert!(
        build.status().unwrap().success(),
        "cargo build -p {package}"
    );
    let so = profile.join(format!("lib{stem}.so"));
    assert!(so.is_file(), "{} is missing", so.display());
    // One folder per call: the tests of a binary run in parallel.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("{id}-table-{}-{call}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("binaries/linux64")).unwrap();
    std::fs::create_dir_all(dir.join("resources")).unwrap();
    std::fs::write(dir.join("modelDescription.xml"), xml).unwrap();
    std::fs::copy(&so, dir.join(format!("binaries/linux64/{id}.so"))).unwrap();
    for (name, text) in files {
        std::fs::write(dir.join("resources").join(name), text).unwrap();
    }
    Folder(dir)
}

/// Every row is a variable of the model description the importer read, with the same value
/// reference, type, causality, variability, initial and description, in the same order; and
/// the description has no other variable.
pub fn rows_are_the_xml(fmu: &Fmu, rows: &[VarDef]) {
    let xml = fmu.model_description().variables();
    assert_eq!(xml.len(), rows.len(), "number of variables");
    for (r, v) in rows.iter().zip(xml) {
        assert_eq!(v.name, r.name);
        assert_eq!(v.value_reference, r.vr, "{}", r.name);
        assert_eq!(v.type_kind(), r.ty.base_type(), "{}", r.name);
        assert_eq!(v.effective_causality(), r.causality, "{}", r.name);
        assert_eq!(v.effective_variability(), r.variability, "{}", r.name);
        assert_eq!(v.initial, r.initial, "{}", r.name);
        assert_eq!(v.description.as_deref().unwrap_or(""), r.description);
    }
}

fn settable(r: &VarDef) -> bool {
    matches!(r.causality, Causality::Parameter | Causality::Input)
}

fn vrs_of(rows: &[VarDef], kind: TypeKind, want: impl Fn(&VarDef) -> bool) -> Vec<u32> {
    rows.iter()
        .filter(|r| r.ty.base_type() == kind && want(r))
        .map(|r| r.vr)
        .collect()
}

/// In initialization mode: every settable Real set to a distinct value (`real(j)` for the
/// j-th) and every settable bounded Integer to its `max`, in one `fmi2SetReal` /
/// `fmi2SetInteger` call each; each reads back the same through `fmi2GetReal` /
/// `fmi2GetInteger`, and again from a fresh instance after the FMU state was serialized
/// and deserialized; every output can be read.
pub fn settable_values_round_trip(fmu: &Fmu, rows: &[VarDef], real: impl Fn(usize) -> f64) {
    let reals = vrs_of(rows, TypeKind::Real, settable);
    // Distinct values, each brought inside its row's declared range.
    let values: Vec<f64> = reals
        .iter()
        .enumerate()
        .map(|(j, vr)| {
            let x = real(j);
            let r = rows
                .iter()
                .find(|r| r.vr == *vr && r.ty.base_type() == TypeKind::Real)
                .unwrap();
            match r.ty {
                VarType::Real { max: Some(m), .. } if x > m => m * (j + 1) as f64 / (j + 2) as f64,
                _ => x,
            }
        })
        .collect();
    let ints = vrs_of(rows, TypeKind::Integer, settable);
    let int_values: Vec<i32> = rows
        .iter()
        .filter(|r| r.ty.base_type() == TypeKind::Integer && settable(r))
        .map(|r| match r.ty {
            VarType::Integer { max: Some(m), .. } => m,
            _ => 1,
        })
        .collect();
    let a = ready(fmu, "a");
    a.set_real(&reals, &values).unwrap();
    a.set_integer(&ints, &int_values).unwrap();
    let check = |inst: &Instance| {
        assert_eq!(inst.get_real(&reals).unwrap(), values);
        assert_eq!(inst.get_integer(&ints).unwrap(), int_values);
        inst.get_real(&vrs_of(rows, TypeKind::Real, |r| !settable(r)))
            .unwrap();
        inst.get_integer(&vrs_of(rows, TypeKind::Integer, |r| !settable(r)))
            .unwrap();
    };
    check(&a);
    let bytes = a.serialize_fmu_state(&a.get_fmu_state().unwrap()).unwrap();
    let b = ready(fmu, "b");
    let state = b.deserialize_fmu_state(&bytes).unwrap();
    b.set_fmu_state(&state).unwrap();
    check(&b);
}

fn ready(fmu: &Fmu, name: &str) -> Instance {
    let inst = fmu.instantiate(name, false, false).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst
}

/// The value `fmi2Get*` reads for an output, as bits (an error reads as `None`).
fn read_outputs(inst: &Instance, reals: &[u32], ints: &[u32]) -> Vec<Option<u64>> {
    let mut v: Vec<Option<u64>> = reals
        .iter()
        .map(|&r| inst.get_real(&[r]).ok().map(|x| x[0].to_bits()))
        .collect();
    v.extend(
        ints.iter()
            .map(|&r| inst.get_integer(&[r]).ok().map(|x| x[0] as u64)),
    );
    v
}

/// Another value of a settable row for its perturbation: inside its declared range, and a
/// real change (an Integer: another value of `min..=max`).
fn perturbed(r: &VarDef, start_real: f64, start_int: i32) -> Perturbation {
    match r.ty {
        VarType::Real { min, max, .. } => {
            let mut x = if start_real == 0.0 {
                0.25
            } else if start_real.is_infinite() {
                1e3
            } else {
                start_real * 1.001
            };
            if max.is_some_and(|m| x > m) || min.is_some_and(|m| x < m) {
                x = start_real * 0.5;
            }
            Perturbation::Real(x)
        }
        VarType::Integer { min, max, .. } => {
            let (lo, hi) = (min.unwrap_or(0), max.unwrap_or(start_int + 1));
            Perturbation::Integer((lo..=hi).find(|&i| i != start_int).unwrap_or(start_int))
        }
        _ => Perturbation::None,
    }
}

enum Perturbation {
    Real(f64),
    Integer(i32),
    None,
}

/// Declared against measured `InitialUnknowns` dependencies: every InitialUnknown declares
/// its `dependencies`, and each Known (a parameter or input, Real or Integer) changed alone in
/// Initialization Mode — from each of the `bases` (Integer settings applied first) — changes
/// only InitialUnknowns that declare it (a read that newly fails counts as a change). Returns, per
/// Known name, the outputs it changed in some base (the measured dependencies).
pub fn initial_dependencies_are_measured(
    fmu: &Fmu,
    rows: &[VarDef],
    bases: &[&[(&str, i32)]],
) -> Vec<(String, Vec<String>)> {
    let md = fmu.model_description();
    let vars = md.variables();
    let unknowns = &md.model_structure.initial_unknowns.unknowns;
    // Name of each InitialUnknown -> the names its dependencies declare.
    let mut declared: Vec<(&str, Vec<&str>)> = Vec::new();
    for u in unknowns {
        let name = vars[u.index as usize - 1].name.as_str();
        let deps = u.dependencies.as_ref().unwrap_or_else(|| {
            panic!("InitialUnknown {name} declares no dependencies (= all Knowns)")
        });
        declared.push((
            name,
            deps.iter()
                .map(|&i| vars[i as usize - 1].name.as_str())
                .collect(),
        ));
    }
    let out_rows: Vec<&VarDef> = declared
        .iter()
        .map(|(n, _)| rows.iter().find(|r| r.name == *n).unwrap())
        .collect();
    let reals: Vec<u32> = out_rows
        .iter()
        .filter(|r| r.ty.base_type() == TypeKind::Real)
        .map(|r| r.vr)
        .collect();
    let ints: Vec<u32> = out_rows
        .iter()
        .filter(|r| r.ty.base_type() == TypeKind::Integer)
        .map(|r| r.vr)
        .collect();
    let names: Vec<&str> = out_rows
        .iter()
        .filter(|r| r.ty.base_type() == TypeKind::Real)
        .chain(
            out_rows
                .iter()
                .filter(|r| r.ty.base_type() == TypeKind::Integer),
        )
        .map(|r| r.name)
        .collect();
    let mut measured: Vec<(String, Vec<String>)> = Vec::new();
    for known in rows.iter().filter(|r| settable(r)) {
        let mut changed: Vec<String> = Vec::new();
        for (b, base) in bases.iter().enumerate() {
            let inst = ready(fmu, &format!("deps-{b}"));
            for (n, x) in base.iter() {
                inst.set_integer(&[fmu.integer_vr(n).unwrap()], &[*x])
                    .unwrap();
            }
            let before = read_outputs(&inst, &reals, &ints);
            let ok = match known.ty {
                VarType::Real { .. } => {
                    let x = inst.get_real(&[known.vr]).unwrap()[0];
                    match perturbed(known, x, 0) {
                        Perturbation::Real(y) => inst.set_real(&[known.vr], &[y]).is_ok(),
                        _ => false,
                    }
                }
                VarType::Integer { .. } => {
                    let x = inst.get_integer(&[known.vr]).unwrap()[0];
                    match perturbed(known, 0.0, x) {
                        Perturbation::Integer(y) if y != x => {
                            inst.set_integer(&[known.vr], &[y]).is_ok()
                        }
                        _ => false,
                    }
                }
                _ => false,
            };
            if !ok {
                continue;
            }
            let after = read_outputs(&inst, &reals, &ints);
            for ((n, x), y) in names.iter().zip(&before).zip(&after) {
                if x != y && !changed.iter().any(|c| c == n) {
                    changed.push(n.to_string());
                }
            }
        }
        for n in &changed {
            let (_, deps) = declared.iter().find(|(d, _)| d == n).unwrap();
            assert!(
                deps.contains(&known.name),
                "{} changes the initial {n}, which does not declare it",
                known.name
            );
        }
        measured.push((known.name.to_string(), changed));
    }
    measured
}

/// Declared ranges are the accepted ones: for every settable Real, in Initialization Mode of a
/// fresh instance, its declared `min` and `max` are accepted by `fmi2SetReal` and by
/// `fmi2ExitInitializationMode` (after `setup`, which may make a combination valid), and the
/// doubles just outside them, `+inf` where no `max` admits it, and NaN are refused with
/// `fmi2Error` and a logged reason. `unbounded`: the rows (names or prefixes) that declare
/// neither, since they accept any value or any finite one. Returns the number of values tried.
pub fn declared_ranges_are_accepted(
    fmu: &Fmu,
    rows: &[VarDef],
    setup: impl Fn(&Instance, &VarDef),
    unbounded: &[&str],
) -> usize {
    let mut tried = 0;
    for r in rows.iter().filter(|r| settable(r)) {
        let VarType::Real { min, max, .. } = r.ty else {
            continue;
        };
        if min.is_none() && max.is_none() {
            // Any value (DgController's inputs: the law's guards say what NaN does) or any
            // finite value: nothing min/max can say.
            assert!(
                unbounded.iter().any(|n| r.name.starts_with(n)),
                "{} declares no range",
                r.name
            );
            continue;
        }
        let rows_range =
            |x: f64| min.is_none_or(|m| x >= m) && max.is_none_or(|m| x <= m) && x.is_finite();
        for x in [min, max].into_iter().flatten() {
            let inst = ready(fmu, "range");
            setup(&inst, r);
            inst.set_real(&[r.vr], &[x])
                .unwrap_or_else(|e| panic!("{} = {x:e} (a declared bound): {e}", r.name));
            inst.exit_initialization_mode()
                .unwrap_or_else(|e| panic!("{} = {x:e} (a declared bound): {e}", r.name));
            tried += 1;
        }
        let mut outside: Vec<f64> = Vec::new();
        if let Some(m) = min {
            outside.push(m.next_down());
        }
        if let Some(m) = max {
            outside.push(m.next_up());
        }
        outside.extend([f64::NAN, f64::NEG_INFINITY]);
        if max.is_some() {
            outside.push(f64::INFINITY);
        }
        for x in outside {
            assert!(!rows_range(x));
            let inst = ready(fmu, "range");
            let e = inst
                .set_real(&[r.vr], &[x])
                .err()
                .unwrap_or_else(|| panic!("{} = {x:e} (outside) was accepted", r.name));
            assert_eq!(e.status, importer::Status::Error, "{}", r.name);
            let logged = e
                .log
                .iter()
                .map(|l| l.message.as_str())
                .collect::<Vec<_>>()
                .join("; ");
            assert!(
                logged.contains(r.name),
                "{} = {x:e}: logged {logged:?}",
                r.name
            );
            assert!(
                logged.contains("out of range")
                    || logged.contains("not finite")
                    || logged.contains("NaN"),
                "{} = {x:e}: logged {logged:?}",
                r.name
            );
            tried += 1;
        }
    }
    tried
}
