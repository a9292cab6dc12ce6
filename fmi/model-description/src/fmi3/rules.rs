//! The FMI 3.0 rules for the attributes of a variable (§2.4.7.4, "Variable Attributes", and
//! the table of `initial`): which causality × variability combinations exist, the default
//! variability, and which values `initial` may take and defaults to. The validator asks
//! these functions; the FMI 3.0 binary layer can too.
//!
//! Where they differ from FMI 2.0's ([`fmi2::rules`]): `structuralParameter` behaves as
//! `parameter`; an input has `initial="exact"` (allowed and the default; FMI 2.0 forbids
//! `initial` on inputs); an absent `variability` is `fixed` for the three parameter
//! causalities, `continuous` for other floats and `discrete` for everything else (FMI 2.0:
//! always `continuous`).

use super::variables::{Causality, TypeKind};
use super::{Initial, Variability};

pub use fmi2::rules::InitialRule;

/// The table of allowed causality × variability combinations: `Err(reason)` for those the
/// standard forbids, with its reason ((a)–(e) of the table's discussion).
pub fn check_combination(c: Causality, v: Variability) -> Result<(), &'static str> {
    use Causality as C;
    use Variability as V;
    match (c, v) {
        (
            C::StructuralParameter | C::Parameter | C::CalculatedParameter | C::Input,
            V::Constant,
        ) => Err(
            "parameters and inputs are set by the importer, whereas a constant has an \
                 unchangeable value",
        ),
        (
            C::StructuralParameter | C::Parameter | C::CalculatedParameter,
            V::Discrete | V::Continuous,
        ) => Err(
            "a parameter does not depend on time, whereas discrete and continuous variables \
                 change during the simulation; parameters must be fixed or tunable",
        ),
        (C::Independent, V::Constant | V::Fixed | V::Tunable | V::Discrete) => {
            Err("for the independent variable only variability=\"continuous\" makes sense")
        }
        (C::Input, V::Fixed | V::Tunable) => {
            Err("a fixed or tunable input is a parameter: use causality=\"parameter\"")
        }
        (C::Output, V::Fixed | V::Tunable) => {
            Err("a fixed or tunable output is a calculated parameter: use \
             causality=\"calculatedParameter\"")
        }
        _ => Ok(()),
    }
}

/// The variability an absent `variability` attribute means: `fixed` for (structural,
/// calculated) parameters, `continuous` for other `Float32`/`Float64`, `discrete` otherwise.
pub fn default_variability(c: Causality, t: TypeKind) -> Variability {
    match c {
        Causality::StructuralParameter | Causality::Parameter | Causality::CalculatedParameter => {
            Variability::Fixed
        }
        _ if t.is_float() => Variability::Continuous,
        _ => Variability::Discrete,
    }
}

/// The table of `initial`: the allowed values and the default for a (legal) causality ×
/// variability combination; `None` for an illegal one ([`check_combination`]).
///
/// | causality × variability | allowed | default |
/// |---|---|---|
/// | independent | none (absent) | — |
/// | any constant; structuralParameter, parameter; input | exact | exact |
/// | calculatedParameter, local × fixed, tunable | calculated, approx | calculated |
/// | output, local × discrete, continuous | calculated, exact, approx | calculated |
pub fn initial_rule(c: Causality, v: Variability) -> Option<InitialRule> {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    check_combination(c, v).ok()?;
    const A: &[Initial] = &[I::Exact];
    const B: &[Initial] = &[I::Calculated, I::Approx];
    const CC: &[Initial] = &[I::Calculated, I::Exact, I::Approx];
    Some(match (c, v) {
        (C::Independent, _) => InitialRule::NotAllowed,
        (_, V::Constant) | (C::StructuralParameter | C::Parameter | C::Input, _) => {
            InitialRule::Allowed {
                values: A,
                default: I::Exact,
            }
        }
        (C::CalculatedParameter | C::Local, V::Fixed | V::Tunable) => InitialRule::Allowed {
            values: B,
            default: I::Calculated,
        },
        _ => InitialRule::Allowed {
            values: CC,
            default: I::Calculated,
        },
    })
}

