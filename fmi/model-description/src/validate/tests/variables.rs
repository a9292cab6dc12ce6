//! The rules for each variable: causality × variability, initial, start, ranges, declared
//! types, units and definitions.

use super::*;

fn single(c: Option<Causality>, v: Option<Variability>, start: Option<f64>) -> FmiModelDescription {
    let mut md = FmiModelDescription::new("One", "One");
    md.guid = "{x}".into();
    let mut sv = ScalarVariable::new(
        "v",
        0,
        VariableType::Real(RealVariable {
            start,
            ..Default::default()
        }),
    );
    sv.causality = c;
    sv.variability = v;
    md.model_variables.variables.push(sv);
    md
}

#[test]
fn causality_variability_table() {
    use Causality as C;
    use Variability as V;
    let legal = [
        (C::Parameter, V::Fixed),
        (C::Parameter, V::Tunable),
        (C::CalculatedParameter, V::Fixed),
        (C::CalculatedParameter, V::Tunable),
        (C::Input, V::Discrete),
        (C::Input, V::Continuous),
        (C::Output, V::Constant),
        (C::Output, V::Discrete),
        (C::Output, V::Continuous),
        (C::Local, V::Constant),
        (C::Local, V::Fixed),
        (C::Local, V::Tunable),
        (C::Local, V::Discrete),
        (C::Local, V::Continuous),
        (C::Independent, V::Continuous),
    ];
    for c in Causality::ALL {
        for v in Variability::ALL {
            let md = single(Some(c), Some(v), None);
            let is_legal = legal.contains(&(c, v));
            assert_eq!(check_combination(c, v).is_ok(), is_legal, "{c} {v}");
            if is_legal {
                no(&md, ProblemKind::CausalityVariability);
            } else {
                rejects(
                    &md,
                    ProblemKind::CausalityVariability,
                    &format!("variable \"v\": causality=\"{c}\" with variability=\"{v}\""),
                );
            }
        }
    }
    // defaults: absent causality = local, absent variability = continuous: legal
    no(&single(None, None, None), ProblemKind::CausalityVariability);
    // absent variability with a parameter: continuous parameter, illegal
    rejects(
        &single(Some(C::Parameter), None, Some(1.0)),
        ProblemKind::CausalityVariability,
        "fixed or tunable",
    );
}

#[test]
fn continuous_only_for_real() {
    let mut md = base();
    var(&mut md, "n").variability = None;
    rejects(
        &md,
        ProblemKind::ContinuousNonReal,
        "variability defaults to continuous",
    );
    let mut md = base();
    var(&mut md, "on").variability = Some(Variability::Continuous);
    rejects(&md, ProblemKind::ContinuousNonReal, "\"on\"");
    no(&base(), ProblemKind::ContinuousNonReal);
}

#[test]
fn at_most_one_independent() {
    let mut md = base();
    var(&mut md, "x").causality = Some(Causality::Independent);
    rejects(&md, ProblemKind::CausalityVariability, "independent");
}

#[test]
fn initial_allowed_values() {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    let cases: &[(C, V, &[I])] = &[
        (C::Parameter, V::Fixed, &[I::Exact]),
        (C::Parameter, V::Tunable, &[I::Exact]),
        (
            C::CalculatedParameter,
            V::Fixed,
            &[I::Calculated, I::Approx],
        ),
        (
            C::CalculatedParameter,
            V::Tunable,
            &[I::Calculated, I::Approx],
        ),
        (C::Input, V::Discrete, &[]),
        (C::Input, V::Continuous, &[]),
        (C::Output, V::Constant, &[I::Exact]),
        (
            C::Output,
            V::Discrete,
            &[I::Calculated, I::Exact, I::Approx],
        ),
        (
            C::Output,
            V::Continuous,
            &[I::Calculated, I::Exact, I::Approx],
        ),
        (C::Local, V::Constant, &[I::Exact]),
        (C::Local, V::Fixed, &[I::Calculated, I::Approx]),
        (C::Local, V::Tunable, &[I::Calculated, I::Approx]),
        (C::Local, V::Discrete, &[I::Calculated, I::Exact, I::Approx]),
        (
            C::Local,
            V::Continuous,
            &[I::Calculated, I::Exact, I::Approx],
        ),
        (C::Independent, V::Continuous, &[]),
    ];
    for &(c, v, allowed) in cases {
        for i in Initial::ALL {
            let mut md = single(Some(c), Some(v), None);
            md.model_variables.variables[0].initial = Some(i);
            if allowed.contains(&i) {
                no(&md, ProblemKind::Initial);
            } else {
                rejects(&md, ProblemKind::Initial, &format!("initial=\"{i}\""));
            }
        }
        // absent initial is always fine
        no(&single(Some(c), Some(v), None), ProblemKind::Initial);
    }
}

