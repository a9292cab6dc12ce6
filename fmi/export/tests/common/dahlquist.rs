//! The toy FMU used by the tests and by `examples/dahlquist.rs`: Dahlquist's test equation with an
//! input, `dx/dt = -k·x + u`, solved exactly over each step for constant `u`.
//!
//! Variables (value references per base type):
//!
//! | type | vr | name | causality | variability | initial |
//! |---|---|---|---|---|---|
//! | Real | 0 | x | output | continuous | calculated (= x0 at init) |
//! | Real | 1 | k | parameter | fixed | exact (1.0) |
//! | Real | 2 | x0 | parameter | fixed | exact (1.0) |
//! | Real | 3 | u | input | continuous | (start 0.0) |
//! | Real | 4 | gain | parameter | tunable | exact (1.0) |
//! | Real | 5 | y | output | continuous | calculated (= gain·x) |
//! | Real | 6 | c | local | constant | exact (42.0) |
//! | Real | 7 | der_x | local | continuous | calculated |
//! | Integer | 0 | steps | output | discrete | calculated |
//! | Integer | 1 | fault | parameter | tunable | exact (0) |
//! | Boolean | 0 | enabled | parameter | tunable | exact (true) |
//! | Boolean | 1 | positive | output | discrete | calculated |
//! | String | 0 | label | parameter | fixed | exact ("dahlquist") |
//! | String | 1 | resourceDir | local | fixed | calculated |
//!
//! `fault` injects failures for the tests: 1 panic in do_step, 2 Discard at half step, 3 Error,
//! 4 Terminate at half step, 5 panic in get_real, 6 panic in Drop, 7 Warning, 8 Fatal,
//! 9 log a message containing '%' and NUL from do_step. The instance name
//! `panic-in-instantiate` makes the constructor panic.

#![allow(dead_code)]

use std::borrow::Cow;

use fmi_export::state_io::{Reader, Writer};
use fmi_export::{
    BaseType as B, Causality as C, Fmi2Model, InstantiateArgs, LogCategory, Logger, StepOutcome,
    Variability as V, VariableInfo,
};

pub const GUID: &str = "{3c1f6c52-9f25-4c8e-a1d5-6d2a8f0e4b17}";

pub const VR_X: u32 = 0;
pub const VR_K: u32 = 1;
pub const VR_X0: u32 = 2;
pub const VR_U: u32 = 3;
pub const VR_GAIN: u32 = 4;
pub const VR_Y: u32 = 5;
pub const VR_C: u32 = 6;
pub const VR_DER_X: u32 = 7;
pub const VR_STEPS: u32 = 0;
pub const VR_FAULT: u32 = 1;
pub const VR_ENABLED: u32 = 0;
pub const VR_POSITIVE: u32 = 1;
pub const VR_LABEL: u32 = 0;
pub const VR_RESOURCE_DIR: u32 = 1;

pub const FAULT_PANIC_STEP: i32 = 1;
pub const FAULT_DISCARD: i32 = 2;
pub const FAULT_ERROR: i32 = 3;
pub const FAULT_TERMINATE: i32 = 4;
pub const FAULT_PANIC_GET: i32 = 5;
pub const FAULT_PANIC_DROP: i32 = 6;
pub const FAULT_WARNING: i32 = 7;
pub const FAULT_FATAL: i32 = 8;
pub const FAULT_ODD_LOG: i32 = 9;

static VARIABLES: [VariableInfo; 14] = [
    VariableInfo::new("x", VR_X, B::Real, C::Output, V::Continuous),
    VariableInfo::new("k", VR_K, B::Real, C::Parameter, V::Fixed),
    VariableInfo::new("x0", VR_X0, B::Real, C::Parameter, V::Fixed),
    VariableInfo::new("u", VR_U, B::Real, C::Input, V::Continuous),
    VariableInfo::new("gain", VR_GAIN, B::Real, C::Parameter, V::Tunable),
    VariableInfo::new("y", VR_Y, B::Real, C::Output, V::Continuous),
    VariableInfo::new("c", VR_C, B::Real, C::Local, V::Constant),
    VariableInfo::new("der_x", VR_DER_X, B::Real, C::Local, V::Continuous),
    VariableInfo::new("steps", VR_STEPS, B::Integer, C::Output, V::Discrete),
    VariableInfo::new("fault", VR_FAULT, B::Integer, C::Parameter, V::Tunable),
    VariableInfo::new("enabled", VR_ENABLED, B::Boolean, C::Parameter, V::Tunable),
    VariableInfo::new("positive", VR_POSITIVE, B::Boolean, C::Output, V::Discrete),
    VariableInfo::new("label", VR_LABEL, B::String, C::Parameter, V::Fixed),
    VariableInfo::new(
        "resourceDir",
        VR_RESOURCE_DIR,
        B::String,
        C::Local,
        V::Fixed,
    ),
];

