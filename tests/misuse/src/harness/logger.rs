//! The rules for what the FMU logs: every logger call well formed and no importer text used as
//! a printf format ([`check_records`]), and a non-OK status explained by a message
//! ([`explained`]).

use std::ffi::c_void;

use fmu_test_support::LogRecord;

use super::status::{status_name, DISCARD, ERROR, FATAL, WARNING};

/// The texts among `texts` that contain a `%`.
pub(super) fn tainted<'a>(texts: impl IntoIterator<Item = Option<&'a [u8]>>) -> Vec<String> {
    texts
        .into_iter()
        .flatten()
        .filter(|t| t.contains(&b'%'))
        .map(|t| String::from_utf8_lossy(t).into_owned())
        .collect()
}

/// What every logger call must look like: the instance's `componentEnvironment` passed back,
/// `instanceName` exactly as given to `fmi2Instantiate` (even with format characters in it), a
/// category, a message, and a status that is an `fmi2Status`.
///
/// And no importer text used as a format: `message` is a printf format (FMI 2.0 §2.1.5), so text
/// the importer supplied — the instance name, a string value, a category name — must reach it
/// escaped or as an argument. `tainted` lists such texts containing `%`; if one appears in the
/// raw format but not in the formatted message, printf interpreted it.
pub fn check_records(
    records: &[LogRecord],
    name: Option<&[u8]>,
    env: *mut c_void,
    tainted: &[String],
) -> Result<(), String> {
    for r in records {
        let msg = r.message.as_deref().unwrap_or("<NULL>");
        if r.env != env as usize {
            return Err(format!(
                "logger called with componentEnvironment {:#x}, not the instance's {:#x} ({msg})",
                r.env, env as usize
            ));
        }
        if let Some(name) = name {
            let want = String::from_utf8_lossy(name);
            if r.instance_name.as_deref() != Some(&*want) {
                return Err(format!(
                    "logger called with instanceName {:?}, expected {want:?} ({msg})",
                    r.instance_name
                ));
            }
        }
        if r.category.is_none() {
            return Err(format!("logger called with a NULL category ({msg})"));
        }
        if !(0..=5).contains(&r.status) {
            return Err(format!(
                "logger called with status {}, not an fmi2Status ({msg})",
                r.status
            ));
        }
        let (Some(raw), Some(formatted)) = (r.raw_format.as_deref(), r.message.as_deref()) else {
            return Err("logger called with a NULL message".into());
        };
        for t in tainted {
            if raw.contains(t.as_str()) && !formatted.contains(t.as_str()) {
                return Err(format!(
                    "the importer's text {t:?} was used as (part of) the printf format: {raw:?} printed as {formatted:?}"
                ));
            }
        }
    }
    Ok(())
}

/// A non-OK status must have been explained through the logger: `fmi2Warning`, `fmi2Error` and
/// `fmi2Fatal` always ("function logger was called", FMI 2.0 §2.1.3), `fmi2Discard` when the
/// instance was created with `loggingOn = fmi2True` ("if the FMU was called in debug mode").
pub fn explained(
    what: &str,
    got: i32,
    records: &[LogRecord],
    logging_on: bool,
) -> Result<(), String> {
    let needs = match got {
        WARNING | ERROR | FATAL => true,
        DISCARD => logging_on,
        _ => false,
    };
    if needs && !records.iter().any(|r| r.status == got) {
        return Err(format!(
            "{what} returned {} without a logged message with that status{}",
            status_name(got),
            if records.is_empty() {
                String::new()
            } else {
                format!(
                    " (logged: {})",
                    records
                        .iter()
                        .map(|r| format!(
                            "[{}] {}",
                            status_name(r.status),
                            r.message.as_deref().unwrap_or("")
                        ))
                        .collect::<Vec<_>>()
                        .join(" | ")
                )
            }
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::harness::OK;
    use std::ptr;

    fn record(raw: &str, formatted: &str) -> LogRecord {
        LogRecord {
            env: 0,
            instance_name: Some("n".into()),
            status: 0,
            category: Some("c".into()),
            message: Some(formatted.into()),
            raw_format: Some(raw.into()),
        }
    }

    #[test]
    fn importer_text_as_format_is_detected() {
        let t = vec!["%d%x".to_string(), "100%".to_string()];
        let ok =
            |raw: &str, f: &str| check_records(&[record(raw, f)], Some(b"n"), ptr::null_mut(), &t);
        // Escaped, or passed as an argument: fine.
        assert!(ok("value %%d%%x refused", "value %d%x refused").is_ok());
        assert!(ok("value %s refused", "value %d%x refused").is_ok());
        assert!(ok("at 100%% load", "at 100% load").is_ok());
        assert!(ok("step %d done", "step 3 done").is_ok());
        // Used as the format: printf consumed it.
        assert!(ok("value %d%x refused", "value 0 7f refused").is_err());
    }

    #[test]
    fn explanation_rules() {
        let rec = |status| LogRecord {
            env: 0,
            instance_name: None,
            status,
            category: None,
            message: Some("m".into()),
            raw_format: Some("m".into()),
        };
        assert!(explained("f", OK, &[], false).is_ok());
        assert!(explained("f", ERROR, &[], false).is_err());
        assert!(explained("f", ERROR, &[rec(WARNING)], false).is_err());
        assert!(explained("f", ERROR, &[rec(ERROR)], false).is_ok());
        assert!(explained("f", DISCARD, &[], false).is_ok());
        assert!(explained("f", DISCARD, &[], true).is_err());
    }
}