#[test]
fn initial_defaults() {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    let cases = [
        (C::Parameter, V::Fixed, Some(I::Exact)),
        (C::CalculatedParameter, V::Tunable, Some(I::Calculated)),
        (C::Input, V::Continuous, None),
        (C::Output, V::Constant, Some(I::Exact)),
        (C::Output, V::Continuous, Some(I::Calculated)),
        (C::Local, V::Fixed, Some(I::Calculated)),
        (C::Local, V::Discrete, Some(I::Calculated)),
        (C::Independent, V::Continuous, None),
        (C::Input, V::Constant, None), // illegal combination: no default
    ];
    for (c, v, expected) in cases {
        let md = single(Some(c), Some(v), None);
        assert_eq!(
            md.model_variables.variables[0].effective_initial(),
            expected,
            "{c} {v}"
        );
    }
}

#[test]
fn start_required() {
    use Causality as C;
    use Variability as V;
    // rejected: input, parameter, constant, explicit exact and approx without start
    for (c, v, i, why) in [
        (C::Input, V::Continuous, None, "an input"),
        (
            C::Parameter,
            V::Fixed,
            None,
            "initial=\"exact\" (the default)",
        ),
        (C::Output, V::Constant, None, "initial=\"exact\""),
        (C::Local, V::Constant, None, "initial=\"exact\""),
        (
            C::Output,
            V::Continuous,
            Some(Initial::Exact),
            "initial=\"exact\"",
        ),
        (
            C::Local,
            V::Discrete,
            Some(Initial::Approx),
            "initial=\"approx\"",
        ),
        (
            C::CalculatedParameter,
            V::Fixed,
            Some(Initial::Approx),
            "initial=\"approx\"",
        ),
    ] {
        let mut md = single(Some(c), Some(v), None);
        md.model_variables.variables[0].initial = i;
        rejects(&md, ProblemKind::MissingStart, why);
        // the same with a start value is accepted
        let mut md = single(Some(c), Some(v), Some(1.0));
        md.model_variables.variables[0].initial = i;
        no(&md, ProblemKind::MissingStart);
    }
    // calculated output without start: fine
    no(
        &single(Some(C::Output), Some(V::Continuous), None),
        ProblemKind::MissingStart,
    );
    // other types: Boolean input without start
    let mut md = base();
    var(&mut md, "mode").ty = VariableType::Enumeration(EnumerationVariable {
        declared_type: Some("Mode".into()),
        ..Default::default()
    });
    rejects(&md, ProblemKind::MissingStart, "variable \"mode\"");
    let mut md = base();
    var(&mut md, "label").ty = VariableType::String(StringVariable::default());
    rejects(&md, ProblemKind::MissingStart, "variable \"label\"");
}

#[test]
fn start_not_allowed() {
    use Causality as C;
    use Variability as V;
    for (c, v, i, why) in [
        (
            C::CalculatedParameter,
            V::Fixed,
            None,
            "initial=\"calculated\" (the default",
        ),
        (
            C::Output,
            V::Continuous,
            None,
            "initial=\"calculated\" (the default",
        ),
        (
            C::Local,
            V::Tunable,
            Some(Initial::Calculated),
            "initial=\"calculated\"",
        ),
        (C::Independent, V::Continuous, None, "independent variable"),
    ] {
        let mut md = single(Some(c), Some(v), Some(0.5));
        md.model_variables.variables[0].initial = i;
        rejects(&md, ProblemKind::StartNotAllowed, why);
    }
    let mut md = single(Some(C::Output), Some(V::Continuous), Some(0.5));
    md.model_variables.variables[0].initial = Some(Initial::Approx);
    no(&md, ProblemKind::StartNotAllowed);
    // base: output "on" (Boolean, calculated) given a start
    let mut md = base();
    var(&mut md, "on").ty = VariableType::Boolean(BooleanVariable {
        declared_type: None,
        start: Some(true),
    });
    rejects(&md, ProblemKind::StartNotAllowed, "variable \"on\"");
}

#[test]
fn min_start_max() {
    let mut md = base();
    real(&mut md, "k").start = Some(10.0); // at max: fine
    real(&mut md, "x").min = Some(1.0); // start == min: fine
    no(&md, ProblemKind::Range);
    let mut md = base();
    real(&mut md, "k").start = Some(10.5);
    rejects(
        &md,
        ProblemKind::Range,
        "variable \"k\": start 10.5 > max 10",
    );
    let mut md = base();
    real(&mut md, "k").start = Some(-1.0);
    rejects(&md, ProblemKind::Range, "variable \"k\": start -1 < min 0");
    let mut md = base();
    real(&mut md, "k").min = Some(11.0);
    rejects(&md, ProblemKind::Range, "variable \"k\": min 11 > max 10");
    // inherited from the declared type Voltage (max 1000)
    let mut md = base();
    real(&mut md, "u").start = Some(2000.0);
    rejects(
        &md,
        ProblemKind::Range,
        "variable \"u\": start 2000 > max 1000",
    );
    // Integer
    let mut md = base();
    if let VariableType::Integer(i) = &mut var(&mut md, "n").ty {
        i.start = Some(6);
    }
    rejects(&md, ProblemKind::Range, "variable \"n\": start 6 > max 5");
    // Enumeration start must be an item value
    let mut md = base();
    if let VariableType::Enumeration(e) = &mut var(&mut md, "mode").ty {
        e.start = Some(7);
    }
    rejects(&md, ProblemKind::Range, "variable \"mode\": start 7");
    // SimpleType min > max
    let mut md = base();
    if let SimpleTypeKind::Real(r) = &mut md.type_definitions.types[0].kind {
        r.min = Some(5000.0);
    }
    rejects(&md, ProblemKind::Range, "type \"Voltage\"");
}

