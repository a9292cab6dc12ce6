//! The parts `variable_table!` is made of (exported because its expansion names them with
//! `$crate::`; not for direct use): the rows as `VarDef`s, the get/set/store accessors (one
//! dispatch for every operation, base type and kind of section), start values, the state
//! blocks, and the compile-time filters by base type, causality and kind of section.

#[doc(hidden)]
#[macro_export]
macro_rules! __table_vars {
    ($rows:ident, $d:ident, $deps:tt, $vr:ident, [],
        $( ($C:ident, $name:literal, $caus:ident, $T:ident $targs:tt, $range:tt, [$($doc:literal),+]) )*) => {
        $(
            $rows.push($crate::__table_deps!($caus, $deps,
                $crate::table::__private::VarDef::$caus($name, $vr::$C,
                    $crate::__table_ranged!($crate::__table_type!($T $targs), $range))
                    .describe($crate::table::__private::doc_text(::core::concat!($($doc),+)))));
        )*
    };
    ($rows:ident, $d:ident, $deps:tt, $vr:ident, [$k:ident, $Cp:ty],
        $( ($C:ident, $name:literal, $caus:ident, $T:ident $targs:tt, $range:tt, [$($doc:literal),+]) )*) => {
        for $k in 1..=<$Cp as $crate::table::Copies>::count_in($d) {
            $(
                $rows.push($crate::__table_deps!($caus, $deps,
                    $crate::table::__private::VarDef::$caus(
                        $crate::table::__private::intern(<$Cp as $crate::table::Copies>::name($name, $k)),
                        <$Cp as $crate::table::Copies>::vr($k, $vr::$C),
                        $crate::__table_ranged!($crate::__table_type!($T $targs), $range),
                    )
                    .describe($crate::table::__private::intern(
                        <$Cp as $crate::table::Copies>::description(
                            $d, $k, $crate::table::__private::doc_text(::core::concat!($($doc),+))),
                    ))
                    .copy_of($crate::table::__private::Template {
                        name: $name,
                        description: $crate::table::__private::doc_text(::core::concat!($($doc),+)),
                        first_vr: <$Cp as $crate::table::Copies>::vr(1, $vr::$C),
                        copy: $k,
                    })));
            )*
        }
    };
}

