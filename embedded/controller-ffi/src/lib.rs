//! C ABI of the controller core (`controller`) for firmware written in C: one DG's control
//! law in `f32`, no heap, no global state; and (module `unit`) the DG unit of the EMT/firmware
//! path: the law fed with instantaneous samples through its front end, the line-drop
//! compensation and the double loop. The header is `include/cascade_controller.h`;
//! `embedded/check.sh` checks it against this file (struct sizes, field offsets,
//! constants and every function's type, as printed by the `layout` test below) and drives
//! the functions from C against the Rust run bit for bit.
//!
//! Contract (also in the header):
//! * A `cascade_ctrl` (and a `cascade_unit`) is caller-owned storage (static, stack,
//!   anything). Before `cascade_ctrl_init` (`cascade_unit_init`) succeeded on it, it must be
//!   all zero (e.g. `= {0}` or static), so that the other functions can tell it is not set up
//!   (`CASCADE_ERR_NOT_INIT`).
//! * The three tables passed to `cascade_ctrl_init` are borrowed, not copied: they must stay
//!   valid and unchanged for as long as the controller is used (typically `const` in flash).
//! * Calls on one `cascade_ctrl` or `cascade_unit` must not overlap (no locking; one
//!   controller and one unit per DG).
//! * Every pointer is checked for NULL and alignment; no function panics or allocates.

#![cfg_attr(not(test), no_std)]
#![deny(unsafe_op_in_unsafe_fn)]
#![deny(clippy::undocumented_unsafe_blocks)]

use controller::{
    Curves, DgController, DgState, Flags, LawError, Measurement, Output, Params, PhaseRate, Scheme,
};
use core::mem::{align_of, size_of};
use core::ptr;

/// Version of this ABI; bumped on any incompatible change of the header.
pub const CASCADE_ABI_VERSION: u32 = 2;

pub const CASCADE_OK: i32 = 0;
/// A required pointer is NULL.
pub const CASCADE_ERR_NULL: i32 = -1;
/// A pointer is not aligned for its type.
pub const CASCADE_ERR_ALIGN: i32 = -2;
/// The `cascade_ctrl` was not set up by a successful `cascade_ctrl_init`.
pub const CASCADE_ERR_NOT_INIT: i32 = -3;
/// The tables were refused (fewer than 2 points, currents not increasing, negative or
/// non-finite values, sums not positive or not the sums of the rows).
pub const CASCADE_ERR_TABLE: i32 = -4;
/// A parameter (or `dt_s`) is not finite or out of range.
pub const CASCADE_ERR_PARAM: i32 = -5;
/// `index` is not a row of the tables (scheme optimal).
pub const CASCADE_ERR_INDEX: i32 = -6;
/// `k * n` floats do not fit in memory.
pub const CASCADE_ERR_SIZE: i32 = -7;
/// `scheme` is not one of the `CASCADE_SCHEME_*` values.
pub const CASCADE_ERR_SCHEME: i32 = -8;

/// `φ_i = g_i(I) / Σ_j g_j(I)` from the dispatch tables (the paper's scheme).
pub const CASCADE_SCHEME_OPTIMAL: u32 = 0;
/// Fixed share `phi_fixed` (the baseline, normally `P_max,i / Σ P_max`).
pub const CASCADE_SCHEME_PROPORTIONAL: u32 = 1;

pub const CASCADE_FLAG_LOW_CURRENT: u32 = Flags::LOW_CURRENT;
pub const CASCADE_FLAG_ABOVE_TABLE: u32 = Flags::ABOVE_TABLE;
pub const CASCADE_FLAG_BAD_CURRENT: u32 = Flags::BAD_CURRENT;
pub const CASCADE_FLAG_BAD_POWER: u32 = Flags::BAD_POWER;
pub const CASCADE_FLAG_POWER_CLAMPED: u32 = Flags::POWER_CLAMPED;
pub const CASCADE_FLAG_PHI_FLOOR: u32 = Flags::PHI_FLOOR;
pub const CASCADE_FLAG_FREQ_HIGH: u32 = Flags::FREQ_HIGH;
pub const CASCADE_FLAG_FREQ_LOW: u32 = Flags::FREQ_LOW;

