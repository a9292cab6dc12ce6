//! The DG unit's front-end square root (`UnitSqrt`, a `controller::SquareRoot`): libm's, except
//! on hard-float ARM (`cascade_vsqrt`, set by `build.rs`; cargo 1.65 has no check-cfg, hence
//! the `allow` where this module is declared), where it is `Vsqrt`, one
//! `VSQRT.F32` instead of libm's software `sqrtf` (46 instructions per unit step on the
//! Cortex-M4F). IEEE 754's correctly rounded square root, as `controller::SquareRoot`'s
//! contract asks, so the same bits, with the FPU in its reset configuration (round to nearest,
//! no flush to zero; under FPSCR.FZ a subnormal argument would give 0). A two-instruction leaf function in `global_asm!`, called: rustc 1.63 refuses
//! `asm!`'s `sreg` operands on these targets (it asks for `vfp2`, which implies double
//! precision; rust-lang/rust#159976). The same code as the firmware's `Vsqrt`
//! (`embedded/firmware/src/main.rs`, under another symbol).

#[cfg(not(cascade_vsqrt))]
pub(crate) use controller::LibmSqrt as UnitSqrt;
#[cfg(cascade_vsqrt)]
pub(crate) use Vsqrt as UnitSqrt;

#[cfg(cascade_vsqrt)]
use controller::SquareRoot;

/// The FPU's square root (see the module).
#[cfg(cascade_vsqrt)]
pub(crate) struct Vsqrt;

#[cfg(cascade_vsqrt)]
core::arch::global_asm!(
    ".section .text.controller_ffi_vsqrtf,\"ax\",%progbits",
    ".global controller_ffi_vsqrtf",
    ".type controller_ffi_vsqrtf,%function",
    ".thumb_func",
    "controller_ffi_vsqrtf:",
    "vsqrt.f32 s0, s0",
    "bx lr",
    ".size controller_ffi_vsqrtf, . - controller_ffi_vsqrtf",
);

#[cfg(cascade_vsqrt)]
extern "C" {
    /// `VSQRT.F32 s0, s0`: argument and result in s0 (AAPCS-VFP, the hard-float ABI).
    fn controller_ffi_vsqrtf(x: f32) -> f32;
}

#[cfg(cascade_vsqrt)]
impl SquareRoot<f32> for Vsqrt {
    #[inline(always)]
    fn sqrt(x: f32) -> f32 {
        // SAFETY: `controller_ffi_vsqrtf` (the `global_asm!` above) is a complete function of
        // the AAPCS-VFP: it takes and returns an f32 in s0, writes nothing else (s0 is
        // caller-saved; VSQRT may set FPSCR's cumulative exception bits, which no code here
        // relies on), touches no memory and no stack, and returns. On the `…eabihf` targets
        // the FPU is enabled whenever floating-point code runs (the hard-float ABI passes
        // every f32 in its registers).
        unsafe { controller_ffi_vsqrtf(x) }
    }
}
