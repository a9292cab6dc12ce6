//! The FMI 3.0 functions of both FMUs, as their binaries export them (`export_fmi3!` expanded
//! here without `#[no_mangle]`, one module per model), and instances made through them: shared
//! by the `fmu_state_fmi3` target and the `seeds_fmi3` example (`#[path]`-included).

#![allow(dead_code)]

use std::ffi::CString;
use std::ptr;

use cascade_fuzz::{models, resources};
use fmi_export::abi3::*;
use fmi_export::model::{BaseType, Causality, Fmi2Model};

/// DgController's FMI 3.0 functions.
pub mod dg {
    fmi_export::export_fmi3!(dg_controller::DgControllerFmu, mangled);
}

/// CascadedNetwork's FMI 3.0 functions.
pub mod net {
    fmi_export::export_fmi3!(cascaded_network::CascadedNetworkFmu, mangled);
}

type Vr = *const fmi3ValueReference;

/// The functions the target calls, of one FMU.
#[derive(Clone, Copy)]
pub struct Api {
    pub instantiate: unsafe extern "C" fn(
        fmi3String,
        fmi3String,
        fmi3String,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        Vr,
        usize,
        fmi3InstanceEnvironment,
        Option<fmi3LogMessageCallback>,
        Option<fmi3IntermediateUpdateCallback>,
    ) -> fmi3Instance,
    pub enter:
        unsafe extern "C" fn(fmi3Instance, fmi3Boolean, f64, f64, fmi3Boolean, f64) -> fmi3Status,
    pub exit: unsafe extern "C" fn(fmi3Instance) -> fmi3Status,
    pub terminate: unsafe extern "C" fn(fmi3Instance) -> fmi3Status,
    pub do_step: unsafe extern "C" fn(
        fmi3Instance,
        f64,
        f64,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut f64,
    ) -> fmi3Status,
    pub get_f64: unsafe extern "C" fn(fmi3Instance, Vr, usize, *mut f64, usize) -> fmi3Status,
    pub set_i32: unsafe extern "C" fn(fmi3Instance, Vr, usize, *const i32, usize) -> fmi3Status,
    pub get_state: unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status,
    pub set_state: unsafe extern "C" fn(fmi3Instance, fmi3FMUState) -> fmi3Status,
    pub free_state: unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status,
    pub state_size: unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut usize) -> fmi3Status,
    pub serialize:
        unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut fmi3Byte, usize) -> fmi3Status,
    pub deserialize:
        unsafe extern "C" fn(fmi3Instance, *const fmi3Byte, usize, *mut fmi3FMUState) -> fmi3Status,
}

macro_rules! api_of {
    ($m:ident) => {
        Api {
            instantiate: $m::fmi3InstantiateCoSimulation,
            enter: $m::fmi3EnterInitializationMode,
            exit: $m::fmi3ExitInitializationMode,
            terminate: $m::fmi3Terminate,
            do_step: $m::fmi3DoStep,
            get_f64: $m::fmi3GetFloat64,
            set_i32: $m::fmi3SetInt32,
            get_state: $m::fmi3GetFMUState,
            set_state: $m::fmi3SetFMUState,
            free_state: $m::fmi3FreeFMUState,
            state_size: $m::fmi3SerializedFMUStateSize,
            serialize: $m::fmi3SerializeFMUState,
            deserialize: $m::fmi3DeserializeFMUState,
        }
    };
}

/// One of the two FMUs through its FMI 3.0 functions: the table, the instantiation token (for
/// the fuzz resources; the network's hashes its arrays in, docs/design.md §6.11), the GUID
/// every serialised FMU state carries (the FMI 2.0 one, in both interfaces), the Float64
/// outputs by FMI 3.0 value reference (an array's once) with their number of values, and the
/// `fidelity` parameter.
#[derive(Clone)]
pub struct Fmu3 {
    pub api: Api,
    pub token: String,
    pub state_guid: String,
    pub outputs: Vec<u32>,
    pub output_values: usize,
    pub fidelity_vr: u32,
}

