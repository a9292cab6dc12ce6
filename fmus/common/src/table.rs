//! One row per variable: [`variable_table!`](crate::variable_table) turns an FMU's variable
//! table into everything that has to agree with it, so that a variable is declared once.
//!
//! A row names the variable's `vr` constant and value reference, its FMI name, causality, type
//! (unit, start, min, max), its description (the row's doc comment) and the place in the model
//! that holds its value; a settable Real row may name its [`Range`](crate::Range) (`range
//! EXPR`: its `min`/`max` in the XML and the first check `fmi2SetReal` runs, so that the declared
//! range is the accepted one), and a settable row a check (`fn(&self, value) -> Result<(),
//! String>`, run before the value is stored) and a hook (`fn(&mut self)`, run after). From the
//! rows the macro generates
//!
//! - `pub mod vr`: one documented constant per row (the value reference; the offset within a
//!   copy for rows of a [`Copies`] section), plus the items written in the invocation;
//! - `pub fn variables(defaults) -> Vec<VarDef>`: the table in row order, which becomes
//!   `modelDescription.xml`, its GUID, the layer's [`VariableInfo`](fmi_export::VariableInfo)s
//!   and the documentation;
//! - on the model, `table_get_{real,integer,string}(vr) -> Option<_>`,
//!   `table_set_*(vr, value) -> Option<Result<(), String>>` (check, store, hook; `None`: no
//!   settable variable of that type), `table_store_*` (store only), `table_apply_starts`
//!   (every settable row's start value), `table_write_state` / `table_read_state` (every
//!   settable value, section by section: Integers, then one block of Reals, then Strings, each
//!   in value-reference order; a [`Copies`] section copy by copy) and `table_field_owner`
//!   (the FMI name of the settable variable stored in a field of that name).
//!
//! Inside the model's `impl Fmi2Model`, [`table_accessors!`](crate::table_accessors) writes
//! `get_real` … `set_string` over these.
//!
//! Dispatch is a `match` on the value reference per base type (one for the plain sections,
//! one per section of copies on the offset), as a hand-written one would be, and the getters
//! and setters are always inlined into the FMI layer's `fmi2Get*`/`fmi2Set*`.
//!
//! Sections keep the row order of the XML: a plain section `{ rows }` lists its rows once; a
//! section `for k in C { rows }` repeats its rows for `k = 1..=count` with the numbering,
//! names and descriptions of `C:` [`Copies`] (one row template per per-DG variable); in its
//! places and start values `k` is the copy's number.
//!
//! ```
//! use fmu_common::table::Copies;
//! #[derive(Default)]
//! pub struct Gain { k: f64, u: Vec<f64>, y: Vec<f64>, n: usize }
//! pub struct Defaults { k: f64, n: usize }
//! pub struct Channel;
//! impl Copies for Channel {
//!     type Model = Gain;
//!     type Defaults = Defaults;
//!     fn count_in(d: &Defaults) -> usize { d.n }
//!     fn count(m: &Gain) -> usize { m.n }
//!     fn vr(k: usize, offset: u32) -> u32 { 10 * k as u32 + offset }
//!     fn split(m: &Gain, vr: u32) -> Option<(usize, u32)> {
//!         let k = (vr / 10) as usize;
//!         (1..=m.n).contains(&k).then_some((k, vr % 10))
//!     }
//!     fn name(base: &str, k: usize) -> String { format!("{base}_{k}") }
//!     fn description(_: &Defaults, k: usize, what: &str) -> String { format!("channel {k}: {what}") }
//! }
//! impl Gain {
//!     fn finite(&self, v: f64) -> Result<(), String> {
//!         if v.is_finite() { Ok(()) } else { Err(format!("{v} is not finite")) }
//!     }
//! }
//! fmu_common::variable_table! {
//!     model Gain;
//!     defaults d: Defaults;
//!     /// Value references.
//!     pub mod vr {}
//!     {
//!         /// Gain
//!         K = 0, "k": parameter Real { unit: "1", start: d.k } => k, check finite;
//!     }
//!     for k in Channel {
//!         /// input
//!         U = 1, "u": input Real { unit: "V", start: 0.0 } => u[k - 1];
//!         /// output, k u
//!         Y = 2, "y": output Real { unit: "V" } => y[k - 1];
//!     }
//! }
//! let d = Defaults { k: 2.0, n: 2 };
//! let names: Vec<_> = variables(&d).iter().map(|v| (v.name, v.vr)).collect();
//! assert_eq!(names, [("k", 0), ("u_1", 11), ("y_1", 12), ("u_2", 21), ("y_2", 22)]);
//! let mut m = Gain { u: vec![0.0; 2], y: vec![0.0; 2], n: 2, ..Gain::default() };
//! m.table_apply_starts(&d);
//! assert_eq!(m.table_get_real(vr::K), Some(2.0));
//! assert!(m.table_set_real(vr::K, f64::NAN).unwrap().is_err());
//! assert!(m.table_set_real(Channel::vr(2, vr::U), 3.0).unwrap().is_ok());
//! assert_eq!(m.u, [0.0, 3.0]);
//! assert!(m.table_set_real(Channel::vr(2, vr::Y), 3.0).is_none());
//! ```

