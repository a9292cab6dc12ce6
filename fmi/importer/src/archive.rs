//! Safe extraction of `.fmu` (zip) archives.

use std::collections::HashSet;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Read};
use std::path::{Component, Path, PathBuf};

use crate::error::ImportError;

/// Limits against zip bombs, checked while extracting (on the bytes actually inflated, not only
/// on the sizes the archive declares).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ExtractLimits {
    /// Largest total uncompressed size of all entries (default 1 GiB).
    pub max_total_bytes: u64,
    /// Largest number of entries (default 100 000).
    pub max_entries: usize,
}

impl Default for ExtractLimits {
    fn default() -> Self {
        ExtractLimits {
            max_total_bytes: 1 << 30,
            max_entries: 100_000,
        }
    }
}

/// Checks an entry name and turns it into a relative path of normal components.
///
/// Refused: empty names, NUL bytes, backslashes (Windows separators that a zip library on
/// another system would honour), absolute paths, drive letters (`C:`), `..` components. `.` and
/// empty components (`a//b`, `./a`) are dropped. `Ok(None)` for a name that is only the root.
pub(crate) fn entry_path(name: &str) -> Result<Option<PathBuf>, String> {
    if name.is_empty() {
        return Err("empty name".into());
    }
    if name.contains('\0') {
        return Err("contains a NUL byte".into());
    }
    if name.contains('\\') {
        return Err("contains a backslash".into());
    }
    if name.starts_with('/') {
        return Err("is an absolute path".into());
    }
    let b = name.as_bytes();
    if b.len() >= 2 && b[0].is_ascii_alphabetic() && b[1] == b':' {
        return Err("starts with a drive letter".into());
    }
    let mut out = PathBuf::new();
    for part in name.split('/') {
        match part {
            "" | "." => {}
            ".." => return Err("contains a \"..\" component".into()),
            p => {
                // Belt and braces: the component must be one normal path component.
                let mut c = Path::new(p).components();
                match (c.next(), c.next()) {
                    (Some(Component::Normal(_)), None) => out.push(p),
                    _ => return Err(format!("has an invalid component \"{p}\"")),
                }
            }
        }
    }
    Ok(if out.as_os_str().is_empty() {
        None
    } else {
        Some(out)
    })
}

struct Planned {
    index: usize,
    path: PathBuf,
    is_dir: bool,
}

fn io_err<'a>(action: &'static str, path: &'a Path) -> impl FnOnce(io::Error) -> ImportError + 'a {
    move |source| ImportError::Io {
        action,
        path: path.to_path_buf(),
        source,
    }
}

