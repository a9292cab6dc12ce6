//! The microgrid configuration file (TOML), `docs/design.md` §2. Units are SI and in the key names;
//! unknown keys and bad values are refused with a message naming the key.

use crate::cost::Cost;
use crate::dispatch::{Problem, Unit};
use crate::inner::{Band, InnerSpec, LcFilter};
use crate::table::DispatchTable;
use controller::{InnerGains, Params, PhaseRate, Scheme};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;

/// A configuration error: the key (`grid.h_hz_per_pu`, `dg[1].cost.a`, …) and what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    pub key: String,
    pub message: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.key.is_empty() {
            f.write_str(&self.message)
        } else {
            write!(f, "{}: {}", self.key, self.message)
        }
    }
}

impl std::error::Error for ConfigError {}

fn fail<T>(key: impl Into<String>, message: impl Into<String>) -> Result<T, ConfigError> {
    Err(ConfigError {
        key: key.into(),
        message: message.into(),
    })
}

/// `[grid]`: what all DGs share.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    /// Rated PCC voltage, V RMS.
    pub v_pcc_v: f64,
    pub f_min_hz: f64,
    pub f_max_hz: f64,
    /// Frequency gain, Hz per unit of `s_base_va`.
    pub h_hz_per_pu: f64,
    /// Base power of the per-unit frequency law, VA.
    pub s_base_va: f64,
    /// Power filter cut-off `w_c`, rad/s.
    pub w_c_rad_s: f64,
    /// Minimum-current guard, A RMS. Default: 1 % of the rated current `Σ P_max / V_PCC`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub i_min_a: Option<f64>,
    /// Floor of `φ` in the frequency law. Default 1e-3.
    #[serde(default = "default_phi_min")]
    pub phi_min: f64,
    /// Nominal frequency at which reactances are quoted, Hz. Default: the middle of
    /// `[f_min_hz, f_max_hz]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub f_nom_hz: Option<f64>,
    /// Tolerance of dispatch tables for costs whose share curves are not piecewise linear, W.
    #[serde(default = "default_table_tol")]
    pub table_tol_w: f64,
    /// How every DG's inverter is modelled (overridden per DG); see [`DgModel`]. Default:
    /// [`DgModel::DEFAULT`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dg_model: Option<DgModel>,
    /// The older name of `dg_model`: `true` is `"ideal"`, `false` is `"open-loop"`. Refused
    /// together with `dg_model`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inner_voltage_loop: Option<bool>,
    /// Each DG adds its own line's drop, computed from the string current it measures, to its
    /// voltage reference, so that the load sees `V_PCC` (`docs/design.md` §3.6). Default
    /// `false`: the paper's scheme.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub line_drop_compensation: bool,
    /// Gain of the optional phase-rate term `k_ψ` (see `controller::PhaseRate`), in `[0, 1)`.
    /// Default 0: the paper's law.
    #[serde(default)]
    pub k_psi: f64,
    /// Corner of the phase-rate term's angle filter `w_ψ`, rad/s. Default 10.
    #[serde(default = "default_w_psi")]
    pub w_psi_rad_s: f64,
    /// The double loop of every `"double-loop"` DG: its design targets, or gains given
    /// outright (`[grid.inner]`, `docs/design.md` §3.5).
    #[serde(default, skip_serializing_if = "InnerSpecToml::is_empty")]
    pub inner: InnerSpecToml,
    /// Default LC filter of every DG (overridden per DG).
    #[serde(flatten)]
    pub filter: FilterSpec,
}

/// `[grid.inner]`: overrides of `design::inner::InnerSpec`'s targets (each optional), or the
/// three gains `kp_v_a_per_v`, `kr_v_a_per_vs`, `kp_i_v_per_a` given together instead of
/// designed (then checked, not designed).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InnerSpecToml {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pm_i_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay_samples: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bandwidth_ratio: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau_r_cycles: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub w_r_rad_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_ff_i: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_ff_v: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u_max_v: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zeta_min: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pm_v_min_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kp_v_a_per_v: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kr_v_a_per_vs: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kp_i_v_per_a: Option<f64>,
}

impl InnerSpecToml {
    pub fn is_empty(&self) -> bool {
        *self == InnerSpecToml::default()
    }

