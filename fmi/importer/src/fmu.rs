//! Opening an FMU: extraction, model description (FMI 2.0 or 3.0), binary, function table.

use std::collections::HashMap;
use std::ffi::CStr;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicUsize;
use std::sync::Arc;

use model_description::{
    fmi3, Causality, FmiModelDescription, ScalarVariable, TypeKind, Variability, FMI_VERSION,
};

use crate::archive::{extract, ExtractLimits};
use crate::error::ImportError;
use crate::ffi::RawApi;
use crate::ffi3::RawApi3;

/// The FMI version an FMU speaks, from its `modelDescription.xml` (`fmiVersion`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FmiVersion {
    /// FMI 2.0 Co-Simulation: `binaries/linux64/…`, the 34 `fmi2*` functions.
    V2,
    /// FMI 3.0 Co-Simulation: `binaries/x86_64-linux/…`, the `fmi3*` functions.
    V3,
}

impl FmiVersion {
    /// `"2.0"` or `"3.0"`.
    pub const fn as_str(self) -> &'static str {
        match self {
            FmiVersion::V2 => "2.0",
            FmiVersion::V3 => "3.0",
        }
    }
}

impl std::fmt::Display for FmiVersion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "FMI {}", self.as_str())
    }
}

/// The function table of the version the FMU speaks (one per opened FMU, behind its `Arc`: the
/// variants' sizes do not matter).
#[derive(Clone, Copy, Debug)]
#[allow(clippy::large_enum_variant)]
pub(crate) enum Api {
    V2(RawApi),
    V3(RawApi3),
}

/// The platform this importer runs on: the `binaries/` folder it loads from
/// (`linux64`, `win64`, `aarch64-linux`, …; [`fmi2::platform`]) and the library extension,
/// from `cfg!(target_arch)` and `cfg!(target_os)`. `None` on a platform FMI has no folder for.
pub fn host_platform() -> Option<fmi2::Platform> {
    fmi2::Platform::host()
}

/// An opened FMU: extracted files, model description and loaded binary.
///
/// Cheap to clone (shared). The binary stays loaded, and the extraction folder stays on disk,
/// until the last clone and the last [`crate::Instance`] of it are dropped; the temporary
/// extraction folder of an archive is then removed.
///
/// Every `Fmu::open` of an archive extracts into a fresh folder and so `dlopen`s a distinct
/// file: two `Fmu`s of the same archive have separate copies of the binary's global data.
/// Opening the same *directory* twice gives the same library handle (the dynamic loader
/// shares it), so globals are shared then.
#[derive(Clone)]
pub struct Fmu {
    pub(crate) inner: Arc<FmuInner>,
}

pub(crate) struct FmuInner {
    pub(crate) api: Api,
    /// Closed before the extraction folder is removed (field order = drop order).
    _library: libloading::Library,
    /// The FMI 2.0 description, or the FMI 2.0 view of the FMI 3.0 one (`crate::view`).
    pub(crate) description: FmiModelDescription,
    /// The FMI 3.0 description as read (FMI 3.0 FMUs only).
    pub(crate) description3: Option<fmi3::ModelDescription>,
    /// The view's array elements (`crate::view::Elements`; FMI 3.0 arrays only).
    pub(crate) elements: crate::view::Elements,
    pub(crate) by_name: HashMap<String, usize>,
    pub(crate) root: PathBuf,
    pub(crate) binary: PathBuf,
    pub(crate) resources_uri: String,
    pub(crate) resource_path: String,
    pub(crate) live_instances: AtomicUsize,
    _temp: Option<tempfile::TempDir>,
}

/// A variable's value reference with its type, as found by [`Fmu::vr`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VarRef {
    pub value_reference: u32,
    pub kind: TypeKind,
    pub causality: Causality,
    pub variability: Variability,
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu")
            .field("model_identifier", &self.model_identifier())
            .field("root", &self.inner.root)
            .finish_non_exhaustive()
    }
}

impl Fmu {
    /// Opens a `.fmu` archive (extracted into a fresh temporary folder) or an already
    /// extracted FMU directory, with the default [`ExtractLimits`].
    pub fn open(path: impl AsRef<Path>) -> Result<Fmu, ImportError> {
        Fmu::open_with_limits(path, &ExtractLimits::default())
    }