mod parts;

/// How a section of the table is repeated (one copy per DG, say): how many copies, and the
/// value reference, name and description of copy `k` (`1..=count`).
pub trait Copies {
    /// The model the copies live in.
    type Model;
    /// What the start values come from.
    type Defaults;
    /// The number of copies described by `d` (the table's length).
    fn count_in(d: &Self::Defaults) -> usize;
    /// The number of copies in a model.
    fn count(m: &Self::Model) -> usize;
    /// The value reference of the row at `offset` in copy `k`.
    fn vr(k: usize, offset: u32) -> u32;
    /// `(k, offset)` of a value reference of some copy of `m`, else `None` (inverse of
    /// [`Copies::vr`]).
    fn split(m: &Self::Model, vr: u32) -> Option<(usize, u32)>;
    /// The name of copy `k` of the row named `base`.
    fn name(base: &str, k: usize) -> String;
    /// The description of copy `k` of the row described by `what`.
    fn description(d: &Self::Defaults, k: usize, what: &str) -> String;
}

pub use __private::{parameters, parameters_and_inputs};

/// What the macro's expansion refers to.
#[doc(hidden)]
pub mod __private {
    pub use crate::intern;
    pub use fmi_export::state_io::{Reader, Writer};
    pub use fmi_export::Logger;
    pub use model_description::builder::{Template, VarDef, VarType};

    /// The refusal of a getter for a value reference no row of base type `ty` has (out of
    /// line: the getters are inlined into the FMI layer's value loops).
    #[cold]
    #[inline(never)]
    pub fn no_variable(ty: &str, vr: u32) -> String {
        format!("no {ty} variable with value reference {vr}")
    }

    /// The refusal of a setter for a value reference no settable row of base type `ty` has
    /// (out of line, as [`no_variable`]).
    #[cold]
    #[inline(never)]
    pub fn not_settable(ty: &str, vr: u32) -> String {
        format!("{ty} variable {vr} cannot be set")
    }

    /// A row's type with the `min`/`max` of its [`Range`](crate::Range) (a Real's).
    pub fn ranged(ty: VarType, r: &crate::Range) -> VarType {
        match ty {
            VarType::Real {
                unit,
                start,
                nominal,
                ..
            } => VarType::Real {
                unit,
                start,
                min: r.min,
                max: r.max,
                nominal,
            },
            other => other,
        }
    }

    /// Every InitialUnknown output of `rows` depends on the Knowns of Initialization Mode that
    /// `known` selects (FMI 2.0 §2.2.8: inputs and variables with initial exact or approx),
    /// in row order: the table's `initial outputs depend on` rule.
    pub fn initial_dependencies(rows: &mut [VarDef], known: fn(&VarDef) -> bool) {
        use model_description::{Causality, Initial};
        let vrs: ::std::vec::Vec<u32> = rows.iter().filter(|r| known(r)).map(|r| r.vr).collect();
        let vrs = crate::intern_vrs(vrs);
        for r in rows.iter_mut() {
            let unknown = r.causality == Causality::Output
                && matches!(
                    r.effective_initial(),
                    Some(Initial::Approx | Initial::Calculated)
                );
            if unknown {
                r.init_depends_on = Some(vrs);
            }
        }
    }