/// `initial` as given, or its default; `None` for the independent variable and for illegal
/// combinations.
pub fn effective_initial(
    c: Causality,
    v: Variability,
    initial: Option<Initial>,
) -> Option<Initial> {
    match initial_rule(c, v)? {
        InitialRule::NotAllowed => None,
        InitialRule::Allowed { default, .. } => Some(initial.unwrap_or(default)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The standard's table of causality × variability, row by row (variability) and column
    /// by column (structuralParameter, parameter, calculatedParameter, input, output, local,
    /// independent): which combinations exist.
    #[test]
    fn the_table_of_combinations() {
        let columns = [
            Causality::StructuralParameter,
            Causality::Parameter,
            Causality::CalculatedParameter,
            Causality::Input,
            Causality::Output,
            Causality::Local,
            Causality::Independent,
        ];
        let rows: [(Variability, [bool; 7]); 5] = [
            (
                Variability::Constant,
                [false, false, false, false, true, true, false],
            ),
            (
                Variability::Fixed,
                [true, true, true, false, false, true, false],
            ),
            (
                Variability::Tunable,
                [true, true, true, false, false, true, false],
            ),
            (
                Variability::Discrete,
                [false, false, false, true, true, true, false],
            ),
            (
                Variability::Continuous,
                [false, false, false, true, true, true, true],
            ),
        ];
        for (v, allowed) in rows {
            for (c, ok) in columns.iter().zip(allowed) {
                assert_eq!(check_combination(*c, v).is_ok(), ok, "{c} x {v}");
                assert_eq!(initial_rule(*c, v).is_some(), ok, "{c} x {v}");
            }
        }
    }

    /// The table of `initial` (default first), as fmpy's validator lists the legal triples.
    #[test]
    fn the_table_of_initial() {
        use Causality as C;
        use Initial as I;
        use Variability as V;
        let expect = |c, v, values: &[Initial]| {
            let got = match initial_rule(c, v) {
                Some(InitialRule::Allowed { values, default }) => {
                    assert_eq!(default, values[0]);
                    values.to_vec()
                }
                other => panic!("{c} x {v}: {other:?}"),
            };
            assert_eq!(got, values, "{c} x {v}");
        };
        for v in [V::Fixed, V::Tunable] {
            expect(C::StructuralParameter, v, &[I::Exact]);
            expect(C::Parameter, v, &[I::Exact]);
            expect(C::CalculatedParameter, v, &[I::Calculated, I::Approx]);
            expect(C::Local, v, &[I::Calculated, I::Approx]);
        }
        for v in [V::Discrete, V::Continuous] {
            expect(C::Input, v, &[I::Exact]);
            expect(C::Output, v, &[I::Calculated, I::Exact, I::Approx]);
            expect(C::Local, v, &[I::Calculated, I::Exact, I::Approx]);
        }
        expect(C::Output, V::Constant, &[I::Exact]);
        expect(C::Local, V::Constant, &[I::Exact]);
        assert_eq!(
            initial_rule(C::Independent, V::Continuous),
            Some(InitialRule::NotAllowed)
        );
        assert_eq!(
            effective_initial(C::Input, V::Continuous, None),
            Some(I::Exact)
        );
        assert_eq!(effective_initial(C::Independent, V::Continuous, None), None);
    }

    #[test]
    fn default_variability_depends_on_causality_and_type() {
        use Causality as C;
        assert_eq!(
            default_variability(C::StructuralParameter, TypeKind::UInt64),
            Variability::Fixed
        );
        assert_eq!(
            default_variability(C::CalculatedParameter, TypeKind::Float64),
            Variability::Fixed
        );
        assert_eq!(
            default_variability(C::Output, TypeKind::Float32),
            Variability::Continuous
        );
        assert_eq!(
            default_variability(C::Input, TypeKind::Int32),
            Variability::Discrete
        );
        assert_eq!(
            default_variability(C::Local, TypeKind::Boolean),
            Variability::Discrete
        );
    }
}
