//! The attributes of a variable: base type, `causality`, `variability`, `initial` (FMI 2.0
//! §2.2.7), each with its name in `modelDescription.xml`.
//!
//! With the feature `serde` the attribute enums read and write their XML names (camel case,
//! e.g. `calculatedParameter`); `Default` is the value an absent attribute means (`local`,
//! `continuous`).

use std::fmt;

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// The FMI 2.0 base type of a variable: which `fmi2Get*`/`fmi2Set*` family accesses it.
/// Value references are unique per base type (an `Enumeration` is accessed as `Integer`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum BaseType {
    /// `Real` (`fmi2Real`, f64).
    Real,
    /// `Integer` (`fmi2Integer`, i32); also used for enumerations.
    Integer,
    /// `Boolean` (`fmi2Boolean`).
    Boolean,
    /// `String` (`fmi2String`, UTF-8).
    String,
}

/// `causality` of a variable (absent means `local`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "camelCase")
)]
pub enum Causality {
    /// `parameter`: set by the environment before/at initialisation; tunable ones also later.
    Parameter,
    /// `calculatedParameter`: computed from parameters.
    CalculatedParameter,
    /// `input`: set by the environment at any settable state.
    Input,
    /// `output`: computed by the FMU.
    Output,
    /// `local`: internal, readable for debugging.
    #[default]
    Local,
    /// `independent`: the independent variable (time).
    Independent,
}

/// `variability` of a variable (absent means `continuous`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "camelCase")
)]
pub enum Variability {
    /// `constant`: never changes, never set.
    Constant,
    /// `fixed`: fixed after initialisation.
    Fixed,
    /// `tunable`: may change at communication points (parameters only via `fmi2Set*`).
    Tunable,
    /// `discrete`: changes only at events/communication points.
    Discrete,
    /// `continuous`: may change continuously (Real only).
    #[default]
    Continuous,
}

/// `initial` of a variable (absent means the default of its causality × variability,
/// [`crate::default_initial`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "camelCase")
)]
pub enum Initial {
    /// `exact`: initialised with its start value.
    Exact,
    /// `approx`: the start value is a guess for an iteration.
    Approx,
    /// `calculated`: computed from other variables during initialisation.
    Calculated,
}

/// `ALL` and `as_str` (the XML name) of each enum, from one list of (variant, name).
macro_rules! xml_names {
    ($t:ident { $($variant:ident => $name:literal),* $(,)? }) => {
        impl $t {
            /// Every value, in declaration order.
            pub const ALL: [$t; [$($t::$variant),*].len()] = [$($t::$variant),*];

            /// The name as in `modelDescription.xml`.
            pub const fn as_str(self) -> &'static str {
                match self {
                    $($t::$variant => $name,)*
                }
            }

            /// The value for its `modelDescription.xml` name.
            pub fn parse(name: &str) -> Option<$t> {
                match name {
                    $($name => Some($t::$variant),)*
                    _ => None,
                }
            }
        }

        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.as_str())
            }
        }
    };
}

xml_names!(BaseType {
    Real => "Real",
    Integer => "Integer",
    Boolean => "Boolean",
    String => "String",
});
xml_names!(Causality {
    Parameter => "parameter",
    CalculatedParameter => "calculatedParameter",
    Input => "input",
    Output => "output",
    Local => "local",
    Independent => "independent",
});
xml_names!(Variability {
    Constant => "constant",
    Fixed => "fixed",
    Tunable => "tunable",
    Discrete => "discrete",
    Continuous => "continuous",
});
xml_names!(Initial {
    Exact => "exact",
    Approx => "approx",
    Calculated => "calculated",
});

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back() {
        for c in Causality::ALL {
            assert_eq!(Causality::parse(c.as_str()), Some(c));
        }
        for v in Variability::ALL {
            assert_eq!(Variability::parse(&v.to_string()), Some(v));
        }
        for i in Initial::ALL {
            assert_eq!(Initial::parse(i.as_str()), Some(i));
        }
        for b in BaseType::ALL {
            assert_eq!(BaseType::parse(b.as_str()), Some(b));
        }
        assert_eq!(
            Causality::CalculatedParameter.as_str(),
            "calculatedParameter"
        );
        assert_eq!(Causality::parse("Parameter"), None);
        assert_eq!(Causality::default(), Causality::Local);
        assert_eq!(Variability::default(), Variability::Continuous);
    }
}
