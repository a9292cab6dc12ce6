//! What `cascade-fmu build` writes into `resources/` for the controllers of a string, and
//! how the FMU reads it back: the parameter defaults (`controller.json`) and the dispatch
//! table (`dispatch_table.json`).

use design::{Config, DispatchTable};
use fmu_common::{GainsSpec, ResourceDefaults};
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
    /// Each DG's unit around its law, in string order: its double loop's gains and its
    /// line-drop compensation. DG 1's are the start values of the variable table (`dg_index`
    /// starts at 1); `system.json` and `microgrid.ssp` set each instance's own.
    pub units: Vec<UnitSpec>,
}

/// One DG's unit: the start values of `kp_v` … `u_max`, `R_line_comp`, `L_line_comp`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnitSpec {
    /// The double loop's gains (run in fidelity 3).
    pub inner: GainsSpec,
    /// Line-drop compensation, Ω and H: the DG's own line with
    /// `grid.line_drop_compensation`, else 0 (off).
    pub r_line_comp_ohm: f64,
    pub l_line_comp_h: f64,
}

impl UnitSpec {
    /// DG `i`'s unit in `cfg`, as the native simulation runs it (`sim::Plant::new`).
    pub fn of_config(cfg: &Config, i: usize) -> Result<UnitSpec, String> {
        let d = &cfg.dg[i];
        let on = cfg.grid.line_drop_compensation;
        Ok(UnitSpec {
            inner: GainsSpec::of_config(cfg, i)?,
            r_line_comp_ohm: if on { d.r_line_ohm } else { 0.0 },
            l_line_comp_h: if on { d.l_line_h } else { 0.0 },
        })
    }
}

fn default_w_psi() -> f64 {
    controller::PhaseRate::<f64>::off().w_psi_rad_s
}

impl ResourceDefaults for ControllerDefaults {
    const FILE: &'static str = DEFAULTS_FILE;
    const FORMAT: &'static str = "cascade-fmu controller defaults v2";

    fn format(&self) -> &str {
        &self.format
    }

    fn check(&self) -> Result<(), String> {
        if self.names.is_empty() || self.names.len() != self.p_max_w.len() {
            return Err("names and p_max_w must list the same DGs (at least one)".into());
        }
        if self.units.len() != self.names.len() {
            return Err("names and units must list the same DGs".into());
        }
        Ok(())
    }
}

impl ControllerDefaults {
    /// From a configuration; a `"double-loop"` DG needs its gains.
    pub fn from_config(cfg: &Config) -> Result<ControllerDefaults, String> {
        let g = &cfg.grid;
        let units = (0..cfg.dg.len())
            .map(|i| UnitSpec::of_config(cfg, i))
            .collect::<Result<Vec<_>, String>>()?;
        Ok(ControllerDefaults {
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
            units,
        })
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

    /// The start values of the unit's parameters: DG 1's.
    pub fn start_unit(&self) -> UnitSpec {
        self.units.first().copied().unwrap_or(UnitSpec {
            inner: GainsSpec::PLACEHOLDER,
            r_line_comp_ohm: 0.0,
            l_line_comp_h: 0.0,
        })
    }
}

/// A dispatch table file: only a regular file of at most `fmu_common::MAX_RESOURCE_BYTES`
/// (a `table_file` naming `/dev/zero` or a FIFO must fail, not exhaust memory or block the
/// importer).
pub(crate) fn read_table(dir: &Path, name: &str) -> Result<DispatchTable, String> {
    DispatchTable::from_json(&fmu_common::read_resource(dir, name)?)
        .map_err(|e| format!("{name}: {e}"))
}
