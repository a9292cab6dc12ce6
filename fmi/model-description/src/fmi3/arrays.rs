//! The copies of a row template as one FMI 3.0 array: what [`super::build`] does with the rows
//! that carry a [`Template`] (a variable table's `for k in C` section, one copy per DG).
//!
//! - Each template becomes one 1-D array variable named as the template, described by the
//!   template's description, at the value reference of copy 1 ([`Template::first_vr`]), with
//!   `<Dimension valueReference=`[`SIZE_VALUE_REFERENCE`]`/>` and the copies' start values as
//!   its start list, in copy order. Every other attribute must be the same for all copies
//!   (refused otherwise: an array has one unit, one range, one causality).
//! - The size is the `UInt64` constant [`SIZE_NAME`] at [`SIZE_VALUE_REFERENCE`] (local,
//!   constant, start = the number of copies), written after `time`: the number of copies is
//!   fixed for a description (it comes from the FMU's resources), so a constant states it and
//!   a structural parameter would claim that Configuration Mode changes it. All templates of a
//!   table must have the same number of copies.
//! - `<ModelStructure>`: dependencies are on whole arrays (FMI 3.0 §2.4.8, without
//!   `providesPerElementDependencies`): a copy's value reference becomes its array's, the
//!   unknowns of one array merge into one (their dependencies the union; absent if one is
//!   absent; a Known listed with different kinds is `dependent`).
//! - The instantiation token hashes the FMI 2.0 GUID with the grouping ([`token`]): the FMI
//!   3.0 description is then a function of the two, and another grouping gives another token.

use std::collections::BTreeMap;

use sha2::{Digest, Sha256};

use super::error::{Error, Result};
use super::structure::Unknown;
use super::variables::{Causality, Dimension, IntVariable, Variable, VariableType};
use super::{DependencyKind, ModelDescription, Variability};
use crate::builder::{Template, VarDef};

/// The value reference of the arrays' size constant [`SIZE_NAME`]: 2³¹ − 2, next to
/// [`super::TIME_VALUE_REFERENCE`], reserved as it is (a table must not use it).
pub use fmi3::SIZE_VALUE_REFERENCE;

/// The name of the arrays' size constant.
pub const SIZE_NAME: &str = "n";

/// One array: its template and the value references of its copies, in copy order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArrayGroup {
    pub template: Template,
    pub elements: Vec<u32>,
}

/// The arrays of the table `vars`, in the order of their first copy (empty: no templates).
/// Fails if a template's copies are not numbered `1..=count`, or if templates differ in count.
pub fn groups(vars: &[VarDef]) -> Result<Vec<ArrayGroup>> {
    let mut out: Vec<ArrayGroup> = Vec::new();
    for v in vars {
        let Some(t) = v.template else { continue };
        match out.iter_mut().find(|g| g.template.first_vr == t.first_vr) {
            Some(g) => {
                if g.template.name != t.name || t.copy != g.elements.len() + 1 {
                    return Err(Error::Convert(format!(
                        "row \"{}\": copy {} of template \"{}\" out of order (expected copy {})",
                        v.name,
                        t.copy,
                        t.name,
                        g.elements.len() + 1
                    )));
                }
                g.elements.push(v.vr);
            }
            None => {
                if t.copy != 1 || v.vr != t.first_vr {
                    return Err(Error::Convert(format!(
                        "row \"{}\": the first copy of template \"{}\" must be copy 1 at value \
                         reference {}",
                        v.name, t.name, t.first_vr
                    )));
                }
                out.push(ArrayGroup {
                    template: Template { copy: 1, ..t },
                    elements: vec![v.vr],
                });
            }
        }
    }
    if let Some(g) = out
        .iter()
        .find(|g| g.elements.len() != out[0].elements.len())
    {
        return Err(Error::Convert(format!(
            "template \"{}\" has {} copies, \"{}\" {}: the arrays share one size",
            g.template.name,
            g.elements.len(),
            out[0].template.name,
            out[0].elements.len()
        )));
    }
    Ok(out)
}

