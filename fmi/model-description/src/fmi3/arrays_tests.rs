//! The copies of row templates as FMI 3.0 arrays.

use super::*;
use crate::builder::{units, ModelInfo, VarType};
use crate::fmi3::{from_xml, to_xml, Dimension, TIME_VALUE_REFERENCE};

const fn t(name: &'static str, description: &'static str, first_vr: u32, copy: usize) -> Template {
    Template {
        name,
        description,
        first_vr,
        copy,
    }
}

/// A global input, two templates (input `u`, output `y`) with two copies each, copy by copy.
static VARS: &[VarDef] = &[
    VarDef::parameter("g", 0, VarType::real(Some("1"), Some(2.0))),
    VarDef::input("u_1", 11, VarType::real(Some("V"), Some(1.5)))
        .describe("copy 1: input")
        .copy_of(t("u", "input", 11, 1)),
    VarDef::output("y_1", 12, VarType::real(Some("V"), None))
        .describe("copy 1: output")
        .depends_on(&[11])
        .copy_of(t("y", "output", 12, 1)),
    VarDef::input("u_2", 21, VarType::real(Some("V"), Some(-3.0)))
        .describe("copy 2: input")
        .copy_of(t("u", "input", 11, 2)),
    VarDef::output("y_2", 22, VarType::real(Some("V"), None))
        .describe("copy 2: output")
        .depends_on(&[21])
        .copy_of(t("y", "output", 12, 2)),
];

fn info() -> ModelInfo {
    ModelInfo {
        units: units::ALL,
        ..ModelInfo::new("Copies", "Copies")
    }
}

#[test]
fn each_template_is_one_array_sized_by_the_constant_n() {
    let md = crate::fmi3::build_arrays(&info(), VARS).unwrap();
    let names: Vec<_> = md
        .variables()
        .iter()
        .map(|v| (v.name.as_str(), v.value_reference))
        .collect();
    assert_eq!(
        names,
        [
            ("time", TIME_VALUE_REFERENCE),
            ("n", SIZE_VALUE_REFERENCE),
            ("g", 0),
            ("u", 11),
            ("y", 12)
        ]
    );
    let n = md.variable(SIZE_VALUE_REFERENCE).unwrap();
    assert_eq!(n.effective_variability(), Variability::Constant);
    assert_eq!(
        n.ty,
        VariableType::UInt64(IntVariable {
            start: vec![2],
            ..IntVariable::default()
        })
    );
    let u = md.variable(11).unwrap();
    assert_eq!(u.dimensions, [Dimension::sized_by(SIZE_VALUE_REFERENCE)]);
    assert_eq!(u.description.as_deref(), Some("input"));
    let VariableType::Float64(f) = &u.ty else {
        panic!("{:?}", u.ty)
    };
    assert_eq!(f.start, [1.5, -3.0]);
    assert_eq!(f.unit.as_deref(), Some("V"));
    // One output, depending on the whole array u and the parameter g.
    let outs = &md.model_structure.outputs;
    assert_eq!(outs.len(), 1);
    assert_eq!(outs[0].value_reference, 12);
    assert_eq!(outs[0].dependencies.as_deref(), Some(&[0, 11][..]));
    // The XML round-trips and validates.
    let xml = to_xml(&md).unwrap();
    assert!(
        xml.contains(r#"<Dimension valueReference="2147483646"/>"#),
        "{xml}"
    );
    assert_eq!(from_xml(&xml).unwrap(), md);
}

#[test]
fn the_token_covers_the_grouping_and_the_fmi2_guid_does_not_change() {
    let md2 = crate::build(&info(), VARS).unwrap();
    let md3 = crate::fmi3::build_arrays(&info(), VARS).unwrap();
    assert_ne!(md3.instantiation_token, md2.guid);
    let gs = groups(VARS).unwrap();
    assert_eq!(md3.instantiation_token, token(&md2.guid, &gs));
    // Without templates the FMI 2.0 description is the same and so is the GUID, but the FMI
    // 3.0 token is the GUID: another grouping, another token.
    let plain: Vec<VarDef> = VARS
        .iter()
        .map(|v| VarDef {
            template: None,
            ..*v
        })
        .collect();
    assert_eq!(crate::build(&info(), &plain).unwrap().guid, md2.guid);
    let md3_plain = crate::fmi3::build_arrays(&info(), &plain).unwrap();
    assert_eq!(md3_plain.instantiation_token, md2.guid);
    // Another description of an array, another token.
    let mut other = gs.clone();
    other[0].template.description = "the input";
    assert_ne!(token(&md2.guid, &other), md3.instantiation_token);
    assert!(token(&md2.guid, &other).starts_with('{'));
}

#[test]
fn copies_that_differ_beyond_name_description_and_start_are_refused() {
    let mut vars = VARS.to_vec();
    vars[3].ty = VarType::real(Some("A"), Some(-3.0));
    let e = crate::fmi3::build_arrays(&info(), &vars)
        .unwrap_err()
        .to_string();
    assert!(e.contains("\"u_1\" and \"u_2\" differ"), "{e}");
}

#[test]
fn templates_of_different_counts_or_out_of_order_copies_are_refused() {
    let e = groups(&VARS[..4]).unwrap_err().to_string();
    assert!(e.contains("template \"y\" has 1 copies, \"u\" 2"), "{e}");
    let mut vars = VARS.to_vec();
    vars.swap(1, 3);
    let e = groups(&vars).unwrap_err().to_string();
    assert!(e.contains("must be copy 1"), "{e}");
}

#[test]
fn a_table_that_uses_the_size_name_or_value_reference_is_refused() {
    let mut vars = VARS.to_vec();
    vars.push(VarDef::parameter(
        "n",
        1,
        VarType::real(Some("1"), Some(1.0)),
    ));
    let e = crate::fmi3::build_arrays(&info(), &vars)
        .unwrap_err()
        .to_string();
    assert!(e.contains("reserved for the size of the arrays"), "{e}");
}

#[test]
fn merged_unknowns_take_the_union_and_an_absent_list_stays_absent() {
    let map: BTreeMap<u32, u32> = [(11, 11), (21, 11), (12, 12), (22, 12)].into();
    let u = |vr, deps: Option<Vec<u32>>| Unknown {
        value_reference: vr,
        dependencies: deps,
        dependencies_kind: None,
    };
    let merged = merge(
        vec![
            u(12, Some(vec![0, 11])),
            u(22, Some(vec![21, 3])),
            u(5, None),
        ],
        &map,
    );
    assert_eq!(merged, [u(12, Some(vec![0, 3, 11])), u(5, None)]);
    let merged = merge(vec![u(12, Some(vec![0])), u(22, None)], &map);
    assert_eq!(merged, [u(12, None)]);
}