    /// The design targets: the defaults with this table's overrides, in the band `band`.
    pub fn spec(&self, band: Band) -> InnerSpec {
        let d = InnerSpec::default();
        InnerSpec {
            pm_i_deg: self.pm_i_deg.unwrap_or(d.pm_i_deg),
            delay_samples: self.delay_samples.unwrap_or(d.delay_samples),
            bandwidth_ratio: self.bandwidth_ratio.unwrap_or(d.bandwidth_ratio),
            tau_r_cycles: self.tau_r_cycles.unwrap_or(d.tau_r_cycles),
            w_r_rad_s: self.w_r_rad_s.unwrap_or(d.w_r_rad_s),
            k_ff_i: self.k_ff_i.unwrap_or(d.k_ff_i),
            k_ff_v: self.k_ff_v.unwrap_or(d.k_ff_v),
            u_max_v: self.u_max_v.unwrap_or(d.u_max_v),
            band,
            zeta_min: self.zeta_min.unwrap_or(d.zeta_min),
            pm_v_min_deg: self.pm_v_min_deg.unwrap_or(d.pm_v_min_deg),
        }
    }
}

/// How a DG's inverter is modelled (`docs/design.md` §3.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DgModel {
    /// The paper's DG unit: a voltage-source inverter whose double loop (`controller::inner`,
    /// gains from `design::inner`) regulates its output voltage behind the LC filter.
    DoubleLoop,
    /// An ideal voltage loop: the output voltage is the reference; the filter is inside the
    /// loop and absent from the network.
    Ideal,
    /// An averaged inverter without voltage control: the bridge voltage is the reference, and
    /// the filter's `R_f`, `L_f` sit in the string (`docs/design.md` §11.1).
    OpenLoop,
}

impl DgModel {
    /// The model of a DG when the configuration names none: the paper's DG unit.
    pub const DEFAULT: DgModel = DgModel::DoubleLoop;

    /// The configuration's name of the model.
    pub fn name(self) -> &'static str {
        match self {
            DgModel::DoubleLoop => "double-loop",
            DgModel::Ideal => "ideal",
            DgModel::OpenLoop => "open-loop",
        }
    }
}

/// The output LC filter of a DG (Fig. 4): `L_f`, `R_f` in series, `C_f` with damping `R_d`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilterSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub l_f_h: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r_f_ohm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_f_f: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r_d_ohm: Option<f64>,
}

/// A cost in the file: `{ a, b, c }` (quadratic), `{ piecewise = [[P, C], ..] }` or
/// `{ poly = [c0, c1, ..] }`; P in W.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub piecewise: Option<Vec<[f64; 2]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub poly: Option<Vec<f64>>,
}

/// `[[dg]]`: one DG, in string order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DgSpec {
    pub name: String,
    pub cost: CostSpec,
    #[serde(default)]
    pub p_min_w: f64,
    pub p_max_w: f64,
    /// Reactive power rating, var. Default: `p_max_w`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q_max_var: Option<f64>,
    #[serde(default)]
    pub l_line_h: f64,
    #[serde(default)]
    pub r_line_ohm: f64,
    /// This DG's model, over `grid.dg_model`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dg_model: Option<DgModel>,
    #[serde(flatten)]
    pub filter: FilterSpec,
}

/// A whole microgrid configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    pub grid: Grid,
    pub dg: Vec<DgSpec>,
}

fn default_phi_min() -> f64 {
    1e-3
}

fn default_w_psi() -> f64 {
    10.0
}

fn default_table_tol() -> f64 {
    1e-3
}

/// The filter values of one DG after defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Filter {
    pub l_f_h: f64,
    pub r_f_ohm: f64,
    pub c_f_f: f64,
    pub r_d_ohm: f64,
}

