//! `fmi2Get{Real,Integer,Boolean,String}` and `fmi2Set*`, or FMI 3.0's
//! `fmi3Get/Set{Float64,Int32,Boolean,String}`: arrays checked for equal length; FMI 3.0
//! array elements of the view (`crate::view::Elements`) gathered into whole arrays, one call
//! with `nValues` the sum of the sizes (Float64 and Int32); booleans converted to and from `fmi2Boolean` (C `int`) or
//! `fmi3Boolean` (one byte), strings copied in and out.

use std::cell::RefCell;
use std::collections::HashMap;
use std::ffi::{CStr, CString};
use std::ptr;
use std::sync::Arc;

use fmi2::abi::fmi2_boolean as fmi_bool;
use fmi2::Status;
use fmi3::abi::fmi3_boolean;

use super::Instance;
use crate::error::FmiError;
use crate::ffi::{Boolean, FmiString, FMI2_FALSE};
use crate::ffi3::FMI3_FALSE;

/// FMI 3.0 with arrays: the value references of one call for view value references `vrs`
/// (each array once and whole, in the order of first mention; scalars as they are), the
/// position of each of `vrs` in that call's values, and their number (FMI 3.0's `nValues`).
pub(super) struct Gathered {
    pub(super) call: Vec<u32>,
    pub(super) pos: Vec<usize>,
    pub(super) total: usize,
    /// For a set that names only some elements of an array: the view value references of
    /// every element of the call, read first so that the others keep their values (empty
    /// when `vrs` covers every element).
    pub(super) read_first: Vec<u32>,
}

/// How many value-reference lists an instance keeps the plan of ([`Plans`]).
const PLANS_KEPT: usize = 16;

/// The gather plans ([`Gathered`], or `None`: only scalars) of the value-reference lists an
/// FMI 3.0 instance with arrays was asked last. A master asks the same few lists at every
/// step: a plan found again costs one comparison of the lists, instead of a hash lookup per
/// value reference and the plan's allocations.
#[derive(Default)]
pub(super) struct Plans(RefCell<Vec<Plan>>);

/// A value-reference list and its plan ([`Plans`]).
type Plan = (Box<[u32]>, Option<Arc<Gathered>>);

/// How many values a gathered call moves through a buffer on the stack (more: on the heap).
const STACK_VALUES: usize = 64;

impl Instance {
    /// `None` unless `vrs` names an array element of the view (`crate::view::Elements`).
    fn gather(&self, vrs: &[u32]) -> Option<Gathered> {
        let el = &self.fmu.inner.elements;
        if el.of.is_empty() || !vrs.iter().any(|v| el.of.contains_key(v)) {
            return None;
        }
        let mut call = Vec::new();
        let mut start: HashMap<u32, usize> = HashMap::new();
        let mut total = 0;
        let pos: Vec<usize> = vrs
            .iter()
            .map(|vr| {
                let (a, i) = el.of.get(vr).copied().unwrap_or((*vr, 0));
                let s = *start.entry(a).or_insert_with(|| {
                    call.push(a);
                    let s = total;
                    total += el.len.get(&a).copied().unwrap_or(1);
                    s
                });
                s + i
            })
            .collect();
        let mut covered = pos.clone();
        covered.sort_unstable();
        covered.dedup();
        let mut read_first = Vec::new();
        if covered.len() < total {
            // the current values, read element by element through the view
            for a in &call {
                let n = el.len.get(a).copied().unwrap_or(1);
                read_first.extend((0..n).map(|i| {
                    el.of
                        .iter()
                        .find(|(_, &(x, j))| x == *a && j == i)
                        .map_or(*a, |(v, _)| *v)
                }));
            }
        }
        Some(Gathered {
            call,
            pos,
            total,
            read_first,
        })
    }

    /// [`Instance::gather`] of `vrs`, from [`Plans`] when it was asked recently.
    fn plan(&self, vrs: &[u32]) -> Option<Arc<Gathered>> {
        if self.fmu.inner.elements.of.is_empty() {
            return None;
        }
        if let Some((_, g)) = self.plans.0.borrow().iter().find(|(k, _)| **k == *vrs) {
            return g.clone();
        }
        let g = self.gather(vrs).map(Arc::new);
        let mut plans = self.plans.0.borrow_mut();
        if plans.len() == PLANS_KEPT {
            plans.remove(0);
        }
        plans.push((vrs.into(), g.clone()));
        g
    }

    /// [`Instance::gather`], or `vrs` as they are (scalars).
    pub(super) fn gathered(&self, vrs: &[u32]) -> Gathered {
        self.gather(vrs).unwrap_or_else(|| Gathered {
            call: vrs.to_vec(),
            pos: (0..vrs.len()).collect(),
            total: vrs.len(),
            read_first: Vec::new(),
        })
    }