/// Extracts `archive` into the existing, empty directory `dest`.
///
/// All entry names are checked before anything is written, so a refused archive writes
/// nothing. Symbolic links are refused; file modes from the archive are not applied (files are
/// created with the process umask, never setuid or executable).
pub(crate) fn extract(
    archive: &Path,
    dest: &Path,
    limits: &ExtractLimits,
) -> Result<(), ImportError> {
    let file = File::open(archive).map_err(io_err("opening", archive))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| ImportError::Archive {
        path: archive.to_path_buf(),
        message: e.to_string(),
    })?;
    if zip.len() > limits.max_entries {
        return Err(ImportError::ArchiveTooLarge {
            message: format!(
                "{} entries, more than the limit of {}",
                zip.len(),
                limits.max_entries
            ),
        });
    }

    // Pass 1: names, kinds and declared sizes, without inflating anything.
    let mut plan = Vec::with_capacity(zip.len());
    let mut seen = HashSet::new();
    let mut declared: u64 = 0;
    for index in 0..zip.len() {
        let entry = zip.by_index_raw(index).map_err(|e| ImportError::Archive {
            path: archive.to_path_buf(),
            message: format!("entry {index}: {e}"),
        })?;
        let raw_name = String::from_utf8_lossy(entry.name_raw()).into_owned();
        let name = match entry.name() {
            Ok(n) => n.into_owned(),
            Err(e) => {
                return Err(ImportError::UnsafeEntry {
                    entry: raw_name,
                    reason: format!("undecodable name: {e}"),
                })
            }
        };
        let unsafe_entry = |reason: String| ImportError::UnsafeEntry {
            entry: name.clone(),
            reason,
        };
        let mode_is_link = entry.unix_mode().is_some_and(|m| m & 0o170000 == 0o120000);
        if entry.is_symlink() || mode_is_link {
            return Err(unsafe_entry("is a symbolic link".into()));
        }
        if entry.encrypted() {
            return Err(unsafe_entry("is encrypted".into()));
        }
        let Some(path) = entry_path(&name).map_err(unsafe_entry)? else {
            continue;
        };
        // The zip crate's own check must agree (it also rejects what it considers unsafe).
        if entry.enclosed_name().is_none() {
            return Err(unsafe_entry(
                "resolves outside the extraction folder".into(),
            ));
        }
        let is_dir = entry.is_dir();
        if !seen.insert(path.clone()) && !is_dir {
            return Err(unsafe_entry("appears twice in the archive".into()));
        }
        declared = declared.saturating_add(entry.size());
        if declared > limits.max_total_bytes {
            return Err(ImportError::ArchiveTooLarge {
                message: format!(
                    "the entries declare more than {} bytes uncompressed",
                    limits.max_total_bytes
                ),
            });
        }
        plan.push(Planned {
            index,
            path,
            is_dir,
        });
    }

    // Pass 2: write, counting the bytes actually inflated.
    let root = fs::canonicalize(dest).map_err(io_err("resolving", dest))?;
    let mut written: u64 = 0;
    for p in plan {
        let target = root.join(&p.path);
        if p.is_dir {
            fs::create_dir_all(&target).map_err(io_err("creating directory", &target))?;
            check_inside(&root, &target, &p.path)?;
            continue;
        }
        let parent = target.parent().unwrap_or(&root).to_path_buf();
        fs::create_dir_all(&parent).map_err(io_err("creating directory", &parent))?;
        check_inside(&root, &parent, &p.path)?;
        let mut entry = zip.by_index(p.index).map_err(|e| ImportError::Archive {
            path: archive.to_path_buf(),
            message: format!("entry {}: {e}", p.path.display()),
        })?;
        // create_new: O_EXCL, which also refuses to follow an existing symbolic link.
        let mut out = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&target)
            .map_err(io_err("creating", &target))?;
        let remaining = limits.max_total_bytes - written;
        let n = io::copy(&mut (&mut entry).take(remaining + 1), &mut out).map_err(|e| {
            ImportError::Archive {
                path: archive.to_path_buf(),
                message: format!("inflating {}: {e}", p.path.display()),
            }
        })?;
        if n > remaining {
            return Err(ImportError::ArchiveTooLarge {
                message: format!(
                    "it inflates to more than {} bytes (at entry \"{}\")",
                    limits.max_total_bytes,
                    p.path.display()
                ),
            });
        }
        written += n;
    }
    Ok(())
}

fn check_inside(root: &Path, dir: &Path, entry: &Path) -> Result<(), ImportError> {
    let real = fs::canonicalize(dir).map_err(io_err("resolving", dir))?;
    if real.starts_with(root) {
        Ok(())
    } else {
        Err(ImportError::UnsafeEntry {
            entry: entry.display().to_string(),
            reason: "resolves outside the extraction folder".into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::entry_path;
    use std::path::PathBuf;

    #[test]
    fn entry_names() {
        assert_eq!(
            entry_path("binaries/linux64/x.so").unwrap(),
            Some(PathBuf::from("binaries/linux64/x.so"))
        );
        assert_eq!(entry_path("./a//b/").unwrap(), Some(PathBuf::from("a/b")));
        assert_eq!(entry_path("./").unwrap(), None);
        for bad in [
            "../../evil",
            "a/../../../evil",
            "a/..",
            "/abs/path",
            "C:/x",
            "c:x",
            "a\\..\\b",
            "",
            "a\0b",
        ] {
            assert!(entry_path(bad).is_err(), "{bad:?} accepted");
        }
    }
}
