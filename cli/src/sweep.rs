//! `cascade-fmu sweep`: a grid of scenarios (loads × h × w_c × cost sets), each a native
//! simulation of one constant load ([`sim::run`], which equals the co-simulation of the FMUs
//! bit for bit), run in parallel on all cores; one tidy CSV row per scenario, summary plots,
//! and `plan.json` (the scenarios as FMU parameter values, for a master that is not ours, e.g.
//! `examples/python/sweep_dask.py`).
//!
//! Everything is checked before anything runs (every scenario's configuration and load), and
//! nothing is written unless every scenario ran.

use crate::plots::{self, Panel};
use design::config::{parse_toml, CostSpec};
use design::Config;
use serde::Deserialize;
use sim::{Fidelity, Plant, Scenario, SchemeKind};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// One load of the grid: a label as given and its scenario `[[load]]`.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadPoint {
    pub label: String,
    pub spec: sim::scenario::LoadSpec,
}

/// One cost set: a name (`config`, or the file's stem) and one cost per DG (`None`: the
/// configuration's own).
#[derive(Clone, Debug, PartialEq)]
pub struct CostSet {
    pub name: String,
    pub costs: Option<Vec<CostSpec>>,
}

/// The grid; an empty `h` or `w_c` means the configuration's value.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub loads: Vec<LoadPoint>,
    pub h: Vec<f64>,
    pub w_c: Vec<f64>,
    pub costs: Vec<CostSet>,
}

/// How every scenario runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunOptions {
    pub t_end_s: f64,
    pub dt_s: f64,
    pub scheme: SchemeKind,
    pub fidelity: Fidelity,
}

/// One scenario of the grid, ready to run.
#[derive(Clone, Debug)]
pub struct Point {
    pub index: usize,
    pub load: LoadPoint,
    pub h: f64,
    pub w_c: f64,
    pub costs: String,
    pub plant: Plant,
    pub scenario: Scenario,
    /// The load as the network FMU's `R_load`, `L_load`.
    pub r_ohm: f64,
    pub l_h: f64,
}

/// The result of one scenario, at the end of its run.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub index: usize,
    pub load: String,
    pub r_ohm: f64,
    pub l_h: f64,
    pub h: f64,
    pub w_c: f64,
    pub costs: String,
    pub summary: sim::IntervalSummary,
    /// Time constant of the slowest non-rotational mode of the full linearised closed loop,
    /// s (`None`: no synchronous equilibrium, or no decaying slow mode).
    pub tau_slowest_s: Option<f64>,
}

/// A comma-separated list of numbers; `80pi` is 80π, `pi` is π.
pub fn parse_numbers(text: &str, what: &str) -> Result<Vec<f64>, String> {
    let mut v = Vec::new();
    for item in text.split(',') {
        let s = item.trim();
        let (num, factor) = match s.strip_suffix("pi") {
            Some("") => ("1", std::f64::consts::PI),
            Some(n) => (n, std::f64::consts::PI),
            None => (s, 1.0),
        };
        let x: f64 = num
            .trim()
            .parse()
            .map_err(|_| format!("{what}: `{s}` is not a number (e.g. 0.3 or 100pi)"))?;
        let x = x * factor;
        if !(x.is_finite() && x > 0.0) {
            return Err(format!("{what}: `{s}` must be a finite number > 0"));
        }
        v.push(x);
    }
    Ok(v)
}

