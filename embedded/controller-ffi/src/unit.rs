//! The DG unit for the EMT/firmware path: the law fed with instantaneous samples through its
//! front end (`DgLaw::step_instantaneous`), then the line-drop compensation and the double loop
//! (`controller::DgUnit::emt`), both in one call (`DgUnit::step_emt`), in `f32`. A `cascade_unit` holds the unit and its states
//! (the front end's SOGIs, the resonator, the delayed command); the law's state stays in the
//! `cascade_ctrl` it is stepped with. Same contract as the rest of the ABI (see the crate docs).

use controller::{
    DgUnit, FrontEndState, InnerError, InnerGains, InnerLoop, InnerSamples, InnerState, LineDrop,
};
use core::mem::{align_of, size_of};
use core::ptr;

use crate::sqrt::UnitSqrt;
use crate::{check_ptr, inner, CascadeCtrl, CascadeOut};
use crate::{CASCADE_ERR_NOT_INIT, CASCADE_ERR_PARAM, CASCADE_OK};

/// `kp_v_a_per_v` is not finite or negative.
pub const CASCADE_ERR_KP_V: i32 = -9;
/// `kr_v_a_per_vs` is not finite, negative, or so large that `2·kr` overflows.
pub const CASCADE_ERR_KR_V: i32 = -10;
/// `w_r_rad_s` is not finite or negative, or `w_r_rad_s · dt_s` overflows.
pub const CASCADE_ERR_W_R: i32 = -11;
/// `kp_i_v_per_a` is not finite or not positive.
pub const CASCADE_ERR_KP_I: i32 = -12;
/// `k_ff_i` is not in `[0, 1]`.
pub const CASCADE_ERR_K_FF_I: i32 = -13;
/// `k_ff_v` is not in `[0, 1]`.
pub const CASCADE_ERR_K_FF_V: i32 = -14;
/// `u_max_v` is not positive (NaN, 0 or negative; `+∞` is allowed: no limit).
pub const CASCADE_ERR_U_MAX: i32 = -15;
/// `r_line_ohm` is not finite or negative.
pub const CASCADE_ERR_R_LINE: i32 = -16;
/// `l_line_h` is not finite or negative.
pub const CASCADE_ERR_L_LINE: i32 = -17;

/// Bytes of a `cascade_unit`.
pub const CASCADE_UNIT_SIZE: usize = 128;

/// `cascade_inner_gains`: the double loop's gains (`controller::InnerGains<f32>`, same fields
/// and units).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CascadeInnerGains {
    /// Outer (voltage) loop, proportional, A per V, `≥ 0`.
    pub kp_v_a_per_v: f32,
    /// Outer loop, resonant (`2·kr·s/(s² + 2·w_r·s + ω²)`), A per V·s, `≥ 0`.
    pub kr_v_a_per_vs: f32,
    /// Damping of the resonance, rad/s, `≥ 0` (0: ideal resonator).
    pub w_r_rad_s: f32,
    /// Inner (current) loop, proportional, V per A, `> 0`.
    pub kp_i_v_per_a: f32,
    /// Feed-forward of the output current into the current reference, `[0, 1]`.
    pub k_ff_i: f32,
    /// Feed-forward of the output voltage into the bridge command, `[0, 1]`.
    pub k_ff_v: f32,
    /// Bridge voltage limit, V peak, `> 0`; `+∞`: no limit.
    pub u_max_v: f32,
}

/// `cascade_unit_state`: the unit's whole state, plain data.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CascadeUnitState {
    /// The resonator's states, V·s.
    pub x1_vs: f32,
    pub x2_vs: f32,
    /// The command computed at the last sample, applied over the next one, V.
    pub u_next_v: f32,
    /// 1 when the last command hit `±u_max_v` (the resonator then held its state).
    pub saturated: u32,
    /// The front end's SOGIs: the output voltage and the output current and their
    /// 90°-lagging copies, V and A.
    pub v_alpha_v: f32,
    pub v_beta_v: f32,
    pub i_alpha_a: f32,
    pub i_beta_a: f32,
}