impl CostSpec {
    fn to_cost(&self, key: &str) -> Result<Cost, ConfigError> {
        let quad = self.a.is_some() || self.b.is_some() || self.c.is_some();
        let forms = [quad, self.piecewise.is_some(), self.poly.is_some()];
        if forms.iter().filter(|&&x| x).count() != 1 {
            return fail(
                key,
                "give exactly one of { a, b, c } (quadratic), piecewise = [[P, C], ..] \
                 or poly = [c0, c1, ..]",
            );
        }
        if let Some(points) = &self.piecewise {
            return Ok(Cost::PiecewiseLinear {
                points: points.iter().map(|p| (p[0], p[1])).collect(),
            });
        }
        if let Some(coeffs) = &self.poly {
            return Ok(Cost::Polynomial {
                coeffs: coeffs.clone(),
            });
        }
        match self.a {
            None => fail(
                format!("{key}.a"),
                "missing: the quadratic coefficient is needed",
            ),
            Some(a) => Ok(Cost::Quadratic {
                a,
                b: self.b.unwrap_or(0.0),
                c: self.c.unwrap_or(0.0),
            }),
        }
    }
}

fn finite(x: f64, key: &str) -> Result<(), ConfigError> {
    if x.is_finite() {
        Ok(())
    } else {
        fail(key, format!("{x} is not a finite number"))
    }
}

fn positive(x: f64, key: &str) -> Result<(), ConfigError> {
    finite(x, key)?;
    if x > 0.0 {
        Ok(())
    } else {
        fail(key, format!("{x} must be > 0"))
    }
}

fn non_negative(x: f64, key: &str) -> Result<(), ConfigError> {
    finite(x, key)?;
    if x >= 0.0 {
        Ok(())
    } else {
        fail(key, format!("{x} must be >= 0"))
    }
}

impl FilterSpec {
    fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        let fields = [
            (self.l_f_h, "l_f_h"),
            (self.r_f_ohm, "r_f_ohm"),
            (self.c_f_f, "c_f_f"),
            (self.r_d_ohm, "r_d_ohm"),
        ];
        for (v, name) in fields {
            if let Some(v) = v {
                non_negative(v, &format!("{prefix}{name}"))?;
            }
        }
        Ok(())
    }
}

