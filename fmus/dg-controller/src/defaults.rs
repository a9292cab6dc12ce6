//! What `cascade-fmu build` writes into `resources/` for the controllers of a string, and
//! how the FMU reads it back: the parameter defaults (`controller.json`) and the dispatch
//! table (`dispatch_table.json`).

use design::{Config, DispatchTable};
use fmu_common::ResourceDefaults;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// File names inside `resources/`.
pub const TABLE_FILE: &str = "dispatch_table.json";
pub const DEFAULTS_FILE: &str = "controller.json";

/// The parameter defaults of a string, written to `resources/controller.json`: the start
/// values of the variable table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerDefaults {
    pub format: String,
    /// DG names in string order.
    pub names: Vec<String>,
    /// Ratings, W (proportional sharing uses `P_max,i / Σ P_max`).
    pub p_max_w: Vec<f64>,
    pub v_pcc_v: f64,
    pub f_min_hz: f64,
    pub f_max_hz: f64,
    pub h_hz_per_pu: f64,
    pub s_base_va: f64,
    pub w_c_rad_s: f64,
    pub i_min_a: f64,
    pub phi_min: f64,
    /// Phase-rate term (`controller::PhaseRate`): gain, 0 = off (absent in older files).
    #[serde(default)]
    pub k_psi: f64,
    /// Phase-rate term: corner of the angle filter, rad/s.
    #[serde(default = "default_w_psi")]
    pub w_psi_rad_s: f64,
}

fn default_w_psi() -> f64 {
    controller::PhaseRate::<f64>::off().w_psi_rad_s
}

impl ResourceDefaults for ControllerDefaults {
    const FILE: &'static str = DEFAULTS_FILE;
    const FORMAT: &'static str = "cascade-fmu controller defaults v1";

    fn format(&self) -> &str {
        &self.format
    }

    fn check(&self) -> Result<(), String> {
        if self.names.is_empty() || self.names.len() != self.p_max_w.len() {
            return Err("names and p_max_w must list the same DGs (at least one)".into());
        }
        Ok(())
    }
}

impl ControllerDefaults {
    pub fn from_config(cfg: &Config) -> ControllerDefaults {
        let g = &cfg.grid;
        ControllerDefaults {
            format: Self::FORMAT.into(),
            names: cfg.dg.iter().map(|d| d.name.clone()).collect(),
            p_max_w: cfg.dg.iter().map(|d| d.p_max_w).collect(),
            v_pcc_v: g.v_pcc_v,
            f_min_hz: g.f_min_hz,
            f_max_hz: g.f_max_hz,
            h_hz_per_pu: g.h_hz_per_pu,
            s_base_va: g.s_base_va,
            w_c_rad_s: g.w_c_rad_s,
            i_min_a: cfg.i_min_a(),
            phi_min: g.phi_min,
            k_psi: g.k_psi,
            w_psi_rad_s: g.w_psi_rad_s,
        }
    }

    /// `resources/controller.json` read back (see `fmu_common::defaults_from_json`).
    pub fn from_json(text: &str) -> Result<ControllerDefaults, String> {
        fmu_common::defaults_from_json(text)
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("serialisable")
    }

    /// The number of DGs in the string.
    pub fn n(&self) -> usize {
        self.names.len()
    }
}

/// A dispatch table file: only a regular file of at most `fmu_common::MAX_RESOURCE_BYTES`
/// (a `table_file` naming `/dev/zero` or a FIFO must fail, not exhaust memory or block the
/// importer).
pub(crate) fn read_table(dir: &Path, name: &str) -> Result<DispatchTable, String> {
    DispatchTable::from_json(&fmu_common::read_resource(dir, name)?)
        .map_err(|e| format!("{name}: {e}"))
}
