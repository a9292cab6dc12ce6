//! Each `<ScalarVariable>`: names, value references, causality × variability, `initial`,
//! `start`, ranges, declared types and units.

use std::collections::HashMap;
use std::fmt;

use crate::model::{
    Causality, Initial, ScalarVariable, SimpleType, SimpleTypeKind, TypeKind, Variability,
    VariableNamingConvention, VariableType,
};

use super::{
    check_combination, initial_rule, is_flat_name, is_structured_name, var_label, InitialRule,
    ProblemKind, Validator,
};

impl<'a> Validator<'a> {
    pub(super) fn variables(&mut self) {
        let md = self.md;
        let convention = md.naming_convention();
        let mut names: HashMap<&str, usize> = HashMap::new();
        let mut vrs: HashMap<(TypeKind, u32), &str> = HashMap::new();
        let independents = self
            .vars()
            .iter()
            .filter(|v| v.effective_causality() == Causality::Independent)
            .count();
        if independents > 1 {
            self.push(
                ProblemKind::CausalityVariability,
                None,
                format!("{independents} variables have causality=\"independent\"; at most one may"),
            );
        }
        for (i, v) in self.vars().iter().enumerate() {
            let label = var_label(v);
            // names
            let legal = match convention {
                VariableNamingConvention::Flat => is_flat_name(&v.name),
                VariableNamingConvention::Structured => is_structured_name(&v.name),
            };
            if !legal {
                self.push(
                    ProblemKind::VariableName,
                    Some(v),
                    format!(
                        "{label} (index {}): the name is not legal for variableNamingConvention=\"{}\"",
                        i + 1,
                        convention
                    ),
                );
            }
            if let Some(first) = names.insert(v.name.as_str(), i) {
                self.push(
                    ProblemKind::DuplicateName,
                    Some(v),
                    format!(
                        "{label}: the name is used by variables {} and {}",
                        first + 1,
                        i + 1
                    ),
                );
            }
            let space = v.type_kind().base_type();
            if let Some(other) = vrs.insert((space, v.value_reference), v.name.as_str()) {
                self.push(
                    ProblemKind::DuplicateValueReference,
                    Some(v),
                    format!(
                        "{label}: valueReference {} of base type {space} is also used by variable \"{other}\"",
                        v.value_reference
                    ),
                );
            }
            self.variable_kind(v);
            self.variable_type(v, i as u32 + 1);
        }
    }

    /// Causality × variability, initial, start.
    pub(super) fn variable_kind(&mut self, v: &ScalarVariable) {
        let label = var_label(v);
        let c = v.effective_causality();
        let var = v.effective_variability();
        if var == Variability::Continuous && v.type_kind() != TypeKind::Real {
            let hint = if v.variability.is_none() {
                " (variability defaults to continuous: give variability=\"discrete\" or another)"
            } else {
                ""
            };
            self.push(
                ProblemKind::ContinuousNonReal,
                Some(v),
                format!(
                    "{label}: only Real variables can be continuous, this one is {}{hint}",
                    v.type_kind()
                ),
            );
        }
        if let Some(can) = v.can_handle_multiple_set_per_time_instant {
            if c != Causality::Input {
                self.push(
                    ProblemKind::MultipleSet,
                    Some(v),
                    format!(
                        "{label}: canHandleMultipleSetPerTimeInstant=\"{can}\" is only allowed for inputs"
                    ),
                );
            }
        }
        let rule = match check_combination(c, var) {
            Err(reason) => {
                self.push(
                    ProblemKind::CausalityVariability,
                    Some(v),
                    format!(
                        "{label}: causality=\"{c}\" with variability=\"{var}\" is not allowed: {reason}"
                    ),
                );
                return;
            }
            Ok(()) => initial_rule(c, var),
        };
        let initial = match (rule, v.initial) {
            (Some(InitialRule::NotAllowed), Some(i)) => {
                self.push(
                    ProblemKind::Initial,
                    Some(v),
                    format!(
                        "{label}: initial=\"{i}\" is not allowed for causality=\"{c}\" (initial must be absent)"
                    ),
                );
                return;
            }
            (Some(InitialRule::Allowed { values, .. }), Some(i)) if !values.contains(&i) => {
                let allowed: Vec<&str> = values.iter().map(|x| x.as_str()).collect();
                self.push(
                    ProblemKind::Initial,
                    Some(v),
                    format!(
                        "{label}: initial=\"{i}\" is not allowed for causality=\"{c}\", variability=\"{var}\" \
                         (allowed: {})",
                        allowed.join(", ")
                    ),
                );
                return;
            }
            _ => v.effective_initial(),
        };
        let has_start = v.has_start();
        let needs =
            c == Causality::Input || matches!(initial, Some(Initial::Exact | Initial::Approx));
        if needs && !has_start {
            let why = match initial {
                Some(i) if c != Causality::Input => format!(
                    "initial=\"{i}\"{}",
                    if v.initial.is_none() {
                        " (the default)"
                    } else {
                        ""
                    }
                ),
                _ => "an input".to_string(),
            };
            self.push(
                ProblemKind::MissingStart,
                Some(v),
                format!("{label}: a start value is required for {why} (causality=\"{c}\", variability=\"{var}\")"),
            );
        }
        if has_start {
            if c == Causality::Independent {
                self.push(
                    ProblemKind::StartNotAllowed,
                    Some(v),
                    format!("{label}: the independent variable must not have a start value"),
                );
            } else if initial == Some(Initial::Calculated) {
                self.push(
                    ProblemKind::StartNotAllowed,
                    Some(v),
                    format!(
                        "{label}: a start value is not allowed with initial=\"calculated\"{}",
                        if v.initial.is_none() {
                            format!(" (the default for causality=\"{c}\", variability=\"{var}\")")
                        } else {
                            String::new()
                        }
                    ),
                );
            }
        }
    }