impl Config {
    /// Parses and validates a configuration.
    pub fn from_toml_str(text: &str) -> Result<Config, ConfigError> {
        let cfg: Config = parse_toml(text)?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Reads, parses and validates a configuration file.
    pub fn from_file(path: &Path) -> Result<Config, ConfigError> {
        Self::from_toml_str(&read_text(path)?)
    }

    /// Checks every value; the first problem is reported with its key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let g = &self.grid;
        positive(g.v_pcc_v, "grid.v_pcc_v")?;
        positive(g.f_min_hz, "grid.f_min_hz")?;
        finite(g.f_max_hz, "grid.f_max_hz")?;
        if g.f_max_hz <= g.f_min_hz {
            return fail(
                "grid.f_max_hz",
                format!(
                    "{} Hz must be above f_min_hz = {} Hz",
                    g.f_max_hz, g.f_min_hz
                ),
            );
        }
        positive(g.h_hz_per_pu, "grid.h_hz_per_pu")?;
        positive(g.s_base_va, "grid.s_base_va")?;
        positive(g.w_c_rad_s, "grid.w_c_rad_s")?;
        if let Some(i) = g.i_min_a {
            positive(i, "grid.i_min_a")?;
        }
        positive(g.phi_min, "grid.phi_min")?;
        if g.phi_min > 1.0 {
            return fail("grid.phi_min", format!("{} must be <= 1", g.phi_min));
        }
        if let Some(f) = g.f_nom_hz {
            positive(f, "grid.f_nom_hz")?;
        }
        positive(g.table_tol_w, "grid.table_tol_w")?;
        if !(g.k_psi.is_finite() && (0.0..1.0).contains(&g.k_psi)) {
            return fail(
                "grid.k_psi",
                format!("{} must be in [0, 1) (0: no phase-rate term)", g.k_psi),
            );
        }
        positive(g.w_psi_rad_s, "grid.w_psi_rad_s")?;
        if let (Some(m), Some(old)) = (g.dg_model, g.inner_voltage_loop) {
            return fail(
                "grid.inner_voltage_loop",
                format!(
                    "is the older name of grid.dg_model (true: \"ideal\", false: \"open-loop\"); \
                     give only dg_model = \"{}\" (inner_voltage_loop = {old} was also given)",
                    m.name()
                ),
            );
        }
        g.filter.validate("grid.")?;
        if self.dg.is_empty() {
            return fail("dg", "at least one [[dg]] is needed");
        }
        for (i, d) in self.dg.iter().enumerate() {
            let k = |name: &str| format!("dg[{i}].{name}");
            if d.name.trim().is_empty() {
                return fail(k("name"), "must not be empty");
            }
            if let Some(j) = self.dg[..i].iter().position(|o| o.name == d.name) {
                return fail(
                    k("name"),
                    format!("`{}` is also the name of dg[{j}]", one_line(&d.name)),
                );
            }
            non_negative(d.p_min_w, &k("p_min_w"))?;
            positive(d.p_max_w, &k("p_max_w"))?;
            if d.p_min_w > d.p_max_w {
                return fail(
                    k("p_min_w"),
                    format!(
                        "inverted limits: p_min_w = {} W > p_max_w = {} W",
                        d.p_min_w, d.p_max_w
                    ),
                );
            }
            if let Some(q) = d.q_max_var {
                non_negative(q, &k("q_max_var"))?;
            }
            non_negative(d.l_line_h, &k("l_line_h"))?;
            non_negative(d.r_line_ohm, &k("r_line_ohm"))?;
            d.filter.validate(&format!("dg[{i}]."))?;
            let cost = d.cost.to_cost(&k("cost"))?;
            if let Err(e) = cost.validate(d.p_min_w, d.p_max_w) {
                return fail(k("cost"), e.0);
            }
        }
        for i in 0..self.dg.len() {
            if self.dg_model(i) == DgModel::DoubleLoop {
                self.inner_gains(i)?;
            }
        }
        // The steady-state frequency f_min + h·P/S_base must stay in range up to rated load.
        let rated = self.rated_load_w();
        let f_rated = g.f_min_hz + g.h_hz_per_pu * rated / g.s_base_va;
        if f_rated > g.f_max_hz {
            return fail(
                "grid.h_hz_per_pu",
                format!(
                    "at rated load (Σ p_max_w = {rated} W) the frequency law gives \
                     f = f_min + h·P/S_base = {f_rated} Hz > f_max_hz = {} Hz; lower h or \
                     raise s_base_va",
                    g.f_max_hz
                ),
            );
        }
        if self.i_min_a() * g.v_pcc_v >= rated {
            return fail(
                "grid.i_min_a",
                format!(
                    "{} A is at or above the rated current {} A",
                    self.i_min_a(),
                    rated / g.v_pcc_v
                ),
            );
        }
        Ok(())
    }

    /// `Σ P_max`, W.
    pub fn rated_load_w(&self) -> f64 {
        self.dg.iter().map(|d| d.p_max_w).sum()
    }

    /// The minimum-current guard in force, A.
    pub fn i_min_a(&self) -> f64 {
        self.grid
            .i_min_a
            .unwrap_or(0.01 * self.rated_load_w() / self.grid.v_pcc_v)
    }

    /// Nominal frequency, Hz.
    pub fn f_nom_hz(&self) -> f64 {
        self.grid
            .f_nom_hz
            .unwrap_or(0.5 * (self.grid.f_min_hz + self.grid.f_max_hz))
    }

    /// The dispatch units.
    pub fn units(&self) -> Result<Vec<Unit>, ConfigError> {
        self.dg
            .iter()
            .enumerate()
            .map(|(i, d)| {
                Ok(Unit {
                    name: d.name.clone(),
                    cost: d.cost.to_cost(&format!("dg[{i}].cost"))?,
                    p_min_w: d.p_min_w,
                    p_max_w: d.p_max_w,
                })
            })
            .collect()
    }

    /// The dispatch problem of the configured units.
    pub fn problem(&self) -> Result<Problem, ConfigError> {
        Problem::new(self.units()?).map_err(|e| ConfigError {
            key: "dg".into(),
            message: e.to_string(),
        })
    }

    /// The dispatch table the controllers use.
    pub fn table(&self) -> Result<DispatchTable, ConfigError> {
        DispatchTable::build(
            &self.problem()?,
            self.grid.v_pcc_v,
            self.i_min_a(),
            self.grid.table_tol_w,
        )
        .map_err(|e| ConfigError {
            key: "dg".into(),
            message: e.to_string(),
        })
    }