/// Bytes of a `cascade_ctrl`.
pub const CASCADE_CTRL_SIZE: usize = 256;

/// `cascade_params`: one DG's law parameters (units in the names, as in `controller::Params`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CascadeParams {
    /// Position of this DG in the string, 0-based: its row of the tables.
    pub index: u32,
    /// `CASCADE_SCHEME_OPTIMAL` or `CASCADE_SCHEME_PROPORTIONAL`.
    pub scheme: u32,
    /// The share of `CASCADE_SCHEME_PROPORTIONAL`, in (0, 1]; ignored otherwise.
    pub phi_fixed: f32,
    pub v_pcc_v: f32,
    pub f_min_hz: f32,
    pub f_max_hz: f32,
    pub h_hz_per_pu: f32,
    pub s_base_va: f32,
    pub w_c_rad_s: f32,
    pub i_min_a: f32,
    pub phi_min: f32,
    /// Phase-rate term (`controller::PhaseRate`): gain in `[0, 1)`; 0 = off (the paper's law),
    /// and then `w_psi_rad_s` is ignored, so a zero-initialised struct means "off".
    pub k_psi: f32,
    /// Phase-rate term: corner of the angle filter, rad/s, > 0 when `k_psi > 0`.
    pub w_psi_rad_s: f32,
}

/// `cascade_state`: the law's whole state (`controller::DgState<f32>`), plain data.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CascadeState {
    pub theta_turns: f32,
    pub theta_lo_turns: f32,
    pub p_f_w: f32,
    pub q_f_w: f32,
    pub i_a: f32,
    pub phi: f32,
    pub flags: u32,
    /// Phase-rate term: filtered power angle, rad, its last error, rad, and 1 when the
    /// filter holds an angle (all zero without the term).
    pub psi_f_rad: f32,
    pub psi_err_rad: f32,
    pub psi_valid: u32,
}

/// `cascade_out`: the outputs of a step (`controller::Output<f32>`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CascadeOut {
    pub f_hz: f32,
    pub omega_rad_s: f32,
    pub theta_turns: f32,
    pub theta_rad: f32,
    pub v_ref_rms_v: f32,
    pub v_ref_v: f32,
    pub sin_theta: f32,
    pub cos_theta: f32,
    pub phi: f32,
    pub p_f_w: f32,
    pub q_f_w: f32,
    pub flags: u32,
}

/// `cascade_ctrl`: opaque, caller-owned storage for one controller.
#[repr(C, align(8))]
pub struct CascadeCtrl {
    opaque: [u64; CASCADE_CTRL_SIZE / 8],
}

/// What a `cascade_ctrl` holds once set up. `magic` comes first (`repr(C)`) so that it can be
/// read before anything else is trusted.
#[repr(C)]
struct Inner {
    magic: u32,
    ctrl: DgController<'static, f32>,
}

const MAGIC: u32 = 0xCA5C_AD01;

const _: () = assert!(size_of::<Inner>() <= size_of::<CascadeCtrl>());
const _: () = assert!(align_of::<Inner>() <= align_of::<CascadeCtrl>());
const _: () = assert!(size_of::<CascadeCtrl>() == CASCADE_CTRL_SIZE);

impl From<Output<f32>> for CascadeOut {
    fn from(o: Output<f32>) -> Self {
        CascadeOut {
            f_hz: o.f_hz,
            omega_rad_s: o.omega_rad_s,
            theta_turns: o.theta_turns,
            theta_rad: o.theta_rad,
            v_ref_rms_v: o.v_ref_rms_v,
            v_ref_v: o.v_ref_v,
            sin_theta: o.sin_theta,
            cos_theta: o.cos_theta,
            phi: o.phi,
            p_f_w: o.p_f_w,
            q_f_w: o.q_f_w,
            flags: o.flags.0,
        }
    }
}

impl From<DgState<f32>> for CascadeState {
    fn from(s: DgState<f32>) -> Self {
        CascadeState {
            theta_turns: s.theta_turns,
            theta_lo_turns: s.theta_lo_turns,
            p_f_w: s.p_f_w,
            q_f_w: s.q_f_w,
            i_a: s.i_a,
            phi: s.phi,
            flags: s.flags,
            psi_f_rad: s.psi_f_rad,
            psi_err_rad: s.psi_err_rad,
            psi_valid: s.psi_valid as u32,
        }
    }
}

