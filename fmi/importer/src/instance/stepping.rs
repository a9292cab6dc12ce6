//! `fmi2DoStep`, `fmi2CancelStep`, the `fmi2Get*Status` inquiries and the derivative calls.

use std::ffi::CStr;
use std::ptr;

use fmi2::abi::fmi2_boolean as fmi_bool;
use fmi2::{Status, StatusKind};

use super::Instance;
use crate::error::FmiError;
use crate::ffi::{Boolean, FmiString, RawStatus, FMI2_FALSE};

impl Instance {
    /// `fmi2DoStep(currentCommunicationPoint, communicationStepSize,
    /// noSetFMUStatePriorToCurrentPoint)`.
    pub fn do_step(
        &self,
        current_communication_point: f64,
        communication_step_size: f64,
        no_set_fmu_state_prior_to_current_point: bool,
    ) -> Result<Status, FmiError> {
        self.call("fmi2DoStep", |api, c| {
            // SAFETY: scalar arguments only; `c` is this live instance.
            unsafe {
                (api.fmi2DoStep)(
                    c,
                    current_communication_point,
                    communication_step_size,
                    fmi_bool(no_set_fmu_state_prior_to_current_point),
                )
            }
        })
    }

    /// `fmi2CancelStep`.
    pub fn cancel_step(&self) -> Result<Status, FmiError> {
        self.call("fmi2CancelStep", |api, c| {
            // SAFETY: `c` is this live instance.
            unsafe { (api.fmi2CancelStep)(c) }
        })
    }

    /// `fmi2GetStatus(kind)`: the status value the FMU reports.
    pub fn get_status(&self, kind: StatusKind) -> Result<Status, FmiError> {
        let mut value: RawStatus = 0;
        let mark = self.env.total();
        self.call("fmi2GetStatus", |api, c| {
            // SAFETY: `value` is a valid out-pointer for the duration of the call.
            unsafe { (api.fmi2GetStatus)(c, kind.as_raw(), &mut value) }
        })?;
        Status::from_raw(value).ok_or_else(|| {
            self.error(
                "fmi2GetStatus",
                Status::Error,
                Some(format!("reported the invalid fmi2Status value {value}")),
                mark,
            )
        })
    }

    /// `fmi2GetRealStatus(kind)` (e.g. `LastSuccessfulTime`).
    pub fn get_real_status(&self, kind: StatusKind) -> Result<f64, FmiError> {
        let mut value = 0.0;
        self.call("fmi2GetRealStatus", |api, c| {
            // SAFETY: `value` is a valid out-pointer for the duration of the call.
            unsafe { (api.fmi2GetRealStatus)(c, kind.as_raw(), &mut value) }
        })?;
        Ok(value)
    }

    /// `fmi2GetIntegerStatus(kind)`.
    pub fn get_integer_status(&self, kind: StatusKind) -> Result<i32, FmiError> {
        let mut value = 0;
        self.call("fmi2GetIntegerStatus", |api, c| {
            // SAFETY: `value` is a valid out-pointer for the duration of the call.
            unsafe { (api.fmi2GetIntegerStatus)(c, kind.as_raw(), &mut value) }
        })?;
        Ok(value)
    }

    /// `fmi2GetBooleanStatus(kind)` (e.g. `Terminated`).
    pub fn get_boolean_status(&self, kind: StatusKind) -> Result<bool, FmiError> {
        let mut value: Boolean = FMI2_FALSE;
        self.call("fmi2GetBooleanStatus", |api, c| {
            // SAFETY: `value` is a valid out-pointer for the duration of the call.
            unsafe { (api.fmi2GetBooleanStatus)(c, kind.as_raw(), &mut value) }
        })?;
        Ok(value != FMI2_FALSE)
    }

    /// `fmi2GetStringStatus(kind)` (e.g. `PendingStatus`), copied out at once.
    pub fn get_string_status(&self, kind: StatusKind) -> Result<String, FmiError> {
        let mut value: FmiString = ptr::null();
        let mark = self.env.total();
        self.call("fmi2GetStringStatus", |api, c| {
            // SAFETY: `value` is a valid out-pointer for the duration of the call.
            unsafe { (api.fmi2GetStringStatus)(c, kind.as_raw(), &mut value) }
        })?;
        if value.is_null() {
            return Err(self.error(
                "fmi2GetStringStatus",
                Status::Error,
                Some("returned a NULL string".into()),
                mark,
            ));
        }
        // SAFETY: a C string valid until the FMU's next call, copied now.
        Ok(unsafe { CStr::from_ptr(value) }
            .to_string_lossy()
            .into_owned())
    }

    /// `fmi2GetDirectionalDerivative(vUnknown_ref, vKnown_ref, dvKnown)` → `dvUnknown`.
    pub fn get_directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
    ) -> Result<Vec<f64>, FmiError> {
        self.check_len("fmi2GetDirectionalDerivative", knowns.len(), dv_known.len())?;
        let mut out = vec![0.0; unknowns.len()];
        self.call("fmi2GetDirectionalDerivative", |api, c| {
            // SAFETY: every array has the length passed with it and outlives the call.
            unsafe {
                (api.fmi2GetDirectionalDerivative)(
                    c,
                    unknowns.as_ptr(),
                    unknowns.len(),
                    knowns.as_ptr(),
                    knowns.len(),
                    dv_known.as_ptr(),
                    out.as_mut_ptr(),
                )
            }
        })?;
        Ok(out)
    }

    /// `fmi2SetRealInputDerivatives(vr, order, value)`.
    pub fn set_real_input_derivatives(
        &self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<Status, FmiError> {
        self.check_len("fmi2SetRealInputDerivatives", vrs.len(), orders.len())?;
        self.check_len("fmi2SetRealInputDerivatives", vrs.len(), values.len())?;
        self.call("fmi2SetRealInputDerivatives", |api, c| {
            // SAFETY: all arrays have `vrs.len()` elements and outlive the call.
            unsafe {
                (api.fmi2SetRealInputDerivatives)(
                    c,
                    vrs.as_ptr(),
                    vrs.len(),
                    orders.as_ptr(),
                    values.as_ptr(),
                )
            }
        })
    }

    /// `fmi2GetRealOutputDerivatives(vr, order)` → values.
    pub fn get_real_output_derivatives(
        &self,
        vrs: &[u32],
        orders: &[i32],
    ) -> Result<Vec<f64>, FmiError> {
        self.check_len("fmi2GetRealOutputDerivatives", vrs.len(), orders.len())?;
        let mut out = vec![0.0; vrs.len()];
        self.call("fmi2GetRealOutputDerivatives", |api, c| {
            // SAFETY: all arrays have `vrs.len()` elements and outlive the call.
            unsafe {
                (api.fmi2GetRealOutputDerivatives)(
                    c,
                    vrs.as_ptr(),
                    vrs.len(),
                    orders.as_ptr(),
                    out.as_mut_ptr(),
                )
            }
        })?;
        Ok(out)
    }
}