/// `--load`: comma-separated loads, each `P` or `P:Q` (W, var: the series R–L load drawing
/// that power at the rated PCC voltage and nominal frequency, as `p_w`/`q_var` in a scenario)
/// or `Rohm` (a resistance, Ω).
pub fn parse_loads(text: &str) -> Result<Vec<LoadPoint>, String> {
    let num = |s: &str, item: &str| -> Result<f64, String> {
        s.trim()
            .parse::<f64>()
            .map_err(|_| format!("--load: `{item}` is not P, P:Q (W, var) or Rohm"))
    };
    let mut v = Vec::new();
    for item in text.split(',') {
        let item = item.trim();
        let mut spec = sim::scenario::LoadSpec {
            t_start_s: 0.0,
            r_ohm: None,
            l_h: None,
            p_w: None,
            q_var: None,
        };
        if let Some(r) = item.strip_suffix("ohm") {
            spec.r_ohm = Some(num(r, item)?);
        } else if let Some((p, q)) = item.split_once(':') {
            spec.p_w = Some(num(p, item)?);
            spec.q_var = Some(num(q, item)?);
        } else {
            spec.p_w = Some(num(item, item)?);
        }
        v.push(LoadPoint {
            label: item.to_string(),
            spec,
        });
    }
    Ok(v)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CostFile {
    cost: Vec<CostSpec>,
}

/// `--costs`: comma-separated cost-set files (`cost = [{ a = .. }, ..]`, one per DG in string
/// order, the same forms as a configuration's `cost`), or `config` for the configuration's own.
pub fn parse_cost_sets(text: &str) -> Result<Vec<CostSet>, String> {
    let mut v: Vec<CostSet> = Vec::new();
    for item in text.split(',') {
        let item = item.trim();
        let set = if item == "config" {
            CostSet {
                name: "config".into(),
                costs: None,
            }
        } else {
            let path = Path::new(item);
            let text = design::config::read_text(path).map_err(|e| format!("--costs: {e}"))?;
            let f: CostFile =
                parse_toml(&text).map_err(|e| format!("--costs {}: {e}", path.display()))?;
            let name = path
                .file_stem()
                .map_or_else(|| item.to_string(), |s| s.to_string_lossy().into_owned());
            CostSet {
                name,
                costs: Some(f.cost),
            }
        };
        if v.iter().any(|s| s.name == set.name) {
            return Err(format!("--costs: two cost sets are named `{}`", set.name));
        }
        v.push(set);
    }
    Ok(v)
}

/// Every scenario of the grid in row order (loads slowest, then h, w_c, cost sets), each
/// checked: its configuration (with `h`, `w_c` and the costs applied), dispatch table and load.
pub fn expand(cfg: &Config, grid: &Grid, opts: &RunOptions) -> Result<Vec<Point>, String> {
    let h = if grid.h.is_empty() {
        vec![cfg.grid.h_hz_per_pu]
    } else {
        grid.h.clone()
    };
    let w_c = if grid.w_c.is_empty() {
        vec![cfg.grid.w_c_rad_s]
    } else {
        grid.w_c.clone()
    };
    let default_costs = [CostSet {
        name: "config".into(),
        costs: None,
    }];
    let costs: &[CostSet] = if grid.costs.is_empty() {
        &default_costs
    } else {
        &grid.costs
    };
    if grid.loads.is_empty() {
        return Err("--load: at least one load is needed".into());
    }
    let mut points = Vec::new();
    for load in &grid.loads {
        for &hv in &h {
            for &wc in &w_c {
                for set in costs {
                    let index = points.len();
                    let name = format!(
                        "scenario {index} (load {}, h {hv}, w_c {wc}, costs {})",
                        load.label, set.name
                    );
                    let mut c = cfg.clone();
                    c.grid.h_hz_per_pu = hv;
                    c.grid.w_c_rad_s = wc;
                    if let Some(list) = &set.costs {
                        if list.len() != c.dg.len() {
                            return Err(format!(
                                "cost set `{}` has {} costs for {} DGs",
                                set.name,
                                list.len(),
                                c.dg.len()
                            ));
                        }
                        for (d, cost) in c.dg.iter_mut().zip(list) {
                            d.cost = cost.clone();
                        }
                    }
                    c.validate().map_err(|e| format!("{name}: {e}"))?;
                    let plant = Plant::new(c).map_err(|e| format!("{name}: {e}"))?;
                    let scenario = Scenario {
                        run: sim::scenario::RunSpec {
                            t_end_s: opts.t_end_s,
                            dt_s: opts.dt_s,
                            theta0_turns: None,
                            // One sample at the end is all a row needs.
                            record_dt_s: Some(opts.t_end_s),
                        },
                        load: vec![load.spec.clone()],
                    };
                    scenario.validate().map_err(|e| {
                        let key = e.key.replace("load[0].", "").replace("run.", "");
                        format!("{name}: {key}: {}", e.message)
                    })?;
                    let l = sim::scenario::to_load(
                        &load.spec,
                        plant.cfg.grid.v_pcc_v,
                        plant.omega_nom(),
                    );
                    points.push(Point {
                        index,
                        load: load.clone(),
                        h: hv,
                        w_c: wc,
                        costs: set.name.clone(),
                        plant,
                        scenario,
                        r_ohm: l.r_ohm,
                        l_h: l.l_h,
                    });
                }
            }
        }
    }
    Ok(points)
}

/// Runs one scenario natively.
pub fn run_point(p: &Point, opts: &RunOptions) -> Result<Row, String> {
    let r = sim::run(
        &p.plant,
        &p.scenario,
        opts.scheme,
        opts.fidelity,
        &mut |_| {},
    )
    .map_err(|e| format!("scenario {}: {e}", p.index))?;
    let summary = r
        .summary
        .last()
        .cloned()
        .ok_or_else(|| format!("scenario {}: no summary", p.index))?;
    let tau_slowest_s = stability::Microgrid::new(&p.plant.cfg, opts.scheme)
        .and_then(|sys| {
            stability::analyse(
                &sys,
                &network::Load {
                    r_ohm: p.r_ohm,
                    l_h: p.l_h,
                },
                stability::Model::Full,
                &stability::AnalysisOptions::default(),
            )
        })
        .ok()
        .and_then(|a| a.spectrum.slowest().and_then(|m| m.time_constant_s));
    Ok(Row {
        index: p.index,
        load: p.load.label.clone(),
        r_ohm: p.r_ohm,
        l_h: p.l_h,
        h: p.h,
        w_c: p.w_c,
        costs: p.costs.clone(),
        summary,
        tau_slowest_s,
    })
}

/// Runs every scenario on `jobs` threads (at least 1); `progress` gets the number done. The
/// rows come back in scenario order whatever the number of threads; the first failure is
/// returned.
pub fn run_all(
    points: &[Point],
    opts: &RunOptions,
    jobs: usize,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Vec<Row>, String> {
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results: Vec<Mutex<Option<Result<Row, String>>>> =
        points.iter().map(|_| Mutex::new(None)).collect();
    std::thread::scope(|s| {
        for _ in 0..jobs.clamp(1, points.len().max(1)) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(p) = points.get(k) else { break };
                let r = run_point(p, opts);
                let failed = r.is_err();
                if let Ok(mut slot) = results[k].lock() {
                    *slot = Some(r);
                }
                if failed {
                    // The sweep fails: the other threads stop at their next scenario.
                    next.store(points.len(), Ordering::Relaxed);
                }
                progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            });
        }
    });
    let mut rows = Vec::with_capacity(points.len());
    let mut first_error = None;
    for slot in results {
        match slot.into_inner().ok().flatten() {
            Some(Ok(r)) => rows.push(r),
            Some(Err(e)) => {
                first_error.get_or_insert(e);
            }
            None => {}
        }
    }
    if let Some(e) = first_error {
        return Err(e);
    }
    if rows.len() != points.len() {
        return Err("the sweep stopped before every scenario ran".into());
    }
    Ok(rows)
}

fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        String::new()
    }
}

/// The column names of the table for `n` DGs.
pub fn columns(n: usize) -> Vec<String> {
    let mut c: Vec<String> = [
        "scenario",
        "load",
        "r_ohm",
        "l_h",
        "h",
        "w_c",
        "costs",
        "t_end_s",
        "p_load_w",
        "q_load_var",
        "f_mean_hz",
        "f_spread_hz",
        "share_error",
        "tagc",
        "tagc_optimal",
        "tagc_gap",
        "tau_slowest_s",
        "synchronised",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for key in ["f_hz", "p_w", "q_var", "phi"] {
        c.extend((1..=n).map(|i| format!("{key}_{i}")));
    }
    c
}

/// The tidy table: one row per scenario, numbers in shortest round-trip form (an empty field:
/// not available), written with [`trace::csv`].
pub fn to_csv(rows: &[Row], n: usize) -> String {
    let mut s = String::new();
    trace::csv::push_record(&mut s, columns(n));
    for r in rows {
        let m = &r.summary;
        let f_mean = m.f.iter().sum::<f64>() / m.f.len().max(1) as f64;
        let mut v = vec![
            r.index.to_string(),
            r.load.clone(),
            num(r.r_ohm),
            num(r.l_h),
            num(r.h),
            num(r.w_c),
            r.costs.clone(),
            num(m.t_end),
            num(m.p_load),
            num(m.q_load),
            num(f_mean),
            num(m.f_spread_hz),
            num(m.share_error),
            num(m.tagc),
            num(m.tagc_optimal),
            num(m.tagc_gap),
            r.tau_slowest_s.map_or(String::new(), num),
            m.synchronised.to_string(),
        ];
        for per in [&m.f, &m.p, &m.q, &m.phi] {
            v.extend(per.iter().map(|&x| num(x)));
        }
        trace::csv::push_record(&mut s, v);
    }
    s
}

/// `plan.json`: every scenario as the FMU parameter and input values that reproduce it with
/// the FMUs `cascade-fmu build` makes of the same configuration (cost sets as dispatch tables
/// in `tables/`).
pub fn plan_json(points: &[Point], opts: &RunOptions, tables_dir: &Path) -> serde_json::Value {
    let fid = if opts.fidelity == Fidelity::Emt { 2 } else { 1 };
    let scheme = if opts.scheme == SchemeKind::Proportional {
        2
    } else {
        1
    };
    let scenarios: Vec<serde_json::Value> = points
        .iter()
        .map(|p| {
            let mut params = serde_json::Map::new();
            for d in &p.plant.cfg.dg {
                let k = &d.name;
                params.insert(format!("{k}.h"), p.h.into());
                params.insert(format!("{k}.w_c"), p.w_c.into());
                params.insert(format!("{k}.scheme"), scheme.into());
                params.insert(format!("{k}.fidelity"), fid.into());
                params.insert(
                    format!("{k}.table_file"),
                    tables_dir
                        .join(format!("{}.json", p.costs))
                        .display()
                        .to_string()
                        .into(),
                );
            }
            params.insert("network.fidelity".into(), fid.into());
            params.insert("network.h_max".into(), p.plant.emt_h_max_s.into());
            serde_json::json!({
                "scenario": p.index,
                "load": p.load.label,
                "r_ohm": p.r_ohm,
                "l_h": p.l_h,
                "h": p.h,
                "w_c": p.w_c,
                "costs": p.costs,
                "parameters": params,
                "inputs": {"network.R_load": p.r_ohm, "network.L_load": p.l_h},
            })
        })
        .collect();
    serde_json::json!({
        "format": "cascade-fmu sweep plan v1",
        "t_end_s": opts.t_end_s,
        "dt_s": opts.dt_s,
        "fidelity": opts.fidelity.name(),
        "scheme": opts.scheme.name(),
        "scenarios": scenarios,
    })
}

/// The dispatch table of each cost set, as `tables/<name>.json` contents.
pub fn tables(points: &[Point]) -> Result<Vec<(String, String)>, String> {
    let mut v: Vec<(String, String)> = Vec::new();
    for p in points {
        if v.iter().all(|(n, _)| n != &p.costs) {
            let t = p.plant.cfg.table().map_err(|e| e.to_string())?;
            v.push((p.costs.clone(), t.to_json() + "\n"));
        }
    }
    Ok(v)
}

/// The summary plots: against the delivered load, one series per (h, w_c, cost set).
pub fn plot_files(rows: &[Row]) -> Vec<(String, String, Vec<Panel>)> {
    // Series labels name only what the grid varies.
    let varies = |f: &dyn Fn(&Row) -> String| rows.iter().any(|r| f(r) != f(&rows[0]));
    let (vh, vw, vc) = (
        varies(&|r| r.h.to_string()),
        varies(&|r| r.w_c.to_string()),
        varies(&|r| r.costs.clone()),
    );
    let mut groups: Vec<(String, Vec<&Row>)> = Vec::new();
    for r in rows {
        let mut parts = Vec::new();
        if vh {
            parts.push(format!("h = {}", r.h));
        }
        if vw {
            parts.push(format!("w_c = {:.1} rad/s", r.w_c));
        }
        if vc {
            parts.push(format!("costs = {}", r.costs));
        }
        let key = if parts.is_empty() {
            "all scenarios".to_string()
        } else {
            parts.join(", ")
        };
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(r),
            None => groups.push((key, vec![r])),
        }
    }
    let series = |f: &dyn Fn(&Row) -> Option<f64>| -> Vec<(String, Vec<(f64, f64)>)> {
        groups
            .iter()
            .map(|(k, v)| {
                let mut pts: Vec<(f64, f64)> = v
                    .iter()
                    .filter_map(|r| f(r).map(|y| (r.summary.p_load, y)))
                    .filter(|(x, y)| x.is_finite() && y.is_finite())
                    .collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                (k.clone(), pts)
            })
            .collect()
    };
    let log10 = |x: f64| (x > 0.0).then(|| x.log10());
    vec![(
        "sweep_summary.svg".into(),
        "Sweep: steady state at the end of each run against the delivered load".into(),
        vec![
            Panel {
                title: "frequency spread max f − min f (log10 Hz)".into(),
                y_label: "log10 Hz".into(),
                series: series(&|r| log10(r.summary.f_spread_hz)),
            },
            Panel {
                title: "share error max |P_i/ΣP − φ_i| (log10)".into(),
                y_label: "log10".into(),
                series: series(&|r| log10(r.summary.share_error)),
            },
            Panel {
                title: "TAGC gap to the optimum for the delivered power".into(),
                y_label: "TAGC gap".into(),
                series: series(&|r| Some(r.summary.tagc_gap)),
            },
            Panel {
                title: "time constant of the slowest mode (s)".into(),
                y_label: "s".into(),
                series: series(&|r| r.tau_slowest_s),
            },
        ],
    )]
}

