//! FMU states: `fmi2GetFMUstate`, `fmi2SetFMUstate`, `fmi2FreeFMUstate` and their
//! serialisation.

use std::sync::atomic::Ordering;

use crate::abi::*;
use crate::instance::Instance;
use crate::model::{Fmi2Model, Status};
use crate::state::{Call, Func};

use super::*;

fn foreign_state(name: &str) -> String {
    format!("{name} is not an FMU state of this FMU (wrong or freed pointer)")
}

/// `fmi2GetFMUstate`. `*FMUstate == NULL` allocates a new state; otherwise `*FMUstate` must be
/// a state of this FMU, which is overwritten in place.
///
/// # Safety
/// `c` a component of this FMU; `fmu_state` NULL or pointing to an `fmi2FMUstate` that is NULL or
/// a live state of this FMU.
pub unsafe fn get_fmu_state<M: Fmi2Model>(
    c: fmi2Component,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { get_fmu_state_as::<M>(c, Func::GetFMUstate, fmu_state) }
}

/// [`get_fmu_state`] for either interface's function (`func` names it in messages and checks the state).
///
/// # Safety
/// As for [`get_fmu_state`].
pub(super) unsafe fn get_fmu_state_as<M: Fmi2Model>(
    c: fmi2Component,
    func: impl Call,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: `fmu_state` points to one `fmi2FMUstate`.
        let target = unsafe { output(fmu_state, 1, "FMUstate") }?;
        let snap = inst.snapshot();
        if target[0].is_null() {
            target[0] = SnapshotSlot::boxed(snap).cast();
        } else {
            // SAFETY: forwarded contract: a non-null `*FMUstate` is a live state of this FMU.
            let slot = unsafe { SnapshotSlot::<M>::from_state(target[0]) }
                .ok_or_else(|| foreign_state("*FMUstate"))?;
            // SAFETY: the key matches; the importer does not use the state elsewhere
            // during this call.
            unsafe { (*slot).snap = snap };
        }
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, func, body) }
}

/// `fmi2SetFMUstate`: restores the model and the layer's state (FMI state, time, experiment
/// settings). A state from another instance of this FMU with the same GUID is accepted.
///
/// # Safety
/// `c` a component of this FMU; `fmu_state` NULL or a live state of this FMU.
pub unsafe fn set_fmu_state<M: Fmi2Model>(c: fmi2Component, fmu_state: fmi2FMUstate) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { set_fmu_state_as::<M>(c, Func::SetFMUstate, fmu_state) }
}

/// [`set_fmu_state`] for either interface's function (`func` names it in messages and checks the state).
///
/// # Safety
/// As for [`set_fmu_state`].
pub(super) unsafe fn set_fmu_state_as<M: Fmi2Model>(
    c: fmi2Component,
    func: impl Call,
    fmu_state: fmi2FMUstate,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        if fmu_state.is_null() {
            return Err("FMUstate is NULL".into());
        }
        // SAFETY: forwarded contract.
        let slot = unsafe { SnapshotSlot::<M>::from_state(fmu_state) }
            .ok_or_else(|| foreign_state("FMUstate"))?;
        // SAFETY: the key matches; only read here.
        let snap = unsafe { &(*slot).snap };
        inst.restore(snap)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, func, body) }
}

/// `fmi2FreeFMUstate`: frees `*FMUstate` and sets it to NULL; `*FMUstate == NULL` is a no-op.
///
/// # Safety
/// `c` a component of this FMU; `fmu_state` NULL or pointing to an `fmi2FMUstate` that is NULL or
/// a live state of this FMU.
pub unsafe fn free_fmu_state<M: Fmi2Model>(
    c: fmi2Component,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { free_fmu_state_as::<M>(c, Func::FreeFMUstate, fmu_state) }
}

/// [`free_fmu_state`] for either interface's function (`func` names it in messages and checks the state).
///
/// # Safety
/// As for [`free_fmu_state`].
pub(super) unsafe fn free_fmu_state_as<M: Fmi2Model>(
    c: fmi2Component,
    func: impl Call,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    let body = |_inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: `fmu_state` points to one `fmi2FMUstate`.
        let target = unsafe { output(fmu_state, 1, "FMUstate") }?;
        if target[0].is_null() {
            return Ok(Status::Ok);
        }
        // SAFETY: forwarded contract.
        let slot = unsafe { SnapshotSlot::<M>::from_state(target[0]) }
            .ok_or_else(|| foreign_state("*FMUstate"))?;
        // SAFETY: the key matches, so `slot` came from `SnapshotSlot::boxed`; clearing the
        // magic first makes a second free of the same pointer (while the memory is still
        // mapped) detectable; the importer does not use the state afterwards.
        let boxed = unsafe {
            (*std::ptr::addr_of!((*slot).magic)).store(0, Ordering::Release);
            Box::from_raw(slot)
        };
        target[0] = std::ptr::null_mut();
        drop(boxed);
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, func, body) }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `c` a component of this FMU; `fmu_state` NULL or a live state of this FMU; `size` NULL or
/// writable.
pub unsafe fn serialized_fmu_state_size<M: Fmi2Model>(
    c: fmi2Component,
    fmu_state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { serialized_fmu_state_size_as::<M>(c, Func::SerializedFMUstateSize, fmu_state, size) }
}