    /// [`Fmu::open`] with explicit extraction limits.
    pub fn open_with_limits(
        path: impl AsRef<Path>,
        limits: &ExtractLimits,
    ) -> Result<Fmu, ImportError> {
        let path = path.as_ref();
        let meta = fs::metadata(path).map_err(|source| ImportError::Io {
            action: "opening",
            path: path.to_path_buf(),
            source,
        })?;
        let (root, temp) = if meta.is_dir() {
            let root = fs::canonicalize(path).map_err(|source| ImportError::Io {
                action: "resolving",
                path: path.to_path_buf(),
                source,
            })?;
            (root, None)
        } else {
            let temp = tempfile::Builder::new()
                .prefix("fmu-")
                .tempdir()
                .map_err(|source| ImportError::Io {
                    action: "creating a temporary directory for",
                    path: path.to_path_buf(),
                    source,
                })?;
            extract(path, temp.path(), limits)?;
            (temp.path().to_path_buf(), Some(temp))
        };

        let (description, description3) = read_description(&root)?;
        let version = if description3.is_some() {
            FmiVersion::V3
        } else {
            FmiVersion::V2
        };
        let Some(cs) = description.co_simulation.as_ref() else {
            return Err(ImportError::NotCoSimulation {
                model_name: description.model_name.clone(),
            });
        };
        let id = &cs.model_identifier;
        if id.is_empty() || id.contains(['/', '\\', '\0']) || id.starts_with('.') {
            return Err(ImportError::InvalidModelIdentifier {
                model_identifier: id.clone(),
            });
        }
        let platform = host_platform().ok_or(ImportError::UnsupportedHost {
            arch: std::env::consts::ARCH,
            os: std::env::consts::OS,
        })?;
        let rel = match version {
            FmiVersion::V2 => platform.binary_path(id),
            FmiVersion::V3 => platform.fmi3_binary_path(id),
        };
        let binary = root.join(&rel);
        if !binary.is_file() {
            return Err(ImportError::MissingBinary {
                expected: rel,
                available: list_files(&root, "binaries"),
            });
        }

        let library = load_library(&binary).map_err(|e| ImportError::Load {
            path: binary.clone(),
            message: e.to_string(),
        })?;
        let api = match version {
            FmiVersion::V2 => {
                // SAFETY: the binary claims to be an FMI 2.0 FMU, so its fmi2* symbols have the
                // standard's signatures. The pointers are stored next to the library in
                // FmuInner; instances hold an Arc of it, so the library is closed only after the
                // last call.
                let api = unsafe { RawApi::load(&library) }
                    .map_err(|function| ImportError::MissingFunction { function })?;
                // SAFETY: both functions take no arguments and return a static C string.
                let version = unsafe { static_str((api.fmi2GetVersion)()) };
                if version != FMI_VERSION {
                    return Err(ImportError::WrongVersion {
                        function: "fmi2GetVersion",
                        version,
                        expected: FMI_VERSION,
                    });
                }
                // SAFETY: as above.
                let platform = unsafe { static_str((api.fmi2GetTypesPlatform)()) };
                if platform != "default" {
                    return Err(ImportError::WrongTypesPlatform { platform });
                }
                Api::V2(api)
            }
            FmiVersion::V3 => {
                // SAFETY: the binary claims to be an FMI 3.0 FMU (its description says
                // fmiVersion="3.0"), so its fmi3* symbols have the standard's signatures; the
                // pointers live next to the library, as above.
                let api = unsafe { RawApi3::load(&library) }
                    .map_err(|function| ImportError::MissingFunction { function })?;
                // SAFETY: no arguments; returns a static C string.
                let version = unsafe { static_str((api.fmi3GetVersion)()) };
                if version != fmi3::FMI_VERSION {
                    return Err(ImportError::WrongVersion {
                        function: "fmi3GetVersion",
                        version,
                        expected: fmi3::FMI_VERSION,
                    });
                }
                Api::V3(api)
            }
        };

        let elements = match &description3 {
            Some(md3) => crate::view::fmi2_view(md3)?.1,
            None => Default::default(),
        };
        let mut by_name: HashMap<String, usize> = description
            .variables()
            .iter()
            .enumerate()
            .map(|(i, v)| (v.name.clone(), i))
            .collect();
        // An array element `X[k]` is also found as `X_k` (the FMI 2.0 form of the per-copy
        // scalars, which connection files such as system.json name), unless a variable has
        // that name.
        for (i, v) in description.variables().iter().enumerate() {
            if !elements.of.contains_key(&v.value_reference) {
                continue;
            }
            if let Some((base, k)) = v.name.strip_suffix(']').and_then(|s| s.rsplit_once('[')) {
                by_name.entry(format!("{base}_{k}")).or_insert(i);
            }
        }
        let resources_uri = file_uri(&root.join("resources"));
        let resource_path = resource_path(&root.join("resources"));
        Ok(Fmu {
            inner: Arc::new(FmuInner {
                api,
                _library: library,
                description,
                description3,
                elements,
                by_name,
                root,
                binary,
                resources_uri,
                resource_path,
                live_instances: AtomicUsize::new(0),
                _temp: temp,
            }),
        })
    }

