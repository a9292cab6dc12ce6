//! The bridge between an FMU's single variable table ([`VarDef`], from `model-description`)
//! and the FMI layer (`fmi-export`): the same rows become the runtime's [`VariableInfo`] (what
//! may be set when), the `modelDescription.xml` and its GUID (FMI 2.0, and from the same rows
//! the FMI 3.0 description, [`describe_fmi3`]), and the HTML documentation.
//! [`variable_table!`] (module [`table`]) writes such a table, one row per variable, and the
//! get/set dispatch and state serialisation that go with it. [`read_defaults`] reads the
//! defaults `cascade-fmu build` writes into an FMU's `resources/` ([`ResourceDefaults`]).

#![forbid(unsafe_code)]

mod range;
mod resources;
pub mod table;
mod unit;

pub use resources::{
    defaults_from_json, read_defaults, read_resource, ResourceDefaults, MAX_RESOURCE_BYTES,
};

pub use range::{Range, BELOW_ONE, SMALLEST_POSITIVE};
pub use unit::{any_double_loop, GainsSpec};

use fmi_export::model::{capabilities, log_categories, BaseType, Fmi2Model, VariableInfo};
use model_description::builder::{LogCategoryDef, ModelInfo, VarDef, VarType};
use model_description::{build, fmi3, FmiModelDescription};
use std::collections::HashSet;
use std::sync::{Mutex, OnceLock};

/// A `'static` copy of a variable name made at run time (tables whose size depends on the
/// configuration, e.g. `V_ref_7`). Each distinct name is stored once per process and stays
/// reachable, so repeated instantiations do not grow memory.
// Never inlined: its frame names the set's one-time allocations in tests/misuse/valgrind.supp.
#[inline(never)]
pub fn intern(name: String) -> &'static str {
    static NAMES: OnceLock<Mutex<HashSet<&'static str>>> = OnceLock::new();
    let mut set = NAMES
        .get_or_init(|| Mutex::new(HashSet::new()))
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    if let Some(s) = set.get(name.as_str()) {
        return s;
    }
    let s: &'static str = Box::leak(name.into_boxed_str());
    set.insert(s);
    s
}

/// A `'static` copy of a list of value references made at run time (the `dependencies` of a
/// table whose size depends on the configuration), stored once per distinct list, as
/// [`intern`].
#[inline(never)]
pub fn intern_vrs(vrs: Vec<u32>) -> &'static [u32] {
    static LISTS: OnceLock<Mutex<HashSet<&'static [u32]>>> = OnceLock::new();
    let mut set = LISTS
        .get_or_init(|| Mutex::new(HashSet::new()))
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    if let Some(s) = set.get(vrs.as_slice()) {
        return s;
    }
    let s: &'static [u32] = Box::leak(vrs.into_boxed_slice());
    set.insert(s);
    s
}

/// The runtime row of a table row (both use the attribute enums of `fmi2`).
pub fn variable_info(d: &VarDef) -> VariableInfo {
    let base_type = match d.ty {
        VarType::Real { .. } => BaseType::Real,
        VarType::Integer { .. } => BaseType::Integer,
        VarType::Boolean { .. } => BaseType::Boolean,
        VarType::String { .. } => BaseType::String,
    };
    let mut v = VariableInfo::new(d.name, d.vr, base_type, d.causality, d.variability);
    v.initial = d.initial;
    v.fmi3_array = d.template.map(|t| t.first_vr);
    v
}

/// The runtime table of a whole variable table.
pub fn variable_infos(vars: &[VarDef]) -> Vec<VariableInfo> {
    vars.iter().map(variable_info).collect()
}

/// The log categories of model `M` as `'static` rows for [`ModelInfo`] (made once per process).
// Never inlined, as `intern`: its frame names the list's allocation in valgrind.supp.
#[inline(never)]
fn log_category_defs<M: Fmi2Model>() -> &'static [LogCategoryDef] {
    // One list per process is enough: every model of ours uses the layer's built-in categories
    // plus its own, and a process holds one model type per binary.
    static CELL: OnceLock<Vec<LogCategoryDef>> = OnceLock::new();
    CELL.get_or_init(|| {
        log_categories::<M>()
            .into_iter()
            .map(|c| LogCategoryDef {
                name: c.name,
                description: c.description,
            })
            .collect()
    })
}

/// `ModelInfo` with the capability flags and log categories that the FMI layer implements
/// for `M` (so the XML cannot claim what the binary does not do).
pub fn model_info<M: Fmi2Model>(base: ModelInfo) -> ModelInfo {
    ModelInfo {
        model_identifier: M::MODEL_IDENTIFIER,
        capabilities: capabilities::<M>(),
        log_categories: log_category_defs::<M>(),
        ..base
    }
}

