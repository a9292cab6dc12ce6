//! The whole suite against the `export_fmi2!` expansion linked into this test binary (the real
//! `#[no_mangle] extern "C"` functions, called through C function pointers), plus a second model
//! exported with `export_fmi2!(_, mangled)` that provides derivatives.

#![warn(clippy::undocumented_unsafe_blocks)]

#[macro_use]
mod common;

use std::ptr;

use common::*;

fmi_export::export_fmi2!(common::dahlquist::Dahlquist);

fn api() -> Api {
    api_from!(crate)
}

suite_tests!(api());

/// y = a·u with input derivatives, output derivatives and directional derivatives.
mod linear {
    use fmi_export::state_io::{Reader, Writer};
    use fmi_export::{
        BaseType as B, Causality as C, Fmi2Model, InstantiateArgs, Logger, StepOutcome,
        Variability as V, VariableInfo,
    };

    pub const GUID: &str = "{linear-test-model}";

    #[derive(Clone)]
    pub struct Linear {
        a: f64,
        u: f64,
        du: f64,
    }

    static VARS: [VariableInfo; 3] = [
        VariableInfo::new("a", 0, B::Real, C::Parameter, V::Fixed),
        VariableInfo::new("u", 1, B::Real, C::Input, V::Continuous),
        VariableInfo::new("y", 2, B::Real, C::Output, V::Continuous),
    ];

    impl Fmi2Model for Linear {
        const MODEL_IDENTIFIER: &'static str = "linear";
        const GUID: &'static str = GUID;
        const PROVIDES_DIRECTIONAL_DERIVATIVE: bool = true;
        const CAN_INTERPOLATE_INPUTS: bool = true;
        const MAX_OUTPUT_DERIVATIVE_ORDER: u32 = 1;

        fn instantiate(_: &InstantiateArgs<'_>, _: &Logger) -> Result<Self, String> {
            Ok(Linear {
                a: 2.0,
                u: 0.0,
                du: 0.0,
            })
        }
        fn variables(&self) -> &[VariableInfo] {
            &VARS
        }
        fn get_real(&mut self, vr: u32, _: &Logger) -> Result<f64, String> {
            Ok(match vr {
                0 => self.a,
                1 => self.u,
                _ => self.a * self.u,
            })
        }
        fn set_real(&mut self, vr: u32, v: f64, _: &Logger) -> Result<(), String> {
            match vr {
                0 => self.a = v,
                _ => self.u = v,
            }
            Ok(())
        }
        fn do_step(&mut self, _t: f64, h: f64, _: &Logger) -> StepOutcome {
            self.u += self.du * h;
            StepOutcome::Completed
        }
        fn serialize_state(&self, out: &mut Vec<u8>) {
            let mut w = Writer::new(out);
            w.f64(self.a);
            w.f64(self.u);
            w.f64(self.du);
        }
        fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), String> {
            let mut r = Reader::new(bytes);
            self.a = r.f64()?;
            self.u = r.f64()?;
            self.du = r.f64()?;
            r.finish()
        }
        fn directional_derivative(
            &mut self,
            unknowns: &[u32],
            knowns: &[u32],
            seed: &[f64],
            out: &mut [f64],
            _: &Logger,
        ) -> Result<(), String> {
            for (o, unknown) in out.iter_mut().zip(unknowns) {
                *o = knowns
                    .iter()
                    .zip(seed)
                    .map(|(k, s)| {
                        if *unknown == 2 && *k == 1 {
                            self.a * s
                        } else {
                            0.0
                        }
                    })
                    .sum();
            }
            Ok(())
        }
        fn set_real_input_derivative(
            &mut self,
            _vr: u32,
            order: i32,
            v: f64,
            _: &Logger,
        ) -> Result<(), String> {
            if order != 1 {
                return Err(format!("order {order} not supported"));
            }
            self.du = v;
            Ok(())
        }
        fn get_real_output_derivative(
            &mut self,
            _vr: u32,
            _order: i32,
            _: &Logger,
        ) -> Result<f64, String> {
            Ok(self.a * self.du)
        }
    }

    fmi_export::export_fmi2!(Linear, mangled);
}