impl From<CascadeState> for DgState<f32> {
    fn from(s: CascadeState) -> Self {
        DgState {
            theta_turns: s.theta_turns,
            theta_lo_turns: s.theta_lo_turns,
            p_f_w: s.p_f_w,
            q_f_w: s.q_f_w,
            i_a: s.i_a,
            phi: s.phi,
            flags: s.flags,
            psi_f_rad: s.psi_f_rad,
            psi_err_rad: s.psi_err_rad,
            psi_valid: s.psi_valid != 0,
            // Derived: set by `cascade_ctrl_set_state` (`DgLaw::retune`), the only user.
            omega_rad_s: 0.0,
        }
    }
}

fn aligned<T>(p: *const T) -> bool {
    (p as usize) % align_of::<T>() == 0
}

/// Checks a pointer the caller passes for a `T`: NULL, then alignment.
fn check_ptr<T>(p: *const T) -> Result<(), i32> {
    if p.is_null() {
        Err(CASCADE_ERR_NULL)
    } else if !aligned(p) {
        Err(CASCADE_ERR_ALIGN)
    } else {
        Ok(())
    }
}

/// The set-up controller behind `ctrl`, as a raw pointer, or the error code.
///
/// # Safety
/// `ctrl`, if not NULL, points to a `cascade_ctrl` that is all zero or was set up by
/// `cascade_ctrl_init`.
unsafe fn inner(ctrl: *const CascadeCtrl) -> Result<*mut Inner, i32> {
    check_ptr(ctrl)?;
    // SAFETY: `ctrl` is non-NULL and aligned (checked) and points to a `cascade_ctrl` (caller
    // contract), whose first 4 bytes are `Inner::magic` (`repr(C)`); any bit pattern is a
    // valid u32, so the read is sound whatever the storage holds.
    let magic = unsafe { ptr::read(ctrl as *const u32) };
    if magic != MAGIC {
        return Err(CASCADE_ERR_NOT_INIT);
    }
    // The magic word is only ever stored by `cascade_ctrl_init` together with a complete,
    // valid `Inner` (and cleared first when an init fails), so the storage holds one, large
    // and aligned enough (const asserts above).
    Ok(ctrl as *mut Inner)
}

fn law_error(e: LawError) -> i32 {
    match e {
        LawError::IndexOutOfRange => CASCADE_ERR_INDEX,
        LawError::BadParam(_) => CASCADE_ERR_PARAM,
    }
}

