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
use std::sync::Once;

thread_local! {
    static DEPTH: Cell<u32> = const { Cell::new(0) };
    static LAST_PANIC: RefCell<Option<String>> = const { RefCell::new(None) };
}

static HOOK: Once = Once::new();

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
            let inside = DEPTH.try_with(|d| d.get() > 0).unwrap_or(false);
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