/// The instantiation token of a description with these arrays: the UUID form (as the GUID's,
/// §6.4) of the SHA-256 of the FMI 2.0 GUID and, length-prefixed, each array's name,
/// description, value reference and copies' value references, with the size's name and value
/// reference. Without arrays it is the GUID itself.
pub fn token(guid: &str, groups: &[ArrayGroup]) -> String {
    if groups.is_empty() {
        return guid.to_string();
    }
    let mut h = Sha256::new();
    let mut put = |b: &[u8]| {
        h.update((b.len() as u64).to_le_bytes());
        h.update(b);
    };
    put(b"fmi3 arrays of row templates");
    put(guid.as_bytes());
    put(SIZE_NAME.as_bytes());
    put(&SIZE_VALUE_REFERENCE.to_le_bytes());
    for g in groups {
        put(g.template.name.as_bytes());
        put(g.template.description.as_bytes());
        put(&g.template.first_vr.to_le_bytes());
        let vrs: Vec<u8> = g.elements.iter().flat_map(|v| v.to_le_bytes()).collect();
        put(&vrs);
    }
    crate::guid::uuid_form(&h.finalize())
}

/// `md` (the scalar FMI 3.0 form of the table) with each group as one array, the size
/// constant and the token; see [the module](self).
pub fn apply(mut md: ModelDescription, groups: &[ArrayGroup]) -> Result<ModelDescription> {
    let Some(first) = groups.first() else {
        return Ok(md);
    };
    let n = first.elements.len();
    if let Some(v) = md
        .model_variables
        .variables
        .iter()
        .find(|v| v.value_reference == SIZE_VALUE_REFERENCE || v.name == SIZE_NAME)
    {
        return Err(Error::Convert(format!(
            "variable \"{}\" (value reference {}): the name \"{SIZE_NAME}\" and value reference \
             {SIZE_VALUE_REFERENCE} are reserved for the size of the arrays",
            v.name, v.value_reference
        )));
    }
    // copy's value reference -> its array's
    let array_of: BTreeMap<u32, u32> = groups
        .iter()
        .flat_map(|g| g.elements.iter().map(|&e| (e, g.template.first_vr)))
        .collect();
    let mut arrays: BTreeMap<u32, Variable> = BTreeMap::new();
    for g in groups {
        let vars = &md.model_variables.variables;
        let copies: Vec<&Variable> = g
            .elements
            .iter()
            .map(|&vr| {
                vars.iter()
                    .find(|v| v.value_reference == vr)
                    .ok_or_else(|| Error::Convert(format!("no variable at value reference {vr}")))
            })
            .collect::<Result<_>>()?;
        let mut a = copies[0].clone();
        a.name = g.template.name.to_string();
        a.description =
            (!g.template.description.is_empty()).then(|| g.template.description.to_string());
        a.dimensions = vec![Dimension::sized_by(SIZE_VALUE_REFERENCE)];
        let base = without_start(copies[0]);
        for c in &copies[1..] {
            if without_start(c) != base {
                return Err(Error::Convert(format!(
                    "\"{}\" and \"{}\" differ in more than name, description and start: copies \
                     of template \"{}\" cannot be one array",
                    copies[0].name, c.name, g.template.name
                )));
            }
            append_start(&mut a.ty, &c.ty)?;
        }
        if a.ty.derivative().is_some()
            || vars
                .iter()
                .any(|v| v.ty.derivative() == Some(g.elements[0]))
        {
            return Err(Error::Convert(format!(
                "template \"{}\": a state or state derivative is not made an array here",
                g.template.name
            )));
        }
        let starts = a.ty.start_len();
        if starts != 0 && starts != n {
            return Err(Error::Convert(format!(
                "template \"{}\": {starts} of its {n} copies have a start value",
                g.template.name
            )));
        }
        arrays.insert(g.template.first_vr, a);
    }
    let mut variables = Vec::with_capacity(md.model_variables.variables.len());
    for v in std::mem::take(&mut md.model_variables.variables) {
        if let Some(&a) = array_of.get(&v.value_reference) {
            if let Some(array) = arrays.remove(&a) {
                variables.push(array);
            }
        } else {
            let is_time = v.causality == Some(Causality::Independent);
            variables.push(v);
            if is_time {
                variables.push(size_constant(n));
            }
        }
    }
    if !variables.iter().any(|v| v.name == SIZE_NAME) {
        variables.insert(0, size_constant(n));
    }
    md.model_variables.variables = variables;
    let ms = &mut md.model_structure;
    for list in [
        &mut ms.outputs,
        &mut ms.continuous_state_derivatives,
        &mut ms.initial_unknowns,
        &mut ms.event_indicators,
    ] {
        *list = merge(std::mem::take(list), &array_of);
    }
    md.instantiation_token = token(&md.instantiation_token, groups);
    super::validate::validate(&md).map_err(Error::Invalid)?;
    Ok(md)
}

