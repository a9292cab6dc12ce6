//! Test image for the Cortex-M4F (qemu `-M mps2-an386`): runs the controller core in `f32` over
//! two fixed vectors generated on the host and writes every output's raw bits to host files
//! through semihosting:
//!
//! 1. the law alone (`DgLaw::step`) over the paper's Case 1 measurements as the DgController
//!    FMU sees them (`meas.bin` → `target-out.bin`);
//! 2. what a DG's firmware runs at every sample: the law fed through its front end
//!    (`DgLaw::step_instantaneous`), then the line-drop compensation and the double loop
//!    (`DgUnit::emt`), both in one call (`DgUnit::step_emt`), over the samples `(v_o, i_f, i_o)` of a closed loop with Table 1's LC
//!    filters (`emt.bin` → `target-emt-out.bin`: the law's outputs and the bridge command).
//!
//! With the semihosting argument `stress` (`-semihosting-config …,arg=stress`) the same two
//! runs go over the stress vectors instead, which visit every branch of the step: every table
//! segment, below the guard current and beyond the table, phase wraps in each, both frequency
//! clamps, and non-finite or clamped measurements (`stress.bin` → `target-stress-out.bin`,
//! `stress-emt.bin` → `target-stress-emt-out.bin`): the worst case of the step.
//!
//! Exit status:
//!
//! * 0 — ran both vectors, every output finite;
//! * 2 — the tables were refused by `Curves::new`; 3 — a law was refused by `DgLaw::new`;
//! * 4 — a generated float literal did not reproduce its bit pattern;
//! * 5 — an output file could not be opened or written; 6 — a non-finite output;
//! * 7 — a vector blob does not hold `N_STEPS × N_DG` records (`N_STRESS × N_DG` for stress);
//! * 8 — the double loop's gains were refused by `InnerLoop::new`;
//! * 99 — a fault (see `rt`).
//!
//! The steps are `cascade_ctrl_step_measured` (the law) and `cascade_unit_step_measured` (law +
//! double loop): not inlined and each called from one place, so that the instruction-counting
//! qemu plugin can count from entry to return.
//!
//! Any reachable panic is a link error: the panic handler calls a symbol that is defined
//! nowhere (see `panic`). The feature `allow-panics` (diagnostics only) swaps in a handler that
//! links, so that check.sh can list the panicking paths left (today: the core's table bounds
//! checks, `../known-panics.txt`).

#![no_std]
#![no_main]

use controller::{
    Curves, DgLaw, DgState, DgUnit, FrontEndState, InnerLoop, InnerSamples, InnerState,
    Measurement, Output, SquareRoot,
};

mod params;
mod rt;
mod sh;

/// The generated test vector: `N_STEPS`, `N_DG`, `K`, `I_A`, `G_W`, `G_SUM_W`,
/// `DT_S`, `PARAMS`, `INNER_GAINS`, `LINE_DROP` and the bit patterns of every float literal
/// (`*_BITS`).
#[allow(clippy::all)]
mod vector {
    include!(concat!(env!("CASCADE_VECTOR_DIR"), "/vector.rs"));
}
use vector::*;

/// Measurements `(I, P, Q)` as little-endian f32, step-major, `N_DG` records per step.
static MEAS: &[u8] = include_bytes!(concat!(env!("CASCADE_VECTOR_DIR"), "/meas.bin"));

/// Samples `(v_o, i_f, i_o)` as little-endian f32, step-major, `N_DG` records per step.
static EMT: &[u8] = include_bytes!(concat!(env!("CASCADE_VECTOR_DIR"), "/emt.bin"));

/// The stress vectors (`N_STRESS` steps, the same layouts): measurements for the law and
/// samples for the DG unit that visit every branch of the step (host `stress.rs`).
static STRESS: &[u8] = include_bytes!(concat!(env!("CASCADE_VECTOR_DIR"), "/stress.bin"));
static STRESS_EMT: &[u8] = include_bytes!(concat!(env!("CASCADE_VECTOR_DIR"), "/stress-emt.bin"));

/// The control step under test: exactly what the DgController FMU runs, in f32.
#[inline(never)]
#[no_mangle]
pub fn cascade_ctrl_step_measured(
    law: &DgLaw<f32>,
    curves: &Curves<f32>,
    st: &mut DgState<f32>,
    m: &Measurement<f32>,
) -> Output<f32> {
    law.step(curves, st, m)
}

