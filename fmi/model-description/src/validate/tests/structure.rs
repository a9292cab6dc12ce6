//! The rules for `<ModelStructure>`: outputs, derivatives, initial unknowns, dependencies.

use super::*;

#[test]
fn outputs_exactly_the_outputs_in_order() {
    let mut md = base();
    md.model_structure.outputs = unknowns(&[(4, None), (10, None)]);
    rejects(
        &md,
        ProblemKind::Outputs,
        "must list variable \"n\" (index 7)",
    );
    let mut md = base();
    md.model_structure.outputs = unknowns(&[(4, None), (7, None), (8, None), (10, None)]);
    rejects(
        &md,
        ProblemKind::Outputs,
        "must not list variable \"x\" (index 8)",
    );
    let mut md = base();
    md.model_structure.outputs = unknowns(&[(7, None), (4, None), (10, None)]);
    rejects(&md, ProblemKind::Outputs, "ModelVariables (index) order");
    let mut md = base();
    md.model_structure.outputs = unknowns(&[(4, None), (4, None), (7, None), (10, None)]);
    rejects(&md, ProblemKind::Outputs, "twice");
    let mut md = base();
    md.model_structure.outputs = unknowns(&[(4, None), (7, None), (10, None), (12, None)]);
    rejects(
        &md,
        ProblemKind::Outputs,
        "index 12 is not a ScalarVariable index",
    );
    // a new output variable must be listed
    let mut md = base();
    var(&mut md, "x").causality = Some(Causality::Output);
    rejects(&md, ProblemKind::Outputs, "must list variable \"x\"");
}

#[test]
fn derivatives_are_state_derivatives() {
    no(&base(), ProblemKind::Derivatives);
    let mut md = base();
    md.model_structure.derivatives = unknowns(&[(9, None), (8, None)]);
    rejects(
        &md,
        ProblemKind::Derivatives,
        "variable \"x\" (index 8) is not a state derivative",
    );
    let mut md = base();
    md.model_structure.derivatives = unknowns(&[(9, None), (9, None)]);
    rejects(&md, ProblemKind::Derivatives, "twice");
}

#[test]
fn initial_unknowns_exact_set() {
    let mut md = base();
    md.model_structure.initial_unknowns = unknowns(&[(4, None), (9, None), (10, None)]);
    rejects(
        &md,
        ProblemKind::InitialUnknowns,
        "must list variable \"k2\" (index 5)",
    );
    // n is an output with initial="exact": not an initial unknown
    let mut md = base();
    md.model_structure.initial_unknowns =
        unknowns(&[(4, None), (5, None), (7, None), (9, None), (10, None)]);
    rejects(
        &md,
        ProblemKind::InitialUnknowns,
        "must not list variable \"n\" (index 7)",
    );
    let mut md = base();
    md.model_structure.initial_unknowns = unknowns(&[(5, None), (4, None), (9, None), (10, None)]);
    rejects(&md, ProblemKind::InitialUnknowns, "index) order");
    // a state with initial="approx" joins the set when <Derivatives> lists its derivative
    let mut md = base();
    var(&mut md, "x").initial = Some(Initial::Approx);
    rejects(
        &md,
        ProblemKind::InitialUnknowns,
        "must list variable \"x\" (index 8)",
    );
    md.model_structure.initial_unknowns =
        unknowns(&[(4, None), (5, None), (8, None), (9, None), (10, None)]);
    no(&md, ProblemKind::InitialUnknowns);
    // without <Derivatives> (a plain CS FMU) states and derivatives are not in the set
    let mut md = base();
    md.model_structure.derivatives = UnknownList::default();
    rejects(
        &md,
        ProblemKind::InitialUnknowns,
        "must not list variable \"der(x)\"",
    );
    md.model_structure.initial_unknowns = unknowns(&[(4, None), (5, None), (10, None)]);
    no(&md, ProblemKind::InitialUnknowns);
}