/// The test model: the layer checks its value references (the trait's default).
pub type Dahlquist = DahlquistOf<false>;

/// The same model declaring `REFUSES_UNKNOWN_REALS` (its `get_real` refuses an unknown value
/// reference before anything else, the injected panic included), for the fast `fmi2GetReal`
/// that leaves the check to the model.
#[allow(dead_code)]
pub type RefusingDahlquist = DahlquistOf<true>;

/// The model's state (`REFUSES`: [`Fmi2Model::REFUSES_UNKNOWN_REALS`]).
#[derive(Clone, Debug, PartialEq)]
pub struct DahlquistOf<const REFUSES: bool> {
    x: f64,
    k: f64,
    x0: f64,
    u: f64,
    gain: f64,
    steps: i32,
    fault: i32,
    enabled: bool,
    label: String,
    resource_dir: String,
}

impl<const REFUSES: bool> Drop for DahlquistOf<REFUSES> {
    fn drop(&mut self) {
        if self.fault == FAULT_PANIC_DROP && !std::thread::panicking() {
            panic!("injected panic in Drop of {}", self.label);
        }
    }
}

fn finite(name: &str, v: f64) -> Result<f64, String> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{name} must be finite, got {v}"))
    }
}

impl<const REFUSES: bool> Fmi2Model for DahlquistOf<REFUSES> {
    const MODEL_IDENTIFIER: &'static str = "dahlquist";
    const GUID: &'static str = GUID;
    const REFUSES_UNKNOWN_REALS: bool = REFUSES;
    const LOG_CATEGORIES: &'static [LogCategory] = &[LogCategory {
        name: "logDahlquist",
        description: "Per-step trace of the toy model",
    }];

    fn instantiate(args: &InstantiateArgs<'_>, log: &Logger) -> Result<Self, String> {
        if args.instance_name == "panic-in-instantiate" {
            panic!("injected panic in instantiate");
        }
        if let Some(dir) = args.resource_dir {
            if !dir.is_dir() {
                return Err(format!(
                    "resource directory {} does not exist",
                    dir.display()
                ));
            }
        }
        log.event(format_args!(
            "Dahlquist instance {} created",
            args.instance_name
        ));
        Ok(DahlquistOf {
            x: 0.0,
            k: 1.0,
            x0: 1.0,
            u: 0.0,
            gain: 1.0,
            steps: 0,
            fault: 0,
            enabled: true,
            label: "dahlquist".into(),
            resource_dir: args
                .resource_dir
                .map(|d| d.to_string_lossy().into_owned())
                .unwrap_or_default(),
        })
    }

    fn variables(&self) -> &[VariableInfo] {
        &VARIABLES
    }

    fn exit_initialization_mode(&mut self, _log: &Logger) -> Result<(), String> {
        if self.k < 0.0 {
            return Err(format!("k = {} must not be negative", self.k));
        }
        self.x = self.x0;
        Ok(())
    }

    fn get_real(&mut self, vr: u32, _log: &Logger) -> Result<f64, String> {
        let v = match vr {
            VR_X => self.x,
            VR_K => self.k,
            VR_X0 => self.x0,
            VR_U => self.u,
            VR_GAIN => self.gain,
            VR_Y => self.gain * self.x,
            VR_C => 42.0,
            VR_DER_X => -self.k * self.x + self.u,
            _ => return Err("no such variable".into()),
        };
        if self.fault == FAULT_PANIC_GET {
            panic!("injected panic in get_real({vr})");
        }
        Ok(v)
    }

    fn set_real(&mut self, vr: u32, value: f64, _log: &Logger) -> Result<(), String> {
        match vr {
            VR_K => self.k = finite("k", value)?,
            VR_X0 => self.x0 = finite("x0", value)?,
            VR_U => self.u = finite("u", value)?,
            VR_GAIN => self.gain = finite("gain", value)?,
            _ => return Err("not settable".into()),
        }
        Ok(())
    }

    fn get_integer(&mut self, vr: u32, _log: &Logger) -> Result<i32, String> {
        match vr {
            VR_STEPS => Ok(self.steps),
            VR_FAULT => Ok(self.fault),
            _ => Err("no such variable".into()),
        }
    }

    fn set_integer(&mut self, vr: u32, value: i32, _log: &Logger) -> Result<(), String> {
        match vr {
            VR_FAULT => {
                self.fault = value;
                Ok(())
            }
            _ => Err("not settable".into()),
        }
    }

    fn get_boolean(&mut self, vr: u32, _log: &Logger) -> Result<bool, String> {
        match vr {
            VR_ENABLED => Ok(self.enabled),
            VR_POSITIVE => Ok(self.x > 0.0),
            _ => Err("no such variable".into()),
        }
    }

    fn set_boolean(&mut self, vr: u32, value: bool, _log: &Logger) -> Result<(), String> {
        match vr {
            VR_ENABLED => {
                self.enabled = value;
                Ok(())
            }
            _ => Err("not settable".into()),
        }
    }

    fn get_string(&mut self, vr: u32, _log: &Logger) -> Result<Cow<'_, str>, String> {
        match vr {
            VR_LABEL => Ok(Cow::Borrowed(&self.label)),
            VR_RESOURCE_DIR => Ok(Cow::Borrowed(&self.resource_dir)),
            _ => Err("no such variable".into()),
        }
    }

    fn set_string(&mut self, vr: u32, value: &str, _log: &Logger) -> Result<(), String> {
        match vr {
            VR_LABEL => {
                self.label = value.to_string();
                Ok(())
            }
            _ => Err("not settable".into()),
        }
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Logger) -> StepOutcome {
        match self.fault {
            FAULT_PANIC_STEP => panic!("injected panic in do_step at t = {t}"),
            FAULT_DISCARD => {
                self.advance(h / 2.0);
                return StepOutcome::Discard {
                    reached: t + h / 2.0,
                    message: "injected discard at half step".into(),
                };
            }
            FAULT_TERMINATE => {
                self.advance(h / 2.0);
                return StepOutcome::Terminate {
                    reached: t + h / 2.0,
                    message: "injected terminate at half step".into(),
                };
            }
            FAULT_ERROR => return StepOutcome::Error("injected step error".into()),
            FAULT_FATAL => return StepOutcome::Fatal("injected fatal error".into()),
            FAULT_ODD_LOG => log.event(format_args!("odd 100% %s %n\0 {}", self.label)),
            _ => {}
        }
        self.advance(h);
        log.debug(
            "logDahlquist",
            format_args!(
                "{}: step {} to t = {} x = {}",
                self.label,
                self.steps,
                t + h,
                self.x
            ),
        );
        if self.fault == FAULT_WARNING {
            return StepOutcome::Warning(format!("injected warning for {}", self.label));
        }
        StepOutcome::Completed
    }

    fn serialize_state(&self, out: &mut Vec<u8>) {
        let mut w = Writer::new(out);
        w.u32(1); // payload version
        w.f64(self.x);
        w.f64(self.k);
        w.f64(self.x0);
        w.f64(self.u);
        w.f64(self.gain);
        w.i32(self.steps);
        w.i32(self.fault);
        w.bool(self.enabled);
        w.str(&self.label);
        w.str(&self.resource_dir);
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        let mut r = Reader::new(bytes);
        let version = r.u32()?;
        if version != 1 {
            return Err(format!("payload version {version} unknown"));
        }
        // Parse into locals first (a temporary `Dahlquist` would run the fault-armed Drop).
        let x = r.f64()?;
        let k = r.f64()?;
        let x0 = r.f64()?;
        let u = r.f64()?;
        let gain = r.f64()?;
        let steps = r.i32()?;
        let fault = r.i32()?;
        let enabled = r.bool()?;
        let label = r.str()?.to_string();
        let resource_dir = r.str()?.to_string();
        r.finish()?;
        self.x = x;
        self.k = k;
        self.x0 = x0;
        self.u = u;
        self.gain = gain;
        self.steps = steps;
        self.fault = fault;
        self.enabled = enabled;
        self.label = label;
        self.resource_dir = resource_dir;
        Ok(())
    }
}

impl<const REFUSES: bool> DahlquistOf<REFUSES> {
    fn advance(&mut self, h: f64) {
        if self.enabled {
            if self.k == 0.0 {
                self.x += self.u * h;
            } else {
                let xs = self.u / self.k;
                self.x = xs + (self.x - xs) * (-self.k * h).exp();
            }
        }
        self.steps += 1;
    }
}