    /// The FMI version the FMU speaks (its description's `fmiVersion`): which `binaries/`
    /// folder was loaded and which functions every [`crate::Instance`] method calls.
    pub fn fmi_version(&self) -> FmiVersion {
        match self.inner.api {
            Api::V2(_) => FmiVersion::V2,
            Api::V3(_) => FmiVersion::V3,
        }
    }

    /// The model description: for an FMI 2.0 FMU the one it ships; for an FMI 3.0 FMU its FMI
    /// 2.0 view — the same variables, value references, capabilities and structure in FMI 2.0
    /// terms, `fmiVersion` "3.0" and `guid` the `instantiationToken` (see the crate docs) — so
    /// that lookups, the master and recording treat both alike.
    /// [`Fmu::model_description_fmi3`] is the FMI 3.0 description as read.
    pub fn model_description(&self) -> &FmiModelDescription {
        &self.inner.description
    }

    /// The FMI 3.0 description as read (`None` for an FMI 2.0 FMU).
    pub fn model_description_fmi3(&self) -> Option<&fmi3::ModelDescription> {
        self.inner.description3.as_ref()
    }

    /// `<CoSimulation modelIdentifier>`.
    pub fn model_identifier(&self) -> &str {
        self.inner
            .description
            .model_identifier()
            .unwrap_or_default()
    }

    /// The `guid` attribute, passed to `fmi2Instantiate`; for an FMI 3.0 FMU the
    /// `instantiationToken`, passed to `fmi3InstantiateCoSimulation`.
    pub fn guid(&self) -> &str {
        &self.inner.description.guid
    }

    /// The FMU's root folder (the extraction folder of an archive).
    pub fn directory(&self) -> &Path {
        &self.inner.root
    }

    /// The loaded binary, `binaries/<folder>/<modelIdentifier>.<ext>` of this platform
    /// ([`host_platform`]; FMI 3.0: the platform tuple's folder, `x86_64-linux`, …).
    pub fn binary_path(&self) -> &Path {
        &self.inner.binary
    }

    /// The `fmuResourceLocation` passed to `fmi2Instantiate`: the `file://` URI of the
    /// `resources` folder (percent-encoded, no trailing slash; the folder need not exist).
    pub fn resources_uri(&self) -> &str {
        &self.inner.resources_uri
    }

    /// The `resourcePath` passed to `fmi3InstantiateCoSimulation`: the absolute path of the
    /// `resources` folder with a trailing separator (a plain path, FMI 3.0 has no URI; the
    /// folder need not exist).
    pub fn resource_path(&self) -> &str {
        &self.inner.resource_path
    }

    /// The raw FMI 2.0 function table, for calls the safe API does not allow (misuse tests);
    /// `None` for an FMI 3.0 FMU.
    pub fn raw(&self) -> Option<&RawApi> {
        match &self.inner.api {
            Api::V2(api) => Some(api),
            Api::V3(_) => None,
        }
    }

    /// The raw FMI 3.0 function table (misuse tests); `None` for an FMI 2.0 FMU.
    pub fn raw3(&self) -> Option<&RawApi3> {
        match &self.inner.api {
            Api::V3(api) => Some(api),
            Api::V2(_) => None,
        }
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.inner
            .by_name
            .get(name)
            .map(|&i| &self.inner.description.variables()[i])
    }