/// A row's type with its range's `min`/`max` (none: the type as written).
#[doc(hidden)]
#[macro_export]
macro_rules! __table_ranged {
    ($ty:expr, []) => {
        $ty
    };
    ($ty:expr, [$range:expr]) => {
        $crate::table::__private::ranged($ty, &$range)
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __table_deps {
    (output, [$deps:expr], $row:expr) => {
        $row.depends_on($deps)
    };
    ($caus:ident, $deps:tt, $row:expr) => {
        $row
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __table_opt {
    () => {
        ::core::option::Option::None
    };
    ($e:expr) => {
        ::core::option::Option::Some($e)
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __table_type {
    (Real { unit: $u:literal $(, start: $s:expr)? $(, min: $min:expr)? $(, max: $max:expr)? }) => {
        $crate::table::__private::VarType::Real {
            unit: ::core::option::Option::Some($u),
            start: $crate::__table_opt!($($s)?),
            min: $crate::__table_opt!($($min)?),
            max: $crate::__table_opt!($($max)?),
            nominal: ::core::option::Option::None,
        }
    };
    (Integer { $(start: $s:expr)? $(, min: $min:expr)? $(, max: $max:expr)? }) => {
        $crate::table::__private::VarType::Integer {
            start: $crate::__table_opt!($($s)?),
            min: $crate::__table_opt!($($min)?),
            max: $crate::__table_opt!($($max)?),
        }
    };
    (String { start: $s:expr }) => {
        $crate::table::__private::VarType::String {
            start: ::core::option::Option::Some($s),
        }
    };
}

/// The start value of a row (`Real`/`Integer`/`String` with `start`), for storing.
#[doc(hidden)]
#[macro_export]
macro_rules! __table_start {
    ($T:ident { $(unit: $u:literal,)? start: $s:expr $(, min: $min:expr)? $(, max: $max:expr)? }) => {
        ::core::option::Option::Some($s)
    };
    ($T:ident $targs:tt) => {
        ::core::option::Option::None
    };
}

/// `code` if the two base types are the same.
#[doc(hidden)]
#[macro_export]
macro_rules! __table_if_type {
    (Real, Real, { $($code:tt)* }) => { $($code)* };
    (Integer, Integer, { $($code:tt)* }) => { $($code)* };
    (String, String, { $($code:tt)* }) => { $($code)* };
    ($a:ident, $b:ident, $code:tt) => {};
}

/// `code` if the causality lets the environment set the variable.
#[doc(hidden)]
#[macro_export]
macro_rules! __table_if_settable {
    (parameter, { $($code:tt)* }) => { $($code)* };
    (tunable_parameter, { $($code:tt)* }) => { $($code)* };
    (input, { $($code:tt)* }) => { $($code)* };
    ($caus:ident, $code:tt) => {};
}

/// A value as the getter of its base type returns it.
#[doc(hidden)]
#[macro_export]
macro_rules! __table_read {
    (String, $e:expr) => {
        &*$e
    };
    ($T:ident, $e:expr) => {
        $e
    };
}

/// Stores a value of its base type.
#[doc(hidden)]
#[macro_export]
macro_rules! __table_write {
    (String, $e:expr, $v:expr) => {
        $e = ::std::borrow::ToOwned::to_owned($v)
    };
    ($T:ident, $e:expr, $v:expr) => {
        $e = $v
    };
}

/// The nine accessors `table_{get,set,store}_{real,integer,string}`, and for the Real fast
/// paths `table_get_real_output` and `table_try_set_real`, each one
/// [`__table_dispatch!`](crate::__table_dispatch) over the rows `{ [section] { (row) … } … }`.
#[doc(hidden)]
#[macro_export]
macro_rules! __table_methods {
    ($vr:ident, $sections:tt) => {
        $crate::__table_method!(get Real table_get_real -> f64, $vr, $sections);
        $crate::__table_method!(peek Real table_get_real_output -> f64, $vr, $sections);
        $crate::__table_method!(get Integer table_get_integer -> i32, $vr, $sections);
        $crate::__table_method!(get String table_get_string -> &str, $vr, $sections);
        $crate::__table_method!(set Real table_set_real(f64), $vr, $sections);
        $crate::__table_method!(try Real table_try_set_real(f64), $vr, $sections);
        $crate::__table_method!(set Integer table_set_integer(i32), $vr, $sections);
        $crate::__table_method!(set String table_set_string(&str), $vr, $sections);
        $crate::__table_method!(store Real table_store_real(f64), $vr, $sections);
        $crate::__table_method!(store Integer table_store_integer(i32), $vr, $sections);
        $crate::__table_method!(store String table_store_string(&str), $vr, $sections);
    };
}

/// One accessor: its signature, the dispatch, and what it returns when no row answers.
#[doc(hidden)]
#[macro_export]
macro_rules! __table_method {
    (get $W:ident $name:ident -> $R:ty, $vr:ident, $sections:tt) => {
        #[doc = ::core::concat!("The value of a ", ::core::stringify!($W),
            " variable, if the table has one at `vr`.")]
        #[inline(always)]
        pub(crate) fn $name(&self, vr: u32) -> ::core::option::Option<$R> {
            $crate::__table_dispatch!(get $W, self, vr, [], $vr, $sections);
            ::core::option::Option::None
        }
    };
    (peek $W:ident $name:ident -> $R:ty, $vr:ident, $sections:tt) => {
        #[doc = ::core::concat!("The value of a ", ::core::stringify!($W),
            " output, if the table has one at `vr` (the getter over the outputs alone: a ",
            "dispatch that touches only their places).")]
        #[inline(always)]
        #[allow(dead_code)]
        pub(crate) fn $name(&self, vr: u32) -> ::core::option::Option<$R> {
            $crate::__table_dispatch!(peek $W, self, vr, [], $vr, $sections);
            ::core::option::Option::None
        }
    };
    (set $W:ident $name:ident($V:ty), $vr:ident, $sections:tt) => {
        #[doc = ::core::concat!("Sets a settable ", ::core::stringify!($W),
            " variable: the row's check, the store, the row's hook. `None`: no settable ",
            ::core::stringify!($W), " at `vr`.")]
        #[inline(always)]
        pub(crate) fn $name(&mut self, vr: u32, value: $V)
            -> ::core::option::Option<::core::result::Result<(), ::std::string::String>> {
            $crate::__table_dispatch!(set $W, self, vr, [value], $vr, $sections);
            ::core::option::Option::None
        }
    };
    (try $W:ident $name:ident($V:ty), $vr:ident, $sections:tt) => {
        #[doc = ::core::concat!("The setter's success without its message: `true` if a ",
            "settable ", ::core::stringify!($W), " variable at `vr` took `value` (the row's ",
            "check passed, the store and the hook done, as the setter would), `false` with ",
            "nothing changed if the setter would refuse it (the checks come before the store).")]
        #[inline(always)]
        #[allow(dead_code)]
        pub(crate) fn $name(&mut self, vr: u32, value: $V) -> bool {
            $crate::__table_dispatch!(try $W, self, vr, [value], $vr, $sections);
            false
        }
    };
    (store $W:ident $name:ident($V:ty), $vr:ident, $sections:tt) => {
        #[doc = ::core::concat!("Stores a settable ", ::core::stringify!($W),
            " variable without check or hook; `false`: none at `vr`.")]
        pub(crate) fn $name(&mut self, vr: u32, value: $V) -> bool {
            $crate::__table_dispatch!(store $W, self, vr, [value], $vr, $sections);
            false
        }
    };
}