/// The Float64 outputs as FMI 3.0 addresses them: each scalar's value reference, each array's
/// once (its elements are the rows naming it), and the number of values they give.
fn real_outputs<M: Fmi2Model>(m: &M) -> (Vec<u32>, usize) {
    let mut vrs = Vec::new();
    let mut values = 0;
    for v in m
        .variables()
        .iter()
        .filter(|v| v.base_type == BaseType::Real && v.causality == Causality::Output)
    {
        values += 1;
        let vr = v.fmi3_array.unwrap_or(v.vr);
        if !vrs.contains(&vr) {
            vrs.push(vr);
        }
    }
    (vrs, values)
}

/// DgController (`which = 0`) or CascadedNetwork (1).
pub fn fmu(which: usize) -> Fmu3 {
    let m = models();
    if which == 0 {
        let (outputs, output_values) = real_outputs(&m.dg[0]);
        Fmu3 {
            api: api_of!(dg),
            token: m.dg_guid.clone(),
            state_guid: m.dg_guid.clone(),
            outputs,
            output_values,
            fidelity_vr: dg_controller::vr::FIDELITY,
        }
    } else {
        let (outputs, output_values) = real_outputs(&m.net[0]);
        let token = <cascaded_network::CascadedNetworkFmu as Fmi2Model>::expected_token_for(
            fmi_export::Kind::CoSimulation,
            Some(resources()),
        )
        .expect("the network's FMI 3.0 token from the fuzz resources")
        .into_owned();
        Fmu3 {
            api: api_of!(net),
            token,
            state_guid: m.net_guid.clone(),
            outputs,
            output_values,
            fidelity_vr: cascaded_network::vr::FIDELITY,
        }
    }
}

/// An FMI 3.0 instance of the fuzz resources, silent (no logMessage), never freed (one per
/// process and state, like the models of the FMI 2.0 target).
pub struct Inst {
    pub f: Fmu3,
    pub c: fmi3Instance,
}

// SAFETY: the instance is used from one thread at a time (libFuzzer's), through `&mut`.
unsafe impl Send for Inst {}

impl Inst {
    /// A fresh instance (Instantiated).
    pub fn new(f: &Fmu3) -> Inst {
        let name = c"fuzz";
        let token = CString::new(f.token.as_str()).expect("token without NUL");
        let dir = format!("{}/", resources().display());
        let dir = CString::new(dir).expect("path without NUL");
        // SAFETY: NUL-terminated strings that outlive the call; no required intermediate
        // variables; no environment and no callbacks (the FMU logs nowhere).
        let c = unsafe {
            (f.api.instantiate)(
                name.as_ptr(),
                token.as_ptr(),
                dir.as_ptr(),
                fmi3False,
                fmi3False,
                fmi3False,
                fmi3False,
                ptr::null(),
                0,
                ptr::null_mut(),
                None,
                None,
            )
        };
        assert!(
            !c.is_null(),
            "fmi3InstantiateCoSimulation of the fuzz resources failed"
        );
        Inst { f: f.clone(), c }
    }

    /// An instance initialised at `fidelity` (1 phasor, 2 EMT) and stepped `steps` times of
    /// `dt`, then terminated if asked.
    pub fn stepped(f: &Fmu3, fidelity: i32, steps: usize, dt: f64, terminate: bool) -> Inst {
        let i = Inst::new(f);
        // SAFETY: a live instance; arrays of one element; scalar arguments.
        unsafe {
            assert_eq!(
                (f.api.set_i32)(i.c, &f.fidelity_vr, 1, &fidelity, 1),
                fmi3OK
            );
            assert_eq!(
                (f.api.enter)(i.c, fmi3False, 0.0, 0.0, fmi3False, 0.0),
                fmi3OK
            );
            assert_eq!((f.api.exit)(i.c), fmi3OK);
        }
        for k in 0..steps {
            let s = i.step(k as f64 * dt, dt).0;
            assert!(s == fmi3OK || s == fmi3Warning, "a normal step failed: {s}");
        }
        if terminate {
            // SAFETY: a live instance.
            assert_eq!(unsafe { (f.api.terminate)(i.c) }, fmi3OK);
        }
        i
    }

