//! Panic containment.
//!
//! Every entry point runs its body in [`std::panic::catch_unwind`]; since Rust 1.81 a panic that
//! reached an `extern "C"` boundary would abort the importer's process.
//!
//! The default panic hook prints to stderr, which an FMU must not do. [`install_hook`] installs,
//! once per process (per copy of `std`: a cdylib FMU has its own), a hook that chains to the
//! previous one: for a panic raised while the current thread is inside an FMI call it records the
//! message and location (for the `logStatusFatal` message) and prints nothing; any other panic
//! goes to the previous hook unchanged. This hook, its `Once`, and two thread-locals (call depth,
//! last panic text) are the crate's only process-wide state; none of it is shared between
//! instances.

use std::any::Any;
use std::cell::{Cell, RefCell};
use std::panic::{self, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, Once};

thread_local! {
    static DEPTH: Cell<u32> = const { Cell::new(0) };
    static LAST_PANIC: RefCell<Option<String>> = const { RefCell::new(None) };
}

static HOOK: Once = Once::new();

/// The busy flags of the live instances (their addresses): an instance's flag holds the
/// [`thread_token`] of the thread inside a call on it, so that the hook can tell a panic inside
/// an instance call without a thread-local being touched on every call. Changed only by
/// instantiation and `fmi2FreeInstance`; read only by the hook.
static OWNERS: Mutex<Vec<usize>> = Mutex::new(Vec::new());

/// A number that identifies the calling thread among the live ones, never 0 and even (an
/// aligned address, so never an idle busy word, `raw::slot::IDLE_READY`): the thread
/// pointer (one instruction; the FMU's platforms, `docs/design.md` §6.6), elsewhere the address
/// of a thread-local.
#[inline(always)]
pub(crate) fn thread_token() -> usize {
    #[cfg(all(
        target_arch = "x86_64",
        any(target_os = "linux", target_os = "android")
    ))]
    {
        let t: usize;
        // SAFETY: the x86-64 TLS ABI keeps at %fs:0 the thread pointer itself (glibc's and
        // musl's TCB starts with a pointer to itself): a read of this thread's own TCB.
        unsafe {
            std::arch::asm!("mov {}, qword ptr fs:[0]", out(reg) t,
                options(nostack, preserves_flags, readonly, pure));
        }
        t
    }
    #[cfg(all(target_arch = "x86_64", windows))]
    {
        let t: usize;
        // SAFETY: gs:[0x30] is the TEB's NtTib.Self, the address of this thread's own TEB
        // (what NtCurrentTeb returns).
        unsafe {
            std::arch::asm!("mov {}, qword ptr gs:[0x30]", out(reg) t,
                options(nostack, preserves_flags, readonly, pure));
        }
        t
    }
    #[cfg(target_arch = "aarch64")]
    {
        let t: usize;
        // SAFETY: TPIDR_EL0 is the thread pointer register, readable from user space; the OS
        // sets it per thread (nonzero for every thread of a process with TLS).
        unsafe {
            std::arch::asm!("mrs {}, tpidr_el0", out(reg) t,
                options(nostack, preserves_flags, nomem, pure));
        }
        t
    }
    #[cfg(not(any(
        all(
            target_arch = "x86_64",
            any(target_os = "linux", target_os = "android", windows)
        ),
        target_arch = "aarch64"
    )))]
    {
        // A u64: its address is even, so never an idle busy word (`raw::slot::IDLE_READY`).
        thread_local!(static TOKEN: u64 = const { 0 });
        TOKEN.with(|t| t as *const u64 as usize)
    }
}

/// [`OWNERS`] for a change; a poisoned lock is taken over (the list itself is always whole).
fn owners() -> std::sync::MutexGuard<'static, Vec<usize>> {
    OWNERS.lock().unwrap_or_else(|e| e.into_inner())
}

/// Adds a live instance's busy flag to [`OWNERS`].
pub(crate) fn register_owner(flag: &AtomicUsize) {
    owners().push(flag as *const AtomicUsize as usize);
}

/// Removes a busy flag from [`OWNERS`] (before its instance is freed).
pub(crate) fn unregister_owner(flag: &AtomicUsize) {
    let me = flag as *const AtomicUsize as usize;
    let mut v = owners();
    if let Some(i) = v.iter().position(|p| *p == me) {
        v.swap_remove(i);
    }
}

/// Whether this thread is inside a call on some instance: holds its busy flag. Cold (the hook).
fn owns_an_instance() -> bool {
    let me = thread_token();
    match OWNERS.try_lock() {
        // SAFETY: every address in OWNERS is the busy flag of a live slot: it is removed, under
        // this lock, before its slot is freed; the lock is held while reading.
        Ok(v) => v
            .iter()
            .any(|p| unsafe { &*(*p as *const AtomicUsize) }.load(Ordering::Relaxed) == me),
        // Held by an instantiation or a free on another thread (or poisoned): the panic is
        // taken as inside a call (its text kept, not printed) rather than waiting for a lock
        // inside a panic.
        Err(_) => true,
    }
}