    /// The value reference, type, causality and variability of the variable `name`.
    pub fn vr(&self, name: &str) -> Result<VarRef, ImportError> {
        let v = self
            .variable(name)
            .ok_or_else(|| ImportError::UnknownVariable { name: name.into() })?;
        Ok(VarRef {
            value_reference: v.value_reference,
            kind: v.type_kind(),
            causality: v.effective_causality(),
            variability: v.effective_variability(),
        })
    }

    fn typed_vr(
        &self,
        name: &str,
        expected: &'static str,
        ok: &[TypeKind],
    ) -> Result<u32, ImportError> {
        let r = self.vr(name)?;
        if ok.contains(&r.kind) {
            Ok(r.value_reference)
        } else {
            Err(ImportError::WrongType {
                name: name.into(),
                expected,
                found: r.kind,
            })
        }
    }

    /// The value reference of the Real variable `name` (error if it is not Real).
    pub fn real_vr(&self, name: &str) -> Result<u32, ImportError> {
        self.typed_vr(name, "Real", &[TypeKind::Real])
    }

    /// The value reference of the Integer or Enumeration variable `name` (both are accessed
    /// with `fmi2Get/SetInteger`).
    pub fn integer_vr(&self, name: &str) -> Result<u32, ImportError> {
        self.typed_vr(
            name,
            "Integer or Enumeration",
            &[TypeKind::Integer, TypeKind::Enumeration],
        )
    }

    /// The value reference of the Boolean variable `name`.
    pub fn boolean_vr(&self, name: &str) -> Result<u32, ImportError> {
        self.typed_vr(name, "Boolean", &[TypeKind::Boolean])
    }

    /// The value reference of the String variable `name`.
    pub fn string_vr(&self, name: &str) -> Result<u32, ImportError> {
        self.typed_vr(name, "String", &[TypeKind::String])
    }
}

/// The description: FMI 2.0's, or FMI 3.0's with its FMI 2.0 view (`crate::view`).
fn read_description(
    root: &Path,
) -> Result<(FmiModelDescription, Option<fmi3::ModelDescription>), ImportError> {
    let path = root.join("modelDescription.xml");
    if !path.is_file() {
        return Err(ImportError::MissingModelDescription {
            path: root.to_path_buf(),
        });
    }
    let bytes = fs::read(&path).map_err(|source| ImportError::Io {
        action: "reading",
        path: path.clone(),
        source,
    })?;
    let text = String::from_utf8_lossy(&bytes);
    match model_description::from_xml(&text) {
        Ok(md) if md.fmi_version == FMI_VERSION => Ok((md, None)),
        Ok(md) => Err(ImportError::UnsupportedFmiVersion {
            version: md.fmi_version,
        }),
        Err(model_description::Error::UnsupportedVersion(version))
            if version.trim() == fmi3::FMI_VERSION =>
        {
            let md3 = fmi3::from_xml(&text).map_err(|source| ImportError::ModelDescription3 {
                path: path.clone(),
                source,
            })?;
            let (view, _) = crate::view::fmi2_view(&md3)?;
            Ok((view, Some(md3)))
        }
        Err(model_description::Error::UnsupportedVersion(version)) => {
            Err(ImportError::UnsupportedFmiVersion { version })
        }
        Err(source) => Err(ImportError::ModelDescription {
            path: path.clone(),
            source,
        }),
    }
}

/// Files under `root/sub`, as sorted paths relative to `root`.
fn list_files(root: &Path, sub: &str) -> Vec<String> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<String>, budget: &mut usize) {
        let Ok(rd) = fs::read_dir(dir) else { return };
        for e in rd.flatten() {
            if *budget == 0 {
                return;
            }
            *budget -= 1;
            let p = e.path();
            if p.is_dir() {
                walk(root, &p, out, budget);
            } else if let Ok(rel) = p.strip_prefix(root) {
                out.push(rel.display().to_string());
            }
        }
    }
    let mut out = Vec::new();
    let mut budget = 1000;
    walk(root, &root.join(sub), &mut out, &mut budget);
    out.sort();
    out
}

