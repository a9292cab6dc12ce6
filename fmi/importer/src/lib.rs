//! # importer
//!
//! An FMI 2.0 and FMI 3.0 **Co-Simulation** importer written in Rust, and a fixed-step
//! co-simulation master ([`master`]). It loads any FMI 2.0 or FMI 3.0 CS FMU the way a
//! third-party tool does: unzip, read `modelDescription.xml` (its `fmiVersion` chooses),
//! load the binary of the platform it runs on (FMI 2.0: `binaries/linux64/<modelIdentifier>.so`,
//! `binaries/win64/<modelIdentifier>.dll`, `binaries/aarch64-linux/…`; FMI 3.0: the platform
//! tuples `binaries/x86_64-linux/…`, `x86_64-windows/…`, `aarch64-linux/…`: [`host_platform`],
//! [`fmi2::Platform::fmi3_tuple`]), resolve the 34 `fmi2*` functions of the common and
//! Co-Simulation API (FMI 3.0: every `fmi3*` function of the common and Co-Simulation API, the
//! Model Exchange and Scheduled Execution ones where present, [`ffi3::RawApi3`]), instantiate
//! with real callbacks. One [`Fmu`] and one [`Instance`] type serve both versions, so the
//! master and its users do not care which an FMU speaks ([`Fmu::fmi_version`]).
//!
//! ```no_run
//! use importer::{Fmu, StatusKind};
//!
//! let fmu = Fmu::open("Dahlquist.fmu")?;                // archive or extracted directory
//! let x = fmu.real_vr("x")?;                             // type-checked name lookup
//! let inst = fmu.instantiate("dq", false, true)?;        // name, visible, loggingOn
//! inst.setup_experiment(None, 0.0, Some(1.0))?;
//! inst.enter_initialization_mode()?;
//! inst.exit_initialization_mode()?;
//! inst.do_step(0.0, 0.1, true)?;
//! println!("x = {}", inst.get_real(&[x])?[0]);
//! println!("t = {}", inst.get_real_status(StatusKind::LastSuccessfulTime)?);
//! for r in inst.log_records() {
//!     println!("[{}] {}: {}", r.status, r.category, r.message);
//! }
//! inst.terminate()?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Opening ([`Fmu::open`])
//! - A `.fmu` archive is extracted into a fresh temporary folder owned by the [`Fmu`] and
//!   removed when the last user (the `Fmu`, its clones, its instances) is dropped; a directory
//!   is used in place.
//! - **Safe unzip**: all entry names are checked before anything is written. Refused, with an
//!   [`ImportError::UnsafeEntry`] naming the entry: absolute paths, `..` components, drive
//!   letters, backslashes, NUL bytes, symbolic links, encrypted and duplicate entries, and
//!   anything resolving outside the folder. [`ExtractLimits`] caps the entry count and the
//!   total bytes actually inflated (default 100 000 entries, 1 GiB).
//! - `modelDescription.xml` is read with [`model_description::from_xml`] (`fmiVersion`
//!   `2.0`) or [`model_description::fmi3::from_xml`] (`3.0`); a `<CoSimulation>` element must
//!   be present. For FMI 3.0, [`Fmu::model_description`] is the description's FMI 2.0 *view*
//!   (same variables, value references and capabilities in FMI 2.0 terms, `time` as the
//!   independent Real, `guid` the `instantiationToken`; [`Fmu::model_description_fmi3`] is the
//!   description as read); a variable the safe API cannot access — an array, a type other than
//!   Float64, Int32, Boolean and String, a structural parameter — is refused by name
//!   ([`ImportError::UnsupportedVariable`]).
//! - The binary is loaded with `RTLD_NOW | RTLD_LOCAL`; each archive opened gets its own copy
//!   (own globals). A missing function is [`ImportError::MissingFunction`]
//!   ("FMU binary lacks fmi2DoStep"); `fmi2GetVersion()` must be `"2.0"` and
//!   `fmi2GetTypesPlatform()` `"default"` (FMI 3.0: `fmi3GetVersion()` `"3.0"`).
//!
//! ## Instances ([`Fmu::instantiate`], [`Instance`])
//! - `fmi2Instantiate(name, fmi2CoSimulation, guid, resourceURI, callbacks, visible,
//!   loggingOn)` with the GUID of the description and the percent-encoded `file://` URI of the
//!   extracted `resources/` folder ([`Fmu::resources_uri`]). Several instances of one FMU may
//!   live at once (unless it declares `canBeInstantiatedOnlyOncePerProcess`).
//! - FMI 3.0: `fmi3InstantiateCoSimulation(name, instantiationToken, resourcePath = the plain
//!   path of `resources/` with a trailing separator ([`Fmu::resource_path`]), visible,
//!   loggingOn, eventModeUsed = false, earlyReturnAllowed = false, no required intermediate
//!   variables, the instance's environment, logMessage, no intermediateUpdate)`.
//! - Every `fmi2*` function has a safe method returning `Result<Status, FmiError>` (or the
//!   values read), which on an FMI 3.0 instance calls the FMI 3.0 counterpart (`get_real` →
//!   `fmi3GetFloat64`, `setup_experiment` kept for `fmi3EnterInitializationMode`, `do_step` →
//!   `fmi3DoStep` with its out-arguments in [`Instance::last_step_outcome`]; the FMI 2.0-only
//!   status inquiries are refused without a call). `Ok` covers OK, Warning and (FMI 2.0)
//!   Pending; an [`FmiError`] carries the function name, the status and the log records of the
//!   failing call, all shown by its `Display`. Booleans are converted to/from `fmi2Boolean` (C
//!   `int`) or `fmi3Boolean` (one byte), strings to `CString`s and copied out of the FMU at
//!   once.
//! - FMU states ([`FmuState`]) borrow their instance and are freed through it on drop.
//! - Drop calls `fmi2FreeInstance` / `fmi3FreeInstance`, also after an error — but not after
//!   Fatal, after which the standard allows no call at all (and the wrapper makes none).
//! - [`Instance`] is `Send`, not `Sync`: move it to any thread, never share it.
//!
//! ## Callbacks and logging
//! FMI 3.0's `logMessage` is a plain four-argument C function, [`ffi3::log_message`] (no
//! format; FMI 3.0's `##` is recorded as `#`, and the record carries the instance's name, which
//! FMI 3.0 does not pass). `fmi2CallbackLogger` is C-variadic, which stable Rust cannot define: a small C shim
//! (`csrc/logger_shim.c`, built by `build.rs` with `cc`) formats the message with `vsnprintf`
//! (any length: measured, then allocated) and calls a non-variadic Rust function, which never
//! unwinds into C (`catch_unwind`). `allocateMemory` is `calloc`, `freeMemory` is `free`,
//! `stepFinished` is NULL (asynchronous stepping is not supported). The `componentEnvironment`
//! is the address of a per-instance collector, looked up in a registry of live collectors
//! before use, so a faulty FMU passing a wrong pointer cannot crash the importer (such records
//! go to [`orphan_log_records`]). NULL instance names, categories and messages become
//! empty strings. Every record is kept ([`Instance::log_records`], up to
//! [`InstanceOptions::max_log_records`]), optionally handed to a callback and to the `log`
//! crate.
//!
//! ## Safety rules
//! `unsafe` is confined to the FFI layer ([`ffi`], [`ffi3`], the call wrappers in `instance/`, the
//! library loading in `fmu.rs`, the logger sink); every block states why it is sound. What the
//! importer cannot guarantee is the FMU's own behaviour: the binary is native code running in
//! this process, and a crash inside it cannot be caught. [`Fmu::raw`] and [`Fmu::raw3`] expose
//! the resolved function table for deliberate misuse tests; calling it is `unsafe` and the caller takes over
//! the FMI contract, and the pointers must not be used after the `Fmu` and all its instances
//! are dropped.
//!
//! ## Master
//! See [`master`] for [`master::System`] and the exact Gauss–Seidel and Jacobi step semantics
//! (instance `k`'s `doStep(t → t+h)` under Gauss–Seidel sees the outputs of instances `< k` at
//! `t + h` and of instances `≥ k` at `t`; under Jacobi all at `t`).

mod archive;
mod error;
pub mod ffi;
pub mod ffi3;
mod fmu;
mod instance;
mod logging;
pub mod master;
pub mod view;

pub use archive::ExtractLimits;
pub use error::{FmiError, ImportError};
pub use fmi2::{Status, StatusKind};
pub use fmu::{file_uri, host_platform, FmiVersion, Fmu, VarRef};
pub use instance::{FmuState, Instance, InstanceOptions, StepOutcome};
pub use logging::{orphan_log_records, take_orphan_log_records, LogCallback, LogRecord};
pub use master::{Algorithm, System, Value};
pub use model_description::{Causality, TypeKind, Variability};
pub use trace::Trace;