/// The read-only calls: checks `out`, finds the set-up controller behind `ctrl` and writes
/// `f(controller)` to `*out`.
///
/// # Safety
/// `ctrl` as for [`inner`]; `out` is NULL or points to writable storage for a `T`.
unsafe fn read_into<T>(
    ctrl: *const CascadeCtrl,
    out: *mut T,
    f: impl FnOnce(&DgController<'static, f32>) -> T,
) -> i32 {
    if let Err(e) = check_ptr(out) {
        return e;
    }
    // SAFETY: forwarded contract.
    let inner = match unsafe { inner(ctrl) } {
        Ok(i) => i,
        Err(e) => return e,
    };
    // SAFETY: `inner` points to a valid `Inner` (see `inner`), only read here.
    let v = f(unsafe { &(*inner).ctrl });
    // SAFETY: `out` is non-NULL, aligned (checked) and writable (contract).
    unsafe { ptr::write(out, v) };
    CASCADE_OK
}

/// The ABI version the library implements (`CASCADE_ABI_VERSION`).
#[no_mangle]
pub extern "C" fn cascade_abi_version() -> u32 {
    CASCADE_ABI_VERSION
}

/// Sets up `ctrl` for one DG: parameters, the dispatch tables (`i_a`: `k` currents in A,
/// increasing; `g_w`: `n` rows of `k` powers in W, row `j` = DG `j`; `g_sum_w`: the `k` row
/// sums) and the step `dt_s` in s. The phase starts at 0. On failure `ctrl` is left not set up.
///
/// # Safety
/// `ctrl` points to writable `cascade_ctrl` storage; `params` to a `cascade_params`; `i_a`,
/// `g_w`, `g_sum_w` to `k`, `k * n` and `k` floats that stay valid and unchanged while the
/// controller is used. Each may instead be NULL (then `CASCADE_ERR_NULL`).
#[no_mangle]
pub unsafe extern "C" fn cascade_ctrl_init(
    ctrl: *mut CascadeCtrl,
    params: *const CascadeParams,
    i_a: *const f32,
    g_w: *const f32,
    g_sum_w: *const f32,
    k: usize,
    n: usize,
    dt_s: f32,
) -> i32 {
    if let Err(e) = check_ptr(ctrl)
        .and(check_ptr(params))
        .and(check_ptr(i_a))
        .and(check_ptr(g_w))
        .and(check_ptr(g_sum_w))
    {
        return e;
    }
    // SAFETY: `ctrl` is non-NULL, aligned and points to writable `cascade_ctrl` storage
    // (contract); `Inner::magic` is its first u32. Clearing it first means that a failed init
    // leaves the storage "not set up" whatever it held.
    unsafe { ptr::write(ctrl as *mut u32, 0) };
    // SAFETY: `params` is non-NULL, aligned and points to a `cascade_params` (contract); the
    // struct is plain data (any bit pattern is valid).
    let p = unsafe { ptr::read(params) };
    let kn = match k.checked_mul(n) {
        Some(kn) if kn <= isize::MAX as usize / size_of::<f32>() => kn,
        _ => return CASCADE_ERR_SIZE,
    };
    // SAFETY: the pointers are non-NULL and aligned (checked), the arrays have `k`, `k * n`
    // and `k` elements (contract; `k * n * 4` fits in isize, checked) and stay valid and
    // unchanged for as long as the controller is used (contract), which is what the
    // 'static lifetime stands for here.
    let (xs, gs, ss): (&'static [f32], &'static [f32], &'static [f32]) = unsafe {
        (
            core::slice::from_raw_parts(i_a, k),
            core::slice::from_raw_parts(g_w, kn),
            core::slice::from_raw_parts(g_sum_w, k),
        )
    };
    let curves = match Curves::new(xs, gs, ss) {
        Ok(c) if c.n() == n => c,
        _ => return CASCADE_ERR_TABLE,
    };
    let scheme = match p.scheme {
        CASCADE_SCHEME_OPTIMAL => Scheme::Optimal,
        CASCADE_SCHEME_PROPORTIONAL => Scheme::Proportional { phi: p.phi_fixed },
        _ => return CASCADE_ERR_SCHEME,
    };
    let params = Params {
        index: p.index as usize,
        v_pcc_v: p.v_pcc_v,
        f_min_hz: p.f_min_hz,
        f_max_hz: p.f_max_hz,
        h_hz_per_pu: p.h_hz_per_pu,
        s_base_va: p.s_base_va,
        w_c_rad_s: p.w_c_rad_s,
        i_min_a: p.i_min_a,
        phi_min: p.phi_min,
        scheme,
        phase_rate: if p.k_psi == 0.0 {
            PhaseRate::off()
        } else {
            PhaseRate {
                k_psi: p.k_psi,
                w_psi_rad_s: p.w_psi_rad_s,
            }
        },
    };
    let c = match DgController::new(params, dt_s, curves, 0.0) {
        Ok(c) => c,
        Err(e) => return law_error(e),
    };
    // SAFETY: `ctrl` is non-NULL, aligned for `CascadeCtrl` (hence for `Inner`, const assert)
    // and points to writable storage of `CASCADE_CTRL_SIZE >= size_of::<Inner>()` bytes.
    unsafe {
        ptr::write(
            ctrl as *mut Inner,
            Inner {
                magic: MAGIC,
                ctrl: c,
            },
        )
    };
    CASCADE_OK
}

/// One sample: the measured string current `i_rms_a` (A RMS), own active power `p_w` (W) and
/// reactive power `q_var` (var), held over the step; the outputs go to `*out`.
/// Any input values (also NaN, ±Inf) give finite outputs.
///
/// # Safety
/// `ctrl` points to a `cascade_ctrl` that is all zero or set up; `out` to writable
/// `cascade_out` storage. Either may be NULL (then `CASCADE_ERR_NULL`, nothing changes).
#[no_mangle]
pub unsafe extern "C" fn cascade_ctrl_step(
    ctrl: *mut CascadeCtrl,
    i_rms_a: f32,
    p_w: f32,
    q_var: f32,
    out: *mut CascadeOut,
) -> i32 {
    if let Err(e) = check_ptr(out) {
        return e;
    }
    // SAFETY: forwarded contract of this function.
    let inner = match unsafe { inner(ctrl) } {
        Ok(i) => i,
        Err(e) => return e,
    };
    // SAFETY: `inner` points to a valid `Inner` (see `inner`) in writable storage that no
    // other reference aliases during this call (contract: calls do not overlap).
    let inner = unsafe { &mut *inner };
    let o = inner.ctrl.step(&Measurement {
        i_rms_a,
        p_w,
        q_var,
    });
    // SAFETY: `out` is non-NULL, aligned (checked) and points to writable `cascade_out`
    // storage (contract); `inner` is not used after this point.
    unsafe { ptr::write(out, CascadeOut::from(o)) };
    CASCADE_OK
}

/// The outputs of the present state (no step).
///
/// # Safety
/// As for `cascade_ctrl_step`.
#[no_mangle]
pub unsafe extern "C" fn cascade_ctrl_output(
    ctrl: *const CascadeCtrl,
    out: *mut CascadeOut,
) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { read_into(ctrl, out, |c| CascadeOut::from(c.output())) }
}