    /// An FMI 3.0 get through `raw` (value references, values), whole arrays gathered into
    /// the one call.
    fn get3<T: Copy + Default>(
        &self,
        vrs: &[u32],
        out: &mut [T],
        raw: impl Fn(&[u32], &mut [T]) -> Result<Status, FmiError>,
    ) -> Result<Status, FmiError> {
        let Some(g) = self.plan(vrs) else {
            return raw(vrs, out);
        };
        with_buffer(g.total, |buf| {
            let status = raw(&g.call, buf)?;
            for (o, p) in out.iter_mut().zip(&g.pos) {
                *o = buf[*p];
            }
            Ok(status)
        })
    }

    /// An FMI 3.0 set through `raw`, whole arrays in the one call: an array of which `vrs`
    /// names only some elements is read first (`get`), so that the others keep their values.
    fn set3<T: Copy + Default>(
        &self,
        vrs: &[u32],
        values: &[T],
        get: impl Fn(&[u32], &mut [T]) -> Result<Status, FmiError>,
        raw: impl Fn(&[u32], &[T]) -> Result<Status, FmiError>,
    ) -> Result<Status, FmiError> {
        let Some(g) = self.plan(vrs) else {
            return raw(vrs, values);
        };
        with_buffer(g.total, |buf| {
            if !g.read_first.is_empty() {
                get(&g.read_first, buf)?;
            }
            for (v, p) in values.iter().zip(&g.pos) {
                buf[*p] = *v;
            }
            raw(&g.call, buf)
        })
    }

    /// `fmi2GetReal` / `fmi3GetFloat64`.
    pub fn get_real(&self, vrs: &[u32]) -> Result<Vec<f64>, FmiError> {
        let mut out = vec![0.0; vrs.len()];
        self.get_real_into(vrs, &mut out)?;
        Ok(out)
    }

    /// `fmi2GetReal` / `fmi3GetFloat64` into a caller's buffer (`out.len() == vrs.len()`).
    pub fn get_real_into(&self, vrs: &[u32], out: &mut [f64]) -> Result<Status, FmiError> {
        self.get_real_boxed(vrs, out).map_err(|e| *e)
    }