/// One DG's EMT path: its law's state, front end, unit (line drop, double loop) and the double
/// loop's state.
#[derive(Clone, Copy)]
pub struct Unit {
    st: DgState<f32>,
    fe: FrontEndState<f32>,
    unit: DgUnit<f32>,
    inner: InnerState<f32>,
}

/// The Cortex-M4F's square root for the front end: one `VSQRT.F32` (14 cycles) instead of
/// libm's software `sqrtf` (46 instructions). IEEE 754's correctly rounded square root, as the
/// [`SquareRoot`] contract asks (the FPU runs round-to-nearest without flush-to-zero from
/// reset), so the same bits. A two-instruction leaf function in `global_asm!`, called: rustc
/// 1.63 refuses `asm!`'s `sreg` operands on this target (it asks for `vfp2`, which implies
/// double precision; rust-lang/rust#159976), and an inline block through a core register and a
/// saved s0 measured 18 instructions per unit step dearer than the call. The same code as
/// `embedded/controller-ffi/src/sqrt.rs` (under another symbol).
pub struct Vsqrt;

core::arch::global_asm!(
    ".section .text.cascade_firmware_vsqrtf,\"ax\",%progbits",
    ".global cascade_firmware_vsqrtf",
    ".type cascade_firmware_vsqrtf,%function",
    ".thumb_func",
    "cascade_firmware_vsqrtf:",
    "vsqrt.f32 s0, s0",
    "bx lr",
    ".size cascade_firmware_vsqrtf, . - cascade_firmware_vsqrtf",
);

extern "C" {
    /// `VSQRT.F32 s0, s0`: argument and result in s0 (AAPCS-VFP, the hard-float ABI).
    fn cascade_firmware_vsqrtf(x: f32) -> f32;
}

impl SquareRoot<f32> for Vsqrt {
    #[inline(always)]
    fn sqrt(x: f32) -> f32 {
        // SAFETY: `cascade_firmware_vsqrtf` (the `global_asm!` above) is a complete function
        // of the AAPCS-VFP: it takes and returns an f32 in s0, writes nothing else (s0 is
        // caller-saved; VSQRT may set FPSCR's cumulative exception bits, which no Rust code
        // here relies on), touches no memory and no stack, and returns. The FPU is enabled by
        // the reset handler (`rt`) before any Rust code runs.
        unsafe { cascade_firmware_vsqrtf(x) }
    }
}

/// The DG unit's step under test: what a DG's firmware runs at every sample, in f32 — the law
/// through its front end, then the line-drop compensation and the double loop. Returns the
/// law's outputs and the bridge voltage command to apply over the present sample.
#[inline(never)]
#[no_mangle]
pub fn cascade_unit_step_measured(
    law: &DgLaw<f32>,
    curves: &Curves<f32>,
    u: &mut Unit,
    s: &InnerSamples<f32>,
) -> (Output<f32>, f32) {
    let (o, c) = u
        .unit
        .step_emt_with::<Vsqrt>(law, curves, &mut u.st, &mut u.fe, &mut u.inner, s);
    (o, c.v_v)
}

fn le_f32(b: [u8; 4]) -> f32 {
    f32::from_le_bytes(b)
}

/// The measurement in a 12-byte record.
fn decode(rec: &[u8]) -> Measurement<f32> {
    match *rec {
        [a0, a1, a2, a3, b0, b1, b2, b3, c0, c1, c2, c3] => Measurement {
            i_rms_a: le_f32([a0, a1, a2, a3]),
            p_w: le_f32([b0, b1, b2, b3]),
            q_var: le_f32([c0, c1, c2, c3]),
        },
        _ => Measurement {
            i_rms_a: f32::NAN,
            p_w: f32::NAN,
            q_var: f32::NAN,
        },
    }
}

/// The samples in a 12-byte record.
fn decode_samples(rec: &[u8]) -> InnerSamples<f32> {
    let m = decode(rec);
    InnerSamples {
        v_o_v: m.i_rms_a,
        i_f_a: m.p_w,
        i_o_a: m.q_var,
    }
}

