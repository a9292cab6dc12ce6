//! `fmi2DoStep` / `fmi3DoStep`, `fmi2CancelStep`, the `fmi2Get*Status` inquiries and the
//! derivative calls.

use std::ffi::CStr;
use std::ptr;

use fmi2::abi::fmi2_boolean as fmi_bool;
use fmi2::{Status, StatusKind};
use fmi3::abi::fmi3_boolean;

use super::Instance;
use crate::error::FmiError;
use crate::ffi::{Boolean, FmiString, RawStatus, FMI2_FALSE};
use crate::ffi3::FMI3_FALSE;

/// The out-arguments of one `fmi3DoStep`, as the FMU wrote them (FMI 2.0 has none: its
/// terminate request and last successful time are status inquiries).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// `eventHandlingNeeded` (the importer instantiates with `eventModeUsed = false`, so an FMU
    /// has no reason to set it).
    pub event_handling_needed: bool,
    /// `terminateSimulation`: the FMU asks to end the simulation.
    pub terminate_simulation: bool,
    /// `earlyReturn` (the importer does not allow it: `earlyReturnAllowed = false`).
    pub early_return: bool,
    /// `lastSuccessfulTime`: where the FMU's time is after the call.
    pub last_successful_time: f64,
}

impl Instance {
    /// `fmi2DoStep(currentCommunicationPoint, communicationStepSize,
    /// noSetFMUStatePriorToCurrentPoint)`, or `fmi3DoStep` with the same three arguments and
    /// its four out-arguments, kept for [`Instance::last_step_outcome`] whatever the status.
    /// An FMI 3.0 step that succeeds with `earlyReturn = true` is an `Err` (status Error): the
    /// importer passes `earlyReturnAllowed = false`, so the FMU broke the contract and its time
    /// is not `t + h`.
    pub fn do_step(
        &self,
        current_communication_point: f64,
        communication_step_size: f64,
        no_set_fmu_state_prior_to_current_point: bool,
    ) -> Result<Status, FmiError> {
        self.do_step_boxed(
            current_communication_point,
            communication_step_size,
            no_set_fmu_state_prior_to_current_point,
        )
        .map_err(|e| *e)
    }

    /// [`Instance::do_step`] with the error boxed, the FMI 2.0 call inline (the master's hot
    /// path).
    #[inline(always)]
    pub(crate) fn do_step_boxed(
        &self,
        current_communication_point: f64,
        communication_step_size: f64,
        no_set_fmu_state_prior_to_current_point: bool,
    ) -> Result<Status, Box<FmiError>> {
        let r = self.try_call2("fmi2DoStep", |api, c| {
            // SAFETY: scalar arguments only; `c` is this live instance.
            unsafe {
                (api.fmi2DoStep)(
                    c,
                    current_communication_point,
                    communication_step_size,
                    fmi_bool(no_set_fmu_state_prior_to_current_point),
                )
            }
        });
        if let Some(r) = r {
            return r;
        }
        self.do_step_general(
            current_communication_point,
            communication_step_size,
            no_set_fmu_state_prior_to_current_point,
        )
        .map_err(Box::new)
    }

