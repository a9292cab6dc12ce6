//! Reading the FMU's resources: files of at most [`MAX_RESOURCE_BYTES`] ([`read_resource`]),
//! and the JSON defaults that `cascade-fmu build` writes for an FMU ([`ResourceDefaults`],
//! [`read_defaults`]): one reader for both FMUs' files.

use serde::de::DeserializeOwned;
use std::path::Path;

/// The largest resource file read, bytes (a dispatch table at `design::table::MAX_SEGMENTS`
/// breakpoints for 100 DGs is about 130 MB).
pub const MAX_RESOURCE_BYTES: u64 = 256 << 20;

/// Reads a text file of the FMU's resources (or a file a parameter names): a regular file of at
/// most [`MAX_RESOURCE_BYTES`]. A device, FIFO or folder (e.g. a parameter `"/dev/zero"`) is
/// refused before it is opened, so that a wrong path cannot make the FMU block, or allocate
/// without bound, inside the importer's process.
pub fn read_resource(dir: &Path, name: &str) -> Result<String, String> {
    use std::io::Read;
    let p = dir.join(name);
    let fail = |e: &dyn std::fmt::Display| format!("cannot read {}: {e}", p.display());
    let meta = std::fs::metadata(&p).map_err(|e| fail(&e))?;
    if !meta.is_file() {
        return Err(fail(&"not a regular file"));
    }
    if meta.len() > MAX_RESOURCE_BYTES {
        return Err(fail(&format!(
            "{} bytes, more than the {MAX_RESOURCE_BYTES} a resource may have",
            meta.len()
        )));
    }
    let mut text = String::new();
    std::fs::File::open(&p)
        .map_err(|e| fail(&e))?
        .take(MAX_RESOURCE_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(|e| fail(&e))?;
    if text.len() as u64 > MAX_RESOURCE_BYTES {
        return Err(fail(&"it grew beyond the size limit while it was read"));
    }
    Ok(text)
}

/// An FMU's defaults in `resources/` (the start values of its variable table, from the
/// configuration it was built from): a JSON object with a `format` tag.
pub trait ResourceDefaults: DeserializeOwned {
    /// The file's name in `resources/`.
    const FILE: &'static str;
    /// The tag the file's `format` field holds.
    const FORMAT: &'static str;
    /// The `format` field as read.
    fn format(&self) -> &str;
    /// What the file must satisfy beyond its format (its lists describe the same DGs, say).
    fn check(&self) -> Result<(), String>;
}

/// Parses the text of a defaults file: the JSON, the format tag, then
/// [`ResourceDefaults::check`].
pub fn defaults_from_json<D: ResourceDefaults>(text: &str) -> Result<D, String> {
    let d: D = serde_json::from_str(text).map_err(|e| e.to_string())?;
    if d.format() != D::FORMAT {
        return Err(format!(
            "format `{}` is not `{}`",
            design::config::one_line(d.format()),
            D::FORMAT
        ));
    }
    d.check()?;
    Ok(d)
}

/// `resources/<D::FILE>` of the folder the importer named, and that folder; an error names
/// the file.
pub fn read_defaults<D: ResourceDefaults>(
    resource_dir: Option<&Path>,
) -> Result<(&Path, D), String> {
    let dir = resource_dir.ok_or("no fmuResourceLocation given: resources/ is needed")?;
    let d = defaults_from_json(&read_resource(dir, D::FILE)?)
        .map_err(|e| format!("resources/{}: {e}", D::FILE))?;
    Ok((dir, d))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_small_regular_files_are_read() {
        let dir = std::env::temp_dir().join(format!("fmu-common-res-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("ok.json"), "{\"a\": 1}").unwrap();
        assert_eq!(read_resource(&dir, "ok.json").unwrap(), "{\"a\": 1}");
        for bad in ["/dev/zero", "/dev/null", "/", "."] {
            let e = read_resource(&dir, bad).unwrap_err();
            assert!(e.contains("not a regular file"), "{bad}: {e}");
        }
        let e = read_resource(&dir, "missing.json").unwrap_err();
        assert!(
            e.contains("cannot read") && e.contains("missing.json"),
            "{e}"
        );
        let big = std::fs::File::create(dir.join("big.json")).unwrap();
        big.set_len(MAX_RESOURCE_BYTES + 1).unwrap();
        let e = read_resource(&dir, "big.json").unwrap_err();
        assert!(e.contains("more than the"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[derive(Debug, PartialEq, serde::Deserialize)]
    struct Demo {
        format: String,
        dgs: Vec<String>,
    }

    impl ResourceDefaults for Demo {
        const FILE: &'static str = "demo.json";
        const FORMAT: &'static str = "demo v1";
        fn format(&self) -> &str {
            &self.format
        }
        fn check(&self) -> Result<(), String> {
            if self.dgs.is_empty() {
                return Err("at least one DG".into());
            }
            Ok(())
        }
    }

    #[test]
    fn defaults_are_checked_for_their_format_then_by_their_type() {
        let ok = r#"{"format": "demo v1", "dgs": ["a"]}"#;
        assert_eq!(
            defaults_from_json::<Demo>(ok),
            Ok(Demo {
                format: "demo v1".into(),
                dgs: vec!["a".into()]
            })
        );
        // A control character in the tag is shown escaped: the message stays one line.
        let e = defaults_from_json::<Demo>(r#"{"format": "demo\nv2", "dgs": ["a"]}"#);
        assert_eq!(e, Err("format `demo\\nv2` is not `demo v1`".into()));
        let e = defaults_from_json::<Demo>(r#"{"format": "demo v1", "dgs": []}"#);
        assert_eq!(e, Err("at least one DG".into()));
        assert!(defaults_from_json::<Demo>("{").is_err());

        let e = read_defaults::<Demo>(None).unwrap_err();
        assert_eq!(e, "no fmuResourceLocation given: resources/ is needed");
        let dir = std::env::temp_dir().join(format!("fmu-common-def-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = read_defaults::<Demo>(Some(&dir)).unwrap_err();
        assert!(
            e.starts_with("cannot read") && e.contains("demo.json"),
            "{e}"
        );
        std::fs::write(dir.join("demo.json"), r#"{"format": "demo v1", "dgs": []}"#).unwrap();
        let e = read_defaults::<Demo>(Some(&dir)).unwrap_err();
        assert_eq!(e, "resources/demo.json: at least one DG");
        std::fs::write(dir.join("demo.json"), ok).unwrap();
        let (at, d) = read_defaults::<Demo>(Some(&dir)).unwrap();
        assert_eq!((at, d.dgs.len()), (dir.as_path(), 1));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