/// The dispatch of `op` (`get`, `set`: check, store, hook; `store`: store only) for base type
/// `W` on value reference `v`: one `match` over the rows of every plain section, then, for
/// each section of copies, the value reference split into copy and offset and a `match` on the
/// offset over that section's rows (the same dispatch, as a plain section). An arm returns.
#[doc(hidden)]
#[macro_export]
macro_rules! __table_dispatch {
    ($op:ident $W:ident, $s:ident, $v:ident, $val:tt, $vr:ident, {
        $(
            $hdr:tt {
                $( ($C:ident, $T:ident, $caus:ident, $place:tt, $conv:tt, $range:tt, $check:tt, $then:tt) )*
            }
        )*
    }) => {
        match $v {
            $($(
                $vr::$C if $crate::__table_same!($W, $T) && $crate::__table_allows!($op, $caus)
                    && $crate::__table_is_flat!($hdr) => {
                    $crate::__table_if_flat!($hdr, { $crate::__table_if_type!($W, $T, {
                        $crate::__table_if_allows!($op, $caus, {
                            $crate::__table_do!($op $T, $s, $place, $conv, $val, $range, $check, $then);
                        });
                    }); });
                }
            )*)*
            _ => {}
        }
        $(
            $crate::__table_copies!($op $W, $s, $v, $val, $vr, $hdr {
                $( ($C, $T, $caus, $place, $conv, $range, $check, $then) )*
            });
        )*
    };
}

/// A section of copies: split the value reference, dispatch on the offset (nothing for a
/// plain section).
#[doc(hidden)]
#[macro_export]
macro_rules! __table_copies {
    ($op:ident $W:ident, $s:ident, $v:ident, $val:tt, $vr:ident, [] $rows:tt) => {};
    ($op:ident $W:ident, $s:ident, $v:ident, $val:tt, $vr:ident, [$k:ident, $Cp:ty] $rows:tt) => {
        if let ::core::option::Option::Some(($k, offset)) =
            <$Cp as $crate::table::Copies>::split($s, $v)
        {
            $crate::__table_dispatch!($op $W, $s, offset, $val, $vr, { [] $rows });
        }
    };
}