/// The `ModelInfo` every FMU of this project shares: name = modelIdentifier = `M`'s, the
/// description, our version and generation tool, author, copyright and licence (the
/// workspace's `authors` and `license`), SI units, and a default experiment of the
/// paper's Case 1 (3 s at the 12.8 kHz control rate).
pub fn project_model_info<M: Fmi2Model>(description: &'static str) -> ModelInfo {
    model_info::<M>(ModelInfo {
        description: Some(description),
        generation_tool: Some(concat!("cascade-fmu ", env!("CARGO_PKG_VERSION"))),
        // From the workspace's Cargo.toml (`authors`, `license`).
        author: Some(env!("CARGO_PKG_AUTHORS")),
        copyright: Some(concat!(
            "Copyright (c) ",
            env!("CARGO_PKG_AUTHORS"),
            "; the notices of the software the binaries contain are in documentation/licenses/"
        )),
        license: Some(env!("CARGO_PKG_LICENSE")),
        version: Some(env!("CARGO_PKG_VERSION")),
        default_experiment: Some(model_description::DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(3.0),
            tolerance: None,
            step_size: Some(controller::SAMPLE_PERIOD_S),
        }),
        units: model_description::builder::units::ALL,
        ..ModelInfo::new(M::MODEL_IDENTIFIER, M::MODEL_IDENTIFIER)
    })
}

/// The model description of `M` with the given table (GUID set from the interface).
pub fn describe<M: Fmi2Model>(
    base: ModelInfo,
    vars: &[VarDef],
) -> Result<FmiModelDescription, String> {
    build(&model_info::<M>(base), vars).map_err(|e| e.to_string())
}

/// The FMI 3.0 model description of `M` from the same table as [`describe`]'s FMI 2.0 one
/// (`model_description::fmi3::build_arrays`): the same variables, names and value references,
/// the independent variable `time` at `fmi3::TIME_VALUE_REFERENCE`, the copies of each row
/// template as one array sized by the constant `n` (`fmi3::arrays`), and as its
/// `instantiationToken` the FMI 2.0 GUID (no templates) or the hash of the GUID and the arrays. The capability flags are those of the FMI 2.0 layer for `M`, under
/// their FMI 3.0 names: an FMI 3.0 layer for `M` must implement what they claim.
pub fn describe_fmi3<M: Fmi2Model>(
    base: ModelInfo,
    vars: &[VarDef],
) -> Result<fmi3::ModelDescription, String> {
    fmi3::build_arrays(&model_info::<M>(base), vars).map_err(|e| e.to_string())
}

/// Whether the FMI 3.0 description `md3` holds the table `vars` as the FMI 2.0 one `md2`
/// does (the check of "one table, two descriptions", for the FMUs' tests): its scalar form
/// ([`fmi3::from_fmi2`] of `md2`) matches the table ([`fmi3_scalars_match_table`]), and `md3`
/// is that form with the copies of each row template as one array ([`fmi3::arrays::apply`]
/// with the table's [`fmi3::arrays::groups`]; for a table without templates, the scalar form
/// itself). `Err` names the first difference.
pub fn fmi3_matches_table(
    vars: &[VarDef],
    md2: &FmiModelDescription,
    md3: &fmi3::ModelDescription,
) -> Result<(), String> {
    let scalars = fmi3::from_fmi2(md2).map_err(|e| e.to_string())?;
    fmi3_scalars_match_table(vars, md2, &scalars)?;
    let groups = fmi3::arrays::groups(vars).map_err(|e| e.to_string())?;
    let arrays = fmi3::arrays::apply(scalars, &groups).map_err(|e| e.to_string())?;
    if &arrays != md3 {
        return Err(format!(
            "the FMI 3.0 description is not the array form of the table's ({} arrays)",
            groups.len()
        ));
    }
    Ok(())
}