/// Writes `sweep.csv`, `plan.json`, `tables/*.json` and the plots into `out` (rows: `None`
/// for a plan only); returns the paths written. Everything is made in memory first.
pub fn write(
    out: &Path,
    points: &[Point],
    opts: &RunOptions,
    rows: Option<&[Row]>,
) -> Result<Vec<PathBuf>, String> {
    let n = points.first().map_or(0, |p| p.plant.n());
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let out_abs = std::fs::canonicalize(out).unwrap_or_else(|_| out.to_path_buf());
    let tables_dir = out_abs.join("tables");
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    for (name, text) in tables(points)? {
        files.push((tables_dir.join(format!("{name}.json")), text.into_bytes()));
    }
    let plan = serde_json::to_string_pretty(&plan_json(points, opts, &tables_dir))
        .map_err(|e| e.to_string())?
        + "\n";
    files.push((out.join("plan.json"), plan.into_bytes()));
    if let Some(rows) = rows {
        files.push((out.join("sweep.csv"), to_csv(rows, n).into_bytes()));
    }
    std::fs::create_dir_all(&tables_dir)
        .map_err(|e| format!("cannot create {}: {e}", tables_dir.display()))?;
    for (p, bytes) in &files {
        cascade_package::fmu::write_atomically(p, bytes)?;
    }
    let mut written: Vec<PathBuf> = files.into_iter().map(|(p, _)| p).collect();
    if let Some(rows) = rows {
        for (name, title, panels) in plot_files(rows) {
            let p = out.join(&name);
            plots::draw_xy(&p, &title, "delivered load P_load (W)", &panels)?;
            written.push(p);
        }
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn numbers_with_pi() {
        assert_eq!(
            parse_numbers("0.3, 100pi,pi", "--x").unwrap(),
            vec![0.3, 100.0 * PI, PI]
        );
        for bad in ["", "1,,2", "abc", "0", "-1", "inf", "2pie"] {
            let e = parse_numbers(bad, "--x").unwrap_err();
            assert!(e.starts_with("--x: "), "{bad}: {e}");
        }
    }

    #[test]
    fn loads_as_power_or_resistance() {
        let l = parse_loads("683:185, 1000,18ohm").unwrap();
        let s: Vec<_> = l
            .iter()
            .map(|x| (x.spec.p_w, x.spec.q_var, x.spec.r_ohm))
            .collect();
        assert_eq!(
            s,
            vec![
                (Some(683.0), Some(185.0), None),
                (Some(1000.0), None, None),
                (None, None, Some(18.0))
            ]
        );
        assert_eq!(l[0].label, "683:185");
        assert!(parse_loads("1:2:3").is_err());
    }
}
