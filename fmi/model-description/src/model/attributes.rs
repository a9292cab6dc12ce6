//! The attribute groups that several type elements share, declared once.
//!
//! `<Real>` has the same attributes `quantity` … `unbounded` in a `<SimpleType>` and in a
//! `<ScalarVariable>` (which adds `declaredType` before and `start`, `derivative`, `reinit`
//! after them); `<Integer>` and `<Enumeration>` share `quantity`, `min`, `max`; every type
//! element of a variable starts with `declaredType`. [`element!`] writes a struct from such
//! groups plus its own fields, in the order given (which is the order the attributes are
//! written in). `#[serde(flatten)]` cannot do this: quick-xml hands flattened attributes over
//! as strings, which numbers and booleans then fail to parse.

/// `element! { #[derive(..)] pub struct Name [group, ..] { own fields } }` with the groups
/// `declared_type`, `real`, `integer`.
macro_rules! element {
    ($(#[$m:meta])* pub struct $name:ident [$($group:ident),*] { $($own:tt)* }) => {
        element!(@fields [$(#[$m])*] $name [] [$($group),*] { $($own)* });
    };
    (@fields [$($m:tt)*] $name:ident [$($acc:tt)*] [declared_type $(, $rest:ident)*] { $($own:tt)* }) => {
        element!(@fields [$($m)*] $name [$($acc)*
            #[serde(
                rename = "@declaredType",
                default,
                skip_serializing_if = "Option::is_none"
            )]
            pub declared_type: Option<String>,
        ] [$($rest),*] { $($own)* });
    };
    (@fields [$($m:tt)*] $name:ident [$($acc:tt)*] [real $(, $rest:ident)*] { $($own:tt)* }) => {
        element!(@fields [$($m)*] $name [$($acc)*
            #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
            pub quantity: Option<String>,
            #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
            pub unit: Option<String>,
            #[serde(
                rename = "@displayUnit",
                default,
                skip_serializing_if = "Option::is_none"
            )]
            pub display_unit: Option<String>,
            #[serde(
                rename = "@relativeQuantity",
                default,
                skip_serializing_if = "Option::is_none"
            )]
            pub relative_quantity: Option<bool>,
            #[serde(
                rename = "@min",
                default,
                skip_serializing_if = "Option::is_none",
                with = "opt_f64"
            )]
            pub min: Option<f64>,
            #[serde(
                rename = "@max",
                default,
                skip_serializing_if = "Option::is_none",
                with = "opt_f64"
            )]
            pub max: Option<f64>,
            #[serde(
                rename = "@nominal",
                default,
                skip_serializing_if = "Option::is_none",
                with = "opt_f64"
            )]
            pub nominal: Option<f64>,
            #[serde(
                rename = "@unbounded",
                default,
                skip_serializing_if = "Option::is_none"
            )]
            pub unbounded: Option<bool>,
        ] [$($rest),*] { $($own)* });
    };
    (@fields [$($m:tt)*] $name:ident [$($acc:tt)*] [integer $(, $rest:ident)*] { $($own:tt)* }) => {
        element!(@fields [$($m)*] $name [$($acc)*
            #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
            pub quantity: Option<String>,
            #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
            pub min: Option<i32>,
            #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
            pub max: Option<i32>,
        ] [$($rest),*] { $($own)* });
    };
    (@fields [$($m:tt)*] $name:ident [$($acc:tt)*] [] { $($own:tt)* }) => {
        $($m)*
        pub struct $name {
            $($acc)*
            $($own)*
        }
    };
}

pub(crate) use element;
