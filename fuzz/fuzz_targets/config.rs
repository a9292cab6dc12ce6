//! The configuration reader of `cascade-fmu` (`design::Config::from_toml_str`: TOML syntax,
//! types, then the validation) and the scenario reader (`sim::Scenario::from_toml_str`), and
//! what `cascade-fmu build` derives from a configuration that passed.
//!
//! Properties: no panic; every error is one line; a valid configuration gives controller
//! parameters the core accepts, a dispatch table (or a one-line error) that survives its JSON
//! round trip (written by `build`, read by DgController.fmu), resource files that read back the
//! same, and model descriptions.
#![no_main]

use cascaded_network::NetworkDefaults;
use controller::DgLaw;
use design::{Config, DispatchTable};
use dg_controller::ControllerDefaults;
use libfuzzer_sys::fuzz_target;
use sim::Scenario;

fn one_line(e: &dyn std::fmt::Display) {
    let s = e.to_string();
    assert!(!s.is_empty() && !s.contains('\n'), "not one line: {s:?}");
}

fn config(text: &str) {
    let cfg = match Config::from_toml_str(text) {
        Ok(c) => c,
        Err(e) => return one_line(&e),
    };
    for i in 0..cfg.dg.len() {
        for proportional in [false, true] {
            let p = cfg.params(i, proportional);
            if let Err(e) = DgLaw::new(p, cascade_fuzz::DT) {
                panic!("a valid configuration gives DG {i} parameters the core refuses: {e:?}");
            }
        }
        if let Err(e) = cfg.filter(i) {
            one_line(&e);
        }
    }
    match ControllerDefaults::from_config(&cfg) {
        Ok(defaults) => {
            assert_eq!(
                ControllerDefaults::from_json(&defaults.to_json()).as_ref(),
                Ok(&defaults),
                "resources/controller.json does not read back"
            );
            if let Err(e) = dg_controller::model_description(&defaults) {
                one_line(&e);
            }
        }
        Err(e) => one_line(&e),
    }
    match NetworkDefaults::from_config(&cfg) {
        Ok(d) => {
            assert_eq!(
                NetworkDefaults::from_json(&d.to_json()).as_ref(),
                Ok(&d),
                "resources/network.json does not read back"
            );
            if let Err(e) = cascaded_network::model_description(&d) {
                one_line(&e);
            }
        }
        Err(e) => one_line(&e),
    }
    match cfg.table() {
        Ok(t) => {
            let back = DispatchTable::from_json(&t.to_json())
                .unwrap_or_else(|e| panic!("the built table does not read back: {e}"));
            assert_eq!(back, t, "the dispatch table changed in its JSON round trip");
        }
        Err(e) => one_line(&e),
    }
    if let Err(e) = sim::Plant::new(cfg) {
        one_line(&e);
    }
}

fn scenario(text: &str) {
    let sc = match Scenario::from_toml_str(text) {
        Ok(s) => s,
        Err(e) => return one_line(&e),
    };
    let (v, w) = (110.0, std::f64::consts::TAU * 50.0);
    for (a, b, _) in sc.intervals() {
        assert!(a < b, "empty interval [{a}, {b})");
        let load = sc.load_at(a, v, w);
        assert!(
            load.r_ohm >= 0.0 && load.l_h >= 0.0,
            "load {load:?} at {a} s"
        );
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    config(text);
    scenario(text);
});