/// `cascade_unit`: opaque, caller-owned storage for one DG unit.
#[repr(C, align(8))]
pub struct CascadeUnit {
    opaque: [u64; CASCADE_UNIT_SIZE / 8],
}

/// What a `cascade_unit` holds once set up; `magic` first, as in `cascade_ctrl` (with another
/// value, so that one storage can never pass as both).
#[repr(C)]
struct Unit {
    magic: u32,
    unit: DgUnit<f32>,
    inner: InnerState<f32>,
    fe: FrontEndState<f32>,
}

const UNIT_MAGIC: u32 = 0xCA5C_AD02;
const _: () = assert!(UNIT_MAGIC != crate::MAGIC);
const _: () = assert!(size_of::<Unit>() <= size_of::<CascadeUnit>());
const _: () = assert!(align_of::<Unit>() <= align_of::<CascadeUnit>());
const _: () = assert!(size_of::<CascadeUnit>() == CASCADE_UNIT_SIZE);

impl From<CascadeInnerGains> for InnerGains<f32> {
    fn from(g: CascadeInnerGains) -> Self {
        InnerGains {
            kp_v_a_per_v: g.kp_v_a_per_v,
            kr_v_a_per_vs: g.kr_v_a_per_vs,
            w_r_rad_s: g.w_r_rad_s,
            kp_i_v_per_a: g.kp_i_v_per_a,
            k_ff_i: g.k_ff_i,
            k_ff_v: g.k_ff_v,
            u_max_v: g.u_max_v,
        }
    }
}

/// The status code that names the gain (or `dt_s`) `InnerLoop::new` refused.
fn inner_error(e: InnerError) -> i32 {
    match e.0 {
        "kp_v_a_per_v" => CASCADE_ERR_KP_V,
        "kr_v_a_per_vs" => CASCADE_ERR_KR_V,
        "w_r_rad_s" => CASCADE_ERR_W_R,
        "kp_i_v_per_a" => CASCADE_ERR_KP_I,
        "k_ff_i" => CASCADE_ERR_K_FF_I,
        "k_ff_v" => CASCADE_ERR_K_FF_V,
        "u_max_v" => CASCADE_ERR_U_MAX,
        // "dt_s", as in cascade_ctrl_init (and anything the core may name in future).
        _ => CASCADE_ERR_PARAM,
    }
}

/// The set-up unit behind `unit`, as a raw pointer, or the error code.
///
/// # Safety
/// `unit`, if not NULL, points to a `cascade_unit` that is all zero or was set up by
/// `cascade_unit_init`.
unsafe fn unit_inner(unit: *const CascadeUnit) -> Result<*mut Unit, i32> {
    check_ptr(unit)?;
    // SAFETY: `unit` is non-NULL and aligned (checked) and points to a `cascade_unit` (caller
    // contract), whose first 4 bytes are `Unit::magic` (`repr(C)`); any bit pattern is a
    // valid u32.
    let magic = unsafe { ptr::read(unit as *const u32) };
    if magic != UNIT_MAGIC {
        return Err(CASCADE_ERR_NOT_INIT);
    }
    // The magic word is only ever stored by `cascade_unit_init` together with a complete,
    // valid `Unit` (and cleared first when an init fails).
    Ok(unit as *mut Unit)
}