    /// [`Instance::do_step`] other than an FMI 2.0 call that may be made (FMI 3.0, a refusal):
    /// out of line.
    #[inline(never)]
    fn do_step_general(
        &self,
        current_communication_point: f64,
        communication_step_size: f64,
        no_set_fmu_state_prior_to_current_point: bool,
    ) -> Result<Status, FmiError> {
        if let Some(api) = self.api3() {
            let (mut event, mut terminate, mut early) = (FMI3_FALSE, FMI3_FALSE, FMI3_FALSE);
            let mut last = f64::NAN;
            let mark = self.env.total();
            let r = self.call3("fmi3DoStep", api, |api, c| {
                // SAFETY: scalar arguments and four out-pointers to distinct live locals.
                unsafe {
                    (api.fmi3DoStep)(
                        c,
                        current_communication_point,
                        communication_step_size,
                        fmi3_boolean(no_set_fmu_state_prior_to_current_point),
                        &mut event,
                        &mut terminate,
                        &mut early,
                        &mut last,
                    )
                }
            });
            let outcome = StepOutcome {
                event_handling_needed: event != FMI3_FALSE,
                terminate_simulation: terminate != FMI3_FALSE,
                early_return: early != FMI3_FALSE,
                last_successful_time: last,
            };
            self.last_step.set(Some(outcome));
            if r.is_ok() && outcome.early_return {
                return Err(self.error(
                    "fmi3DoStep",
                    Status::Error,
                    Some(format!(
                        "returned early at lastSuccessfulTime = {last}, although the importer instantiated with earlyReturnAllowed = false"
                    )),
                    mark,
                ));
            }
            return r;
        }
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

    /// The out-arguments of the last `fmi3DoStep` (also of one that failed); `None` for an
    /// FMI 2.0 instance and before the first step (and after [`Instance::reset`]).
    pub fn last_step_outcome(&self) -> Option<StepOutcome> {
        self.last_step.get()
    }

    /// `fmi2CancelStep` (FMI 2.0 only).
    pub fn cancel_step(&self) -> Result<Status, FmiError> {
        self.call("fmi2CancelStep", |api, c| {
            // SAFETY: `c` is this live instance.
            unsafe { (api.fmi2CancelStep)(c) }
        })
    }

    /// `fmi2GetStatus(kind)`: the status value the FMU reports (FMI 2.0 only).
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

    /// `fmi2GetRealStatus(kind)` (e.g. `LastSuccessfulTime`; FMI 2.0 only, FMI 3.0 returns it
    /// from the step: [`StepOutcome::last_successful_time`]).
    pub fn get_real_status(&self, kind: StatusKind) -> Result<f64, FmiError> {
        let mut value = 0.0;
        self.call("fmi2GetRealStatus", |api, c| {
            // SAFETY: `value` is a valid out-pointer for the duration of the call.
            unsafe { (api.fmi2GetRealStatus)(c, kind.as_raw(), &mut value) }
        })?;
        Ok(value)
    }

    /// `fmi2GetIntegerStatus(kind)` (FMI 2.0 only).
    pub fn get_integer_status(&self, kind: StatusKind) -> Result<i32, FmiError> {
        let mut value = 0;
        self.call("fmi2GetIntegerStatus", |api, c| {
            // SAFETY: `value` is a valid out-pointer for the duration of the call.
            unsafe { (api.fmi2GetIntegerStatus)(c, kind.as_raw(), &mut value) }
        })?;
        Ok(value)
    }

    /// `fmi2GetBooleanStatus(kind)` (e.g. `Terminated`; FMI 2.0 only, FMI 3.0 returns it
    /// from the step: [`StepOutcome::terminate_simulation`]).
    pub fn get_boolean_status(&self, kind: StatusKind) -> Result<bool, FmiError> {
        let mut value: Boolean = FMI2_FALSE;
        self.call("fmi2GetBooleanStatus", |api, c| {
            // SAFETY: `value` is a valid out-pointer for the duration of the call.
            unsafe { (api.fmi2GetBooleanStatus)(c, kind.as_raw(), &mut value) }
        })?;
        Ok(value != FMI2_FALSE)
    }

    /// `fmi2GetStringStatus(kind)` (e.g. `PendingStatus`), copied out at once (FMI 2.0 only).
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

    /// `fmi2GetDirectionalDerivative(vUnknown_ref, vKnown_ref, dvKnown)` → `dvUnknown`, or
    /// `fmi3GetDirectionalDerivative(unknowns, knowns, seed)` → `sensitivity` (scalars:
    /// `nSeed = nKnowns`, `nSensitivity = nUnknowns`).
    pub fn get_directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
    ) -> Result<Vec<f64>, FmiError> {
        let mut out = vec![0.0; unknowns.len()];
        if let Some(api) = self.api3() {
            self.check_len("fmi3GetDirectionalDerivative", knowns.len(), dv_known.len())?;
            // FMI 3.0 seeds and sensitivities are per element: whole arrays of the view's
            // elements, the seed 0 on the elements not named.
            let (u, k) = (self.gathered(unknowns), self.gathered(knowns));
            let mut seed = vec![0.0; k.total];
            for (x, p) in dv_known.iter().zip(&k.pos) {
                seed[*p] += *x;
            }
            let mut sens = vec![0.0; u.total];
            self.call3("fmi3GetDirectionalDerivative", api, |api, c| {
                // SAFETY: every array has the length passed with it and outlives the call.
                unsafe {
                    (api.fmi3GetDirectionalDerivative)(
                        c,
                        u.call.as_ptr(),
                        u.call.len(),
                        k.call.as_ptr(),
                        k.call.len(),
                        seed.as_ptr(),
                        seed.len(),
                        sens.as_mut_ptr(),
                        sens.len(),
                    )
                }
            })?;
            for (o, p) in out.iter_mut().zip(&u.pos) {
                *o = sens[*p];
            }
            return Ok(out);
        }
        self.check_len("fmi2GetDirectionalDerivative", knowns.len(), dv_known.len())?;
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

    /// `fmi2SetRealInputDerivatives(vr, order, value)` (FMI 2.0 only).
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

    /// `fmi2GetRealOutputDerivatives(vr, order)` / `fmi3GetOutputDerivatives` → values.
    pub fn get_real_output_derivatives(
        &self,
        vrs: &[u32],
        orders: &[i32],
    ) -> Result<Vec<f64>, FmiError> {
        let mut out = vec![0.0; vrs.len()];
        if let Some(api) = self.api3() {
            self.check_len("fmi3GetOutputDerivatives", vrs.len(), orders.len())?;
            self.call3("fmi3GetOutputDerivatives", api, |api, c| {
                // SAFETY: all arrays have `vrs.len()` elements and outlive the call.
                unsafe {
                    (api.fmi3GetOutputDerivatives)(
                        c,
                        vrs.as_ptr(),
                        vrs.len(),
                        orders.as_ptr(),
                        out.as_mut_ptr(),
                        out.len(),
                    )
                }
            })?;
            return Ok(out);
        }
        self.check_len("fmi2GetRealOutputDerivatives", vrs.len(), orders.len())?;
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