/// [`serialized_fmu_state_size`] for either interface's function (`func` names it in messages and checks the state).
///
/// # Safety
/// As for [`serialized_fmu_state_size`].
pub(super) unsafe fn serialized_fmu_state_size_as<M: Fmi2Model>(
    c: fmi2Component,
    func: impl Call,
    fmu_state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    let body = |_inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: `size` points to one `size_t`.
        let size = unsafe { output(size, 1, "size") }?;
        if fmu_state.is_null() {
            return Err("FMUstate is NULL".into());
        }
        // SAFETY: forwarded contract.
        let slot = unsafe { SnapshotSlot::<M>::from_state(fmu_state) }
            .ok_or_else(|| foreign_state("FMUstate"))?;
        // SAFETY: the key matches; only read here.
        let bytes = Instance::serialize(unsafe { &(*slot).snap });
        size[0] = bytes.len();
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, func, body) }
}

/// `fmi2SerializeFMUstate`: writes the record (see [`crate::snapshot`]) into the first bytes of
/// `serialized_state`; `size` must be at least `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `c` a component of this FMU; `fmu_state` NULL or a live state of this FMU;
/// `serialized_state` NULL or `size` writable bytes.
pub unsafe fn serialize_fmu_state<M: Fmi2Model>(
    c: fmi2Component,
    fmu_state: fmi2FMUstate,
    serialized_state: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        serialize_fmu_state_as::<M>(
            c,
            Func::SerializeFMUstate,
            fmu_state,
            serialized_state,
            size,
        )
    }
}

/// [`serialize_fmu_state`] for either interface's function (`func` names it in messages and checks the state).
///
/// # Safety
/// As for [`serialize_fmu_state`].
pub(super) unsafe fn serialize_fmu_state_as<M: Fmi2Model>(
    c: fmi2Component,
    func: impl Call,
    fmu_state: fmi2FMUstate,
    serialized_state: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    let body = |_inst: &mut Instance<M>| -> Result<Status, String> {
        if fmu_state.is_null() {
            return Err("FMUstate is NULL".into());
        }
        // SAFETY: forwarded contract.
        let slot = unsafe { SnapshotSlot::<M>::from_state(fmu_state) }
            .ok_or_else(|| foreign_state("FMUstate"))?;
        // SAFETY: the key matches; only read here.
        let bytes = Instance::serialize(unsafe { &(*slot).snap });
        if size < bytes.len() {
            return Err(format!(
                "the buffer has {size} bytes, the serialized state needs {} (see fmi2SerializedFMUstateSize)",
                bytes.len()
            ));
        }
        // SAFETY: forwarded contract: `serialized_state` has `size` writable bytes.
        let out = unsafe { output(serialized_state.cast::<u8>(), size, "serializedState") }?;
        out[..bytes.len()].copy_from_slice(&bytes);
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, func, body) }
}

/// `fmi2DeSerializeFMUstate`: checks the record (magic, version, GUID, lengths, checksum, then the
/// model's own parse) and creates a state; `*FMUstate` as for [`get_fmu_state`].
///
/// # Safety
/// `c` a component of this FMU; `serialized_state` NULL or `size` readable bytes; `fmu_state` NULL
/// or pointing to an `fmi2FMUstate` that is NULL or a live state of this FMU.
pub unsafe fn deserialize_fmu_state<M: Fmi2Model>(
    c: fmi2Component,
    serialized_state: *const fmi2Byte,
    size: usize,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        deserialize_fmu_state_as::<M>(
            c,
            Func::DeSerializeFMUstate,
            serialized_state,
            size,
            fmu_state,
        )
    }
}

/// [`deserialize_fmu_state`] for either interface's function (`func` names it in messages and checks the state).
///
/// # Safety
/// As for [`deserialize_fmu_state`].
pub(super) unsafe fn deserialize_fmu_state_as<M: Fmi2Model>(
    c: fmi2Component,
    func: impl Call,
    serialized_state: *const fmi2Byte,
    size: usize,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| -> Result<Status, String> {
        // SAFETY: forwarded contract: `fmu_state` points to one `fmi2FMUstate`.
        let target = unsafe { output(fmu_state, 1, "FMUstate") }?;
        // SAFETY: forwarded contract: `serialized_state` has `size` readable bytes.
        let bytes = unsafe { input(serialized_state.cast::<u8>(), size, "serializedState") }?;
        disjoint(
            span(target.as_ptr(), 1),
            "FMUstate",
            &[(span(bytes.as_ptr(), bytes.len()), "serializedState")],
        )?;
        let snap = inst.deserialize(bytes)?;
        if target[0].is_null() {
            target[0] = SnapshotSlot::boxed(snap).cast();
        } else {
            // SAFETY: forwarded contract: a non-null `*FMUstate` is a live state of this FMU.
            let slot = unsafe { SnapshotSlot::<M>::from_state(target[0]) }
                .ok_or_else(|| foreign_state("*FMUstate"))?;
            // SAFETY: the key matches; not used elsewhere during this call.
            unsafe { (*slot).snap = snap };
        }
        Ok(Status::Ok)
    };
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M, _, _>(c, func, body) }
}