    /// `initial outputs depend on`: the parameters (fixed or tunable; initial exact).
    pub fn parameters(r: &VarDef) -> bool {
        r.causality == model_description::Causality::Parameter
    }

    /// `initial outputs depend on`: the parameters and the inputs.
    pub fn parameters_and_inputs(r: &VarDef) -> bool {
        parameters(r) || r.causality == model_description::Causality::Input
    }

    /// A row's description: its doc comment, which arrives as `" text"` (one space after `///`;
    /// continuation lines are joined with that space).
    pub fn doc_text(doc: &'static str) -> &'static str {
        doc.strip_prefix(' ').unwrap_or(doc)
    }

    /// The settable value references of one section, per base type, in value-reference order.
    #[derive(Default)]
    pub struct Block {
        pub integer: Vec<u32>,
        pub real: Vec<u32>,
        pub string: Vec<u32>,
    }

    impl Block {
        pub fn sorted(mut self) -> Self {
            self.integer.sort_unstable();
            self.real.sort_unstable();
            self.string.sort_unstable();
            self
        }
    }
}

/// The variable table of an FMU, one row per variable: see [the module](crate::table).
#[macro_export]
macro_rules! variable_table {
    (
        model $Model:ty;
        defaults $d:ident: $Defaults:ty;
        $(outputs depend on $deps:expr;)?
        $(initial outputs depend on $ideps:expr;)?
        $(#[$vr_meta:meta])*
        pub mod $vr:ident { $($vr_item:item)* }
        $( $(for $k:ident in $Cp:ty)? { $($rows:tt)* } )*
    ) => {
        $crate::variable_table!(@sections
            [$Model] [$d: $Defaults] [$($deps)?] [$($ideps)?] [$(#[$vr_meta])*] [$vr] [$($vr_item)*]
            $( [$($k, $Cp)?] { $($rows)* } )*
        );
    };
    (@sections
        [$Model:ty] [$d:ident: $Defaults:ty] $deps:tt [$($ideps:expr)?] [$(#[$vr_meta:meta])*] [$vr:ident] [$($vr_item:item)*]
        $(
            $hdr:tt
            {
                $(
                    $(#[doc = $doc:literal])+
                    $C:ident = $num:literal, $name:literal: $caus:ident $T:ident $targs:tt
                        => $root:ident $(. $seg:tt)* $([$idx:expr] $(. $tail:ident)*)? $(as $conv:ty)?
                        $(, range $range:expr)? $(, check $check:ident)? $(, then $then:ident)?;
                )*
            }
        )*
    ) => {
        $(#[$vr_meta])*
        pub mod $vr {
            $($vr_item)*
            $($(
                $(#[doc = $doc])+
                pub const $C: u32 = $num;
            )*)*
        }

        /// The variable table in the order of `modelDescription.xml`, with start values from
        /// the defaults.
        pub fn variables($d: &$Defaults) -> ::std::vec::Vec<$crate::table::__private::VarDef> {
            let mut rows = ::std::vec::Vec::new();
            $(
                $crate::__table_vars!(rows, $d, $deps, $vr, $hdr,
                    $( ($C, $name, $caus, $T $targs, [$($range)?], [$($doc),+]) )*);
            )*
            $( $crate::table::__private::initial_dependencies(&mut rows, $ideps); )?
            rows
        }

        #[allow(dead_code, unused_variables, unused_mut, clippy::needless_return)]
        impl $Model {
            $crate::__table_methods!($vr, {
                $(
                    $hdr {
                        $(
                            ($C, $T, $caus, { $root $(. $seg)* $([$idx] $(. $tail)*)? }, [$(as $conv)?],
                                [$($range)?], [$($check)?], [$($then)?])
                        )*
                    }
                )*
            });

            /// Stores every settable row's start value (without checks or hooks).
            pub(crate) fn table_apply_starts(&mut self, $d: &$Defaults) {
                $($crate::__table_starts!(self, $d, $vr, $hdr,
                    $( ($C, $caus, $T $targs) )*);)*
            }

            /// The settable value references of each section, per base type, in
            /// value-reference order (a section of copies: copy by copy).
            pub(crate) fn table_blocks(&self) -> ::std::vec::Vec<$crate::table::__private::Block> {
                ::std::vec![$($crate::__table_block!(self, $vr, $hdr,
                    $( ($C, $caus, $T) )*)),*]
            }

            /// Appends every settable value (see the `table` module of `fmu-common`).
            pub(crate) fn table_write_state(&self, w: &mut $crate::table::__private::Writer<'_>) {
                for b in self.table_blocks() {
                    for vr in &b.integer {
                        w.i32(self.table_get_integer(*vr).unwrap_or_default());
                    }
                    if !b.real.is_empty() {
                        let x: ::std::vec::Vec<f64> = b.real.iter()
                            .map(|vr| self.table_get_real(*vr).unwrap_or(f64::NAN))
                            .collect();
                        w.f64s(&x);
                    }
                    for vr in &b.string {
                        w.str(self.table_get_string(*vr).unwrap_or_default());
                    }
                }
            }

            /// Reads what `table_write_state` wrote and stores it (without checks or hooks).
            pub(crate) fn table_read_state(&mut self, r: &mut $crate::table::__private::Reader<'_>)
                -> ::core::result::Result<(), ::std::string::String> {
                for b in self.table_blocks() {
                    for vr in &b.integer {
                        let x = r.i32()?;
                        self.table_store_integer(*vr, x);
                    }
                    if !b.real.is_empty() {
                        let x = r.f64s()?;
                        if x.len() != b.real.len() {
                            return ::core::result::Result::Err(::std::format!(
                                "a block of {} Real values where the table has {}",
                                x.len(),
                                b.real.len()
                            ));
                        }
                        for (vr, x) in b.real.iter().zip(x) {
                            self.table_store_real(*vr, x);
                        }
                    }
                    for vr in &b.string {
                        let x = r.str()?.to_owned();
                        self.table_store_string(*vr, &x);
                    }
                }
                ::core::result::Result::Ok(())
            }

            /// The FMI name of the settable row (outside sections of copies) whose place
            /// ends in a field named `field`.
            pub(crate) fn table_field_owner(field: &str) -> ::core::option::Option<&'static str> {
                $($crate::__table_owner!(field, $hdr,
                    $( ($name, $caus, [stringify!($root) $(, stringify!($seg))*]) )*);)*
                ::core::option::Option::None
            }
        }
    };
}

/// Inside `impl Fmi2Model for M`: `get_real`, `set_real`, `get_integer`, `set_integer`,
/// `get_string` and `set_string` over the `table_*` methods of `M`'s
/// [`variable_table!`](crate::variable_table).
#[macro_export]
macro_rules! table_accessors {
    () => {
        $crate::__table_accessors!(Real get_real set_real: table_get_real table_set_real,
            f64 => f64, |x| x);
        $crate::__table_accessors!(Integer get_integer set_integer:
            table_get_integer table_set_integer, i32 => i32, |x| x);
        $crate::__table_accessors!(String get_string set_string:
            table_get_string table_set_string, &str => ::std::borrow::Cow<'_, str>,
            ::std::borrow::Cow::Borrowed);
    };
}

/// The `Fmi2Model` getter and setter of one base type over the table's (see
/// [`table_accessors!`](crate::table_accessors)): `wrap` turns the table's value into the
/// trait's.
#[doc(hidden)]
#[macro_export]
macro_rules! __table_accessors {
    ($W:ident $get:ident $set:ident: $tget:ident $tset:ident, $V:ty => $R:ty, $wrap:expr) => {
        #[inline(always)]
        fn $get(
            &mut self,
            vr: u32,
            _log: &$crate::table::__private::Logger,
        ) -> ::core::result::Result<$R, ::std::string::String> {
            self.$tget(vr)
                .map($wrap)
                .ok_or_else(|| $crate::table::__private::no_variable(::core::stringify!($W), vr))
        }

        #[inline(always)]
        fn $set(
            &mut self,
            vr: u32,
            value: $V,
            _log: &$crate::table::__private::Logger,
        ) -> ::core::result::Result<(), ::std::string::String> {
            self.$tset(vr, value).unwrap_or_else(|| {
                ::core::result::Result::Err($crate::table::__private::not_settable(
                    ::core::stringify!($W),
                    vr,
                ))
            })
        }
    };
}
