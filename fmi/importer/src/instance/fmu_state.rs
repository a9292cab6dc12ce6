//! FMU states: [`FmuState`] (freed on drop) and the `fmi2Get/Set/Free/(De)SerializeFMUstate`
//! calls.

use std::os::raw::c_char;
use std::ptr;

use fmi2::Status;

use super::Instance;
use crate::error::FmiError;
use crate::ffi::FmuStatePtr;

impl Instance {
    /// `fmi2GetFMUstate` into a new state.
    pub fn get_fmu_state(&self) -> Result<FmuState<'_>, FmiError> {
        let mut state = FmuState {
            instance: self,
            ptr: ptr::null_mut(),
        };
        self.update_fmu_state(&mut state)?;
        Ok(state)
    }

    /// `fmi2GetFMUstate` into an existing state of this instance (the FMU overwrites it).
    pub fn update_fmu_state(&self, state: &mut FmuState<'_>) -> Result<Status, FmiError> {
        self.own_state("fmi2GetFMUstate", state)?;
        let mark = self.env.total();
        let status = self.call("fmi2GetFMUstate", |api, c| {
            // SAFETY: `state.ptr` is NULL or a state this instance returned earlier.
            unsafe { (api.fmi2GetFMUstate)(c, &mut state.ptr) }
        })?;
        if state.ptr.is_null() {
            return Err(self.error(
                "fmi2GetFMUstate",
                Status::Error,
                Some("returned a NULL state".into()),
                mark,
            ));
        }
        Ok(status)
    }

    /// `fmi2SetFMUstate`.
    pub fn set_fmu_state(&self, state: &FmuState<'_>) -> Result<Status, FmiError> {
        self.own_state("fmi2SetFMUstate", state)?;
        self.call("fmi2SetFMUstate", |api, c| {
            // SAFETY: `state.ptr` is a live state of this instance.
            unsafe { (api.fmi2SetFMUstate)(c, state.ptr) }
        })
    }

    /// `fmi2FreeFMUstate`, reporting the status (dropping a state frees it too, silently).
    pub fn free_fmu_state(&self, mut state: FmuState<'_>) -> Result<Status, FmiError> {
        self.own_state("fmi2FreeFMUstate", &state)?;
        let mut p = std::mem::replace(&mut state.ptr, ptr::null_mut());
        self.call("fmi2FreeFMUstate", |api, c| {
            // SAFETY: `p` is a live state of this instance, freed once (state.ptr is cleared).
            unsafe { (api.fmi2FreeFMUstate)(c, &mut p) }
        })
    }

    /// `fmi2SerializedFMUstateSize` + `fmi2SerializeFMUstate`.
    pub fn serialize_fmu_state(&self, state: &FmuState<'_>) -> Result<Vec<u8>, FmiError> {
        self.own_state("fmi2SerializeFMUstate", state)?;
        let mut size = 0usize;
        self.call("fmi2SerializedFMUstateSize", |api, c| {
            // SAFETY: `state.ptr` is a live state of this instance; `size` a valid out-pointer.
            unsafe { (api.fmi2SerializedFMUstateSize)(c, state.ptr, &mut size) }
        })?;
        let mut bytes = vec![0u8; size];
        self.call("fmi2SerializeFMUstate", |api, c| {
            // SAFETY: `bytes` has `size` writable bytes, as the FMU asked for.
            unsafe {
                (api.fmi2SerializeFMUstate)(c, state.ptr, bytes.as_mut_ptr() as *mut c_char, size)
            }
        })?;
        Ok(bytes)
    }

    /// `fmi2DeSerializeFMUstate` into a new state.
    pub fn deserialize_fmu_state(&self, bytes: &[u8]) -> Result<FmuState<'_>, FmiError> {
        let mut state = FmuState {
            instance: self,
            ptr: ptr::null_mut(),
        };
        let mark = self.env.total();
        self.call("fmi2DeSerializeFMUstate", |api, c| {
            // SAFETY: `bytes` is readable for its length; `state.ptr` is NULL (a new state).
            unsafe {
                (api.fmi2DeSerializeFMUstate)(
                    c,
                    bytes.as_ptr() as *const c_char,
                    bytes.len(),
                    &mut state.ptr,
                )
            }
        })?;
        if state.ptr.is_null() {
            return Err(self.error(
                "fmi2DeSerializeFMUstate",
                Status::Error,
                Some("returned a NULL state".into()),
                mark,
            ));
        }
        Ok(state)
    }

    fn own_state(&self, function: &'static str, state: &FmuState<'_>) -> Result<(), FmiError> {
        if ptr::eq(state.instance, self) {
            Ok(())
        } else {
            Err(self.refuse(
                function,
                format!(
                    "the state belongs to instance \"{}\"",
                    state.instance.name()
                ),
            ))
        }
    }
}

/// An `fmi2FMUstate` of one instance, freed with `fmi2FreeFMUstate` when dropped (unless the
/// instance returned `fmi2Fatal`). It borrows the instance, so it cannot outlive it.
pub struct FmuState<'i> {
    instance: &'i Instance,
    ptr: FmuStatePtr,
}

impl FmuState<'_> {
    /// The raw `fmi2FMUstate`.
    pub fn as_ptr(&self) -> FmuStatePtr {
        self.ptr
    }

    /// The instance the state belongs to.
    pub fn instance(&self) -> &Instance {
        self.instance
    }
}

impl std::fmt::Debug for FmuState<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FmuState")
            .field("instance", &self.instance.name())
            .field("ptr", &self.ptr)
            .finish()
    }
}

impl Drop for FmuState<'_> {
    fn drop(&mut self) {
        if self.ptr.is_null() || self.instance.fatal.get() {
            return;
        }
        let mut p = std::mem::replace(&mut self.ptr, ptr::null_mut());
        let _ = self.instance.call("fmi2FreeFMUstate", |api, c| {
            // SAFETY: `p` is a live state of this (live, borrowed) instance, freed once.
            unsafe { (api.fmi2FreeFMUstate)(c, &mut p) }
        });
    }
}
