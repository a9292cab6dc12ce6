//! Variable access of one instance: `fmi2Get/Set{Real,Integer,Boolean,String}` with given or
//! NULL arrays and explicit counts, and one variable set or read with the function of its type.

use std::ffi::{c_char, CStr, CString};
use std::ptr;

use super::instance::Inst;
use super::target::{Base, Start, Var};

/// `p` as a C array argument: NULL for `None`; a given slice must hold at least `n` elements.
pub(super) fn array<T>(p: Option<&[T]>, n: usize) -> *const T {
    match p {
        Some(s) => {
            assert!(s.len() >= n, "array shorter than the count passed");
            s.as_ptr()
        }
        None => ptr::null(),
    }
}

/// [`array`] for an output array.
pub(super) fn array_mut<T>(p: Option<&mut [T]>, n: usize) -> *mut T {
    match p {
        Some(s) => {
            assert!(s.len() >= n, "array shorter than the count passed");
            s.as_mut_ptr()
        }
        None => ptr::null_mut(),
    }
}

macro_rules! get_set {
    ($get:ident, $get_raw:ident, $set:ident, $set_raw:ident, $ty:ty, $cget:ident, $cset:ident) => {
        impl Inst<'_> {
            /// Reads `vrs`; the values are meaningful only with a successful status.
            pub fn $get(&self, vrs: &[u32]) -> (i32, Vec<$ty>) {
                let mut out: Vec<$ty> = vec![Default::default(); vrs.len()];
                let s = self.$get_raw(Some(vrs), vrs.len(), Some(&mut out));
                (s, out)
            }

            /// The getter with an explicit count and NULL (`None`) or given arrays.
            pub fn $get_raw(&self, vrs: Option<&[u32]>, n: usize, out: Option<&mut [$ty]>) -> i32 {
                let pv = array(vrs, n);
                let po = array_mut(out, n);
                // SAFETY: each array is NULL or holds at least `n` elements (checked by
                // `array`); passing NULL with n > 0 is what some cases test.
                unsafe { (self.t.api.$cget)(self.c, pv, n, po) }
            }

            pub fn $set(&self, vrs: &[u32], values: &[$ty]) -> i32 {
                assert_eq!(vrs.len(), values.len());
                self.$set_raw(Some(vrs), vrs.len(), Some(values))
            }

            /// The setter with an explicit count and NULL (`None`) or given arrays.
            pub fn $set_raw(&self, vrs: Option<&[u32]>, n: usize, values: Option<&[$ty]>) -> i32 {
                let pv = array(vrs, n);
                let pd = array(values, n);
                // SAFETY: as for the getter.
                unsafe { (self.t.api.$cset)(self.c, pv, n, pd) }
            }
        }
    };
}

get_set!(
    get_real,
    get_real_raw,
    set_real,
    set_real_raw,
    f64,
    fmi2GetReal,
    fmi2SetReal
);
get_set!(
    get_integer,
    get_integer_raw,
    set_integer,
    set_integer_raw,
    i32,
    fmi2GetInteger,
    fmi2SetInteger
);
get_set!(
    get_boolean,
    get_boolean_raw,
    set_boolean,
    set_boolean_raw,
    i32,
    fmi2GetBoolean,
    fmi2SetBoolean
);

impl Inst<'_> {
    /// `fmi2GetString`; the strings are copied at once (they are valid only until the next call).
    pub fn get_string(&self, vrs: &[u32]) -> (i32, Vec<Option<Vec<u8>>>) {
        let mut out: Vec<*const c_char> = vec![ptr::null(); vrs.len()];
        let s = self.get_string_raw(Some(vrs), vrs.len(), Some(&mut out));
        let values = out
            .iter()
            .map(|p| {
                (!p.is_null()).then(|| {
                    // SAFETY: after a successful fmi2GetString each entry is a NUL-terminated
                    // string owned by the FMU and valid until its next call on this instance.
                    unsafe { CStr::from_ptr(*p) }.to_bytes().to_vec()
                })
            })
            .collect();
        (s, values)
    }

    pub fn get_string_raw(
        &self,
        vrs: Option<&[u32]>,
        n: usize,
        out: Option<&mut [*const c_char]>,
    ) -> i32 {
        let pv = array(vrs, n);
        let po = array_mut(out, n);
        // SAFETY: each array is NULL or holds at least `n` elements.
        unsafe { (self.t.api.fmi2GetString)(self.c, pv, n, po) }
    }

    pub fn set_string(&self, vrs: &[u32], values: &[&CStr]) -> i32 {
        assert_eq!(vrs.len(), values.len());
        let ptrs: Vec<*const c_char> = values.iter().map(|v| v.as_ptr()).collect();
        self.set_string_raw(Some(vrs), vrs.len(), Some(&ptrs))
    }

    /// `fmi2SetString` with an explicit count and NULL or given arrays (entries may be NULL).
    pub fn set_string_raw(
        &self,
        vrs: Option<&[u32]>,
        n: usize,
        values: Option<&[*const c_char]>,
    ) -> i32 {
        self.taint_strings(values, n);
        let pv = array(vrs, n);
        let pd = array(values, n);
        // SAFETY: each array is NULL or holds at least `n` elements; each string pointer is NULL
        // or a NUL-terminated string alive during the call.
        unsafe { (self.t.api.fmi2SetString)(self.c, pv, n, pd) }
    }

    /// Sets one variable to `value` with the setter of its type.
    pub fn set_value(&self, v: &Var, value: &Start) -> i32 {
        match value {
            Start::Real(x) => self.set_real(&[v.vr], &[*x]),
            Start::Integer(x) => self.set_integer(&[v.vr], &[*x]),
            Start::Boolean(x) => self.set_boolean(&[v.vr], &[i32::from(*x)]),
            Start::String(s) => {
                let c = CString::new(s.as_str()).unwrap_or_default();
                self.set_string(&[v.vr], &[&c])
            }
        }
    }

    /// Reads one variable with the getter of its type (status, and the value as a string).
    pub fn get_value(&self, v: &Var) -> (i32, String) {
        match v.base {
            Base::Real => {
                let (s, x) = self.get_real(&[v.vr]);
                (s, format!("{:?}", x[0]))
            }
            Base::Integer => {
                let (s, x) = self.get_integer(&[v.vr]);
                (s, x[0].to_string())
            }
            Base::Boolean => {
                let (s, x) = self.get_boolean(&[v.vr]);
                (s, x[0].to_string())
            }
            Base::String => {
                let (s, x) = self.get_string(&[v.vr]);
                (
                    s,
                    x[0].as_ref()
                        .map_or("NULL".into(), |b| String::from_utf8_lossy(b).into_owned()),
                )
            }
        }
    }
}
