//! The raw FMI 2.0 calls of one instance besides variable access: the lifecycle
//! (`fmi2SetupExperiment` … `fmi2Reset`, `fmi2DoStep`), `fmi2SetDebugLogging`, the FMU-state
//! functions, the status inquiries and the derivative functions. Each returns the raw
//! `fmi2Status`.

use std::ffi::{c_char, c_void, CStr};
use std::ptr;

use importer::ffi::{FmuStatePtr, FMI2_TRUE};

use super::instance::Inst;
use super::status::{StatusFunc, LAST_SUCCESSFUL_TIME};
use super::values::{array, array_mut};

impl Inst<'_> {
    // ----- lifecycle ---------------------------------------------------------------------------

    pub fn setup(&self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> i32 {
        // SAFETY: `c` is this instance's live component; no pointer arguments.
        unsafe {
            (self.t.api.fmi2SetupExperiment)(
                self.c,
                i32::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                i32::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn enter(&self) -> i32 {
        // SAFETY: live component, no pointers.
        unsafe { (self.t.api.fmi2EnterInitializationMode)(self.c) }
    }

    pub fn exit(&self) -> i32 {
        // SAFETY: live component, no pointers.
        unsafe { (self.t.api.fmi2ExitInitializationMode)(self.c) }
    }

    pub fn terminate(&self) -> i32 {
        // SAFETY: live component, no pointers.
        unsafe { (self.t.api.fmi2Terminate)(self.c) }
    }

    pub fn reset(&self) -> i32 {
        // SAFETY: live component, no pointers.
        unsafe { (self.t.api.fmi2Reset)(self.c) }
    }

    pub fn do_step(&self, t: f64, h: f64) -> i32 {
        // SAFETY: live component, no pointers.
        unsafe { (self.t.api.fmi2DoStep)(self.c, t, h, FMI2_TRUE) }
    }

    pub fn do_step_flag(&self, t: f64, h: f64, no_prior: i32) -> i32 {
        // SAFETY: live component, no pointers.
        unsafe { (self.t.api.fmi2DoStep)(self.c, t, h, no_prior) }
    }

    /// `fmi2SetDebugLogging` with these category names.
    pub fn set_debug_logging(&self, on: bool, categories: &[&CStr]) -> i32 {
        let ptrs: Vec<*const c_char> = categories.iter().map(|c| c.as_ptr()).collect();
        self.set_debug_logging_raw(on, ptrs.len(), Some(&ptrs))
    }

    /// `fmi2SetDebugLogging` with an explicit count and a NULL (`None`) or given array, whose
    /// entries may be NULL.
    pub fn set_debug_logging_raw(
        &self,
        on: bool,
        n: usize,
        categories: Option<&[*const c_char]>,
    ) -> i32 {
        self.taint_strings(categories, n);
        let p = array(categories, n);
        // SAFETY: `p` is NULL or an array of at least `n` entries, each NULL or a NUL-terminated
        // string alive during the call.
        unsafe { (self.t.api.fmi2SetDebugLogging)(self.c, i32::from(on), n, p) }
    }

    // ----- FMU state ---------------------------------------------------------------------------

    /// `fmi2GetFMUstate(c, &state)`.
    pub fn get_state(&self, state: &mut FmuStatePtr) -> i32 {
        // SAFETY: `state` is a valid pointer to an fmi2FMUstate holding NULL or a state of this
        // FMU (or, in misuse cases, a pointer to readable foreign memory).
        unsafe { (self.t.api.fmi2GetFMUstate)(self.c, state) }
    }

    /// `fmi2GetFMUstate(c, NULL)`.
    pub fn get_state_null(&self) -> i32 {
        // SAFETY: NULL is passed on purpose; the FMU must refuse it.
        unsafe { (self.t.api.fmi2GetFMUstate)(self.c, ptr::null_mut()) }
    }

    pub fn set_state(&self, state: FmuStatePtr) -> i32 {
        // SAFETY: `state` is NULL, a state of this FMU, or a pointer to readable foreign memory.
        unsafe { (self.t.api.fmi2SetFMUstate)(self.c, state) }
    }

    pub fn free_state(&self, state: &mut FmuStatePtr) -> i32 {
        // SAFETY: as for `get_state`.
        unsafe { (self.t.api.fmi2FreeFMUstate)(self.c, state) }
    }

    /// `fmi2FreeFMUstate(c, NULL)`.
    pub fn free_state_null(&self) -> i32 {
        // SAFETY: NULL on purpose.
        unsafe { (self.t.api.fmi2FreeFMUstate)(self.c, ptr::null_mut()) }
    }

    /// `fmi2SerializedFMUstateSize`; `size` `None` passes NULL.
    pub fn state_size(&self, state: FmuStatePtr, size: Option<&mut usize>) -> i32 {
        let p = size.map_or(ptr::null_mut(), |s| s as *mut usize);
        // SAFETY: `p` is NULL or a valid size_t; `state` as for `set_state`.
        unsafe { (self.t.api.fmi2SerializedFMUstateSize)(self.c, state, p) }
    }

    /// `fmi2SerializeFMUstate` into `buf` with the given `size`; `buf` `None` passes NULL.
    pub fn serialize_into(&self, state: FmuStatePtr, buf: Option<&mut [u8]>, size: usize) -> i32 {
        let p = array_mut(buf, size).cast::<c_char>();
        // SAFETY: `p` is NULL or `size` writable bytes.
        unsafe { (self.t.api.fmi2SerializeFMUstate)(self.c, state, p, size) }
    }

    /// Size, then serialise: the bytes, or the failing call's status.
    pub fn serialize(&self, state: FmuStatePtr) -> Result<Vec<u8>, String> {
        let mut n = 0usize;
        self.ok(
            "fmi2SerializedFMUstateSize",
            self.state_size(state, Some(&mut n)),
        )?;
        let mut buf = vec![0u8; n];
        self.ok(
            "fmi2SerializeFMUstate",
            self.serialize_into(state, Some(&mut buf), n),
        )?;
        Ok(buf)
    }

    /// `fmi2DeSerializeFMUstate(c, bytes, size, state)`; `bytes` `None` passes NULL.
    pub fn deserialize(&self, bytes: Option<&[u8]>, size: usize, state: &mut FmuStatePtr) -> i32 {
        let p = array(bytes, size).cast::<c_char>();
        // SAFETY: `p` is NULL or `size` readable bytes; `state` as for `get_state`.
        unsafe { (self.t.api.fmi2DeSerializeFMUstate)(self.c, p, size, state) }
    }

    /// `fmi2DeSerializeFMUstate(..., NULL)`.
    pub fn deserialize_null_target(&self, bytes: &[u8]) -> i32 {
        // SAFETY: `bytes` is readable for its length; the NULL target is passed on purpose.
        unsafe {
            (self.t.api.fmi2DeSerializeFMUstate)(
                self.c,
                bytes.as_ptr().cast(),
                bytes.len(),
                ptr::null_mut(),
            )
        }
    }

    // ----- status ------------------------------------------------------------------------------

    /// The five status inquiries by name, with a valid or (`null`) NULL value pointer.
    pub fn status_inquiry(&self, func: StatusFunc, kind: i32, null: bool) -> i32 {
        let mut buf = [0u64; 2];
        let p: *mut c_void = if null {
            ptr::null_mut()
        } else {
            buf.as_mut_ptr().cast()
        };
        let api = &self.t.api;
        // SAFETY: `p` is NULL or points to 16 writable, aligned bytes, enough for any of the
        // value types (fmi2Status, fmi2Real, fmi2Integer, fmi2Boolean, fmi2String).
        unsafe {
            match func {
                StatusFunc::Status => (api.fmi2GetStatus)(self.c, kind, p.cast()),
                StatusFunc::Real => (api.fmi2GetRealStatus)(self.c, kind, p.cast()),
                StatusFunc::Integer => (api.fmi2GetIntegerStatus)(self.c, kind, p.cast()),
                StatusFunc::Boolean => (api.fmi2GetBooleanStatus)(self.c, kind, p.cast()),
                StatusFunc::String => (api.fmi2GetStringStatus)(self.c, kind, p.cast()),
            }
        }
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`.
    pub fn last_successful_time(&self) -> (i32, f64) {
        let mut t = f64::NAN;
        // SAFETY: `t` is a valid fmi2Real.
        let s = unsafe { (self.t.api.fmi2GetRealStatus)(self.c, LAST_SUCCESSFUL_TIME, &mut t) };
        (s, t)
    }

    // ----- derivatives -------------------------------------------------------------------------

    /// Derivative function `which` (0: fmi2GetDirectionalDerivative, 1:
    /// fmi2SetRealInputDerivatives, 2: fmi2GetRealOutputDerivatives) with counts of 1 and every
    /// array NULL.
    pub fn derivative_null_arrays(&self, which: usize) -> i32 {
        let api = &self.t.api;
        let (n, c) = (ptr::null(), self.c);
        // SAFETY: NULL arrays with counts > 0 are passed on purpose; the FMU must refuse them.
        unsafe {
            match which {
                0 => {
                    (api.fmi2GetDirectionalDerivative)(c, n, 1, n, 1, ptr::null(), ptr::null_mut())
                }
                1 => (api.fmi2SetRealInputDerivatives)(c, n, 1, ptr::null(), ptr::null()),
                _ => (api.fmi2GetRealOutputDerivatives)(c, n, 1, ptr::null(), ptr::null_mut()),
            }
        }
    }

    /// `fmi2GetDirectionalDerivative` for one unknown and one known.
    pub fn directional_derivative(&self, unknown: u32, known: u32) -> i32 {
        let seed = [1.0f64];
        let mut out = [0.0f64];
        // SAFETY: every array has the one element its count says.
        unsafe {
            (self.t.api.fmi2GetDirectionalDerivative)(
                self.c,
                &unknown,
                1,
                &known,
                1,
                seed.as_ptr(),
                out.as_mut_ptr(),
            )
        }
    }

    /// `fmi2SetRealInputDerivatives` for one variable (`n = 0`: NULL arrays).
    pub fn set_input_derivatives(&self, vr: u32, n: usize) -> i32 {
        let order = [1i32];
        let value = [0.0f64];
        let (pv, po, pd) = if n == 0 {
            (ptr::null(), ptr::null(), ptr::null())
        } else {
            (&vr as *const u32, order.as_ptr(), value.as_ptr())
        };
        // SAFETY: the arrays are NULL with n = 0 or hold the one element n = 1 says.
        unsafe { (self.t.api.fmi2SetRealInputDerivatives)(self.c, pv, n.min(1), po, pd) }
    }

    /// `fmi2GetRealOutputDerivatives` for one variable (`n = 0`: NULL arrays).
    pub fn get_output_derivatives(&self, vr: u32, n: usize) -> i32 {
        let order = [1i32];
        let mut value = [0.0f64];
        let (pv, po, pd) = if n == 0 {
            (ptr::null(), ptr::null(), ptr::null_mut())
        } else {
            (&vr as *const u32, order.as_ptr(), value.as_mut_ptr())
        };
        // SAFETY: as above.
        unsafe { (self.t.api.fmi2GetRealOutputDerivatives)(self.c, pv, n.min(1), po, pd) }
    }
}