/// Sets up `unit` for one DG: the double loop's gains `*gains`, its own line's resistance
/// `r_line_ohm` (Ω) and inductance `l_line_h` (H) for the line-drop compensation (both 0: off)
/// and the sample period `dt_s` (s), which must be that of the `cascade_ctrl` the unit is
/// stepped with. States start at zero (the bridge command of the first step is 0). On failure
/// `unit` is left not set up and the code names the value refused: `CASCADE_ERR_KP_V` …
/// `CASCADE_ERR_U_MAX` for a gain, `CASCADE_ERR_R_LINE`, `CASCADE_ERR_L_LINE` for the line,
/// `CASCADE_ERR_PARAM` for `dt_s`.
///
/// # Safety
/// `unit` points to writable `cascade_unit` storage; `gains` to a `cascade_inner_gains`. Either
/// may instead be NULL (then `CASCADE_ERR_NULL`).
#[no_mangle]
pub unsafe extern "C" fn cascade_unit_init(
    unit: *mut CascadeUnit,
    gains: *const CascadeInnerGains,
    r_line_ohm: f32,
    l_line_h: f32,
    dt_s: f32,
) -> i32 {
    if let Err(e) = check_ptr(unit).and(check_ptr(gains)) {
        return e;
    }
    // SAFETY: `unit` is non-NULL, aligned and points to writable `cascade_unit` storage
    // (contract); `Unit::magic` is its first u32. Cleared first, so that a failed init leaves
    // the storage "not set up" whatever it held.
    unsafe { ptr::write(unit as *mut u32, 0) };
    // SAFETY: `gains` is non-NULL, aligned and points to a `cascade_inner_gains` (contract);
    // plain data.
    let g = unsafe { ptr::read(gains) };
    let lp = match InnerLoop::new(g.into(), dt_s) {
        Ok(l) => l,
        Err(e) => return inner_error(e),
    };
    let line_drop = LineDrop {
        r_ohm: r_line_ohm,
        l_h: l_line_h,
    };
    match line_drop.validate() {
        Ok(()) => {}
        Err("r_line_ohm") => return CASCADE_ERR_R_LINE,
        Err(_) => return CASCADE_ERR_L_LINE,
    }
    // SAFETY: `unit` is non-NULL, aligned for `CascadeUnit` (hence for `Unit`, const assert)
    // and points to writable storage of `CASCADE_UNIT_SIZE >= size_of::<Unit>()` bytes.
    unsafe {
        ptr::write(
            unit as *mut Unit,
            Unit {
                magic: UNIT_MAGIC,
                unit: DgUnit {
                    line_drop,
                    inner: Some(lp),
                },
                inner: InnerState::default(),
                fe: FrontEndState::default(),
            },
        )
    };
    CASCADE_OK
}

/// One sample of the EMT/firmware path: the DG's output voltage `v_o_v` (V), its filter
/// inductor current `i_f_a` (A) and its output current `i_o_a` (A, in a string the string
/// current), sampled at the same instant. The law steps with `v_o` and `i_o` through the front
/// end (its state in `*ctrl`, the front end's in `*unit`); the law's outputs go to `*out` and
/// the bridge voltage to apply over the present sample, V, to `*u_v` (the command computed at
/// the last sample: the one-sample computation delay). Any input values, NaN and Inf included,
/// give finite outputs. `CASCADE_ERR_PARAM` (and nothing changes) if the unit was set up for
/// another sample period than the controller.
///
/// # Safety
/// `ctrl` points to a `cascade_ctrl` and `unit` to a distinct `cascade_unit`, each all zero or
/// set up; `out` to writable `cascade_out` storage and `u_v` to a writable float. Any may be
/// NULL (then `CASCADE_ERR_NULL`, nothing changes).
#[no_mangle]
pub unsafe extern "C" fn cascade_unit_step(
    ctrl: *mut CascadeCtrl,
    unit: *mut CascadeUnit,
    v_o_v: f32,
    i_f_a: f32,
    i_o_a: f32,
    out: *mut CascadeOut,
    u_v: *mut f32,
) -> i32 {
    if let Err(e) = check_ptr(out).and(check_ptr(u_v)) {
        return e;
    }
    // SAFETY: forwarded contract of this function.
    let (c, u) = match unsafe { (inner(ctrl), unit_inner(unit)) } {
        (Ok(c), Ok(u)) => (c, u),
        (Err(e), _) | (_, Err(e)) => return e,
    };
    // SAFETY: `c` and `u` point to a valid `Inner` and `Unit` (see `inner`, `unit_inner`) in
    // writable storage; they do not overlap (distinct objects by contract; the two magic words
    // differ, so one storage cannot hold both) and no other reference aliases them during this
    // call (contract: calls do not overlap).
    let (c, u) = unsafe { (&mut (*c).ctrl, &mut *u) };
    match &u.unit.inner {
        Some(lp) if lp.dt_s().to_bits() == c.law.dt_s().to_bits() => {}
        Some(_) => return CASCADE_ERR_PARAM,
        None => return CASCADE_ERR_NOT_INIT, // not made by cascade_unit_init
    }
    let s = InnerSamples {
        v_o_v,
        i_f_a,
        i_o_a,
    };
    let (o, cmd) = u.unit.step_emt_with::<UnitSqrt>(
        &c.law,
        &c.curves,
        &mut c.state,
        &mut u.fe,
        &mut u.inner,
        &s,
    );
    // SAFETY: `out` and `u_v` are non-NULL, aligned (checked) and point to writable storage of
    // their types (contract); `c` and `u` are not used after this point.
    unsafe {
        ptr::write(out, CascadeOut::from(o));
        ptr::write(u_v, cmd.v_v);
    }
    CASCADE_OK
}