/// Installs the chaining panic hook (idempotent). Never inlined: its frame names the hook's
/// one-time allocation for `tests/misuse/valgrind.supp` under LTO too.
#[inline(never)]
pub(crate) fn install_hook() {
    if std::thread::panicking() {
        // set_hook would panic; try again on a later call.
        return;
    }
    HOOK.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            let inside = DEPTH.try_with(|d| d.get() > 0).unwrap_or(false) || owns_an_instance();
            if inside {
                let text = match info.location() {
                    Some(loc) => format!(
                        "{} (at {}:{})",
                        payload_text(info.payload()),
                        loc.file(),
                        loc.line()
                    ),
                    None => payload_text(info.payload()),
                };
                let _ = LAST_PANIC.try_with(|p| {
                    if let Ok(mut slot) = p.try_borrow_mut() {
                        *slot = Some(text);
                    }
                });
            } else {
                previous(info);
            }
        }));
    });
}

/// Marks the current thread as inside an FMI call for its lifetime.
///
/// Holds a pointer to this thread's depth counter, so that entering and leaving cost one
/// thread-local lookup (in a shared library each lookup is a `__tls_get_addr` call), not two.
pub(crate) struct CallGuard(*const Cell<u32>);

impl CallGuard {
    #[inline]
    pub(crate) fn enter() -> Self {
        // LAST_PANIC is not cleared here: the hook overwrites it for every panic raised inside a
        // call, and `describe_and_drop` takes it, so a stale text is never reported.
        // `DEPTH` has a const initialiser and no destructor, so it is never torn down while the
        // thread runs: `try_with` fails only in theory, and then the guard counts nothing.
        let depth = DEPTH
            .try_with(|d| {
                d.set(d.get().saturating_add(1));
                d as *const Cell<u32>
            })
            .unwrap_or(std::ptr::null());
        CallGuard(depth)
    }
}

impl Drop for CallGuard {
    #[inline]
    fn drop(&mut self) {
        // SAFETY: a non-null pointer came from `DEPTH.try_with` on this thread (the guard is not
        // `Send`: it holds a raw pointer), and a thread-local without a destructor outlives every
        // stack frame of its thread, so the `Cell` is still alive and only this thread touches it.
        if let Some(d) = unsafe { self.0.as_ref() } {
            d.set(d.get().saturating_sub(1));
        }
    }
}

fn payload_text(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&'static str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic with a non-string payload".to_string()
    }
}

/// The text of a caught panic (from the hook if it ran, else from the payload). The payload is
/// dropped safely: a payload whose destructor panics again is leaked instead.
pub(crate) fn describe_and_drop(payload: Box<dyn Any + Send>) -> String {
    let recorded = LAST_PANIC
        .try_with(|p| p.try_borrow_mut().ok().and_then(|mut s| s.take()))
        .ok()
        .flatten();
    let text = match recorded {
        Some(t) => t,
        None => {
            panic::catch_unwind(AssertUnwindSafe(|| payload_text(&*payload))).unwrap_or_else(|p| {
                std::mem::forget(p);
                "panic".to_string()
            })
        }
    };
    drop_quietly(payload);
    text
}

/// Drops a value; if its destructor panics, the second payload is leaked.
pub(crate) fn drop_quietly<T>(value: T) {
    if let Err(p) = panic::catch_unwind(AssertUnwindSafe(move || drop(value))) {
        std::mem::forget(p);
    }
}

/// Runs `f`, containing any panic; `Err` carries the panic text.
pub(crate) fn contain<R>(f: impl FnOnce() -> R) -> Result<R, String> {
    panic::catch_unwind(AssertUnwindSafe(f)).map_err(describe_and_drop)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_thread_token_is_nonzero_stable_and_differs_between_live_threads() {
        let me = thread_token();
        assert_ne!(me, 0);
        assert_eq!(thread_token(), me);
        let barrier = std::sync::Arc::new(std::sync::Barrier::new(4));
        let others: Vec<_> = (0..3)
            .map(|_| {
                let b = barrier.clone();
                std::thread::spawn(move || {
                    let t = thread_token();
                    // All four alive at once: no token can be reused.
                    b.wait();
                    t
                })
            })
            .collect();
        barrier.wait();
        let mut all: Vec<usize> = others.into_iter().map(|h| h.join().unwrap()).collect();
        all.push(me);
        assert!(all.iter().all(|t| *t != 0));
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), 4, "tokens of four live threads: {all:x?}");
    }

    #[test]
    fn a_registered_flag_holding_this_threads_token_means_inside() {
        let flag = AtomicUsize::new(0);
        register_owner(&flag);
        assert!(!owns_an_instance_for_test(&flag));
        flag.store(thread_token(), Ordering::Relaxed);
        assert!(owns_an_instance());
        flag.store(0, Ordering::Relaxed);
        unregister_owner(&flag);
        flag.store(thread_token(), Ordering::Relaxed);
        assert!(!OWNERS
            .lock()
            .unwrap()
            .contains(&(&flag as *const AtomicUsize as usize)));
    }

    /// Whether `flag` is among the flags that make this thread inside (other tests may hold
    /// instances of their own at the same time).
    fn owns_an_instance_for_test(flag: &AtomicUsize) -> bool {
        flag.load(Ordering::Relaxed) == thread_token()
            && OWNERS
                .lock()
                .unwrap()
                .contains(&(flag as *const AtomicUsize as usize))
    }
}