    /// `P_max,i / Σ P_max`: the fixed share of proportional sharing.
    pub fn proportional_phi(&self, i: usize) -> f64 {
        self.dg[i].p_max_w / self.rated_load_w()
    }

    /// The controller parameters of DG `i` under a scheme.
    pub fn params(&self, i: usize, proportional: bool) -> Params<f64> {
        let g = &self.grid;
        Params {
            index: i,
            v_pcc_v: g.v_pcc_v,
            f_min_hz: g.f_min_hz,
            f_max_hz: g.f_max_hz,
            h_hz_per_pu: g.h_hz_per_pu,
            s_base_va: g.s_base_va,
            w_c_rad_s: g.w_c_rad_s,
            i_min_a: self.i_min_a(),
            phi_min: g.phi_min,
            scheme: if proportional {
                Scheme::Proportional {
                    phi: self.proportional_phi(i),
                }
            } else {
                Scheme::Optimal
            },
            phase_rate: PhaseRate {
                k_psi: g.k_psi,
                w_psi_rad_s: g.w_psi_rad_s,
            },
        }
    }

    /// The model of DG `i`: `dg[i].dg_model`, else `grid.dg_model` (or its older name
    /// `grid.inner_voltage_loop`), else [`DgModel::DEFAULT`].
    pub fn dg_model(&self, i: usize) -> DgModel {
        let g = &self.grid;
        let alias = g.inner_voltage_loop.map(|ideal| {
            if ideal {
                DgModel::Ideal
            } else {
                DgModel::OpenLoop
            }
        });
        self.dg[i]
            .dg_model
            .or(g.dg_model)
            .or(alias)
            .unwrap_or(DgModel::DEFAULT)
    }

    /// Sets every DG's model (per-DG choices are cleared).
    pub fn set_dg_model(&mut self, m: DgModel) {
        self.grid.dg_model = Some(m);
        self.grid.inner_voltage_loop = None;
        for d in &mut self.dg {
            d.dg_model = None;
        }
    }

    /// The filter of DG `i` as the network sees it: zero (absent) with an ideal inner voltage
    /// loop, otherwise [`filter`](Self::filter).
    pub fn network_filter(&self, i: usize) -> Result<Filter, ConfigError> {
        if self.dg_model(i) == DgModel::Ideal {
            Ok(Filter {
                l_f_h: 0.0,
                r_f_ohm: 0.0,
                c_f_f: 0.0,
                r_d_ohm: 0.0,
            })
        } else {
            self.filter(i)
        }
    }

    /// The band a double loop's resonance follows: `[f_min, f_nom, f_max]`.
    pub fn band(&self) -> Band {
        Band {
            f_min_hz: self.grid.f_min_hz,
            f_nom_hz: self.f_nom_hz(),
            f_max_hz: self.grid.f_max_hz,
        }
    }

    /// The double loop of DG `i` at the DSP's rate [`controller::SAMPLE_RATE_HZ`]: designed
    /// from its filter with `[grid.inner]`'s targets, or `[grid.inner]`'s gains, checked
    /// (`design::inner`). An error names `grid.inner` (or the missing filter key) and why.
    pub fn inner_gains(&self, i: usize) -> Result<InnerGains<f64>, ConfigError> {
        let f = self.filter(i).map_err(|e| ConfigError {
            key: e.key,
            message: format!(
                "{}: dg_model = \"{}\" (the default) regulates the LC filter's capacitor \
                 voltage and designs its gains from the filter; give l_f_h, r_f_ohm, c_f_f and \
                 r_d_ohm, or choose dg_model = \"ideal\"",
                e.message,
                DgModel::DoubleLoop.name()
            ),
        })?;
        let filter = LcFilter {
            l_f_h: f.l_f_h,
            r_f_ohm: f.r_f_ohm,
            c_f_f: f.c_f_f,
            r_d_ohm: f.r_d_ohm,
        };
        let t = &self.grid.inner;
        let spec = t.spec(self.band());
        let key = |e: crate::inner::InnerDesignError| ConfigError {
            key: "grid.inner".into(),
            message: format!("dg[{i}] ({}): {}", one_line(&self.dg[i].name), e.0),
        };
        let f_s = controller::SAMPLE_RATE_HZ;
        match (t.kp_v_a_per_v, t.kr_v_a_per_vs, t.kp_i_v_per_a) {
            (None, None, None) => Ok(crate::inner::design(&filter, f_s, &spec)
                .map_err(key)?
                .gains),
            (Some(kp_v), Some(kr), Some(kp_i)) => {
                let gains = InnerGains {
                    kp_v_a_per_v: kp_v,
                    kr_v_a_per_vs: kr,
                    w_r_rad_s: spec.w_r_rad_s,
                    kp_i_v_per_a: kp_i,
                    k_ff_i: spec.k_ff_i,
                    k_ff_v: spec.k_ff_v,
                    u_max_v: spec.u_max_v,
                };
                crate::inner::check(&filter, f_s, &gains, &spec.band).map_err(key)?;
                Ok(gains)
            }
            _ => fail(
                "grid.inner",
                "give all three of kp_v_a_per_v, kr_v_a_per_vs, kp_i_v_per_a (gains \
                 checked as given), or none (gains designed)",
            ),
        }
    }

