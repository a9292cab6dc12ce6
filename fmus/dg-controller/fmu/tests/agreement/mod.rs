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
    let dir = std::env::temp_dir().join(format!("{id}-table-{}", std::process::id()));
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
    let values: Vec<f64> = (0..reals.len()).map(&real).collect();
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