    pub(super) fn declared(&mut self, v: &ScalarVariable) -> Option<&'a SimpleType> {
        let name = v.declared_type()?;
        let label = var_label(v);
        match self.md.type_definitions.get(name) {
            None => {
                self.push(
                    ProblemKind::DeclaredType,
                    Some(v),
                    format!("{label}: declaredType \"{name}\" is not defined in <TypeDefinitions>"),
                );
                None
            }
            Some(t) if t.kind.type_kind() != v.type_kind() => {
                self.push(
                    ProblemKind::DeclaredType,
                    Some(v),
                    format!(
                        "{label}: declaredType \"{name}\" is a {} type, the variable is {}",
                        t.kind.type_kind(),
                        v.type_kind()
                    ),
                );
                None
            }
            Some(t) => Some(t),
        }
    }

    pub(super) fn range<T: PartialOrd + fmt::Display + Copy>(
        &mut self,
        v: &ScalarVariable,
        min: Option<T>,
        max: Option<T>,
        start: Option<T>,
    ) {
        let label = var_label(v);
        if let (Some(lo), Some(hi)) = (min, max) {
            if lo > hi {
                self.push(
                    ProblemKind::Range,
                    Some(v),
                    format!("{label}: min {lo} > max {hi}"),
                );
            }
        }
        if let Some(s) = start {
            if let Some(lo) = min.filter(|lo| s < *lo) {
                self.push(
                    ProblemKind::Range,
                    Some(v),
                    format!("{label}: start {s} < min {lo}"),
                );
            }
            if let Some(hi) = max.filter(|hi| s > *hi) {
                self.push(
                    ProblemKind::Range,
                    Some(v),
                    format!("{label}: start {s} > max {hi}"),
                );
            }
        }
    }

    pub(super) fn variable_type(&mut self, v: &ScalarVariable, index: u32) {
        let label = var_label(v);
        let declared = self.declared(v);
        match &v.ty {
            VariableType::Real(r) => {
                let dt = match declared.map(|t| &t.kind) {
                    Some(SimpleTypeKind::Real(t)) => Some(t),
                    _ => None,
                };
                let unit = r.unit.as_deref().or(dt.and_then(|t| t.unit.as_deref()));
                let display = r
                    .display_unit
                    .as_deref()
                    .or(dt.and_then(|t| t.display_unit.as_deref()));
                self.unit_refs(Some(v), &label, unit, display);
                let min = r.min.or(dt.and_then(|t| t.min));
                let max = r.max.or(dt.and_then(|t| t.max));
                self.range(v, min, max, r.start);
                if let Some(d) = r.derivative {
                    match self.var(d) {
                        _ if d == index => self.push(
                            ProblemKind::Derivative,
                            Some(v),
                            format!("{label}: derivative=\"{d}\" refers to the variable itself"),
                        ),
                        Some(s) if s.type_kind() == TypeKind::Real => {}
                        Some(s) => self.push(
                            ProblemKind::Derivative,
                            Some(v),
                            format!(
                                "{label}: derivative=\"{d}\" refers to {} which is not Real",
                                var_label(s)
                            ),
                        ),
                        None => self.push(
                            ProblemKind::Derivative,
                            Some(v),
                            format!("{label}: derivative=\"{d}\" is not a ScalarVariable index"),
                        ),
                    }
                }
            }
            VariableType::Integer(x) => {
                let dt = match declared.map(|t| &t.kind) {
                    Some(SimpleTypeKind::Integer(t)) => Some(t),
                    _ => None,
                };
                let min = x.min.or(dt.and_then(|t| t.min));
                let max = x.max.or(dt.and_then(|t| t.max));
                self.range(v, min, max, x.start);
            }
            VariableType::Enumeration(x) => {
                if x.declared_type.is_none() {
                    self.push(
                        ProblemKind::DeclaredType,
                        Some(v),
                        format!("{label}: an Enumeration variable requires a declaredType"),
                    );
                }
                let items = match declared.map(|t| &t.kind) {
                    Some(SimpleTypeKind::Enumeration(t)) => Some(&t.items),
                    _ => None,
                };
                self.range(v, x.min, x.max, x.start);
                if let (Some(items), Some(s)) = (items, x.start) {
                    if !items.iter().any(|it| it.value == s) {
                        self.push(
                            ProblemKind::Range,
                            Some(v),
                            format!(
                                "{label}: start {s} is not the value of an item of type \"{}\"",
                                x.declared_type.as_deref().unwrap_or_default()
                            ),
                        );
                    }
                }
            }
            VariableType::Boolean(_) | VariableType::String(_) => {}
        }
    }
}