/// The size constant for `n` copies.
fn size_constant(n: usize) -> Variable {
    Variable {
        description: Some(
            "Number of elements of each array variable (fixed for this description)".into(),
        ),
        causality: Some(Causality::Local),
        variability: Some(Variability::Constant),
        ..Variable::new(
            SIZE_NAME,
            SIZE_VALUE_REFERENCE,
            VariableType::UInt64(IntVariable {
                start: vec![n as u64],
                ..IntVariable::default()
            }),
        )
    }
}

/// A copy without what may differ between copies (name, value reference, description, start).
fn without_start(v: &Variable) -> Variable {
    let mut v = v.clone();
    v.name.clear();
    v.value_reference = 0;
    v.description = None;
    clear_start(&mut v.ty);
    v
}

fn clear_start(t: &mut VariableType) {
    match t {
        VariableType::Float64(x) => x.start.clear(),
        VariableType::Int32(x) => x.start.clear(),
        VariableType::Boolean(x) => x.start.clear(),
        VariableType::String(x) => x.start.clear(),
        _ => {}
    }
}

/// Appends `from`'s start values to `to`'s (the same type: checked by the caller).
fn append_start(to: &mut VariableType, from: &VariableType) -> Result<()> {
    match (to, from) {
        (VariableType::Float64(a), VariableType::Float64(b)) => a.start.extend(&b.start),
        (VariableType::Int32(a), VariableType::Int32(b)) => a.start.extend(&b.start),
        (VariableType::Boolean(a), VariableType::Boolean(b)) => a.start.extend(&b.start),
        (VariableType::String(a), VariableType::String(b)) => {
            a.start.extend(b.start.iter().cloned())
        }
        (a, _) => {
            return Err(Error::Convert(format!(
                "a {} row template has no array form here",
                a.type_kind()
            )))
        }
    }
    Ok(())
}

/// The unknowns with copies' value references replaced by their arrays' and the unknowns of
/// one array merged (in the order of their first).
fn merge(list: Vec<Unknown>, array_of: &BTreeMap<u32, u32>) -> Vec<Unknown> {
    let to = |vr: u32| array_of.get(&vr).copied().unwrap_or(vr);
    // each merged unknown with its Knowns and their kinds (None: depends on all)
    type Deps = Option<BTreeMap<u32, Option<DependencyKind>>>;
    let mut out: Vec<(Unknown, Deps)> = Vec::new();
    for u in list {
        let vr = to(u.value_reference);
        let deps = u.dependencies.as_ref().map(|d| {
            d.iter()
                .enumerate()
                .map(|(i, &k)| {
                    (
                        to(k),
                        u.dependencies_kind
                            .as_ref()
                            .and_then(|ks| ks.get(i).copied()),
                    )
                })
                .collect::<Vec<_>>()
        });
        let has_kinds = u.dependencies_kind.is_some();
        let slot = match out.iter_mut().position(|(x, _)| x.value_reference == vr) {
            Some(i) => &mut out[i],
            None => {
                out.push((
                    Unknown {
                        value_reference: vr,
                        dependencies: None,
                        dependencies_kind: has_kinds.then(Vec::new),
                    },
                    Some(BTreeMap::new()),
                ));
                out.last_mut().expect("just pushed")
            }
        };
        match (deps, &mut slot.1) {
            (Some(deps), Some(map)) => {
                for (k, kind) in deps {
                    let e = map.entry(k).or_insert(kind);
                    if *e != kind {
                        *e = Some(DependencyKind::Dependent);
                    }
                }
            }
            _ => slot.1 = None,
        }
        if !has_kinds {
            slot.0.dependencies_kind = None;
        }
    }
    out.into_iter()
        .map(|(mut u, map)| {
            match map {
                None => {
                    u.dependencies = None;
                    u.dependencies_kind = None;
                }
                Some(map) => {
                    if u.dependencies_kind.is_some() {
                        u.dependencies_kind = Some(
                            map.values()
                                .map(|k| k.unwrap_or(DependencyKind::Dependent))
                                .collect(),
                        );
                    }
                    u.dependencies = Some(map.into_keys().collect());
                }
            }
            u
        })
        .collect()
}

#[cfg(test)]
#[path = "arrays_tests.rs"]
mod tests;