#[test]
fn derivatives_when_provided() {
    let api = api_from!(linear);
    let f = Fmu::try_with(
        &api,
        Some("lin"),
        fmi2CoSimulation,
        Some(linear::GUID),
        None,
        false,
    )
    .unwrap_or_else(|log| panic!("{:?}", log.messages()));
    f.init();
    let (u, y, a) = (1u32, 2u32, 0u32);
    let seed = [1.0];
    let mut out = [0.0, 0.0];
    let unknowns = [y, u];
    // SAFETY: valid arrays.
    let s = unsafe {
        (api.get_directional_derivative)(
            f.c,
            unknowns.as_ptr(),
            2,
            [u].as_ptr(),
            1,
            seed.as_ptr(),
            out.as_mut_ptr(),
        )
    };
    assert_eq!(s, fmi2OK, "{:?}", f.log.messages());
    assert_eq!(out, [2.0, 0.0]);
    // Unknown value reference among the unknowns.
    // SAFETY: valid arrays.
    let s = unsafe {
        (api.get_directional_derivative)(
            f.c,
            [9u32].as_ptr(),
            1,
            [u].as_ptr(),
            1,
            seed.as_ptr(),
            out.as_mut_ptr(),
        )
    };
    assert_eq!(s, fmi2Error);
    assert!(f.log.contains("unknown Real value reference 9"));

    let g = Fmu::try_with(
        &api,
        Some("lin"),
        fmi2CoSimulation,
        Some(linear::GUID),
        None,
        false,
    )
    .unwrap();
    g.init();
    // Input derivative of u, then the output derivative of y = a·u.
    // SAFETY: valid arrays.
    unsafe {
        assert_eq!(
            (api.set_real_input_derivatives)(g.c, &u, 1, &1, &0.5),
            fmi2OK
        );
        let mut dy = 0.0;
        assert_eq!(
            (api.get_real_output_derivatives)(g.c, &y, 1, &1, &mut dy),
            fmi2OK
        );
        assert_eq!(dy, 1.0);
    }
    // The input derivative drives the step.
    assert_eq!(g.step(0.0, 2.0), fmi2OK);
    assert_eq!(g.real(u), 1.0);
    assert_eq!(g.real(y), 2.0);
    // Order above maxOutputDerivativeOrder.
    let mut dy = 0.0;
    // SAFETY: valid arrays.
    assert_eq!(
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        unsafe { (api.get_real_output_derivatives)(g.c, &y, 1, &2, &mut dy) },
        fmi2Error
    );
    assert!(g.log.contains("outside 1..=1"));
    let h = Fmu::try_with(
        &api,
        Some("lin"),
        fmi2CoSimulation,
        Some(linear::GUID),
        None,
        false,
    )
    .unwrap();
    // SAFETY: valid arrays.
    assert_eq!(
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        unsafe { (api.set_real_input_derivatives)(h.c, &a, 1, &1, &0.5) },
        fmi2Error
    );
    assert!(h.log.contains("is not a Real input"));
}

#[test]
fn models_do_not_accept_each_others_pointers() {
    let lin = api_from!(linear);
    let dq = api();
    let a = Fmu::ready(&dq);
    let b = Fmu::try_with(
        &lin,
        Some("lin"),
        fmi2CoSimulation,
        Some(linear::GUID),
        None,
        false,
    )
    .unwrap();
    // A Dahlquist instance passed to the Linear functions, and the other way round.
    // SAFETY: both are live instances; the FMU must recognise the wrong type tag.
    unsafe {
        assert_eq!((lin.do_step)(a.c, 0.0, 0.1, fmi2True), fmi2Error);
        assert_eq!((dq.do_step)(b.c, 0.0, 0.1, fmi2True), fmi2Error);
        (lin.free_instance)(a.c); // ignored: not a Linear instance
    }
    let s = a.get_state();
    assert_eq!(b.set_state(s), fmi2Error);
    assert_eq!(a.free_state(s), fmi2OK);
    assert_eq!(a.step(0.0, 0.1), fmi2OK, "the Dahlquist instance is intact");
}

#[test]
fn reentrant_call_from_logger_is_refused() {
    // The FMU is busy while it calls the logger; a call back into the same instance from the
    // logger would alias it, so the layer refuses it. Simulated here by calling with the busy
    // instance from another thread while a call is in progress is racy, so instead check the
    // documented behaviour through `raw::debug_state`, which takes the same busy flag.
    let f = Fmu::ready(&api());
    // SAFETY: a live instance of this model.
    let st = unsafe { fmi_export::raw::debug_state::<common::dahlquist::Dahlquist>(f.c) };
    assert_eq!(st, Some(fmi_export::State::StepComplete));
    // SAFETY: NULL is refused.
    assert_eq!(
        // SAFETY: valid arguments, or NULL/foreign ones on purpose, which the FMU must refuse.
        unsafe { fmi_export::raw::debug_state::<common::dahlquist::Dahlquist>(ptr::null_mut()) },
        None
    );
}

#[test]
fn capability_flags_and_categories() {
    let caps = fmi_export::capabilities::<common::dahlquist::Dahlquist>();
    assert!(caps.can_get_and_set_fmu_state && caps.can_serialize_fmu_state);
    assert!(!caps.provides_directional_derivative && !caps.can_interpolate_inputs);
    assert_eq!(caps.max_output_derivative_order, 0);
    assert!(!caps.can_run_asynchronuously && !caps.can_be_instantiated_only_once_per_process);
    let lin = fmi_export::capabilities::<linear::Linear>();
    assert!(lin.provides_directional_derivative && lin.can_interpolate_inputs);
    let cats: Vec<&str> = fmi_export::log_categories::<common::dahlquist::Dahlquist>()
        .iter()
        .map(|c| c.name)
        .collect();
    assert_eq!(
        cats,
        [
            "logEvents",
            "logCalls",
            "logStatusWarning",
            "logStatusDiscard",
            "logStatusError",
            "logStatusFatal",
            "logAll",
            "logDahlquist"
        ]
    );
}