/// The 12 words of the law's outputs.
fn words(o: &Output<f32>) -> [u32; 12] {
    [
        o.f_hz.to_bits(),
        o.omega_rad_s.to_bits(),
        o.theta_turns.to_bits(),
        o.theta_rad.to_bits(),
        o.v_ref_rms_v.to_bits(),
        o.v_ref_v.to_bits(),
        o.sin_theta.to_bits(),
        o.cos_theta.to_bits(),
        o.phi.to_bits(),
        o.p_f_w.to_bits(),
        o.q_f_w.to_bits(),
        o.flags.0,
    ]
}

fn literals_exact() -> bool {
    let same = |v: &[f32], b: &[u32]| {
        v.len() == b.len() && v.iter().zip(b).all(|(x, y)| x.to_bits() == *y)
    };
    let p = PARAMS.iter().flat_map(params::param_floats);
    let p_ok = p
        .zip(PARAMS_BITS.iter().flatten())
        .all(|(x, y)| x.to_bits() == *y);
    let l = LINE_DROP.iter().flat_map(params::line_floats);
    let l_ok = l
        .zip(LINE_DROP_BITS.iter().flatten())
        .all(|(x, y)| x.to_bits() == *y);
    same(&I_A, &I_A_BITS)
        && same(&G_W, &G_W_BITS)
        && same(&G_SUM_W, &G_SUM_W_BITS)
        && same(&params::gain_floats(&INNER_GAINS), &INNER_GAINS_BITS)
        && DT_S.to_bits() == DT_S_BITS
        && p_ok
        && l_ok
}

struct Fnv(u32);

impl Fnv {
    fn word(&mut self, w: u32) {
        for b in w.to_le_bytes() {
            self.0 = (self.0 ^ b as u32).wrapping_mul(0x0100_0193);
        }
    }
}

#[no_mangle]
pub extern "C" fn cascade_main() -> ! {
    sh::exit(run())
}

fn run() -> u32 {
    if !literals_exact() {
        return 4;
    }
    let curves = match Curves::new(&I_A, &G_W, &G_SUM_W) {
        Ok(c) => c,
        Err(_) => return 2,
    };
    let mut ctl: [(Option<DgLaw<f32>>, DgState<f32>); N_DG] = [(None, DgState::default()); N_DG];
    for (c, p) in ctl.iter_mut().zip(PARAMS.iter()) {
        let law = match DgLaw::new(*p, DT_S) {
            Ok(l) => l,
            Err(_) => return 3,
        };
        *c = (Some(law), law.initial_state(&curves, 0.0));
    }
    // `-semihosting-config …,arg=stress`: the stress vectors instead of Case 1's.
    let mut buf = [0u8; 256];
    let stress =
        sh::cmdline(&mut buf).map_or(false, |c| c.split(|&b| b == b' ').any(|w| w == b"stress"));
    let (meas, emt, names) = if stress {
        (STRESS, STRESS_EMT, STRESS_FILES)
    } else {
        (MEAS, EMT, CASE1_FILES)
    };
    let law_run = match run_law(&curves, &mut ctl, meas, names[0], stress) {
        Ok(finite) => finite,
        Err(e) => return e,
    };
    match run_emt(&curves, &ctl, emt, names[1], stress) {
        0 if law_run => 0,
        0 => 6,
        e => e,
    }
}

/// Output files of the Case 1 run (law, DG unit) and of the stress run.
const CASE1_FILES: [&[u8]; 2] = [b"target-out.bin\0", b"target-emt-out.bin\0"];
const STRESS_FILES: [&[u8]; 2] = [b"target-stress-out.bin\0", b"target-stress-emt-out.bin\0"];

/// The records a vector must hold: `N_STEPS` (Case 1) or `N_STRESS` steps of `N_DG` DGs.
fn expected(stress: bool) -> usize {
    N_DG * if stress { N_STRESS } else { N_STEPS }
}

