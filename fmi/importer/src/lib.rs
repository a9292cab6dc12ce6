//! # importer
//!
//! An FMI 2.0 **Co-Simulation** importer written in Rust, and a fixed-step co-simulation master
//! ([`master`]). It loads any FMI 2.0 CS FMU the way a third-party tool does: unzip, read
//! `modelDescription.xml`, load the binary of the platform it runs on
//! (`binaries/linux64/<modelIdentifier>.so`, `binaries/win64/<modelIdentifier>.dll`,
//! `binaries/aarch64-linux/…`: [`host_platform`]), resolve the 34
//! functions of the common and Co-Simulation API, instantiate with real callbacks.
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
//! - `modelDescription.xml` is read with [`model_description::from_xml`]; `fmiVersion` must be
//!   `2.0` and a `<CoSimulation>` element present.
//! - The binary is loaded with `RTLD_NOW | RTLD_LOCAL`; each archive opened gets its own copy
//!   (own globals). A missing function is [`ImportError::MissingFunction`]
//!   ("FMU binary lacks fmi2DoStep"); `fmi2GetVersion()` must be `"2.0"` and
//!   `fmi2GetTypesPlatform()` `"default"`.
//!
//! ## Instances ([`Fmu::instantiate`], [`Instance`])
//! - `fmi2Instantiate(name, fmi2CoSimulation, guid, resourceURI, callbacks, visible,
//!   loggingOn)` with the GUID of the description and the percent-encoded `file://` URI of the
//!   extracted `resources/` folder ([`Fmu::resources_uri`]). Several instances of one FMU may
//!   live at once (unless it declares `canBeInstantiatedOnlyOncePerProcess`).
//! - Every `fmi2*` function has a safe method returning `Result<Status, FmiError>` (or the
//!   values read). `Ok` covers `fmi2OK`, `fmi2Warning` and `fmi2Pending`; an [`FmiError`] carries
//!   the function name, the status and the log records of the failing call, all shown by its
//!   `Display`. Booleans are converted to/from `fmi2Boolean` (C `int`), strings to `CString`s
//!   and copied out of the FMU at once.
//! - FMU states ([`FmuState`]) borrow their instance and are freed through it on drop.
//! - Drop calls `fmi2FreeInstance`, also after an error — but not after `fmi2Fatal`, after
//!   which the standard allows no call at all (and the wrapper makes none).
//! - [`Instance`] is `Send`, not `Sync`: move it to any thread, never share it.
//!
//! ## Callbacks and logging
//! `fmi2CallbackLogger` is C-variadic, which stable Rust cannot define: a small C shim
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
//! `unsafe` is confined to the FFI layer ([`ffi`], the call wrappers in `instance/`, the
//! library loading in `fmu.rs`, the logger sink); every block states why it is sound. What the
//! importer cannot guarantee is the FMU's own behaviour: the binary is native code running in
//! this process, and a crash inside it cannot be caught. [`Fmu::raw`] exposes the resolved
//! function table for deliberate misuse tests; calling it is `unsafe` and the caller takes over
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
mod fmu;
mod instance;
mod logging;
pub mod master;

pub use archive::ExtractLimits;
pub use error::{FmiError, ImportError};
pub use fmi2::{Status, StatusKind};
pub use fmu::{file_uri, host_platform, Fmu, VarRef};
pub use instance::{FmuState, Instance, InstanceOptions};
pub use logging::{orphan_log_records, take_orphan_log_records, LogCallback, LogRecord};
pub use master::{Algorithm, System, Value};
pub use model_description::{Causality, TypeKind, Variability};
pub use trace::Trace;