    /// [`Instance::get_real_into`] with the error boxed, the FMI 2.0 call inline (the
    /// master's hot path).
    #[inline(always)]
    pub(crate) fn get_real_boxed(
        &self,
        vrs: &[u32],
        out: &mut [f64],
    ) -> Result<Status, Box<FmiError>> {
        if vrs.len() == out.len() {
            let r = self.try_call2("fmi2GetReal", |api, c| {
                // SAFETY: both arrays have `vrs.len()` elements and outlive the call.
                unsafe { (api.fmi2GetReal)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
            });
            if let Some(r) = r {
                return r;
            }
        }
        self.get_real_general(vrs, out).map_err(Box::new)
    }

    /// [`Instance::get_real_into`] other than an FMI 2.0 call that may be made (FMI 3.0, a
    /// refusal): out of line.
    #[inline(never)]
    fn get_real_general(&self, vrs: &[u32], out: &mut [f64]) -> Result<Status, FmiError> {
        if let Some(api) = self.api3() {
            self.check_len("fmi3GetFloat64", vrs.len(), out.len())?;
            return self.get3(vrs, out, |vrs, out| {
                self.call3("fmi3GetFloat64", api, |api, c| {
                    // SAFETY: the arrays have the lengths passed and outlive the call.
                    unsafe {
                        (api.fmi3GetFloat64)(
                            c,
                            vrs.as_ptr(),
                            vrs.len(),
                            out.as_mut_ptr(),
                            out.len(),
                        )
                    }
                })
            });
        }
        self.check_len("fmi2GetReal", vrs.len(), out.len())?;
        self.call("fmi2GetReal", |api, c| {
            // SAFETY: both arrays have `vrs.len()` elements and outlive the call.
            unsafe { (api.fmi2GetReal)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
        })
    }

    /// `fmi2SetReal` / `fmi3SetFloat64`.
    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> Result<Status, FmiError> {
        self.set_real_boxed(vrs, values).map_err(|e| *e)
    }

    /// [`Instance::set_real`] with the error boxed, the FMI 2.0 call inline (the master's hot
    /// path).
    #[inline(always)]
    pub(crate) fn set_real_boxed(
        &self,
        vrs: &[u32],
        values: &[f64],
    ) -> Result<Status, Box<FmiError>> {
        if vrs.len() == values.len() {
            let r = self.try_call2("fmi2SetReal", |api, c| {
                // SAFETY: both arrays have `vrs.len()` elements and outlive the call.
                unsafe { (api.fmi2SetReal)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
            });
            if let Some(r) = r {
                return r;
            }
        }
        self.set_real_general(vrs, values).map_err(Box::new)
    }

    /// [`Instance::set_real`] other than an FMI 2.0 call that may be made (FMI 3.0, a
    /// refusal): out of line.
    #[inline(never)]
    fn set_real_general(&self, vrs: &[u32], values: &[f64]) -> Result<Status, FmiError> {
        if let Some(api) = self.api3() {
            self.check_len("fmi3SetFloat64", vrs.len(), values.len())?;
            return self.set3(
                vrs,
                values,
                |vrs, out| self.get_real_into(vrs, out),
                |vrs, values| {
                    self.call3("fmi3SetFloat64", api, |api, c| {
                        // SAFETY: the arrays have the lengths passed and outlive the call.
                        unsafe {
                            (api.fmi3SetFloat64)(
                                c,
                                vrs.as_ptr(),
                                vrs.len(),
                                values.as_ptr(),
                                values.len(),
                            )
                        }
                    })
                },
            );
        }
        self.check_len("fmi2SetReal", vrs.len(), values.len())?;
        self.call("fmi2SetReal", |api, c| {
            // SAFETY: both arrays have `vrs.len()` elements and outlive the call.
            unsafe { (api.fmi2SetReal)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
        })
    }

    /// `fmi2GetInteger` (also for Enumeration variables) / `fmi3GetInt32`.
    pub fn get_integer(&self, vrs: &[u32]) -> Result<Vec<i32>, FmiError> {
        let mut out = vec![0; vrs.len()];
        self.get_integer_into(vrs, &mut out)?;
        Ok(out)
    }

    /// `fmi2GetInteger` / `fmi3GetInt32` into a caller's buffer.
    pub fn get_integer_into(&self, vrs: &[u32], out: &mut [i32]) -> Result<Status, FmiError> {
        if let Some(api) = self.api3() {
            self.check_len("fmi3GetInt32", vrs.len(), out.len())?;
            return self.get3(vrs, out, |vrs, out| {
                self.call3("fmi3GetInt32", api, |api, c| {
                    // SAFETY: the arrays have the lengths passed and outlive the call.
                    unsafe {
                        (api.fmi3GetInt32)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
                    }
                })
            });
        }
        self.check_len("fmi2GetInteger", vrs.len(), out.len())?;
        self.call("fmi2GetInteger", |api, c| {
            // SAFETY: both arrays have `vrs.len()` elements and outlive the call.
            unsafe { (api.fmi2GetInteger)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
        })
    }

    /// `fmi2SetInteger` / `fmi3SetInt32`.
    pub fn set_integer(&self, vrs: &[u32], values: &[i32]) -> Result<Status, FmiError> {
        if let Some(api) = self.api3() {
            self.check_len("fmi3SetInt32", vrs.len(), values.len())?;
            return self.set3(
                vrs,
                values,
                |vrs, out| self.get_integer_into(vrs, out),
                |vrs, values| {
                    self.call3("fmi3SetInt32", api, |api, c| {
                        // SAFETY: the arrays have the lengths passed and outlive the call.
                        unsafe {
                            (api.fmi3SetInt32)(
                                c,
                                vrs.as_ptr(),
                                vrs.len(),
                                values.as_ptr(),
                                values.len(),
                            )
                        }
                    })
                },
            );
        }
        self.check_len("fmi2SetInteger", vrs.len(), values.len())?;
        self.call("fmi2SetInteger", |api, c| {
            // SAFETY: both arrays have `vrs.len()` elements and outlive the call.
            unsafe { (api.fmi2SetInteger)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
        })
    }

    /// `fmi2GetBoolean` / `fmi3GetBoolean` (any non-zero value is `true`).
    pub fn get_boolean(&self, vrs: &[u32]) -> Result<Vec<bool>, FmiError> {
        if let Some(api) = self.api3() {
            let mut raw = vec![FMI3_FALSE; vrs.len()];
            self.call3("fmi3GetBoolean", api, |api, c| {
                // SAFETY: both arrays have `vrs.len()` elements (bytes) and outlive the call.
                unsafe {
                    (api.fmi3GetBoolean)(c, vrs.as_ptr(), vrs.len(), raw.as_mut_ptr(), raw.len())
                }
            })?;
            return Ok(raw.into_iter().map(|b| b != FMI3_FALSE).collect());
        }
        let mut raw: Vec<Boolean> = vec![FMI2_FALSE; vrs.len()];
        self.call("fmi2GetBoolean", |api, c| {
            // SAFETY: both arrays have `vrs.len()` elements and outlive the call.
            unsafe { (api.fmi2GetBoolean)(c, vrs.as_ptr(), vrs.len(), raw.as_mut_ptr()) }
        })?;
        Ok(raw.into_iter().map(|b| b != FMI2_FALSE).collect())
    }

    /// `fmi2SetBoolean` / `fmi3SetBoolean` (`true` → 1).
    pub fn set_boolean(&self, vrs: &[u32], values: &[bool]) -> Result<Status, FmiError> {
        if let Some(api) = self.api3() {
            self.check_len("fmi3SetBoolean", vrs.len(), values.len())?;
            let raw: Vec<u8> = values.iter().map(|&b| fmi3_boolean(b)).collect();
            return self.call3("fmi3SetBoolean", api, |api, c| {
                // SAFETY: both arrays have `vrs.len()` elements and outlive the call.
                unsafe { (api.fmi3SetBoolean)(c, vrs.as_ptr(), vrs.len(), raw.as_ptr(), raw.len()) }
            });
        }
        self.check_len("fmi2SetBoolean", vrs.len(), values.len())?;
        let raw: Vec<Boolean> = values.iter().map(|&b| fmi_bool(b)).collect();
        self.call("fmi2SetBoolean", |api, c| {
            // SAFETY: both arrays have `vrs.len()` elements and outlive the call.
            unsafe { (api.fmi2SetBoolean)(c, vrs.as_ptr(), vrs.len(), raw.as_ptr()) }
        })
    }

    /// `fmi2GetString` / `fmi3GetString`; the strings are copied out at once (the FMU's
    /// buffers are only valid until its next call). Invalid UTF-8 is replaced by U+FFFD.
    pub fn get_string(&self, vrs: &[u32]) -> Result<Vec<String>, FmiError> {
        let mut raw: Vec<FmiString> = vec![ptr::null(); vrs.len()];
        let mark = self.env.total();
        let function = if let Some(api) = self.api3() {
            self.call3("fmi3GetString", api, |api, c| {
                // SAFETY: both arrays have `vrs.len()` elements and outlive the call.
                unsafe {
                    (api.fmi3GetString)(c, vrs.as_ptr(), vrs.len(), raw.as_mut_ptr(), raw.len())
                }
            })?;
            "fmi3GetString"
        } else {
            self.call("fmi2GetString", |api, c| {
                // SAFETY: both arrays have `vrs.len()` elements and outlive the call.
                unsafe { (api.fmi2GetString)(c, vrs.as_ptr(), vrs.len(), raw.as_mut_ptr()) }
            })?;
            "fmi2GetString"
        };
        raw.iter()
            .zip(vrs)
            .map(|(&p, vr)| {
                if p.is_null() {
                    Err(self.error(
                        function,
                        Status::Error,
                        Some(format!("returned NULL for value reference {vr}")),
                        mark,
                    ))
                } else {
                    // SAFETY: the FMU returned a C string that is valid until its next call;
                    // it is copied before any other call.
                    Ok(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
                }
            })
            .collect()
    }

    /// `fmi2SetString` / `fmi3SetString` (a value containing a NUL byte is refused without
    /// calling).
    pub fn set_string<S: AsRef<str>>(&self, vrs: &[u32], values: &[S]) -> Result<Status, FmiError> {
        let v3 = self.api3();
        let function = if v3.is_some() {
            "fmi3SetString"
        } else {
            "fmi2SetString"
        };
        self.check_len(function, vrs.len(), values.len())?;
        let owned = values
            .iter()
            .map(|s| CString::new(s.as_ref()))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| self.refuse(function, "a value contains a NUL byte"))?;
        let ptrs: Vec<FmiString> = owned.iter().map(|s| s.as_ptr()).collect();
        if let Some(api) = v3 {
            return self.call3(function, api, |api, c| {
                // SAFETY: `ptrs` holds `vrs.len()` C strings that outlive the call.
                unsafe {
                    (api.fmi3SetString)(c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr(), ptrs.len())
                }
            });
        }
        self.call(function, |api, c| {
            // SAFETY: `ptrs` holds `vrs.len()` C strings that outlive the call.
            unsafe { (api.fmi2SetString)(c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr()) }
        })
    }
}

/// Runs `f` on a buffer of `n` default values: on the stack up to [`STACK_VALUES`], else on
/// the heap.
fn with_buffer<T: Copy + Default, R>(n: usize, f: impl FnOnce(&mut [T]) -> R) -> R {
    if n <= STACK_VALUES {
        let mut buf = [T::default(); STACK_VALUES];
        f(&mut buf[..n])
    } else {
        f(&mut vec![T::default(); n])
    }
}
