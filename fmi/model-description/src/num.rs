//! Text forms of attribute values: `xs:double` written so that it reads back bit for bit, and the
//! space-separated lists of `<Unknown>`.

/// Shortest text that parses back to exactly `v` (Rust's shortest round-trip formatting), in
/// plain notation for "ordinary" magnitudes and in exponent notation for very large or very small
/// ones; `INF`, `-INF`, `NaN` as in `xs:double`.
pub fn format_f64(v: f64) -> String {
    if v.is_nan() {
        return "NaN".to_string();
    }
    if v.is_infinite() {
        return if v > 0.0 { "INF" } else { "-INF" }.to_string();
    }
    let a = v.abs();
    if a == 0.0 || (1e-5..1e16).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Parses an `xs:double` (surrounding whitespace allowed, `INF`/`-INF`/`NaN` accepted).
pub fn parse_f64(s: &str) -> Option<f64> {
    let t = s.trim();
    match t {
        "INF" | "+INF" => Some(f64::INFINITY),
        "-INF" => Some(f64::NEG_INFINITY),
        "NaN" => Some(f64::NAN),
        "" => None,
        _ => t.parse().ok(),
    }
}

/// `#[serde(with)]` for a required/defaulted `f64` attribute.
pub(crate) mod attr_f64 {
    use serde::{de::Error, Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&super::format_f64(*v))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        let s = String::deserialize(d)?;
        super::parse_f64(&s).ok_or_else(|| D::Error::custom(format!("invalid number \"{s}\"")))
    }
}

/// `#[serde(with)]` for an optional `f64` attribute.
pub(crate) mod opt_f64 {
    use serde::{de::Error, Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(x) => s.serialize_str(&super::format_f64(*x)),
            None => s.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        let s = String::deserialize(d)?;
        super::parse_f64(&s)
            .map(Some)
            .ok_or_else(|| D::Error::custom(format!("invalid number \"{s}\"")))
    }
}

/// `#[serde(with)]` for `dependencies`: absent = `None`, `""` = `Some(vec![])`.
pub(crate) mod opt_index_list {
    use serde::{de::Error, Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &Option<Vec<u32>>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(list) => {
                let words: Vec<String> = list.iter().map(|i| i.to_string()).collect();
                s.serialize_str(&words.join(" "))
            }
            None => s.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<u32>>, D::Error> {
        let s = String::deserialize(d)?;
        s.split_whitespace()
            .map(|w| {
                w.parse::<u32>().map_err(|_| {
                    D::Error::custom(format!("invalid index \"{w}\" in dependencies=\"{s}\""))
                })
            })
            .collect::<Result<Vec<_>, _>>()
            .map(Some)
    }
}

/// `#[serde(with)]` for `dependenciesKind`.
pub(crate) mod opt_kind_list {
    use crate::model::DependencyKind;
    use serde::{de::Error, Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(
        v: &Option<Vec<DependencyKind>>,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        match v {
            Some(list) => {
                let words: Vec<&str> = list.iter().map(|k| k.as_str()).collect();
                s.serialize_str(&words.join(" "))
            }
            None => s.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Option<Vec<DependencyKind>>, D::Error> {
        let s = String::deserialize(d)?;
        s.split_whitespace()
            .map(|w| {
                DependencyKind::parse(w).ok_or_else(|| {
                    D::Error::custom(format!(
                        "invalid word \"{w}\" in dependenciesKind=\"{s}\" (allowed: dependent, \
                         constant, fixed, tunable, discrete)"
                    ))
                })
            })
            .collect::<Result<Vec<_>, _>>()
            .map(Some)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn examples_round_trip() {
        for v in [
            1e-3,
            314.1592653589793,
            0.1,
            -0.0,
            0.0,
            1e300,
            -2.5e-300,
            f64::MIN_POSITIVE,
            f64::MAX,
            5e-324,
            123456789012345680.0,
            1e16,
            1e-5,
            9.999999999999999e-6,
        ] {
            let s = format_f64(v);
            assert_eq!(parse_f64(&s).unwrap().to_bits(), v.to_bits(), "{v} -> {s}");
        }
        assert_eq!(format_f64(1e-3), "0.001");
        assert_eq!(format_f64(314.1592653589793), "314.1592653589793");
        assert_eq!(format_f64(1e300), "1e300");
        assert_eq!(format_f64(50.0), "50");
        assert_eq!(format_f64(f64::INFINITY), "INF");
        assert_eq!(format_f64(f64::NEG_INFINITY), "-INF");
        assert_eq!(format_f64(f64::NAN), "NaN");
        assert!(parse_f64(&format_f64(f64::NAN)).unwrap().is_nan());
        assert_eq!(parse_f64(" 2.5 "), Some(2.5));
        assert_eq!(parse_f64("1E3"), Some(1000.0));
        assert_eq!(parse_f64("abc"), None);
        assert_eq!(parse_f64(""), None);
    }

    proptest! {
        #[test]
        fn any_finite_f64_round_trips(bits in any::<u64>()) {
            let v = f64::from_bits(bits);
            prop_assume!(!v.is_nan());
            let s = format_f64(v);
            prop_assert_eq!(parse_f64(&s).unwrap().to_bits(), v.to_bits());
        }
    }
}