#[test]
fn dependencies_exist_sorted_and_known() {
    let set_out = |md: &mut FmiModelDescription, deps: &[u32]| {
        md.model_structure.outputs.unknowns[0].dependencies = Some(deps.to_vec());
        md.model_structure.outputs.unknowns[0].dependencies_kind = None;
    };
    // accepted: input, state, independent variable, nothing
    for ok in [&[2u32, 8][..], &[1][..], &[1, 2, 8][..], &[][..]] {
        let mut md = base();
        set_out(&mut md, ok);
        no(&md, ProblemKind::Dependencies);
    }
    let mut md = base();
    set_out(&mut md, &[8, 2]);
    rejects(&md, ProblemKind::Dependencies, "sorted ascending");
    let mut md = base();
    set_out(&mut md, &[2, 2]);
    rejects(&md, ProblemKind::Dependencies, "without repetition");
    let mut md = base();
    set_out(&mut md, &[2, 40]);
    rejects(
        &md,
        ProblemKind::Dependencies,
        "dependency 40 is not a ScalarVariable index",
    );
    let mut md = base();
    set_out(&mut md, &[3]);
    rejects(
        &md,
        ProblemKind::Dependencies,
        "<Outputs> entry for variable \"y\" (index 4): dependency on variable \"k\" (index 3) is not allowed",
    );
    let mut md = base();
    set_out(&mut md, &[4]);
    rejects(&md, ProblemKind::Dependencies, "itself");
    // a state is not a Known once <Derivatives> no longer lists its derivative
    let mut md = base();
    md.model_structure.derivatives = UnknownList::default();
    md.model_structure.initial_unknowns = unknowns(&[(4, None), (5, None), (10, None)]);
    rejects(
        &md,
        ProblemKind::Dependencies,
        "dependency on variable \"x\" (index 8)",
    );
    // InitialUnknowns: parameters (exact) and approx variables are Knowns, calculated ones not
    let mut md = base();
    var(&mut md, "x").initial = Some(Initial::Approx);
    md.model_structure.initial_unknowns = unknowns(&[
        (4, Some(&[2, 3, 8][..])),
        (5, None),
        (8, None),
        (9, None),
        (10, None),
    ]);
    no(&md, ProblemKind::Dependencies);
    let mut md = base();
    md.model_structure.initial_unknowns.unknowns[0].dependencies = Some(vec![5]);
    rejects(
        &md,
        ProblemKind::Dependencies,
        "<InitialUnknowns> entry for variable \"y\" (index 4): dependency on variable \"k2\" (index 5)",
    );
    // Derivatives entries are checked too
    let mut md = base();
    md.model_structure.derivatives.unknowns[0].dependencies = Some(vec![3]);
    rejects(
        &md,
        ProblemKind::Dependencies,
        "<Derivatives> entry for variable \"der(x)\"",
    );
}

#[test]
fn dependencies_kind() {
    let mut md = base();
    md.model_structure.outputs.unknowns[0].dependencies_kind =
        Some(vec![DependencyKind::Fixed, DependencyKind::Discrete]);
    no(&md, ProblemKind::DependenciesKind);
    let mut md = base();
    md.model_structure.outputs.unknowns[0].dependencies = None;
    rejects(&md, ProblemKind::DependenciesKind, "without dependencies");
    let mut md = base();
    md.model_structure.outputs.unknowns[0].dependencies_kind =
        Some(vec![DependencyKind::Dependent]);
    rejects(
        &md,
        ProblemKind::DependenciesKind,
        "1 entries, dependencies 2",
    );
    let mut md = base();
    md.model_structure.initial_unknowns.unknowns[1].dependencies_kind =
        Some(vec![DependencyKind::Tunable]);
    rejects(
        &md,
        ProblemKind::DependenciesKind,
        "\"tunable\" is not allowed in <InitialUnknowns>",
    );
    // non-Real unknown (Boolean "on", index 10) with "constant"
    let mut md = base();
    md.model_structure.outputs.unknowns[2] = Unknown {
        index: 10,
        dependencies: Some(vec![2]),
        dependencies_kind: Some(vec![DependencyKind::Constant]),
    };
    rejects(
        &md,
        ProblemKind::DependenciesKind,
        "only allowed for Real unknowns",
    );
    md.model_structure.outputs.unknowns[2].dependencies_kind =
        Some(vec![DependencyKind::Dependent]);
    no(&md, ProblemKind::DependenciesKind);
}
