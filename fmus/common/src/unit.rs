//! A DG's double-loop gains as both FMUs' resources hold them ([`GainsSpec`]): DgController.fmu
//! runs the loop with them (fidelity 3), CascadedNetwork.fmu builds the closed loop's Thevenin
//! equivalent from them (phasor fidelity, `source_k = 2`). One reading of the configuration
//! ([`GainsSpec::of_config`]) for both, so that they hold the same numbers.

use crate::Range;
use controller::InnerGains;
use design::{Config, DgModel};
use serde::{Deserialize, Serialize};

/// [`InnerGains`] in JSON: `u_max_v` absent or `null` is `+∞` (no limit; JSON has no infinity).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainsSpec {
    pub kp_v_a_per_v: f64,
    pub kr_v_a_per_vs: f64,
    pub w_r_rad_s: f64,
    pub kp_i_v_per_a: f64,
    pub k_ff_i: f64,
    pub k_ff_v: f64,
    #[serde(default)]
    pub u_max_v: Option<f64>,
}

impl GainsSpec {
    /// The start values of a DG for which the configuration designs no double loop and whose
    /// filter admits none (no capacitor, say): valid gains (so that a fidelity that does not
    /// run the loop is not refused for them) that regulate nothing useful: no voltage loop,
    /// a unit current loop, both feed-forwards.
    pub const PLACEHOLDER: GainsSpec = GainsSpec {
        kp_v_a_per_v: 0.0,
        kr_v_a_per_vs: 0.0,
        w_r_rad_s: 0.0,
        kp_i_v_per_a: 1.0,
        k_ff_i: 1.0,
        k_ff_v: 1.0,
        u_max_v: None,
    };

    /// The FMI name (both FMUs, before any `_k`) of the gain `controller::InnerError` names.
    pub fn fmi_name(field: &str) -> &str {
        match field {
            "kp_v_a_per_v" => "kp_v",
            "kr_v_a_per_vs" => "kr_v",
            "w_r_rad_s" => "w_r",
            "kp_i_v_per_a" => "kp_i",
            "u_max_v" => "u_max",
            other => other,
        }
    }

    /// The range of each gain (`InnerGains::validate`'s rules), which both FMUs' rows declare
    /// and check when set: `kp_v`, `kr_v`, `w_r` finite and `>= 0`, `kp_i > 0`, the
    /// feed-forwards in `[0, 1]`, `u_max > 0` or `INF`.
    pub const KP_V: Range = Range::NON_NEGATIVE;
    pub const KR_V: Range = Range::NON_NEGATIVE;
    pub const W_R: Range = Range::NON_NEGATIVE;
    pub const KP_I: Range = Range::POSITIVE;
    pub const K_FF_I: Range = Range::UNIT;
    pub const K_FF_V: Range = Range::UNIT;
    pub const U_MAX: Range = Range::POSITIVE_OR_INF;

    /// The range of the gain (or line-drop value) `controller::InnerError` names.
    pub fn range_of(field: &str) -> Range {
        match field {
            "kp_v_a_per_v" => Self::KP_V,
            "kr_v_a_per_vs" => Self::KR_V,
            "w_r_rad_s" => Self::W_R,
            "kp_i_v_per_a" => Self::KP_I,
            "k_ff_i" => Self::K_FF_I,
            "k_ff_v" => Self::K_FF_V,
            "u_max_v" => Self::U_MAX,
            _ => Range::NON_NEGATIVE,
        }
    }

    /// What the range check (`InnerGains::validate`) asks of the gain it names.
    pub fn range(field: &str) -> &'static str {
        Self::range_of(field).what
    }

    pub fn of(g: &InnerGains<f64>) -> GainsSpec {
        GainsSpec {
            kp_v_a_per_v: g.kp_v_a_per_v,
            kr_v_a_per_vs: g.kr_v_a_per_vs,
            w_r_rad_s: g.w_r_rad_s,
            kp_i_v_per_a: g.kp_i_v_per_a,
            k_ff_i: g.k_ff_i,
            k_ff_v: g.k_ff_v,
            u_max_v: g.u_max_v.is_finite().then_some(g.u_max_v),
        }
    }

    pub fn gains(&self) -> InnerGains<f64> {
        InnerGains {
            kp_v_a_per_v: self.kp_v_a_per_v,
            kr_v_a_per_vs: self.kr_v_a_per_vs,
            w_r_rad_s: self.w_r_rad_s,
            kp_i_v_per_a: self.kp_i_v_per_a,
            k_ff_i: self.k_ff_i,
            k_ff_v: self.k_ff_v,
            u_max_v: self.u_max_v.unwrap_or(f64::INFINITY),
        }
    }

    /// DG `i`'s gains: `Config::inner_gains(i)` (designed at the DSP's rate, or
    /// `[grid.inner]`'s), the same as the native simulation's. A `"double-loop"` DG whose gains
    /// cannot be made is an error; for any other DG they are only start values, and
    /// [`PLACEHOLDER`](Self::PLACEHOLDER) stands in when its filter admits no design.
    pub fn of_config(cfg: &Config, i: usize) -> Result<GainsSpec, String> {
        match cfg.inner_gains(i) {
            Ok(g) => Ok(GainsSpec::of(&g)),
            Err(e) if cfg.dg_model(i) == DgModel::DoubleLoop => Err(e.to_string()),
            Err(_) => Ok(GainsSpec::PLACEHOLDER),
        }
    }
}

impl Default for GainsSpec {
    fn default() -> Self {
        GainsSpec::PLACEHOLDER
    }
}

/// Whether any DG of `cfg` runs a double loop.
pub fn any_double_loop(cfg: &Config) -> bool {
    (0..cfg.dg.len()).any(|i| cfg.dg_model(i) == DgModel::DoubleLoop)
}