#[test]
fn declared_type_defined_and_matching() {
    no(&base(), ProblemKind::DeclaredType);
    let mut md = base();
    real(&mut md, "u").declared_type = Some("Current".into());
    rejects(
        &md,
        ProblemKind::DeclaredType,
        "variable \"u\": declaredType \"Current\"",
    );
    let mut md = base();
    if let VariableType::Integer(i) = &mut var(&mut md, "n").ty {
        i.declared_type = Some("Voltage".into());
    }
    rejects(
        &md,
        ProblemKind::DeclaredType,
        "is a Real type, the variable is Integer",
    );
    let mut md = base();
    if let VariableType::Enumeration(e) = &mut var(&mut md, "mode").ty {
        e.declared_type = None;
    }
    rejects(
        &md,
        ProblemKind::DeclaredType,
        "variable \"mode\": an Enumeration variable requires",
    );
}

#[test]
fn units_defined() {
    // u gets unit V through its declared type; y has unit V, display unit kV: accepted
    no(&base(), ProblemKind::UndefinedUnit);
    no(&base(), ProblemKind::UndefinedDisplayUnit);
    let mut md = base();
    real(&mut md, "k").unit = Some("W".into());
    rejects(
        &md,
        ProblemKind::UndefinedUnit,
        "variable \"k\": unit \"W\"",
    );
    let mut md = base();
    md.unit_definitions.units.clear();
    rejects(
        &md,
        ProblemKind::UndefinedUnit,
        "type \"Voltage\": unit \"V\"",
    );
    let mut md = base();
    real(&mut md, "y").display_unit = Some("MV".into());
    rejects(
        &md,
        ProblemKind::UndefinedDisplayUnit,
        "variable \"y\": display unit \"MV\"",
    );
    let mut md = base();
    real(&mut md, "k").display_unit = Some("kV".into());
    rejects(&md, ProblemKind::UndefinedDisplayUnit, "without a unit");
}

#[test]
fn definitions_unique() {
    no(&base(), ProblemKind::DuplicateDefinition);
    let mut md = base();
    let u = md.unit_definitions.units[0].clone();
    md.unit_definitions.units.push(u);
    rejects(
        &md,
        ProblemKind::DuplicateDefinition,
        "unit \"V\" is defined twice",
    );
    let mut md = base();
    let t = md.type_definitions.types[0].clone();
    md.type_definitions.types.push(t);
    rejects(
        &md,
        ProblemKind::DuplicateDefinition,
        "type \"Voltage\" is defined twice",
    );
    let mut md = base();
    let c = md.log_categories.categories[0].clone();
    md.log_categories.categories.push(c);
    rejects(
        &md,
        ProblemKind::DuplicateDefinition,
        "log category \"logAll\"",
    );
    let mut md = base();
    if let SimpleTypeKind::Enumeration(e) = &mut md.type_definitions.types[1].kind {
        e.items[1].value = 0;
    }
    rejects(&md, ProblemKind::DuplicateDefinition, "item value 0");
}

#[test]
fn enumeration_needs_items() {
    let mut md = base();
    if let SimpleTypeKind::Enumeration(e) = &mut md.type_definitions.types[1].kind {
        e.items.clear();
    }
    rejects(&md, ProblemKind::EnumerationItems, "type \"Mode\"");
    no(&base(), ProblemKind::EnumerationItems);
}

#[test]
fn derivative_refers_to_real() {
    no(&base(), ProblemKind::Derivative);
    let mut md = base();
    real(&mut md, "der(x)").derivative = Some(99);
    rejects(
        &md,
        ProblemKind::Derivative,
        "variable \"der(x)\": derivative=\"99\"",
    );
    let mut md = base();
    real(&mut md, "der(x)").derivative = Some(9);
    rejects(&md, ProblemKind::Derivative, "itself");
    let mut md = base();
    real(&mut md, "der(x)").derivative = Some(7);
    rejects(&md, ProblemKind::Derivative, "not Real");
}

#[test]
fn multiple_set_only_for_inputs() {
    let mut md = base();
    var(&mut md, "u").can_handle_multiple_set_per_time_instant = Some(false);
    accepts(&md);
    var(&mut md, "y").can_handle_multiple_set_per_time_instant = Some(false);
    rejects(&md, ProblemKind::MultipleSet, "variable \"y\"");
}