/// What an arm of `op` does with its row's place: `get` returns the value; `set` runs the
/// check, stores, runs the hook and returns `Ok`; `store` stores and returns `true`.
#[doc(hidden)]
#[macro_export]
macro_rules! __table_do {
    (get $T:ident, $s:ident, { $($place:tt)* }, [$($conv:tt)*], [], $range:tt, $check:tt, $then:tt) => {
        return ::core::option::Option::Some($crate::__table_read!($T, $s.$($place)* $($conv)*));
    };
    (peek $T:ident, $s:ident, $place:tt, $conv:tt, [], $range:tt, $check:tt, $then:tt) => {
        $crate::__table_do!(get $T, $s, $place, $conv, [], $range, $check, $then);
    };
    (set $T:ident, $s:ident, { $($place:tt)* }, $conv:tt, [$val:ident], [$($range:expr)?],
        [$($check:ident)?], [$($then:ident)?]) => {
        $(
            if let ::core::result::Result::Err(e) = $crate::Range::check(&$range, $val) {
                return ::core::option::Option::Some(::core::result::Result::Err(e));
            }
        )?
        $(
            if let ::core::result::Result::Err(e) = $s.$check($val) {
                return ::core::option::Option::Some(::core::result::Result::Err(e));
            }
        )?
        $crate::__table_write!($T, $s.$($place)*, $val);
        $( $s.$then(); )?
        return ::core::option::Option::Some(::core::result::Result::Ok(()));
    };
    (try $T:ident, $s:ident, { $($place:tt)* }, $conv:tt, [$val:ident], [$($range:expr)?],
        [$($check:ident)?], [$($then:ident)?]) => {
        $(
            if !$crate::Range::contains(&$range, $val) {
                return false;
            }
        )?
        $(
            if $s.$check($val).is_err() {
                return false;
            }
        )?
        $crate::__table_write!($T, $s.$($place)*, $val);
        $( $s.$then(); )?
        return true;
    };
    (store $T:ident, $s:ident, { $($place:tt)* }, $conv:tt, [$val:ident], $range:tt, $check:tt,
        $then:tt) => {
        $crate::__table_write!($T, $s.$($place)*, $val);
        return true;
    };
}

/// `true` if `op` applies to a row of this causality (`set` and `store`: a settable one).
#[doc(hidden)]
#[macro_export]
macro_rules! __table_allows {
    (get, $caus:ident) => {
        true
    };
    (peek, output) => {
        true
    };
    (peek, $caus:ident) => {
        false
    };
    ($op:ident, $caus:ident) => {
        $crate::__table_settable!($caus)
    };
}

/// `code` if `op` applies to a row of this causality (see `__table_allows`).
#[doc(hidden)]
#[macro_export]
macro_rules! __table_if_allows {
    (get, $caus:ident, { $($code:tt)* }) => { $($code)* };
    (peek, output, { $($code:tt)* }) => { $($code)* };
    (peek, $caus:ident, $code:tt) => {};
    ($op:ident, $caus:ident, $code:tt) => { $crate::__table_if_settable!($caus, $code); };
}

/// `true` if the two base types are the same (a guard: the arm's value reference is of the
/// type the getter or setter serves).
#[doc(hidden)]
#[macro_export]
macro_rules! __table_same {
    (Real, Real) => {
        true
    };
    (Integer, Integer) => {
        true
    };
    (String, String) => {
        true
    };
    ($a:ident, $b:ident) => {
        false
    };
}

/// `true` if the causality lets the environment set the variable.
#[doc(hidden)]
#[macro_export]
macro_rules! __table_settable {
    (parameter) => {
        true
    };
    (tunable_parameter) => {
        true
    };
    (input) => {
        true
    };
    ($caus:ident) => {
        false
    };
}

