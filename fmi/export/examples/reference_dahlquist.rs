//! The C reference FMU's model (`fmi/importer/tests/c-fmu/dahlquist.c`, as trivial as the FMI
//! Reference FMUs' `Dahlquist`: `x' = -k·x + u`, one explicit Euler step per `fmi2DoStep`) on
//! this crate's layer, with the same variables and value references. `cascade-fmu bench` runs
//! both binaries through one C harness, so that the difference per call is the FMI layer's:
//! `cargo build --release -p fmi-export --example reference_dahlquist` gives
//! `target/release/examples/libreference_dahlquist.so`.

use std::borrow::Cow;

use fmi_export::state_io::{Reader, Writer};
use fmi_export::{
    BaseType as B, Causality as C, Fmi2Model, InstantiateArgs, Logger, StepOutcome,
    Variability as V, VariableInfo,
};

/// The value references of `dahlquist.c` (per base type).
const VR_X: u32 = 0;
const VR_K: u32 = 1;
const VR_X0: u32 = 2;
const VR_U: u32 = 3;
const VR_Y: u32 = 4;
const VR_STEPS: u32 = 0;
const VR_OFFSET: u32 = 1;
const VR_FROZEN: u32 = 0;
const VR_POSITIVE: u32 = 1;
const VR_LABEL: u32 = 0;

static VARIABLES: [VariableInfo; 10] = [
    VariableInfo::new("x", VR_X, B::Real, C::Output, V::Continuous),
    VariableInfo::new("k", VR_K, B::Real, C::Parameter, V::Fixed),
    VariableInfo::new("x0", VR_X0, B::Real, C::Parameter, V::Fixed),
    VariableInfo::new("u", VR_U, B::Real, C::Input, V::Continuous),
    VariableInfo::new("y", VR_Y, B::Real, C::Output, V::Continuous),
    VariableInfo::new("steps", VR_STEPS, B::Integer, C::Output, V::Discrete),
    VariableInfo::new("offset", VR_OFFSET, B::Integer, C::Input, V::Discrete),
    VariableInfo::new("frozen", VR_FROZEN, B::Boolean, C::Input, V::Discrete),
    VariableInfo::new("positive", VR_POSITIVE, B::Boolean, C::Output, V::Discrete),
    VariableInfo::new("label", VR_LABEL, B::String, C::Parameter, V::Fixed),
];

#[derive(Clone)]
struct ReferenceDahlquist {
    x: f64,
    k: f64,
    x0: f64,
    u: f64,
    steps: i32,
    offset: i32,
    frozen: bool,
    label: String,
}

impl Fmi2Model for ReferenceDahlquist {
    const MODEL_IDENTIFIER: &'static str = "reference_dahlquist";
    const GUID: &'static str = "{5b3e1c9a-7d2f-4e8b-9a61-0c4d2e7f8a10}";
    // `get_real` answers the Real rows and refuses anything else, changing nothing.
    const REFUSES_UNKNOWN_REALS: bool = true;

    fn instantiate(_: &InstantiateArgs<'_>, _: &Logger) -> Result<Self, String> {
        Ok(ReferenceDahlquist {
            x: 1.0,
            k: 1.0,
            x0: 1.0,
            u: 0.0,
            steps: 0,
            offset: 0,
            frozen: false,
            label: "dahlquist".into(),
        })
    }

    fn variables(&self) -> &[VariableInfo] {
        &VARIABLES
    }

    fn exit_initialization_mode(&mut self, _: &Logger) -> Result<(), String> {
        self.x = self.x0;
        Ok(())
    }

    fn get_real(&mut self, vr: u32, _: &Logger) -> Result<f64, String> {
        Ok(match vr {
            VR_X => self.x,
            VR_K => self.k,
            VR_X0 => self.x0,
            VR_U => self.u,
            VR_Y => self.x + self.u,
            _ => return Err("unknown value reference".into()),
        })
    }

    fn set_real(&mut self, vr: u32, value: f64, _: &Logger) -> Result<(), String> {
        match vr {
            VR_K => self.k = value,
            VR_X0 => self.x0 = value,
            VR_U => self.u = value,
            _ => return Err("variable cannot be set".into()),
        }
        Ok(())
    }

    fn get_integer(&mut self, vr: u32, _: &Logger) -> Result<i32, String> {
        match vr {
            VR_STEPS => Ok(self.steps + self.offset),
            VR_OFFSET => Ok(self.offset),
            _ => Err("unknown value reference".into()),
        }
    }

    fn set_integer(&mut self, vr: u32, value: i32, _: &Logger) -> Result<(), String> {
        match vr {
            VR_OFFSET => self.offset = value,
            _ => return Err("variable cannot be set".into()),
        }
        Ok(())
    }

    fn get_boolean(&mut self, vr: u32, _: &Logger) -> Result<bool, String> {
        match vr {
            VR_FROZEN => Ok(self.frozen),
            VR_POSITIVE => Ok(self.x > 0.0),
            _ => Err("unknown value reference".into()),
        }
    }

    fn set_boolean(&mut self, vr: u32, value: bool, _: &Logger) -> Result<(), String> {
        match vr {
            VR_FROZEN => self.frozen = value,
            _ => return Err("variable cannot be set".into()),
        }
        Ok(())
    }

    fn get_string(&mut self, vr: u32, _: &Logger) -> Result<Cow<'_, str>, String> {
        match vr {
            VR_LABEL => Ok(Cow::Borrowed(&self.label)),
            _ => Err("unknown value reference".into()),
        }
    }

    fn set_string(&mut self, vr: u32, value: &str, _: &Logger) -> Result<(), String> {
        match vr {
            VR_LABEL => self.label = value.to_string(),
            _ => return Err("variable cannot be set".into()),
        }
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64, _: &Logger) -> StepOutcome {
        if !self.frozen {
            self.x += h * (-self.k * self.x + self.u);
        }
        self.steps += 1;
        StepOutcome::Completed
    }

    fn serialize_state(&self, out: &mut Vec<u8>) {
        let mut w = Writer::new(out);
        w.f64(self.x);
        w.f64(self.k);
        w.f64(self.x0);
        w.f64(self.u);
        w.i32(self.steps);
        w.i32(self.offset);
        w.bool(self.frozen);
        w.str(&self.label);
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        let mut r = Reader::new(bytes);
        let (x, k, x0, u) = (r.f64()?, r.f64()?, r.f64()?, r.f64()?);
        let (steps, offset, frozen) = (r.i32()?, r.i32()?, r.bool()?);
        let label = r.str()?.to_string();
        r.finish()?;
        *self = ReferenceDahlquist {
            x,
            k,
            x0,
            u,
            steps,
            offset,
            frozen,
            label,
        };
        Ok(())
    }
}

fmi_export::export_fmi2!(ReferenceDahlquist);
