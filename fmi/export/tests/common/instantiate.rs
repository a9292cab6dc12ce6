//! fmi2Instantiate: refusals and the resource location.

use std::path::PathBuf;
use std::ptr;

use super::*;

fn refused(
    api: &Api,
    name: Option<&str>,
    fmu_type: fmi2Type,
    guid: Option<&str>,
    resource: Option<&str>,
) -> Vec<String> {
    match Fmu::try_with(api, name, fmu_type, guid, resource, false) {
        Ok(_) => panic!("instantiate should have failed"),
        Err(log) => {
            let recs = log.records();
            assert!(recs.iter().all(|r| r.env == log.env() as usize));
            log.messages()
        }
    }
}

pub fn failure_modes(api: &Api) {
    let m = refused(api, Some("me"), fmi2ModelExchange, Some(GUID), None);
    assert!(
        m.iter()
            .any(|m| m.contains("implements only Co-Simulation")),
        "{m:?}"
    );
    let m = refused(api, Some("x"), 7, Some(GUID), None);
    assert!(m.iter().any(|m| m.contains("not an fmi2Type")), "{m:?}");
    let m = refused(api, Some("g"), fmi2CoSimulation, Some("{wrong}"), None);
    assert!(
        m.iter()
            .any(|m| m.contains("\"{wrong}\" does not match") && m.contains(GUID)),
        "{m:?}"
    );
    let m = refused(api, Some("g"), fmi2CoSimulation, None, None);
    assert!(m.iter().any(|m| m.contains("fmuGUID is NULL")), "{m:?}");
    let m = refused(api, None, fmi2CoSimulation, Some(GUID), None);
    assert!(
        m.iter().any(|m| m.contains("instanceName is NULL")),
        "{m:?}"
    );
    let m = refused(api, Some(""), fmi2CoSimulation, Some(GUID), None);
    assert!(
        m.iter().any(|m| m.contains("instanceName is empty")),
        "{m:?}"
    );
    // FMI 2.0: at least one character that is no white space.
    let m = refused(api, Some(" \t\n "), fmi2CoSimulation, Some(GUID), None);
    assert!(
        m.iter()
            .any(|m| m.contains("instanceName has no character other than white space")),
        "{m:?}"
    );
    let m = refused(
        api,
        Some("r"),
        fmi2CoSimulation,
        Some(GUID),
        Some("file:///no/such/dir/resources"),
    );
    assert!(
        m.iter()
            .any(|m| m.contains("resource directory /no/such/dir/resources does not exist")),
        "{m:?}"
    );
    // A panic in the model's constructor: NULL, reported as fatal.
    let log = Fmu::try_with(
        api,
        Some("panic-in-instantiate"),
        fmi2CoSimulation,
        Some(GUID),
        None,
        false,
    )
    .err()
    .expect("must fail");
    let r = log.records();
    assert_eq!(r.len(), 1, "{r:?}");
    assert_eq!(r[0].status, fmi2Fatal);
    assert_eq!(r[0].category.as_deref(), Some("logStatusFatal"));
    assert!(r[0]
        .message
        .as_deref()
        .unwrap()
        .contains("fmi2Instantiate: panic in the FMU: injected panic in instantiate"));
    // NULL callbacks: NULL, no crash.
    let name = cstring("n");
    let guid = cstring(GUID);
    // SAFETY: NULL callbacks on purpose.
    let c = unsafe {
        (api.instantiate)(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            ptr::null(),
            ptr::null(),
            fmi2False,
            fmi2False,
        )
    };
    assert!(c.is_null());
}

fn percent_encode(path: &str) -> String {
    let mut out = String::new();
    for b in path.bytes() {
        match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'/' | b'-' | b'_' | b'.' | b'~' => {
                out.push(b as char)
            }
            _ => out.push_str(&format!("%{b:02X}")),
        }
    }
    out
}

pub fn resource_location_decoding(api: &Api) {
    let dir: PathBuf = std::env::temp_dir().join(format!(
        "fmi-export test {}-{:?} 100% é",
        std::process::id(),
        std::thread::current().id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.to_str().unwrap().to_string();
    let encoded = percent_encode(&path);
    for uri in [
        format!("file://{encoded}"),
        format!("file:{encoded}"),
        format!("file://localhost{encoded}/"),
    ] {
        let f = Fmu::try_with(
            api,
            Some("res"),
            fmi2CoSimulation,
            Some(GUID),
            Some(&uri),
            false,
        )
        .unwrap_or_else(|log| panic!("{uri}: {:?}", log.messages()));
        f.init();
        let (s, got) = f.string(VR_RESOURCE_DIR);
        assert_eq!(s, fmi2OK);
        let got = got.unwrap();
        assert_eq!(got.trim_end_matches('/'), path, "{uri}");
        assert!(f.log.records().is_empty());
    }
    // Not a file URI: a warning, and the model gets no directory.
    let f = Fmu::try_with(
        api,
        Some("res"),
        fmi2CoSimulation,
        Some(GUID),
        Some("http://example.org/r"),
        false,
    )
    .unwrap_or_else(|log| panic!("{:?}", log.messages()));
    f.init();
    assert_eq!(f.string(VR_RESOURCE_DIR), (fmi2OK, Some(String::new())));
    let recs = f.log.records();
    assert_eq!(recs.len(), 1);
    assert_eq!(recs[0].status, fmi2Warning);
    assert!(recs[0]
        .message
        .as_deref()
        .unwrap()
        .contains("is not a file: URI"));
    std::fs::remove_dir_all(&dir).unwrap();
}