    /// `fmi3DoStep` and its `terminateSimulation`, `lastSuccessfulTime`.
    pub fn step(&self, t: f64, h: f64) -> (fmi3Status, f64) {
        let (mut e, mut term, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
        // SAFETY: a live instance and four distinct out-pointers.
        let s = unsafe {
            (self.f.api.do_step)(
                self.c, t, h, fmi3True, &mut e, &mut term, &mut early, &mut last,
            )
        };
        assert!(
            e <= 1 && term <= 1 && early <= 1,
            "fmi3DoStep wrote a flag other than 0 or 1"
        );
        (s, last)
    }

    /// The FMU time (`time`, read with fmi3GetFloat64).
    pub fn time(&self) -> (fmi3Status, f64) {
        let vr = fmi3::TIME_VALUE_REFERENCE;
        let mut t = f64::NAN;
        // SAFETY: one value reference, one value.
        let s = unsafe { (self.f.api.get_f64)(self.c, &vr, 1, &mut t, 1) };
        (s, t)
    }

    /// Every Float64 output (the status and the values).
    pub fn outputs(&self) -> (fmi3Status, Vec<f64>) {
        let vrs = &self.f.outputs;
        let mut x = vec![0.0; self.f.output_values];
        // SAFETY: `vrs.len()` value references, room for the `output_values` they address.
        let s = unsafe {
            (self.f.api.get_f64)(self.c, vrs.as_ptr(), vrs.len(), x.as_mut_ptr(), x.len())
        };
        (s, x)
    }

    /// `fmi3GetFMUState` into a new state.
    pub fn get_state(&self) -> fmi3FMUState {
        let mut s = ptr::null_mut();
        // SAFETY: a valid out-pointer holding NULL.
        assert_eq!(unsafe { (self.f.api.get_state)(self.c, &mut s) }, fmi3OK);
        s
    }

    /// `fmi3SetFMUState`.
    pub fn set_state(&self, s: fmi3FMUState) -> fmi3Status {
        // SAFETY: `s` is a live state of this FMU.
        unsafe { (self.f.api.set_state)(self.c, s) }
    }

    /// `fmi3FreeFMUState`.
    pub fn free_state(&self, mut s: fmi3FMUState) {
        // SAFETY: `s` is a live state of this instance, freed once.
        assert_eq!(unsafe { (self.f.api.free_state)(self.c, &mut s) }, fmi3OK);
    }

    /// `fmi3SerializedFMUStateSize` + `fmi3SerializeFMUState` of a live state.
    pub fn serialize(&self, s: fmi3FMUState) -> Vec<u8> {
        let mut n = 0usize;
        // SAFETY: a live state, a valid out-pointer.
        assert_eq!(
            unsafe { (self.f.api.state_size)(self.c, s, &mut n) },
            fmi3OK
        );
        let mut buf = vec![0u8; n];
        // SAFETY: `buf` holds `n` bytes.
        assert_eq!(
            unsafe { (self.f.api.serialize)(self.c, s, buf.as_mut_ptr(), n) },
            fmi3OK
        );
        buf
    }

    /// `fmi3DeserializeFMUState`: the status and the new state (NULL unless OK).
    pub fn deserialize(&self, bytes: &[u8]) -> (fmi3Status, fmi3FMUState) {
        let mut s = ptr::null_mut();
        // The FMU must not read an empty slice's dangling pointer: pass a real one.
        let one = [0u8; 1];
        let p = if bytes.is_empty() {
            one.as_ptr()
        } else {
            bytes.as_ptr()
        };
        // SAFETY: `p` is readable for `bytes.len()` bytes; `s` a valid out-pointer.
        let st = unsafe { (self.f.api.deserialize)(self.c, p, bytes.len(), &mut s) };
        (st, s)
    }
}