/// Copies the whole state into `*state` (to save it).
///
/// # Safety
/// `ctrl` points to a `cascade_ctrl` that is all zero or set up; `state` to writable
/// `cascade_state` storage. Either may be NULL (then `CASCADE_ERR_NULL`).
#[no_mangle]
pub unsafe extern "C" fn cascade_ctrl_get_state(
    ctrl: *const CascadeCtrl,
    state: *mut CascadeState,
) -> i32 {
    // SAFETY: forwarded contract.
    unsafe { read_into(ctrl, state, |c| CascadeState::from(c.state)) }
}

/// Replaces the whole state by `*state` (to restore a saved one). Any values are accepted:
/// the next step replaces non-finite filter, phase or current values by zero.
///
/// # Safety
/// `ctrl` points to a `cascade_ctrl` that is all zero or set up; `state` to a
/// `cascade_state`. Either may be NULL (then `CASCADE_ERR_NULL`).
#[no_mangle]
pub unsafe extern "C" fn cascade_ctrl_set_state(
    ctrl: *mut CascadeCtrl,
    state: *const CascadeState,
) -> i32 {
    if let Err(e) = check_ptr(state) {
        return e;
    }
    // SAFETY: `state` is non-NULL, aligned (checked) and points to a `cascade_state`
    // (contract), plain data.
    let s = unsafe { ptr::read(state) };
    // SAFETY: forwarded contract.
    let inner = match unsafe { inner(ctrl) } {
        Ok(i) => i,
        Err(e) => return e,
    };
    // SAFETY: `inner` points to a valid `Inner` in writable storage, not aliased during the
    // call (contract); a `DgState` is plain data, any values are valid.
    let c = unsafe { &mut (*inner).ctrl };
    c.state = s.into();
    // The frequency the next `cascade_unit_step` tunes its front end to, from the state.
    c.law.retune(&mut c.state);
    CASCADE_OK
}

#[cfg(all(not(test), not(feature = "strict-no-panic")))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // Unreachable with tables accepted by `cascade_ctrl_init` (the only panicking paths left
    // are the core's table bounds checks; see embedded/known-panics.txt). Should
    // one ever be taken, stop here: a watchdog resets the MCU.
    loop {}
}

#[cfg(all(not(test), feature = "strict-no-panic"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    extern "C" {
        // Defined nowhere: linking fails while any panicking path is reachable.
        fn cascade_controller_has_a_reachable_panic() -> !;
    }
    // SAFETY: never executes in a linked program (the symbol does not exist).
    unsafe { cascade_controller_has_a_reachable_panic() }
}

mod unit;

#[allow(unexpected_cfgs)] // `cascade_vsqrt` is build.rs's (see the module)
mod sqrt;
pub use unit::*;

#[cfg(test)]
mod layout;
