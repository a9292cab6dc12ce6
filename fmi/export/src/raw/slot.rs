//! The heap blocks behind `fmi2Component` and `fmi2FMUstate`: a key word, the layer's magic
//! combined with the model's type tag (so that NULL, freed and foreign pointers, and another
//! model's, are recognised before use, in one comparison), and the busy flag, which holds the
//! calling thread's token while a call is inside.

use std::cell::UnsafeCell;
use std::mem::size_of;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use super::args::non_null_and_aligned;
use crate::abi::*;
use crate::instance::{Instance, Snapshot};
use crate::model::Fmi2Model;

pub(super) const INSTANCE_MAGIC: u64 = u64::from_le_bytes(*b"CFMU2INS");
pub(super) const SNAPSHOT_MAGIC: u64 = u64::from_le_bytes(*b"CFMU2SNP");

/// FNV-1a, 64 bit, over several parts (each followed by a separator byte).
pub(super) const fn fnv1a64(parts: &[&[u8]]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut p = 0;
    while p < parts.len() {
        let part = parts[p];
        let mut i = 0;
        while i < part.len() {
            h ^= part[i] as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
            i += 1;
        }
        h ^= 0xff;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
        p += 1;
    }
    h
}

/// Identifies the memory layout `Slot<M>` / `SnapshotSlot<M>` (model identifier, GUID, size and
/// alignment of the model type), computed at compile time: a pointer of another model (another
/// FMU built with this crate, loaded in the same process) is refused.
pub(super) struct TypeTag<M>(std::marker::PhantomData<M>);

impl<M: Fmi2Model> TypeTag<M> {
    pub(super) const VALUE: u64 = fnv1a64(&[
        M::MODEL_IDENTIFIER.as_bytes(),
        M::GUID.as_bytes(),
        &(size_of::<M>() as u64).to_le_bytes(),
        &(std::mem::align_of::<M>() as u64).to_le_bytes(),
    ]);
}

impl<M: Fmi2Model> TypeTag<M> {
    /// The key word of a live `Slot<M>`: our magic, made this model's by its tag. Freeing
    /// writes 0, which no key is.
    pub(super) const INSTANCE_KEY: u64 = INSTANCE_MAGIC ^ Self::VALUE;
    /// The key word of a live `SnapshotSlot<M>`.
    pub(super) const SNAPSHOT_KEY: u64 = SNAPSHOT_MAGIC ^ Self::VALUE;
    const KEYS_ARE_DISTINCT: () = assert!(
        Self::INSTANCE_KEY != 0
            && Self::SNAPSHOT_KEY != 0
            && Self::INSTANCE_KEY != Self::SNAPSHOT_KEY
    );
}

/// The key word of a live instance of `M` ([`TypeTag::INSTANCE_KEY`]).
pub(super) fn instance_key<M: Fmi2Model>() -> u64 {
    #[allow(clippy::let_unit_value)]
    let () = TypeTag::<M>::KEYS_ARE_DISTINCT;
    TypeTag::<M>::INSTANCE_KEY
}

/// The key word of a live snapshot of `M` ([`TypeTag::SNAPSHOT_KEY`]).
pub(super) fn snapshot_key<M: Fmi2Model>() -> u64 {
    #[allow(clippy::let_unit_value)]
    let () = TypeTag::<M>::KEYS_ARE_DISTINCT;
    TypeTag::<M>::SNAPSHOT_KEY
}

/// The busy word of an instance nobody is calling, whose state is not the fast paths' own.
pub(super) const IDLE: usize = 0;
/// The busy word of an instance nobody is calling, in the state the fast paths serve without
/// asking the gate: an FMI 2.0 Co-Simulation instance in *stepComplete*, calls not traced
/// ([`Instance::fast_ready`], [`idle_word`]). Odd, so never a [`crate::panic::thread_token`].
pub(super) const IDLE_READY: usize = 1;

/// Whether a busy word says nobody is inside a call ([`IDLE`] or [`IDLE_READY`]; a thread
/// token is even).
#[inline(always)]
fn is_idle(word: usize) -> bool {
    word <= IDLE_READY
}

/// The idle word for `inst` as a call leaves it ([`Instance::fast_ready`]).
#[inline]
pub(super) fn idle_word<M: Fmi2Model>(inst: &Instance<M>) -> usize {
    if inst.fast_ready() {
        IDLE_READY
    } else {
        IDLE
    }
}

/// The heap block behind an `fmi2Component`.
#[repr(C)]
pub(super) struct Slot<M: Fmi2Model> {
    /// [`instance_key`] while the instance lives, 0 once it is freed.
    pub(super) magic: AtomicU64,
    /// The busy word: [`IDLE`] or [`IDLE_READY`] while no call is inside, else the
    /// [`crate::panic::thread_token`] of the thread inside a call on the instance (the panic
    /// hook reads it: [`crate::panic::register_owner`]). The idle value folds the fast paths'
    /// state and trace tests into the compare-and-swap that takes the flag.
    pub(super) busy: AtomicUsize,
    pub(super) inner: UnsafeCell<Instance<M>>,
}

