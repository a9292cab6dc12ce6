//! The standard's rules for the attributes of a variable, in one place: which causality ×
//! variability combinations exist (§2.2.7), which values `initial` may take and which it
//! defaults to (§2.2.7), and which variables `fmi2Set*` may set in which instance state (the
//! footnotes of the Co-Simulation state table, §4.2.4).
//!
//! The XML validator (`model-description`) and the export layer's table check (`fmi-export`) both
//! ask these functions; neither restates a rule.

use crate::state::State;
use crate::variable::{Causality, Initial, Variability};

/// `0 < x < ∞` (a NaN is neither), the rule for `fmi2DoStep`'s `communicationStepSize`
/// (§4.2.2: positive; a step must also be finite), as one subtraction and one comparison:
/// `x − x` is 0 for a finite `x` and NaN for ±∞ and NaN, which fail any comparison. LLVM turns
/// the plain `x > 0.0 && x < ∞` (or `x.is_finite()`) into a class test on the bits: 17 to 27
/// instructions where this is 4 (callgrind). The export layer's step check and the importer's
/// master ask it.
#[inline(always)]
#[allow(clippy::eq_op)] // `x - x` is the point: 0 or NaN
pub fn positive_and_finite(x: f64) -> bool {
    x > x - x
}

/// §2.2.7, table of causality × variability: `Err(reason)` for the combinations the standard
/// forbids, with the standard's reason.
pub fn check_combination(c: Causality, v: Variability) -> Result<(), &'static str> {
    use Causality as C;
    use Variability as V;
    match (c, v) {
        (C::Parameter | C::CalculatedParameter | C::Input, V::Constant) => Err(
            "a constant always has a value, whereas parameters and inputs are set from the environment",
        ),
        (C::Parameter | C::CalculatedParameter, V::Discrete | V::Continuous) => Err(
            "a parameter does not depend on time, whereas discrete and continuous variables do; \
             parameters must be fixed or tunable",
        ),
        (C::Independent, V::Constant | V::Fixed | V::Tunable | V::Discrete) => {
            Err("the independent variable must be continuous")
        }
        (C::Input, V::Fixed | V::Tunable) => {
            Err("a fixed or tunable input is a parameter: use causality=\"parameter\"")
        }
        (C::Output, V::Fixed | V::Tunable) => Err(
            "a fixed or tunable output is a calculated parameter: use causality=\"calculatedParameter\"",
        ),
        _ => Ok(()),
    }
}

/// What §2.2.7 allows for `initial` for a (legal) causality × variability combination.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InitialRule {
    /// `initial` must not be given (inputs and the independent variable).
    NotAllowed,
    /// `initial` may be one of `values`; absent means `default`.
    Allowed {
        /// The allowed values, the default first.
        values: &'static [Initial],
        /// The value an absent `initial` means.
        default: Initial,
    },
}

/// §2.2.7: the allowed values and the default of `initial`; `None` for an illegal combination
/// ([`check_combination`]).
///
/// | causality × variability | allowed | default |
/// |---|---|---|
/// | input, independent | none (absent) | — |
/// | any constant; parameter | exact | exact |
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
        (C::Input, _) | (C::Independent, _) => InitialRule::NotAllowed,
        (_, V::Constant) | (C::Parameter, _) => InitialRule::Allowed {
            values: A,
            default: I::Exact,
        },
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

/// The default of `initial` ([`initial_rule`]); `None` where `initial` is not defined (inputs,
/// the independent variable) and for illegal combinations.
pub fn default_initial(c: Causality, v: Variability) -> Option<Initial> {
    match initial_rule(c, v)? {
        InitialRule::Allowed { default, .. } => Some(default),
        InitialRule::NotAllowed => None,
    }
}

/// `initial` as given, or its default for the causality and variability.
pub fn effective_initial(
    c: Causality,
    v: Variability,
    initial: Option<Initial>,
) -> Option<Initial> {
    initial.or_else(|| default_initial(c, v))
}