/// Whether the scalar FMI 3.0 description `md3` holds the table `vars` as the FMI 2.0 one
/// `md2` does: the token is the GUID; the first variable is the independent `time` at
/// `fmi3::TIME_VALUE_REFERENCE`; then each row in table order with its name, value reference,
/// description, causality, variability, initial, type (Real as Float64, Integer as Int32),
/// unit, min, max and start; nothing else; and the same outputs and initial unknowns, by value
/// reference. `Err` names the first difference.
pub fn fmi3_scalars_match_table(
    vars: &[VarDef],
    md2: &FmiModelDescription,
    md3: &fmi3::ModelDescription,
) -> Result<(), String> {
    use fmi3::VariableType as T;
    if md3.instantiation_token != md2.guid {
        return Err(format!(
            "instantiationToken {} is not the GUID {}",
            md3.instantiation_token, md2.guid
        ));
    }
    let (time, rest) = md3.variables().split_first().ok_or("no variables")?;
    if time.name != fmi3::TIME_NAME
        || time.value_reference != fmi3::TIME_VALUE_REFERENCE
        || time.effective_causality() != fmi3::Causality::Independent
    {
        return Err(format!(
            "the first variable is {time:?}, not the independent time"
        ));
    }
    if rest.len() != vars.len() {
        return Err(format!(
            "{} variables besides time, the table has {}",
            rest.len(),
            vars.len()
        ));
    }
    for (d, v) in vars.iter().zip(rest) {
        let same_type = match (&d.ty, &v.ty) {
            (
                VarType::Real {
                    unit,
                    start,
                    min,
                    max,
                    nominal,
                },
                T::Float64(x),
            ) => {
                x.unit.as_deref() == *unit
                    && x.start == start.iter().copied().collect::<Vec<_>>()
                    && (x.min, x.max, x.nominal) == (*min, *max, *nominal)
            }
            (VarType::Integer { start, min, max }, T::Int32(x)) => {
                x.start == start.iter().copied().collect::<Vec<_>>()
                    && (x.min, x.max) == (*min, *max)
            }
            (VarType::Boolean { start }, T::Boolean(x)) => {
                x.start == start.iter().copied().collect::<Vec<_>>()
            }
            (VarType::String { start }, T::String(x)) => {
                x.start == start.iter().map(|s| s.to_string()).collect::<Vec<_>>()
            }
            _ => false,
        };
        let same = v.name == d.name
            && v.value_reference == d.vr
            && v.description.as_deref().unwrap_or("") == d.description
            && v.effective_causality() == fmi3::Causality::from_fmi2(d.causality)
            && v.effective_variability() == d.variability
            && v.initial == d.initial
            && v.dimensions.is_empty()
            && same_type;
        if !same {
            return Err(format!("row {d:?} is {v:?} in FMI 3.0"));
        }
    }
    let vrs2 = |list: &model_description::UnknownList| -> Vec<u32> {
        list.unknowns
            .iter()
            .filter_map(|u| md2.variable(u.index).map(|v| v.value_reference))
            .collect()
    };
    let vrs3 =
        |list: &[fmi3::Unknown]| -> Vec<u32> { list.iter().map(|u| u.value_reference).collect() };
    let ms2 = &md2.model_structure;
    let ms3 = &md3.model_structure;
    if vrs2(&ms2.outputs) != vrs3(&ms3.outputs)
        || vrs2(&ms2.initial_unknowns) != vrs3(&ms3.initial_unknowns)
    {
        return Err("the outputs or initial unknowns differ".into());
    }
    Ok(())
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `documentation/index.html`: every variable of the table with its value reference, type,
/// causality, variability, unit, start value, the values it accepts (its `min`/`max`) and
/// description.
pub fn documentation_html(md: &FmiModelDescription, vars: &[VarDef], intro: &str) -> String {
    let mut rows = String::new();
    for v in vars {
        let range = match v.ty {
            VarType::Real { min, max, .. } => {
                let f = |x: Option<f64>| x.map(model_description::format_f64);
                match (f(min), f(max)) {
                    (Some(a), Some(b)) => format!("[{a}, {b}]"),
                    (Some(a), None) => format!(">= {a}"),
                    (None, Some(b)) => format!("<= {b}"),
                    (None, None) => String::new(),
                }
            }
            VarType::Integer { min, max, .. } => match (min, max) {
                (Some(a), Some(b)) => format!("[{a}, {b}]"),
                _ => String::new(),
            },
            _ => String::new(),
        };
        let (ty, unit, start) = match v.ty {
            VarType::Real { unit, start, .. } => (
                "Real",
                unit.unwrap_or(""),
                start.map_or(String::new(), |s| format!("{s}")),
            ),
            VarType::Integer { start, .. } => (
                "Integer",
                "",
                start.map_or(String::new(), |s| s.to_string()),
            ),
            VarType::Boolean { start } => (
                "Boolean",
                "",
                start.map_or(String::new(), |s| s.to_string()),
            ),
            VarType::String { start } => (
                "String",
                "",
                start.map_or(String::new(), |s| format!("\"{s}\"")),
            ),
        };
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{:?}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            esc(v.name),
            v.vr,
            ty,
            v.causality,
            v.variability,
            esc(unit),
            esc(&start),
            esc(&range),
            esc(v.description)
        ));
    }
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{name}</title>\
         <style>body{{font-family:sans-serif;max-width:70em;margin:2em auto}}table{{border-collapse:collapse}}\
         td,th{{border:1px solid #bbb;padding:.2em .5em;text-align:left}}</style></head><body>\n\
         <h1>{name}</h1>\n<p>{intro}</p>\n<p>FMI 2.0 Co-Simulation, model identifier <code>{id}</code>, GUID <code>{guid}</code>.</p>\n\
         <table><tr><th>name</th><th>value reference</th><th>type</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>accepted</th><th>description</th></tr>\n{rows}</table>\n</body></html>\n",
        name = esc(&md.model_name),
        intro = esc(intro),
        id = esc(md.model_identifier().unwrap_or("")),
        guid = esc(&md.guid),
    )
}