    /// The filter of DG `i`, per-DG values over `[grid]` defaults; `None` names a missing key.
    pub fn filter(&self, i: usize) -> Result<Filter, ConfigError> {
        let d = &self.dg[i].filter;
        let g = &self.grid.filter;
        let pick = |a: Option<f64>, b: Option<f64>, name: &str| {
            a.or(b).ok_or_else(|| ConfigError {
                key: format!("dg[{i}].{name}"),
                message: "missing (give it per DG or in [grid])".into(),
            })
        };
        Ok(Filter {
            l_f_h: pick(d.l_f_h, g.l_f_h, "l_f_h")?,
            r_f_ohm: pick(d.r_f_ohm, g.r_f_ohm, "r_f_ohm")?,
            c_f_f: pick(d.c_f_f, g.c_f_f, "c_f_f")?,
            r_d_ohm: pick(d.r_d_ohm, g.r_d_ohm, "r_d_ohm")?,
        })
    }
}

/// Deserialises TOML text into `T`, with errors of one line naming the key (`grid.v_pcc_v`,
/// `dg[1].cost.a`) or, for syntax errors, the line and column. Shared by every TOML file the
/// project reads (configurations, scenarios).
pub fn parse_toml<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, ConfigError> {
    let value: toml::Table = text.parse().map_err(|e: toml::de::Error| ConfigError {
        key: String::new(),
        message: toml_message(text, &e),
    })?;
    serde_path_to_error::deserialize(value).map_err(|e| {
        let key = one_line(&e.path().to_string());
        ConfigError {
            key: if key == "." { String::new() } else { key },
            // The message alone (without toml's "in `key`" suffix; the key is above), on one
            // line: it quotes the offending key or value, which may hold a newline.
            message: one_line(e.into_inner().message().trim_end()),
        }
    })
}

/// `s` on one line: control characters (newlines, tabs, …) quoted from the input are written as
/// escapes (`\n`), so that an error message stays one line.
pub fn one_line(s: &str) -> String {
    if !s.chars().any(char::is_control) {
        return s.to_string();
    }
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// A text file's contents, or an error naming the file.
pub fn read_text(path: &Path) -> Result<String, ConfigError> {
    std::fs::read_to_string(path).map_err(|e| ConfigError {
        key: String::new(),
        message: format!("cannot read {}: {e}", path.display()),
    })
}

/// One line out of a TOML syntax error: position and the first line of its message.
fn toml_message(text: &str, e: &toml::de::Error) -> String {
    let msg = e.message().lines().next().unwrap_or("syntax error").trim();
    match e.span() {
        Some(span) => {
            let before = text.get(..span.start.min(text.len())).unwrap_or(text);
            let line = before.matches('\n').count() + 1;
            let col = before[before.rfind('\n').map_or(0, |p| p + 1)..]
                .chars()
                .count()
                + 1;
            format!("TOML syntax error at line {line}, column {col}: {msg}")
        }
        None => format!("TOML syntax error: {msg}"),
    }
}
