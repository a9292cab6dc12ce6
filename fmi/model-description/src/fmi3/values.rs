//! The text forms of FMI 3.0 attribute values: one trait for the element types of the
//! variables' `start`, `min`, `max` and `nominal`, and their space-separated lists.

use std::fmt::Debug;

use crate::num::{format_f64, parse_f64};

/// A value type of a variable element (`f64` of `<Float64>`, `i32` of `<Int32>`, `bool` of
/// `<Boolean>`, …) with its XML text form.
pub trait XmlValue: Copy + PartialOrd + Debug {
    /// The XML Schema type (`xs:double`, `xs:int`, …), for messages.
    const XSD: &'static str;
    /// The text that reads back to exactly this value.
    fn to_xml(self) -> String;
    /// Parses the XML text (surrounding whitespace allowed); `None` if it is none of this type.
    fn from_xml(s: &str) -> Option<Self>;
}

impl XmlValue for f64 {
    const XSD: &'static str = "xs:double";
    fn to_xml(self) -> String {
        format_f64(self)
    }
    fn from_xml(s: &str) -> Option<Self> {
        parse_f64(s)
    }
}

impl XmlValue for f32 {
    const XSD: &'static str = "xs:float";
    /// The shortest text that parses back to this `f32` (plain or exponent notation as
    /// [`format_f64`]); `INF`, `-INF`, `NaN`.
    fn to_xml(self) -> String {
        if self.is_nan() {
            return "NaN".to_string();
        }
        if self.is_infinite() {
            return if self > 0.0 { "INF" } else { "-INF" }.to_string();
        }
        let a = self.abs();
        if a == 0.0 || (1e-5..1e16).contains(&a) {
            format!("{self}")
        } else {
            format!("{self:e}")
        }
    }
    fn from_xml(s: &str) -> Option<Self> {
        let t = s.trim();
        match t {
            "INF" | "+INF" => Some(f32::INFINITY),
            "-INF" => Some(f32::NEG_INFINITY),
            "NaN" => Some(f32::NAN),
            "" => None,
            _ => t.parse().ok(),
        }
    }
}

macro_rules! integer_values {
    ($($t:ty => $xsd:literal),*) => {$(
        impl XmlValue for $t {
            const XSD: &'static str = $xsd;
            fn to_xml(self) -> String {
                self.to_string()
            }
            fn from_xml(s: &str) -> Option<Self> {
                s.trim().parse().ok()
            }
        }
    )*};
}

integer_values!(
    i8 => "xs:byte", u8 => "xs:unsignedByte", i16 => "xs:short", u16 => "xs:unsignedShort",
    i32 => "xs:int", u32 => "xs:unsignedInt", i64 => "xs:long", u64 => "xs:unsignedLong"
);

impl XmlValue for bool {
    const XSD: &'static str = "xs:boolean";
    fn to_xml(self) -> String {
        self.to_string()
    }
    fn from_xml(s: &str) -> Option<Self> {
        match s.trim() {
            "true" | "1" => Some(true),
            "false" | "0" => Some(false),
            _ => None,
        }
    }
}

/// The values separated by single spaces (an `xs:list`).
pub(crate) fn format_list<T: XmlValue>(values: &[T]) -> String {
    values
        .iter()
        .map(|v| v.to_xml())
        .collect::<Vec<_>>()
        .join(" ")
}

/// Parses an `xs:list` of `T`; the message names the word that is no `T`.
pub(crate) fn parse_list<T: XmlValue>(s: &str) -> Result<Vec<T>, String> {
    s.split_whitespace()
        .map(|w| T::from_xml(w).ok_or_else(|| format!("\"{w}\" is no {}", T::XSD)))
        .collect()
}

/// Parses one value of `T`.
pub(crate) fn parse_one<T: XmlValue>(s: &str) -> Result<T, String> {
    T::from_xml(s).ok_or_else(|| format!("\"{s}\" is no {}", T::XSD))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn examples() {
        assert_eq!(0.1f32.to_xml(), "0.1");
        assert_eq!(1e30f32.to_xml(), "1e30");
        assert_eq!(f32::INFINITY.to_xml(), "INF");
        assert_eq!(f32::MIN_POSITIVE.to_xml(), "1.1754944e-38");
        assert_eq!(u64::MAX.to_xml(), "18446744073709551615");
        assert_eq!(u64::from_xml(" 3 "), Some(3));
        assert_eq!(u64::from_xml("-1"), None);
        assert_eq!(i8::from_xml("128"), None);
        assert_eq!(bool::from_xml("1"), Some(true));
        assert_eq!(format_list(&[1.5f64, f64::NEG_INFINITY]), "1.5 -INF");
        assert_eq!(parse_list::<i32>(" 1  2\t3 "), Ok(vec![1, 2, 3]));
        assert_eq!(
            parse_list::<i32>("1 x"),
            Err("\"x\" is no xs:int".to_string())
        );
        assert!(parse_list::<f64>("").unwrap().is_empty());
    }

    proptest! {
        #[test]
        fn any_f32_round_trips(bits in any::<u32>()) {
            let v = f32::from_bits(bits);
            prop_assume!(!v.is_nan());
            prop_assert_eq!(f32::from_xml(&v.to_xml()).unwrap().to_bits(), v.to_bits());
        }

        #[test]
        fn any_i64_list_round_trips(v in proptest::collection::vec(any::<i64>(), 0..8)) {
            prop_assert_eq!(parse_list::<i64>(&format_list(&v)).unwrap(), v);
        }
    }
}