/// The busy flag, held: dropping it gives the flag back with `idle` as the idle word, which is
/// the word found on entry unless the holder changed the instance and set it again
/// ([`BusyGuard::set_idle`]).
pub(super) struct BusyGuard<'a> {
    flag: &'a AtomicUsize,
    idle: usize,
}

impl BusyGuard<'_> {
    /// The idle word to give the flag back with: [`Instance::idle_word`] of the instance as the
    /// call leaves it.
    #[inline(always)]
    pub(super) fn set_idle(&mut self, idle: usize) {
        self.idle = idle;
    }
}

impl Drop for BusyGuard<'_> {
    #[inline]
    fn drop(&mut self) {
        self.flag.store(self.idle, Ordering::Release);
    }
}

impl<M: Fmi2Model> Slot<M> {
    /// The slot behind a component pointer, if it carries this model's instance key.
    ///
    /// # Safety
    /// `c` must be NULL or point to at least 8 readable bytes (true for any pointer this FMU
    /// returned and has not freed; for other pointers this is the best that can be done).
    #[inline]
    pub(super) unsafe fn from_component<'a>(c: fmi2Component) -> Option<&'a Slot<M>> {
        // Two tests, not `non_null_and_aligned`'s rotation, whose bound takes a 64-bit
        // constant: 5 instructions where that is 6 (the disassembly).
        if c.is_null() || !c.cast::<Slot<M>>().is_aligned() {
            return None;
        }
        let p = c as *const Slot<M>;
        // SAFETY: `p` is non-null and aligned; by the caller's contract the header word is
        // readable. `magic` is read through a raw pointer to an AtomicU64 (same layout as u64)
        // before any reference to the whole slot is formed.
        let magic = unsafe { (*std::ptr::addr_of!((*p).magic)).load(Ordering::Acquire) };
        if magic != instance_key::<M>() {
            return None;
        }
        // SAFETY: the key matches: this is a live `Slot<M>` made by `instantiate` (the key is
        // cleared before it is freed). Only shared access is created here; mutation goes through
        // the atomics and, under the busy flag, through the UnsafeCell.
        Some(unsafe { &*p })
    }

    /// Takes the busy flag if nobody holds it, whatever the idle word.
    #[inline]
    pub(super) fn lock(&self) -> Option<BusyGuard<'_>> {
        match self.take(IDLE) {
            Err(found) if found == IDLE_READY => self.take(IDLE_READY).ok(),
            taken => taken.ok(),
        }
    }

    /// Takes the busy flag if nobody holds it and the idle word is `idle`; else the word found.
    #[inline(always)]
    pub(super) fn take(&self, idle: usize) -> Result<BusyGuard<'_>, usize> {
        debug_assert!(is_idle(idle));
        self.busy
            .compare_exchange(
                idle,
                crate::panic::thread_token(),
                Ordering::Acquire,
                Ordering::Relaxed,
            )
            .map(|_| BusyGuard {
                flag: &self.busy,
                idle,
            })
    }
}

/// The heap block behind an `fmi2FMUstate`.
#[repr(C)]
pub(super) struct SnapshotSlot<M: Fmi2Model> {
    /// [`snapshot_key`] while the snapshot lives, 0 once it is freed.
    pub(super) magic: AtomicU64,
    pub(super) snap: Snapshot<M>,
}

impl<M: Fmi2Model> SnapshotSlot<M> {
    pub(super) fn boxed(snap: Snapshot<M>) -> *mut SnapshotSlot<M> {
        Box::into_raw(Box::new(SnapshotSlot {
            magic: AtomicU64::new(snapshot_key::<M>()),
            snap,
        }))
    }

    /// The snapshot behind a state pointer, if it carries this model's snapshot key.
    ///
    /// # Safety
    /// `s` must be NULL or point to at least 8 readable bytes; if it is a live snapshot, the
    /// caller must not use it concurrently from another call (FMI 2.0 leaves FMU states to the
    /// importer, one user at a time).
    pub(super) unsafe fn from_state(s: fmi2FMUstate) -> Option<*mut SnapshotSlot<M>> {
        if !non_null_and_aligned(s as usize, std::mem::align_of::<SnapshotSlot<M>>()) {
            return None;
        }
        let p = s as *mut SnapshotSlot<M>;
        // SAFETY: non-null, aligned, readable header by the caller's contract.
        let magic = unsafe { (*std::ptr::addr_of!((*p).magic)).load(Ordering::Acquire) };
        (magic == snapshot_key::<M>()).then_some(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_is_stable() {
        assert_eq!(fnv1a64(&[]), 0xcbf2_9ce4_8422_2325);
        assert_ne!(fnv1a64(&[b"ab"]), fnv1a64(&[b"a", b"b"]));
    }
}
