//! Scenario files: the load over time and how long to run.

use design::ConfigError;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `[[load]]`: from `t_start_s` on, a series R–L load given either as `r_ohm`/`l_h`, or as
/// the power `p_w`/`q_var` it draws at the rated PCC voltage and nominal frequency.
/// `r_ohm = inf` is an open circuit (no load), `r_ohm = 0` without `l_h` a short circuit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    pub t_start_s: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r_ohm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub l_h: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p_w: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q_var: Option<f64>,
}

/// `[run]`: duration, step and start-up conditions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// End of the run, s.
    pub t_end_s: f64,
    /// Communication (control) step, s. Default 1/12800 s, the paper's sampling.
    #[serde(default = "default_dt")]
    pub dt_s: f64,
    /// Initial phase of each DG, turns. Default: all in phase.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta0_turns: Option<Vec<f64>>,
    /// Interval between recorded samples, s. Default: every 1 ms.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub record_dt_s: Option<f64>,
}

fn default_dt() -> f64 {
    controller::SAMPLE_PERIOD_S
}

/// A scenario: one run and its loads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub run: RunSpec,
    pub load: Vec<LoadSpec>,
}

fn fail<T>(key: impl Into<String>, message: impl Into<String>) -> Result<T, ConfigError> {
    Err(ConfigError {
        key: key.into(),
        message: message.into(),
    })
}

/// The paper's Case 1 (Fig. 5(a), 6(a): 683 W + j185 var, 1350 W + j366 var, 2000 W + j541 var)
/// with `len_s` seconds per load, as scenario-file text: `examples/paper-case1.toml` is the
/// paper's `len_s = 1`; tests run it longer.
pub fn case1_toml(len_s: f64, dt_s: f64, record_dt_s: f64) -> String {
    format!(
        "[run]\nt_end_s = {:?}\ndt_s = {dt_s:?}\nrecord_dt_s = {record_dt_s:?}\n\
         [[load]]\nt_start_s = 0.0\np_w = 683.0\nq_var = 185.0\n\
         [[load]]\nt_start_s = {len_s:?}\np_w = 1350.0\nq_var = 366.0\n\
         [[load]]\nt_start_s = {:?}\np_w = 2000.0\nq_var = 541.0\n",
        3.0 * len_s,
        2.0 * len_s
    )
}

impl Scenario {
    pub fn from_toml_str(text: &str) -> Result<Scenario, ConfigError> {
        let s: Scenario = design::config::parse_toml(text)?;
        s.validate()?;
        Ok(s)
    }

    pub fn from_file(path: &Path) -> Result<Scenario, ConfigError> {
        Self::from_toml_str(&design::config::read_text(path)?)
    }

    /// The number of communication steps of the run, `round(t_end_s / dt_s)`.
    pub fn steps(&self) -> u64 {
        self.step_index(self.run.t_end_s)
    }

    /// The step at (the nearest to) time `t_s`, `round(t_s / dt_s)`.
    pub fn step_index(&self, t_s: f64) -> u64 {
        (t_s / self.run.dt_s).round() as u64
    }

    pub fn validate(&self) -> Result<(), ConfigError> {
        let r = &self.run;
        if !(r.t_end_s.is_finite() && r.t_end_s > 0.0) {
            return fail("run.t_end_s", format!("{} must be > 0", r.t_end_s));
        }
        if !(r.dt_s.is_finite() && r.dt_s > 0.0 && r.dt_s <= r.t_end_s) {
            return fail("run.dt_s", format!("{} must be in (0, t_end_s]", r.dt_s));
        }
        if let Some(d) = r.record_dt_s {
            if !(d.is_finite() && d > 0.0) {
                return fail("run.record_dt_s", format!("{d} must be > 0"));
            }
        }
        if let Some(th) = &r.theta0_turns {
            if let Some(k) = th.iter().position(|x| !x.is_finite()) {
                return fail(format!("run.theta0_turns[{k}]"), "must be a finite number");
            }
        }
        if self.load.is_empty() {
            return fail("load", "at least one [[load]] is needed");
        }
        for (k, l) in self.load.iter().enumerate() {
            let key = |n: &str| format!("load[{k}].{n}");
            if !(l.t_start_s.is_finite() && l.t_start_s >= 0.0) {
                return fail(key("t_start_s"), "must be a finite time >= 0");
            }
            if k == 0 && l.t_start_s != 0.0 {
                return fail(key("t_start_s"), "the first load must start at 0");
            }
            if k > 0 && l.t_start_s <= self.load[k - 1].t_start_s {
                return fail(key("t_start_s"), "loads must be in increasing time order");
            }
            let imp = l.r_ohm.is_some() || l.l_h.is_some();
            let pow = l.p_w.is_some() || l.q_var.is_some();
            if imp == pow {
                return fail(
                    format!("load[{k}]"),
                    "give either r_ohm (and l_h) or p_w (and q_var)",
                );
            }
            if let Some(r) = l.r_ohm {
                if r.is_nan() || r < 0.0 {
                    return fail(
                        key("r_ohm"),
                        format!("{r} must be >= 0 (inf: open circuit, 0: short circuit)"),
                    );
                }
            }
            for (v, n) in [(l.l_h, "l_h"), (l.q_var, "q_var")] {
                if let Some(v) = v {
                    if !(v.is_finite() && v >= 0.0) {
                        return fail(key(n), format!("{v} must be finite and >= 0"));
                    }
                }
            }
            if let Some(p) = l.p_w {
                if !(p.is_finite() && p > 0.0) {
                    return fail(key("p_w"), format!("{p} must be > 0"));
                }
            }
            if imp && l.r_ohm.is_none() {
                return fail(key("r_ohm"), "missing");
            }
        }
        Ok(())
    }

    /// The load in force at `t`, as an impedance.
    pub fn load_at(&self, t: f64, v_pcc_v: f64, omega_nom: f64) -> network::Load {
        let l = self
            .load
            .iter()
            .rev()
            .find(|l| t >= l.t_start_s)
            .unwrap_or(&self.load[0]);
        to_load(l, v_pcc_v, omega_nom)
    }

    /// The load intervals `[t_start, t_end)` with their loads.
    pub fn intervals(&self) -> Vec<(f64, f64, &LoadSpec)> {
        (0..self.load.len())
            .map(|k| {
                let end = self
                    .load
                    .get(k + 1)
                    .map_or(self.run.t_end_s, |n| n.t_start_s);
                (
                    self.load[k].t_start_s,
                    end.min(self.run.t_end_s),
                    &self.load[k],
                )
            })
            .filter(|(a, b, _)| b > a)
            .collect()
    }
}

/// A load specification as an impedance.
pub fn to_load(l: &LoadSpec, v_pcc_v: f64, omega_nom: f64) -> network::Load {
    match (l.r_ohm, l.p_w) {
        (Some(r), _) => network::Load {
            r_ohm: r,
            l_h: l.l_h.unwrap_or(0.0),
        },
        (None, Some(p)) => network::Load::from_power(p, l.q_var.unwrap_or(0.0), v_pcc_v, omega_nom),
        (None, None) => network::Load {
            r_ohm: f64::INFINITY,
            l_h: 0.0,
        },
    }
}