/// # Safety
/// `p` is NULL or a NUL-terminated string that stays valid during the call.
unsafe fn static_str(p: *const std::os::raw::c_char) -> String {
    if p.is_null() {
        "(NULL)".into()
    } else {
        // SAFETY: per the caller's contract.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// FMI 3.0's `resourcePath` of a folder: its absolute path with a trailing separator.
fn resource_path(dir: &Path) -> String {
    let mut p = dir.to_string_lossy().into_owned();
    if !p.ends_with(std::path::MAIN_SEPARATOR) {
        p.push(std::path::MAIN_SEPARATOR);
    }
    p
}

/// Loads an FMU binary.
#[cfg(unix)]
fn load_library(path: &Path) -> Result<libloading::Library, libloading::Error> {
    use libloading::os::unix::{Library, RTLD_LOCAL, RTLD_NOW};
    // SAFETY: loading a library runs its initialisers; an FMU binary is trusted code by the
    // nature of FMI (the importer runs it anyway). RTLD_NOW surfaces unresolved symbols
    // here; RTLD_LOCAL keeps its symbols out of the global namespace, so several FMUs
    // exporting the same fmi2* names do not interfere.
    unsafe { Library::open(Some(path), RTLD_NOW | RTLD_LOCAL) }.map(Into::into)
}

/// Loads an FMU binary.
#[cfg(windows)]
fn load_library(path: &Path) -> Result<libloading::Library, libloading::Error> {
    // SAFETY: as for unix: loading runs the DLL's initialisers (DllMain), trusted code by the
    // nature of FMI. `LoadLibraryExW` resolves every import at load; the symbols of a DLL are
    // private to it, so several FMUs exporting the same fmi2* names do not interfere. The
    // path is absolute, so the DLL search order applies to its dependencies only.
    unsafe { libloading::os::windows::Library::new(path) }.map(Into::into)
}

/// The bytes of a path to write into a `file://` URI, with `/` as the separator: the path
/// itself on Unix; on Windows its UTF-8 form with `\\?\` removed, `\` turned into `/` and
/// a `/` before a drive letter (`/C:/dir`), or `//server/share` for a UNC path.
fn uri_path_bytes(path: &Path) -> Vec<u8> {
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        path.as_os_str().as_bytes().to_vec()
    }
    #[cfg(not(unix))]
    {
        windows_uri_path(&path.to_string_lossy()).into_bytes()
    }
}

/// The URI path of a Windows path (see [`uri_path_bytes`]); a pure function of the text, so
/// that it is tested on every host.
#[cfg_attr(unix, allow(dead_code))]
fn windows_uri_path(p: &str) -> String {
    let p = p.replace('\\', "/");
    let p = if let Some(unc) = p.strip_prefix("//?/UNC/") {
        format!("//{unc}")
    } else if let Some(local) = p.strip_prefix("//?/") {
        local.to_string()
    } else {
        p
    };
    let b = p.as_bytes();
    if b.len() >= 2 && b[0].is_ascii_alphabetic() && b[1] == b':' {
        format!("/{p}")
    } else {
        p
    }
}

/// The `file://` URI of an absolute path: every byte outside RFC 3986's unreserved set, `/`
/// and (for a Windows drive, `file:///C:/dir`) `:` is percent-encoded (so spaces, `%`, `#`,
/// `?` and non-ASCII names survive).
pub fn file_uri(path: &Path) -> String {
    let mut s = String::from("file://");
    for b in uri_path_bytes(path) {
        if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'.' | b'_' | b'~' | b'/' | b':') {
            s.push(b as char);
        } else {
            s.push_str(&format!("%{b:02X}"));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::{file_uri, windows_uri_path};
    use std::path::Path;

    #[cfg(unix)]
    #[test]
    fn uri_encoding() {
        assert_eq!(
            file_uri(Path::new("/tmp/a b/100%/é/resources")),
            "file:///tmp/a%20b/100%25/%C3%A9/resources"
        );
    }

    #[cfg(windows)]
    #[test]
    fn uri_encoding() {
        assert_eq!(
            file_uri(Path::new(r"C:\Temp\a b\é\resources")),
            "file:///C:/Temp/a%20b/%C3%A9/resources"
        );
    }

    #[test]
    fn windows_paths_become_uri_paths() {
        for (path, want) in [
            (r"C:\Users\x\fmu-1\resources", "/C:/Users/x/fmu-1/resources"),
            (r"\\?\C:\Temp\fmu\resources", "/C:/Temp/fmu/resources"),
            (r"\\?\UNC\server\share\fmu", "//server/share/fmu"),
            (r"Z:\work\out", "/Z:/work/out"),
        ] {
            assert_eq!(windows_uri_path(path), want, "{path}");
        }
    }
}