/// The law alone over a measurement vector, from the states in `ctl`: every output's words to
/// `file`. Ok(all outputs finite), or the exit status of a failure.
fn run_law(
    curves: &Curves<f32>,
    ctl: &mut [(Option<DgLaw<f32>>, DgState<f32>); N_DG],
    data: &[u8],
    file: &[u8],
    stress: bool,
) -> Result<bool, u32> {
    let mut out = match sh::WordFile::create(file) {
        Some(f) => f,
        None => return Err(5),
    };
    let mut fnv = Fnv(0x811c_9dc5);
    let mut records = 0u32;
    let mut finite = true;
    for (j, rec) in data.chunks_exact(12).enumerate() {
        let (law, st) = &mut ctl[j % N_DG];
        let law = match law {
            Some(l) => &*l,
            None => return Err(3),
        };
        let m = decode(rec);
        let o = cascade_ctrl_step_measured(law, curves, st, &m);
        let words = words(&o);
        finite &= words[..11].iter().all(|&w| f32::from_bits(w).is_finite());
        for w in words {
            fnv.word(w);
            out.push(w);
        }
        records += 1;
    }
    if !out.close() {
        return Err(5);
    }
    if records as usize != expected(stress) {
        return Err(7);
    }
    report(if stress { "law (stress)" } else { "law" }, records, fnv.0);
    Ok(finite)
}

/// The DG unit (law through the front end, line drop, double loop) per sample over a sample
/// vector; the laws of `ctl` (fresh states).
fn run_emt(
    curves: &Curves<f32>,
    ctl: &[(Option<DgLaw<f32>>, DgState<f32>); N_DG],
    data: &[u8],
    file: &[u8],
    stress: bool,
) -> u32 {
    let inner = match InnerLoop::new(INNER_GAINS, DT_S) {
        Ok(l) => l,
        Err(_) => return 8,
    };
    let mut units = [(
        None,
        Unit {
            st: DgState::default(),
            fe: FrontEndState::default(),
            unit: DgUnit::plain(),
            inner: InnerState::default(),
        },
    ); N_DG];
    for ((u, (law, _)), line) in units.iter_mut().zip(ctl.iter()).zip(LINE_DROP.iter()) {
        let law = match law {
            Some(l) => *l,
            None => return 3,
        };
        u.0 = Some(law);
        u.1.st = law.initial_state(curves, 0.0);
        u.1.unit = DgUnit {
            line_drop: *line,
            inner: Some(inner),
        };
    }
    let mut out = match sh::WordFile::create(file) {
        Some(f) => f,
        None => return 5,
    };
    let mut fnv = Fnv(0x811c_9dc5);
    let mut records = 0u32;
    let mut finite = true;
    for (j, rec) in data.chunks_exact(12).enumerate() {
        let (law, u) = &mut units[j % N_DG];
        let law = match law {
            Some(l) => &*l,
            None => return 3,
        };
        let s = decode_samples(rec);
        let (o, cmd) = cascade_unit_step_measured(law, curves, u, &s);
        let words = words(&o);
        finite &= words[..11].iter().all(|&w| f32::from_bits(w).is_finite()) && cmd.is_finite();
        for w in words.into_iter().chain([cmd.to_bits()]) {
            fnv.word(w);
            out.push(w);
        }
        records += 1;
    }
    if !out.close() {
        return 5;
    }
    if records as usize != expected(stress) {
        return 7;
    }
    let what = if stress {
        "law + double loop (stress)"
    } else {
        "law + double loop"
    };
    report(what, records, fnv.0);
    if finite {
        0
    } else {
        6
    }
}

fn report(what: &str, records: u32, fnv: u32) {
    sh::write_str("cascade-firmware: ");
    sh::write_str(what);
    sh::write_str(": ");
    sh::write_dec(records / N_DG as u32);
    sh::write_str(" steps x ");
    sh::write_dec(N_DG as u32);
    sh::write_str(" DGs, output fnv1a ");
    sh::write_hex(fnv);
    sh::write_str("\n");
}

#[cfg(not(feature = "allow-panics"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    extern "C" {
        // Deliberately defined nowhere: if any panicking path survives optimisation, the
        // reference from here survives too and the link fails with this name.
        fn cascade_firmware_has_a_reachable_panic() -> !;
    }
    // SAFETY: never executes in a linked image (the symbol does not exist).
    unsafe { cascade_firmware_has_a_reachable_panic() }
}

/// Diagnostics only (`--features allow-panics`, never used by check.sh's build): links an
/// image that still has panicking paths, so that `objdump` can show where they are.
#[cfg(feature = "allow-panics")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    sh::write_str("cascade-firmware: panic\n");
    sh::exit(101)
}