/// Copies the unit's whole state into `*state` (to save it).
///
/// # Safety
/// `unit` points to a `cascade_unit` that is all zero or set up; `state` to writable
/// `cascade_unit_state` storage. Either may be NULL (then `CASCADE_ERR_NULL`).
#[no_mangle]
pub unsafe extern "C" fn cascade_unit_get_state(
    unit: *const CascadeUnit,
    state: *mut CascadeUnitState,
) -> i32 {
    if let Err(e) = check_ptr(state) {
        return e;
    }
    // SAFETY: forwarded contract.
    let u = match unsafe { unit_inner(unit) } {
        Ok(u) => u,
        Err(e) => return e,
    };
    // SAFETY: `u` points to a valid `Unit` (see `unit_inner`), only read here.
    let (i, f) = unsafe { ((*u).inner, (*u).fe) };
    let s = CascadeUnitState {
        x1_vs: i.x1,
        x2_vs: i.x2,
        u_next_v: i.u_next_v,
        saturated: i.saturated as u32,
        v_alpha_v: f.v_alpha,
        v_beta_v: f.v_beta,
        i_alpha_a: f.i_alpha,
        i_beta_a: f.i_beta,
    };
    // SAFETY: `state` is non-NULL, aligned (checked) and writable (contract).
    unsafe { ptr::write(state, s) };
    CASCADE_OK
}