/// `true` for a plain section (its rows are dispatched by value reference directly).
#[doc(hidden)]
#[macro_export]
macro_rules! __table_is_flat {
    ([]) => {
        true
    };
    ([$($hdr:tt)*]) => {
        false
    };
}

/// `code` for a plain section (the rows of a section of copies name `k`).
#[doc(hidden)]
#[macro_export]
macro_rules! __table_if_flat {
    ([], { $($code:tt)* }) => { $($code)* };
    ([$($hdr:tt)*], $code:tt) => {};
}

/// Stores one value through the store of its base type.
#[doc(hidden)]
#[macro_export]
macro_rules! __table_store_call {
    (Real, $s:ident, $vr:expr, $x:expr) => {
        $s.table_store_real($vr, $x)
    };
    (Integer, $s:ident, $vr:expr, $x:expr) => {
        $s.table_store_integer($vr, $x)
    };
    (String, $s:ident, $vr:expr, $x:expr) => {
        $s.table_store_string($vr, $x)
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __table_starts {
    ($s:ident, $d:ident, $vr:ident, [], $( ($C:ident, $caus:ident, $T:ident $targs:tt) )*) => {
        $(
            $crate::__table_if_settable!($caus, {
                if let ::core::option::Option::Some(x) = $crate::__table_start!($T $targs) {
                    $crate::__table_store_call!($T, $s, $vr::$C, x);
                }
            });
        )*
    };
    ($s:ident, $d:ident, $vr:ident, [$k:ident, $Cp:ty], $( ($C:ident, $caus:ident, $T:ident $targs:tt) )*) => {
        for $k in 1..=<$Cp as $crate::table::Copies>::count_in($d) {
            $(
                $crate::__table_if_settable!($caus, {
                    if let ::core::option::Option::Some(x) = $crate::__table_start!($T $targs) {
                        $crate::__table_store_call!(
                            $T, $s, <$Cp as $crate::table::Copies>::vr($k, $vr::$C), x);
                    }
                });
            )*
        }
    };
}

/// Adds a value reference to the list of its base type.
#[doc(hidden)]
#[macro_export]
macro_rules! __table_push {
    (Real, $b:ident, $vr:expr) => {
        $b.real.push($vr)
    };
    (Integer, $b:ident, $vr:expr) => {
        $b.integer.push($vr)
    };
    (String, $b:ident, $vr:expr) => {
        $b.string.push($vr)
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __table_block {
    ($s:ident, $vr:ident, [], $( ($C:ident, $caus:ident, $T:ident) )*) => {{
        let mut b = $crate::table::__private::Block::default();
        $( $crate::__table_if_settable!($caus, { $crate::__table_push!($T, b, $vr::$C); }); )*
        b.sorted()
    }};
    ($s:ident, $vr:ident, [$k:ident, $Cp:ty], $( ($C:ident, $caus:ident, $T:ident) )*) => {{
        let mut offsets = $crate::table::__private::Block::default();
        $( $crate::__table_if_settable!($caus, { $crate::__table_push!($T, offsets, $vr::$C); }); )*
        let offsets = offsets.sorted();
        let mut b = $crate::table::__private::Block::default();
        for k in 1..=<$Cp as $crate::table::Copies>::count($s) {
            let at = |o: &u32| <$Cp as $crate::table::Copies>::vr(k, *o);
            b.integer.extend(offsets.integer.iter().map(at));
            b.real.extend(offsets.real.iter().map(at));
            b.string.extend(offsets.string.iter().map(at));
        }
        b
    }};
}

#[doc(hidden)]
#[macro_export]
macro_rules! __table_owner {
    ($field:ident, [], $( ($name:literal, $caus:ident, [$($seg:expr),*]) )*) => {
        $(
            $crate::__table_if_settable!($caus, {
                if [$($seg),*].last().copied() == ::core::option::Option::Some($field) {
                    return ::core::option::Option::Some($name);
                }
            });
        )*
    };
    ($field:ident, [$k:ident, $Cp:ty], $($rows:tt)*) => {};
}