/// Whether `fmi2Set{Real,Integer,Boolean,String}` may set a variable with these attributes in
/// `state` (`initial` as given; absent means its default): the footnotes of the FMI 2.0
/// Co-Simulation and Model Exchange state tables. `Err` carries the reason, for the message.
///
/// | state | may be set |
/// |---|---|
/// | *instantiated* | inputs; variables with `initial` exact or approx |
/// | *initializationMode* | inputs; variables with `initial` exact |
/// | *stepComplete*, *eventMode* | inputs; parameters with variability tunable |
/// | *continuousTimeMode* | continuous inputs |
/// | any other | nothing (the function itself is not allowed there) |
///
/// Constants and the independent variable are never settable, in any state.
pub fn may_set(
    c: Causality,
    v: Variability,
    initial: Option<Initial>,
    state: State,
) -> Result<(), &'static str> {
    if v == Variability::Constant {
        return Err("a constant can never be set");
    }
    if c == Causality::Independent {
        return Err("the independent variable can never be set");
    }
    let input = c == Causality::Input;
    let initial = effective_initial(c, v, initial);
    let (allowed, reason) = match state {
        State::Instantiated => (
            matches!(initial, Some(Initial::Exact | Initial::Approx)),
            "before initialization only variables with initial=\"exact\" or \"approx\" and inputs can be set",
        ),
        State::InitializationMode => (
            initial == Some(Initial::Exact),
            "in initialization mode only variables with initial=\"exact\" and inputs can be set",
        ),
        State::StepComplete | State::EventMode => (
            c == Causality::Parameter && v == Variability::Tunable,
            "after initialization only inputs and tunable parameters can be set",
        ),
        // FMI 2.0 §3.2.3: in continuousTimeMode only continuous-time inputs.
        State::ContinuousTimeMode => {
            return if input && v == Variability::Continuous {
                Ok(())
            } else {
                Err("in continuousTimeMode only continuous inputs can be set (discrete inputs and tunable parameters in eventMode)")
            }
        }
        _ => return Err("no variable can be set in this state"),
    };
    if input || allowed {
        Ok(())
    } else {
        Err(reason)
    }
}

#[cfg(test)]
mod tests {

    #[test]
    fn positive_and_finite_is_the_two_comparisons() {
        let special = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            1.0,
            -1.0,
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            1.0 / 12800.0,
        ];
        for x in special {
            assert_eq!(
                positive_and_finite(x),
                x > 0.0 && x < f64::INFINITY,
                "{x:e}"
            );
        }
    }

    use super::*;
    use Causality as C;
    use Variability as V;

    #[test]
    fn defaults_follow_the_standard_table() {
        assert_eq!(
            default_initial(C::Parameter, V::Fixed),
            Some(Initial::Exact)
        );
        assert_eq!(
            default_initial(C::CalculatedParameter, V::Tunable),
            Some(Initial::Calculated)
        );
        assert_eq!(default_initial(C::Input, V::Continuous), None);
        assert_eq!(
            default_initial(C::Output, V::Constant),
            Some(Initial::Exact)
        );
        assert_eq!(
            default_initial(C::Output, V::Continuous),
            Some(Initial::Calculated)
        );
        assert_eq!(
            default_initial(C::Local, V::Fixed),
            Some(Initial::Calculated)
        );
        assert_eq!(default_initial(C::Parameter, V::Continuous), None);
    }

    #[test]
    fn every_legal_combination_has_a_rule_and_every_illegal_none() {
        let mut legal = 0;
        for c in Causality::ALL {
            for v in Variability::ALL {
                assert_eq!(
                    check_combination(c, v).is_ok(),
                    initial_rule(c, v).is_some()
                );
                legal += usize::from(check_combination(c, v).is_ok());
            }
        }
        // parameter ×2, calculatedParameter ×2, input ×2, output ×3, local ×5, independent ×1.
        assert_eq!(legal, 15);
    }

    #[test]
    fn set_permissions() {
        use State as S;
        let ok = |c, v, i, s| may_set(c, v, i, s).is_ok();
        let exact = Some(Initial::Exact);
        let approx = Some(Initial::Approx);
        assert!(ok(C::Parameter, V::Fixed, None, S::Instantiated));
        assert!(ok(C::Parameter, V::Fixed, None, S::InitializationMode));
        assert!(!ok(C::Parameter, V::Fixed, None, S::StepComplete));
        assert!(ok(C::Parameter, V::Tunable, None, S::StepComplete));
        for s in [S::Instantiated, S::InitializationMode, S::StepComplete] {
            assert!(ok(C::Input, V::Continuous, None, s));
            assert!(!ok(C::Output, V::Continuous, None, s));
        }
        assert!(ok(C::Output, V::Continuous, exact, S::Instantiated));
        assert!(ok(C::Output, V::Continuous, exact, S::InitializationMode));
        assert!(!ok(C::Output, V::Continuous, exact, S::StepComplete));
        assert!(ok(C::Local, V::Continuous, approx, S::Instantiated));
        assert!(!ok(C::Local, V::Continuous, approx, S::InitializationMode));
        assert!(!ok(C::CalculatedParameter, V::Fixed, None, S::Instantiated));
        for s in State::ALL {
            assert!(!ok(C::Output, V::Constant, None, s));
            assert!(!ok(C::Independent, V::Continuous, None, s));
        }
        assert!(!ok(C::Input, V::Continuous, None, S::Terminated));
    }
}