/// Replaces the unit's whole state by `*state` (to restore a saved one). Any values are
/// accepted: non-finite ones become zero and the command is limited to `±u_max_v`, so the
/// next step's outputs are finite.
///
/// # Safety
/// `unit` points to a `cascade_unit` that is all zero or set up; `state` to a
/// `cascade_unit_state`. Either may be NULL (then `CASCADE_ERR_NULL`).
#[no_mangle]
pub unsafe extern "C" fn cascade_unit_set_state(
    unit: *mut CascadeUnit,
    state: *const CascadeUnitState,
) -> i32 {
    if let Err(e) = check_ptr(state) {
        return e;
    }
    // SAFETY: `state` is non-NULL, aligned (checked) and points to a `cascade_unit_state`
    // (contract), plain data.
    let s = unsafe { ptr::read(state) };
    // SAFETY: forwarded contract.
    let u = match unsafe { unit_inner(unit) } {
        Ok(u) => u,
        Err(e) => return e,
    };
    // SAFETY: `u` points to a valid `Unit` in writable storage, not aliased during the call
    // (contract).
    let u = unsafe { &mut *u };
    let finite = |x: f32| if x.is_finite() { x } else { 0.0 };
    let u_max = match &u.unit.inner {
        Some(lp) => lp.gains().u_max_v,
        None => f32::INFINITY,
    };
    let u_next = finite(s.u_next_v);
    u.inner = InnerState {
        x1: finite(s.x1_vs),
        x2: finite(s.x2_vs),
        // NaN-free and u_max > 0 (checked at init): the clamp is well defined.
        u_next_v: if u_next > u_max {
            u_max
        } else if u_next < -u_max {
            -u_max
        } else {
            u_next
        },
        saturated: s.saturated != 0,
    };
    u.fe = FrontEndState {
        v_alpha: finite(s.v_alpha_v),
        v_beta: finite(s.v_beta_v),
        i_alpha: finite(s.i_alpha_a),
        i_beta: finite(s.i_beta_a),
    };
    CASCADE_OK
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CASCADE_ERR_NULL;
    use crate::{cascade_ctrl_init, CascadeParams, CASCADE_CTRL_SIZE, CASCADE_SCHEME_OPTIMAL};

    const GAINS: CascadeInnerGains = CascadeInnerGains {
        kp_v_a_per_v: 0.05,
        kr_v_a_per_vs: 20.0,
        w_r_rad_s: 0.0,
        kp_i_v_per_a: 6.0,
        k_ff_i: 1.0,
        k_ff_v: 1.0,
        u_max_v: f32::INFINITY,
    };

    fn zeroed() -> CascadeUnit {
        CascadeUnit {
            opaque: [0; CASCADE_UNIT_SIZE / 8],
        }
    }

    fn init(u: &mut CascadeUnit, g: CascadeInnerGains, r: f32, l: f32, dt: f32) -> i32 {
        // SAFETY: pointers to live locals of the right types.
        unsafe { cascade_unit_init(u, &g, r, l, dt) }
    }

    /// Every gain the core refuses is named by its own code, and the unit stays not set up.
    #[test]
    fn bad_gains_are_named() {
        let mut u = zeroed();
        let dt = 1.0 / 12_800.0;
        type Spoil = fn(&mut CascadeInnerGains);
        let cases: [(Spoil, i32); 14] = [
            (|g| g.kp_v_a_per_v = f32::NAN, CASCADE_ERR_KP_V),
            (|g| g.kp_v_a_per_v = -1.0, CASCADE_ERR_KP_V),
            (|g| g.kr_v_a_per_vs = f32::INFINITY, CASCADE_ERR_KR_V),
            (|g| g.kr_v_a_per_vs = 3e38, CASCADE_ERR_KR_V),
            (|g| g.w_r_rad_s = -0.5, CASCADE_ERR_W_R),
            (|g| g.kp_i_v_per_a = 0.0, CASCADE_ERR_KP_I),
            (|g| g.kp_i_v_per_a = f32::NAN, CASCADE_ERR_KP_I),
            (|g| g.k_ff_i = 1.5, CASCADE_ERR_K_FF_I),
            (|g| g.k_ff_i = -0.1, CASCADE_ERR_K_FF_I),
            (|g| g.k_ff_v = 1.01, CASCADE_ERR_K_FF_V),
            (|g| g.k_ff_v = f32::NAN, CASCADE_ERR_K_FF_V),
            (|g| g.u_max_v = 0.0, CASCADE_ERR_U_MAX),
            (|g| g.u_max_v = f32::NAN, CASCADE_ERR_U_MAX),
            (|g| g.u_max_v = -200.0, CASCADE_ERR_U_MAX),
        ];
        for (k, (bad, code)) in cases.iter().enumerate() {
            assert_eq!(init(&mut u, GAINS, 0.0, 0.0, dt), CASCADE_OK);
            let mut g = GAINS;
            bad(&mut g);
            assert_eq!(init(&mut u, g, 0.0, 0.0, dt), *code, "case {k}: {g:?}");
            let mut st = CascadeUnitState::default();
            // SAFETY: pointers to live locals.
            let r = unsafe { cascade_unit_get_state(&u, &mut st) };
            assert_eq!(r, CASCADE_ERR_NOT_INIT, "case {k}: left set up");
        }
        assert_eq!(init(&mut u, GAINS, -1.0, 0.0, dt), CASCADE_ERR_R_LINE);
        assert_eq!(init(&mut u, GAINS, 0.0, f32::NAN, dt), CASCADE_ERR_L_LINE);
        assert_eq!(init(&mut u, GAINS, 0.0, 0.0, 0.0), CASCADE_ERR_PARAM);
        assert_eq!(init(&mut u, GAINS, 0.1, 1.5e-3, dt), CASCADE_OK);
        // SAFETY: NULL pointers are what is tested; the others are live locals.
        unsafe {
            assert_eq!(
                cascade_unit_init(ptr::null_mut(), &GAINS, 0.0, 0.0, dt),
                CASCADE_ERR_NULL
            );
            assert_eq!(
                cascade_unit_init(&mut u, ptr::null(), 0.0, 0.0, dt),
                CASCADE_ERR_NULL
            );
        }
    }

    /// The step is the law's `step_instantaneous` then `DgUnit::emt`, and the state round trip
    /// replays it.
    #[test]
    fn step_is_the_core_unit_and_replays() {
        static I: [f32; 3] = [1.0, 2.0, 4.0];
        static G: [f32; 6] = [10.0, 20.0, 20.0, 0.0, 10.0, 50.0];
        static S: [f32; 3] = [10.0, 30.0, 70.0];
        let p = CascadeParams {
            index: 1,
            scheme: CASCADE_SCHEME_OPTIMAL,
            phi_fixed: 0.0,
            v_pcc_v: 110.0,
            f_min_hz: 49.0,
            f_max_hz: 51.0,
            h_hz_per_pu: 0.1,
            s_base_va: 1000.0,
            w_c_rad_s: 314.159_27,
            i_min_a: 0.1,
            phi_min: 1e-3,
            k_psi: 0.0,
            w_psi_rad_s: 0.0,
        };
        let dt = 1.0 / 12_800.0;
        let mut c = CascadeCtrl {
            opaque: [0; CASCADE_CTRL_SIZE / 8],
        };
        let mut u = zeroed();
        let (mut out, mut cmd) = (CascadeOut::default(), 0.0f32);
        let sample = |k: usize| {
            let t = k as f32 * dt;
            let w = core::f32::consts::TAU * 50.0;
            (
                80.0 * (w * t).sin(),
                5.0 * (w * t).cos(),
                4.0 * (w * t - 0.3).sin(),
            )
        };
        // The same in the core.
        let curves = controller::Curves::new(&I, &G, &S).unwrap();
        let mut law = controller::DgController::new(
            controller::Params {
                index: 1,
                v_pcc_v: 110.0,
                f_min_hz: 49.0,
                f_max_hz: 51.0,
                h_hz_per_pu: 0.1,
                s_base_va: 1000.0,
                w_c_rad_s: 314.159_27,
                i_min_a: 0.1,
                phi_min: 1e-3,
                scheme: controller::Scheme::Optimal,
                phase_rate: controller::PhaseRate::off(),
            },
            dt,
            curves,
            0.0,
        )
        .unwrap();
        let unit = DgUnit {
            line_drop: LineDrop {
                r_ohm: 0.1,
                l_h: 1.5e-3,
            },
            inner: Some(InnerLoop::new(GAINS.into(), dt).unwrap()),
        };
        let (mut fe, mut ist) = (FrontEndState::default(), InnerState::default());
        // SAFETY: pointers to live locals and statics of the right types; the tables are
        // statics, so they outlive the controller.
        unsafe {
            assert_eq!(
                cascade_unit_step(&mut c, &mut u, 1.0, 1.0, 1.0, &mut out, &mut cmd),
                CASCADE_ERR_NOT_INIT
            );
            assert_eq!(
                cascade_ctrl_init(&mut c, &p, I.as_ptr(), G.as_ptr(), S.as_ptr(), 3, 2, dt),
                CASCADE_OK
            );
            assert_eq!(
                cascade_unit_step(&mut c, &mut u, 1.0, 1.0, 1.0, &mut out, &mut cmd),
                CASCADE_ERR_NOT_INIT
            );
            assert_eq!(init(&mut u, GAINS, 0.0, 0.0, 2.0 * dt), CASCADE_OK);
            assert_eq!(
                cascade_unit_step(&mut c, &mut u, 1.0, 1.0, 1.0, &mut out, &mut cmd),
                CASCADE_ERR_PARAM,
                "another sample period"
            );
            assert_eq!(init(&mut u, GAINS, 0.1, 1.5e-3, dt), CASCADE_OK);
            assert_eq!(
                cascade_unit_step(&mut c, &mut u, 1.0, 1.0, 1.0, ptr::null_mut(), &mut cmd),
                CASCADE_ERR_NULL
            );
            assert_eq!(
                cascade_unit_step(&mut c, &mut u, 1.0, 1.0, 1.0, &mut out, ptr::null_mut()),
                CASCADE_ERR_NULL
            );
            assert_eq!(
                cascade_unit_step(&mut c, ptr::null_mut(), 1.0, 1.0, 1.0, &mut out, &mut cmd),
                CASCADE_ERR_NULL
            );
            let mut saved = (crate::CascadeState::default(), CascadeUnitState::default());
            let mut got = [(CascadeOut::default(), 0.0f32); 400];
            for (k, g) in got.iter_mut().enumerate() {
                if k == 200 {
                    assert_eq!(crate::cascade_ctrl_get_state(&c, &mut saved.0), CASCADE_OK);
                    assert_eq!(cascade_unit_get_state(&u, &mut saved.1), CASCADE_OK);
                }
                let (v, i_f, i_o) = sample(k);
                assert_eq!(
                    cascade_unit_step(&mut c, &mut u, v, i_f, i_o, &mut out, &mut cmd),
                    CASCADE_OK
                );
                *g = (out, cmd);
                let o = law
                    .law
                    .step_instantaneous(&law.curves, &mut law.state, &mut fe, v, i_o);
                let s = InnerSamples {
                    v_o_v: v,
                    i_f_a: i_f,
                    i_o_a: i_o,
                };
                let want = unit.emt(&mut ist, &fe, &o, &s);
                assert_eq!(out, CascadeOut::from(o), "step {k}");
                assert_eq!(cmd.to_bits(), want.v_v.to_bits(), "step {k}");
            }
            assert!(got[399].1 != 0.0);
            assert_eq!(crate::cascade_ctrl_set_state(&mut c, &saved.0), CASCADE_OK);
            assert_eq!(cascade_unit_set_state(&mut u, &saved.1), CASCADE_OK);
            for (k, g) in got.iter().enumerate().skip(200) {
                let (v, i_f, i_o) = sample(k);
                cascade_unit_step(&mut c, &mut u, v, i_f, i_o, &mut out, &mut cmd);
                assert_eq!(out, g.0, "replay step {k}");
                assert_eq!(cmd.to_bits(), g.1.to_bits(), "replay step {k}");
            }
            // A garbage state and garbage samples: finite outputs.
            let junk = CascadeUnitState {
                x1_vs: f32::NAN,
                x2_vs: f32::INFINITY,
                u_next_v: f32::NAN,
                saturated: 7,
                v_alpha_v: f32::NEG_INFINITY,
                v_beta_v: 1e38,
                i_alpha_a: f32::NAN,
                i_beta_a: 0.0,
            };
            assert_eq!(cascade_unit_set_state(&mut u, &junk), CASCADE_OK);
            for _ in 0..3 {
                assert_eq!(
                    cascade_unit_step(
                        &mut c,
                        &mut u,
                        f32::NAN,
                        1e30,
                        f32::INFINITY,
                        &mut out,
                        &mut cmd
                    ),
                    CASCADE_OK
                );
                assert!(cmd.is_finite(), "u = {cmd}");
                assert!(out.v_ref_v.is_finite() && out.f_hz.is_finite());
            }
        }
    }
}
