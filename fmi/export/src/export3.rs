//! [`export_fmi3!`](crate::export_fmi3): the 75 `extern "C"` functions of `fmi3FunctionTypes.h`,
//! each forwarding to [`crate::raw::fmi3`].

/// Exports a model as an FMI 3.0 FMU (Co-Simulation, and Model Exchange if the model offers it): expands into every function of
/// `fmi3FunctionTypes.h` (`fmi3GetVersion` … `fmi3ActivateModelPartition`), each forwarding to
/// [`raw::fmi3`](crate::raw::fmi3). Functions of features the FMU lacks (Event Mode, clocks,
/// configuration, Model Exchange, Scheduled Execution) are exported too and refuse with the
/// reason, so that an importer that binds every symbol finds them.
///
/// * `export_fmi3!(MyModel);` — with `#[no_mangle]`, for the model's `cdylib` (beside
///   `export_fmi2!`: the names do not clash, so one binary serves both interfaces).
/// * `export_fmi3!(MyModel, mangled);` — without `#[no_mangle]`, e.g. in a test module.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        $crate::__export_fmi3_functions!([#[no_mangle]] $model);
    };
    ($model:ty, mangled) => {
        $crate::__export_fmi3_functions!([] $model);
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __export_fmi3_functions {
    ([$($attr:tt)*] $model:ty) => {
        /// `fmi3GetVersion`.
        $($attr)*
        #[allow(non_snake_case)]
        pub extern "C" fn fmi3GetVersion() -> *const ::std::ffi::c_char {
            $crate::raw::fmi3::get_version()
        }

        /// `fmi3SetDebugLogging`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetDebugLogging(
            instance: $crate::abi3::fmi3Instance,
            loggingOn: $crate::abi3::fmi3Boolean,
            nCategories: usize,
            categories: *const $crate::abi3::fmi3String
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::set_debug_logging::<$model>(instance, loggingOn, nCategories, categories) }
        }

        /// `fmi3InstantiateModelExchange`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3InstantiateModelExchange(
            instanceName: $crate::abi3::fmi3String,
            instantiationToken: $crate::abi3::fmi3String,
            resourcePath: $crate::abi3::fmi3String,
            visible: $crate::abi3::fmi3Boolean,
            loggingOn: $crate::abi3::fmi3Boolean,
            instanceEnvironment: $crate::abi3::fmi3InstanceEnvironment,
            logMessage: Option<$crate::abi3::fmi3LogMessageCallback>
        ) -> $crate::abi3::fmi3Instance {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::instantiate_model_exchange::<$model>(instanceName, instantiationToken, resourcePath, visible, loggingOn, instanceEnvironment, logMessage) }
        }

        /// `fmi3InstantiateCoSimulation`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
            instanceName: $crate::abi3::fmi3String,
            instantiationToken: $crate::abi3::fmi3String,
            resourcePath: $crate::abi3::fmi3String,
            visible: $crate::abi3::fmi3Boolean,
            loggingOn: $crate::abi3::fmi3Boolean,
            eventModeUsed: $crate::abi3::fmi3Boolean,
            earlyReturnAllowed: $crate::abi3::fmi3Boolean,
            requiredIntermediateVariables: *const $crate::abi3::fmi3ValueReference,
            nRequiredIntermediateVariables: usize,
            instanceEnvironment: $crate::abi3::fmi3InstanceEnvironment,
            logMessage: Option<$crate::abi3::fmi3LogMessageCallback>,
            intermediateUpdate: Option<$crate::abi3::fmi3IntermediateUpdateCallback>
        ) -> $crate::abi3::fmi3Instance {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::instantiate_co_simulation::<$model>(instanceName, instantiationToken, resourcePath, visible, loggingOn, eventModeUsed, earlyReturnAllowed, requiredIntermediateVariables, nRequiredIntermediateVariables, instanceEnvironment, logMessage, intermediateUpdate) }
        }

        /// `fmi3InstantiateScheduledExecution`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
            instanceName: $crate::abi3::fmi3String,
            instantiationToken: $crate::abi3::fmi3String,
            resourcePath: $crate::abi3::fmi3String,
            visible: $crate::abi3::fmi3Boolean,
            loggingOn: $crate::abi3::fmi3Boolean,
            instanceEnvironment: $crate::abi3::fmi3InstanceEnvironment,
            logMessage: Option<$crate::abi3::fmi3LogMessageCallback>,
            clockUpdate: Option<$crate::abi3::fmi3ClockUpdateCallback>,
            lockPreemption: Option<$crate::abi3::fmi3LockPreemptionCallback>,
            unlockPreemption: Option<$crate::abi3::fmi3UnlockPreemptionCallback>
        ) -> $crate::abi3::fmi3Instance {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (instantiationToken, resourcePath, visible, loggingOn, clockUpdate, lockPreemption, unlockPreemption); $crate::raw::fmi3::instantiate_other::<$model>("ScheduledExecution", instanceName, instanceEnvironment, logMessage) } }
        }

        /// `fmi3FreeInstance`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3FreeInstance(
            instance: $crate::abi3::fmi3Instance
        ) {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::free_instance::<$model>(instance) }
        }

        /// `fmi3EnterInitializationMode`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3EnterInitializationMode(
            instance: $crate::abi3::fmi3Instance,
            toleranceDefined: $crate::abi3::fmi3Boolean,
            tolerance: f64,
            startTime: f64,
            stopTimeDefined: $crate::abi3::fmi3Boolean,
            stopTime: f64
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::enter_initialization_mode::<$model>(instance, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime) }
        }

        /// `fmi3ExitInitializationMode`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3ExitInitializationMode(
            instance: $crate::abi3::fmi3Instance
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::exit_initialization_mode::<$model>(instance) }
        }

        /// `fmi3EnterEventMode`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3EnterEventMode(
            instance: $crate::abi3::fmi3Instance
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::enter_event_mode::<$model>(instance) }
        }

        /// `fmi3Terminate`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3Terminate(
            instance: $crate::abi3::fmi3Instance
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::terminate::<$model>(instance) }
        }

        /// `fmi3Reset`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3Reset(
            instance: $crate::abi3::fmi3Instance
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::reset::<$model>(instance) }
        }

        /// `fmi3GetFloat32`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetFloat32(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *mut f32,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (values, nValues); $crate::raw::fmi3::no_variables_of_type::<$model>(instance, $crate::Func3::GetFloat32, "Float32", valueReferences, nValueReferences) } }
        }

        /// `fmi3GetFloat64`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetFloat64(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *mut f64,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::get_float64::<$model>(instance, valueReferences, nValueReferences, values, nValues) }
        }

        /// `fmi3GetInt8`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetInt8(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *mut i8,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (values, nValues); $crate::raw::fmi3::no_variables_of_type::<$model>(instance, $crate::Func3::GetInt8, "Int8", valueReferences, nValueReferences) } }
        }

        /// `fmi3GetUInt8`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetUInt8(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *mut u8,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (values, nValues); $crate::raw::fmi3::no_variables_of_type::<$model>(instance, $crate::Func3::GetUInt8, "UInt8", valueReferences, nValueReferences) } }
        }

        /// `fmi3GetInt16`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetInt16(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *mut i16,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (values, nValues); $crate::raw::fmi3::no_variables_of_type::<$model>(instance, $crate::Func3::GetInt16, "Int16", valueReferences, nValueReferences) } }
        }

        /// `fmi3GetUInt16`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetUInt16(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *mut u16,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (values, nValues); $crate::raw::fmi3::no_variables_of_type::<$model>(instance, $crate::Func3::GetUInt16, "UInt16", valueReferences, nValueReferences) } }
        }

        /// `fmi3GetInt32`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetInt32(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *mut i32,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::get_int32::<$model>(instance, valueReferences, nValueReferences, values, nValues) }
        }

        /// `fmi3GetUInt32`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetUInt32(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *mut u32,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (values, nValues); $crate::raw::fmi3::no_variables_of_type::<$model>(instance, $crate::Func3::GetUInt32, "UInt32", valueReferences, nValueReferences) } }
        }

        /// `fmi3GetInt64`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetInt64(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *mut i64,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (values, nValues); $crate::raw::fmi3::no_variables_of_type::<$model>(instance, $crate::Func3::GetInt64, "Int64", valueReferences, nValueReferences) } }
        }

        /// `fmi3GetUInt64`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetUInt64(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *mut u64,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::get_uint64::<$model>(instance, valueReferences, nValueReferences, values, nValues) }
        }

        /// `fmi3GetBoolean`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetBoolean(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $crate::abi3::fmi3Boolean,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::get_boolean::<$model>(instance, valueReferences, nValueReferences, values, nValues) }
        }

        /// `fmi3GetString`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetString(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $crate::abi3::fmi3String,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::get_string::<$model>(instance, valueReferences, nValueReferences, values, nValues) }
        }

        /// `fmi3GetBinary`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetBinary(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            valueSizes: *mut usize,
            values: *mut $crate::abi3::fmi3Binary,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (valueSizes, values, nValues); $crate::raw::fmi3::no_variables_of_type::<$model>(instance, $crate::Func3::GetBinary, "Binary", valueReferences, nValueReferences) } }
        }

        /// `fmi3GetClock`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetClock(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $crate::abi3::fmi3Clock
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (valueReferences, nValueReferences, values); $crate::raw::fmi3::unsupported::<$model>(instance, $crate::Func3::GetClock) } }
        }

        /// `fmi3SetFloat32`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetFloat32(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *const f32,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (values, nValues); $crate::raw::fmi3::no_variables_of_type::<$model>(instance, $crate::Func3::SetFloat32, "Float32", valueReferences, nValueReferences) } }
        }

        /// `fmi3SetFloat64`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetFloat64(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *const f64,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::set_float64::<$model>(instance, valueReferences, nValueReferences, values, nValues) }
        }

        /// `fmi3SetInt8`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetInt8(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *const i8,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (values, nValues); $crate::raw::fmi3::no_variables_of_type::<$model>(instance, $crate::Func3::SetInt8, "Int8", valueReferences, nValueReferences) } }
        }

        /// `fmi3SetUInt8`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetUInt8(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *const u8,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (values, nValues); $crate::raw::fmi3::no_variables_of_type::<$model>(instance, $crate::Func3::SetUInt8, "UInt8", valueReferences, nValueReferences) } }
        }

        /// `fmi3SetInt16`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetInt16(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *const i16,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (values, nValues); $crate::raw::fmi3::no_variables_of_type::<$model>(instance, $crate::Func3::SetInt16, "Int16", valueReferences, nValueReferences) } }
        }

        /// `fmi3SetUInt16`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetUInt16(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *const u16,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (values, nValues); $crate::raw::fmi3::no_variables_of_type::<$model>(instance, $crate::Func3::SetUInt16, "UInt16", valueReferences, nValueReferences) } }
        }

        /// `fmi3SetInt32`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetInt32(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *const i32,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::set_int32::<$model>(instance, valueReferences, nValueReferences, values, nValues) }
        }

        /// `fmi3SetUInt32`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetUInt32(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *const u32,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (values, nValues); $crate::raw::fmi3::no_variables_of_type::<$model>(instance, $crate::Func3::SetUInt32, "UInt32", valueReferences, nValueReferences) } }
        }

        /// `fmi3SetInt64`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetInt64(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *const i64,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (values, nValues); $crate::raw::fmi3::no_variables_of_type::<$model>(instance, $crate::Func3::SetInt64, "Int64", valueReferences, nValueReferences) } }
        }

        /// `fmi3SetUInt64`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetUInt64(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *const u64,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (values, nValues); $crate::raw::fmi3::no_variables_of_type::<$model>(instance, $crate::Func3::SetUInt64, "UInt64", valueReferences, nValueReferences) } }
        }

        /// `fmi3SetBoolean`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetBoolean(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *const $crate::abi3::fmi3Boolean,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::set_boolean::<$model>(instance, valueReferences, nValueReferences, values, nValues) }
        }

        /// `fmi3SetString`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetString(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *const $crate::abi3::fmi3String,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::set_string::<$model>(instance, valueReferences, nValueReferences, values, nValues) }
        }

        /// `fmi3SetBinary`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetBinary(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            valueSizes: *const usize,
            values: *const $crate::abi3::fmi3Binary,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (valueSizes, values, nValues); $crate::raw::fmi3::no_variables_of_type::<$model>(instance, $crate::Func3::SetBinary, "Binary", valueReferences, nValueReferences) } }
        }

        /// `fmi3SetClock`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetClock(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            values: *const $crate::abi3::fmi3Clock
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (valueReferences, nValueReferences, values); $crate::raw::fmi3::unsupported::<$model>(instance, $crate::Func3::SetClock) } }
        }

        /// `fmi3GetNumberOfVariableDependencies`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
            instance: $crate::abi3::fmi3Instance,
            valueReference: $crate::abi3::fmi3ValueReference,
            nDependencies: *mut usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (valueReference, nDependencies); $crate::raw::fmi3::variable_dependencies::<$model>(instance, $crate::Func3::GetNumberOfVariableDependencies) } }
        }

        /// `fmi3GetVariableDependencies`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetVariableDependencies(
            instance: $crate::abi3::fmi3Instance,
            dependent: $crate::abi3::fmi3ValueReference,
            elementIndicesOfDependent: *mut usize,
            independents: *mut $crate::abi3::fmi3ValueReference,
            elementIndicesOfIndependents: *mut usize,
            dependencyKinds: *mut $crate::abi3::fmi3DependencyKind,
            nDependencies: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (dependent, elementIndicesOfDependent, independents, elementIndicesOfIndependents, dependencyKinds, nDependencies); $crate::raw::fmi3::variable_dependencies::<$model>(instance, $crate::Func3::GetVariableDependencies) } }
        }

        /// `fmi3GetFMUState`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetFMUState(
            instance: $crate::abi3::fmi3Instance,
            FMUState: *mut $crate::abi3::fmi3FMUState
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::get_fmu_state::<$model>(instance, FMUState) }
        }

        /// `fmi3SetFMUState`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetFMUState(
            instance: $crate::abi3::fmi3Instance,
            FMUState: $crate::abi3::fmi3FMUState
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::set_fmu_state::<$model>(instance, FMUState) }
        }

        /// `fmi3FreeFMUState`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3FreeFMUState(
            instance: $crate::abi3::fmi3Instance,
            FMUState: *mut $crate::abi3::fmi3FMUState
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::free_fmu_state::<$model>(instance, FMUState) }
        }

        /// `fmi3SerializedFMUStateSize`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
            instance: $crate::abi3::fmi3Instance,
            FMUState: $crate::abi3::fmi3FMUState,
            size: *mut usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::serialized_fmu_state_size::<$model>(instance, FMUState, size) }
        }

        /// `fmi3SerializeFMUState`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SerializeFMUState(
            instance: $crate::abi3::fmi3Instance,
            FMUState: $crate::abi3::fmi3FMUState,
            serializedState: *mut $crate::abi3::fmi3Byte,
            size: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::serialize_fmu_state::<$model>(instance, FMUState, serializedState, size) }
        }

        /// `fmi3DeserializeFMUState`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3DeserializeFMUState(
            instance: $crate::abi3::fmi3Instance,
            serializedState: *const $crate::abi3::fmi3Byte,
            size: usize,
            FMUState: *mut $crate::abi3::fmi3FMUState
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::deserialize_fmu_state::<$model>(instance, serializedState, size, FMUState) }
        }

        /// `fmi3GetDirectionalDerivative`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
            instance: $crate::abi3::fmi3Instance,
            unknowns: *const $crate::abi3::fmi3ValueReference,
            nUnknowns: usize,
            knowns: *const $crate::abi3::fmi3ValueReference,
            nKnowns: usize,
            seed: *const f64,
            nSeed: usize,
            sensitivity: *mut f64,
            nSensitivity: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::get_directional_derivative::<$model>(instance, unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity) }
        }

        /// `fmi3GetAdjointDerivative`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetAdjointDerivative(
            instance: $crate::abi3::fmi3Instance,
            unknowns: *const $crate::abi3::fmi3ValueReference,
            nUnknowns: usize,
            knowns: *const $crate::abi3::fmi3ValueReference,
            nKnowns: usize,
            seed: *const f64,
            nSeed: usize,
            sensitivity: *mut f64,
            nSensitivity: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity); $crate::raw::fmi3::get_adjoint_derivative::<$model>(instance) } }
        }

        /// `fmi3EnterConfigurationMode`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3EnterConfigurationMode(
            instance: $crate::abi3::fmi3Instance
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { $crate::raw::fmi3::unsupported::<$model>(instance, $crate::Func3::EnterConfigurationMode) } }
        }

        /// `fmi3ExitConfigurationMode`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3ExitConfigurationMode(
            instance: $crate::abi3::fmi3Instance
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { $crate::raw::fmi3::unsupported::<$model>(instance, $crate::Func3::ExitConfigurationMode) } }
        }

        /// `fmi3GetIntervalDecimal`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetIntervalDecimal(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            intervals: *mut f64,
            qualifiers: *mut $crate::abi3::fmi3IntervalQualifier
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (valueReferences, nValueReferences, intervals, qualifiers); $crate::raw::fmi3::unsupported::<$model>(instance, $crate::Func3::GetIntervalDecimal) } }
        }

        /// `fmi3GetIntervalFraction`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetIntervalFraction(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            counters: *mut u64,
            resolutions: *mut u64,
            qualifiers: *mut $crate::abi3::fmi3IntervalQualifier
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (valueReferences, nValueReferences, counters, resolutions, qualifiers); $crate::raw::fmi3::unsupported::<$model>(instance, $crate::Func3::GetIntervalFraction) } }
        }

        /// `fmi3GetShiftDecimal`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetShiftDecimal(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            shifts: *mut f64
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (valueReferences, nValueReferences, shifts); $crate::raw::fmi3::unsupported::<$model>(instance, $crate::Func3::GetShiftDecimal) } }
        }

        /// `fmi3GetShiftFraction`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetShiftFraction(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            counters: *mut u64,
            resolutions: *mut u64
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (valueReferences, nValueReferences, counters, resolutions); $crate::raw::fmi3::unsupported::<$model>(instance, $crate::Func3::GetShiftFraction) } }
        }

        /// `fmi3SetIntervalDecimal`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetIntervalDecimal(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            intervals: *const f64
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (valueReferences, nValueReferences, intervals); $crate::raw::fmi3::unsupported::<$model>(instance, $crate::Func3::SetIntervalDecimal) } }
        }

        /// `fmi3SetIntervalFraction`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetIntervalFraction(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            counters: *const u64,
            resolutions: *const u64
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (valueReferences, nValueReferences, counters, resolutions); $crate::raw::fmi3::unsupported::<$model>(instance, $crate::Func3::SetIntervalFraction) } }
        }

        /// `fmi3SetShiftDecimal`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetShiftDecimal(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            shifts: *const f64
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (valueReferences, nValueReferences, shifts); $crate::raw::fmi3::unsupported::<$model>(instance, $crate::Func3::SetShiftDecimal) } }
        }

        /// `fmi3SetShiftFraction`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetShiftFraction(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            counters: *const u64,
            resolutions: *const u64
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (valueReferences, nValueReferences, counters, resolutions); $crate::raw::fmi3::unsupported::<$model>(instance, $crate::Func3::SetShiftFraction) } }
        }

        /// `fmi3EvaluateDiscreteStates`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(
            instance: $crate::abi3::fmi3Instance
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::evaluate_discrete_states::<$model>(instance) }
        }

        /// `fmi3UpdateDiscreteStates`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
            instance: $crate::abi3::fmi3Instance,
            discreteStatesNeedUpdate: *mut $crate::abi3::fmi3Boolean,
            terminateSimulation: *mut $crate::abi3::fmi3Boolean,
            nominalsOfContinuousStatesChanged: *mut $crate::abi3::fmi3Boolean,
            valuesOfContinuousStatesChanged: *mut $crate::abi3::fmi3Boolean,
            nextEventTimeDefined: *mut $crate::abi3::fmi3Boolean,
            nextEventTime: *mut f64
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::update_discrete_states::<$model>(instance, discreteStatesNeedUpdate, terminateSimulation, nominalsOfContinuousStatesChanged, valuesOfContinuousStatesChanged, nextEventTimeDefined, nextEventTime) }
        }

        /// `fmi3EnterContinuousTimeMode`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(
            instance: $crate::abi3::fmi3Instance
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::enter_continuous_time_mode::<$model>(instance) }
        }

        /// `fmi3CompletedIntegratorStep`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
            instance: $crate::abi3::fmi3Instance,
            noSetFMUStatePriorToCurrentPoint: $crate::abi3::fmi3Boolean,
            enterEventMode: *mut $crate::abi3::fmi3Boolean,
            terminateSimulation: *mut $crate::abi3::fmi3Boolean
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::completed_integrator_step::<$model>(instance, noSetFMUStatePriorToCurrentPoint, enterEventMode, terminateSimulation) }
        }

        /// `fmi3SetTime`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetTime(
            instance: $crate::abi3::fmi3Instance,
            time: f64
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::set_time::<$model>(instance, time) }
        }

        /// `fmi3SetContinuousStates`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3SetContinuousStates(
            instance: $crate::abi3::fmi3Instance,
            continuousStates: *const f64,
            nContinuousStates: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::set_continuous_states::<$model>(instance, continuousStates, nContinuousStates) }
        }

        /// `fmi3GetContinuousStateDerivatives`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
            instance: $crate::abi3::fmi3Instance,
            derivatives: *mut f64,
            nContinuousStates: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::get_vector::<$model>(instance, $crate::Func3::GetContinuousStateDerivatives, derivatives, nContinuousStates) }
        }

        /// `fmi3GetEventIndicators`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetEventIndicators(
            instance: $crate::abi3::fmi3Instance,
            eventIndicators: *mut f64,
            nEventIndicators: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::get_vector::<$model>(instance, $crate::Func3::GetEventIndicators, eventIndicators, nEventIndicators) }
        }

        /// `fmi3GetContinuousStates`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetContinuousStates(
            instance: $crate::abi3::fmi3Instance,
            continuousStates: *mut f64,
            nContinuousStates: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::get_vector::<$model>(instance, $crate::Func3::GetContinuousStates, continuousStates, nContinuousStates) }
        }

        /// `fmi3GetNominalsOfContinuousStates`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
            instance: $crate::abi3::fmi3Instance,
            nominals: *mut f64,
            nContinuousStates: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::get_vector::<$model>(instance, $crate::Func3::GetNominalsOfContinuousStates, nominals, nContinuousStates) }
        }

        /// `fmi3GetNumberOfEventIndicators`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
            instance: $crate::abi3::fmi3Instance,
            nEventIndicators: *mut usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::get_number_of::<$model>(instance, $crate::Func3::GetNumberOfEventIndicators, nEventIndicators) }
        }

        /// `fmi3GetNumberOfContinuousStates`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
            instance: $crate::abi3::fmi3Instance,
            nContinuousStates: *mut usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::get_number_of::<$model>(instance, $crate::Func3::GetNumberOfContinuousStates, nContinuousStates) }
        }

        /// `fmi3EnterStepMode`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3EnterStepMode(
            instance: $crate::abi3::fmi3Instance
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { $crate::raw::fmi3::unsupported::<$model>(instance, $crate::Func3::EnterStepMode) } }
        }

        /// `fmi3GetOutputDerivatives`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3GetOutputDerivatives(
            instance: $crate::abi3::fmi3Instance,
            valueReferences: *const $crate::abi3::fmi3ValueReference,
            nValueReferences: usize,
            orders: *const i32,
            values: *mut f64,
            nValues: usize
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::get_output_derivatives::<$model>(instance, valueReferences, nValueReferences, orders, values, nValues) }
        }

        /// `fmi3DoStep`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3DoStep(
            instance: $crate::abi3::fmi3Instance,
            currentCommunicationPoint: f64,
            communicationStepSize: f64,
            noSetFMUStatePriorToCurrentPoint: $crate::abi3::fmi3Boolean,
            eventHandlingNeeded: *mut $crate::abi3::fmi3Boolean,
            terminateSimulation: *mut $crate::abi3::fmi3Boolean,
            earlyReturn: *mut $crate::abi3::fmi3Boolean,
            lastSuccessfulTime: *mut f64
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { $crate::raw::fmi3::do_step::<$model>(instance, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint, eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime) }
        }

        /// `fmi3ActivateModelPartition`.
        ///
        /// # Safety
        /// FMI 3.0 calling contract.
        $($attr)*
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3ActivateModelPartition(
            instance: $crate::abi3::fmi3Instance,
            clockReference: $crate::abi3::fmi3ValueReference,
            activationTime: f64
        ) -> $crate::abi3::fmi3Status {
            // SAFETY: the importer upholds the FMI 3.0 contract; the callee checks what it can.
            unsafe { { let _ = (clockReference, activationTime); $crate::raw::fmi3::unsupported::<$model>(instance, $crate::Func3::ActivateModelPartition) } }
        }

    };
}
