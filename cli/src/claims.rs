//! The paper's claims (its Sections 4–7) against what the demo computes. `demo` prints the
//! table and writes it as `OUT/paper-claims.md`; `docs/paper-claims.md` is that file as the
//! demo writes it with the built-in paper configuration (CI compares the two, so the page
//! cannot drift from the code).
//!
//! Each claim has what the paper says, whether we reproduce it (by the criterion given in the
//! row), our number, the model it holds for and the command that makes it.

use design::Config;
use sim::{IntervalSummary, RunResult};
use stability::root_locus::SweepResult;

/// The runs a claim is judged on (all of the paper's Case 1 scenario unless named).
pub struct Evidence<'a> {
    /// The paper's configuration as the demo ran it.
    pub cfg: &'a Config,
    /// Case 1, phasor and EMT: the proposed scheme and proportional sharing.
    pub phasor: (&'a RunResult, &'a RunResult),
    pub emt: (&'a RunResult, &'a RunResult),
    /// Case 1 with `line_drop_compensation = true`, phasor and EMT.
    pub line_drop: (&'a RunResult, &'a RunResult),
    /// The experiment (Table 2, `examples/paper-experiment*.toml`), phasor and EMT.
    pub experiment: (&'a RunResult, &'a RunResult),
    pub experiment_cfg: &'a Config,
    /// Root loci: the load sweep and the w_c sweep, by `--model paper` and `--model full`.
    pub load_paper: &'a SweepResult,
    pub load_full: &'a SweepResult,
    pub wc_paper: &'a SweepResult,
    pub wc_full: &'a SweepResult,
}

/// One row of the table.
pub struct Claim {
    pub source: &'static str,
    pub paper: &'static str,
    pub reproduced: bool,
    pub ours: String,
    pub model: String,
    pub command: &'static str,
}

/// The loads of Case 1 (Fig. 5(a), Fig. 6(a)), W and var.
const P_LOAD_W: [f64; 3] = [683.0, 1350.0, 2000.0];
const Q_LOAD_VAR: [f64; 3] = [185.0, 366.0, 541.0];
/// The synchronisation criterion at an interval's end, Hz: `summary.json`'s.
const SPREAD_HZ: f64 = sim::summary::SYNC_TOL_HZ;
/// `P_i/ΣP = φ_i` within this.
const SHARE_TOL: f64 = 1e-3;
/// The PCC voltage band we take as "allowable" (the paper names none): ±5 % of rated.
const V_BAND: f64 = 0.05;

const CMD_CASE1: &str = "cascade-fmu simulate --config examples/paper.toml --scenario examples/paper-case1.toml --fidelity emt --out out/case1-emt";
const CMD_CASE2: &str = "cascade-fmu simulate --config examples/paper.toml --scenario examples/paper-case1.toml --scheme proportional --fidelity emt --out out/case2-emt";
const CMD_LDC: &str = "cascade-fmu simulate --config examples/paper-line-drop.toml --scenario examples/paper-case1.toml --fidelity emt --out out/ldc-emt";

fn models(cfg: &Config, fid: &str) -> String {
    let names: Vec<&str> = (0..cfg.dg.len()).map(|i| cfg.dg_model(i).name()).collect();
    let m = if names.iter().all(|n| *n == names[0]) {
        names[0].to_string()
    } else {
        names.join("/")
    };
    let ldc = if cfg.grid.line_drop_compensation {
        ", line-drop compensation"
    } else {
        ""
    };
    format!("{m}{ldc}, {fid}")
}

fn both(cfg: &Config) -> String {
    models(cfg, "phasor and EMT")
}

fn sums(r: &RunResult) -> &[IntervalSummary] {
    &r.summary
}

fn list(xs: impl Iterator<Item = String>) -> String {
    xs.collect::<Vec<_>>().join(" / ")
}

fn e(x: f64) -> String {
    format!("{x:.1e}")
}

/// The largest `f(interval)` over the intervals of both runs.
fn worst(a: &RunResult, b: &RunResult, f: impl Fn(&IntervalSummary) -> f64) -> f64 {
    sums(a)
        .iter()
        .chain(sums(b))
        .map(f)
        .fold(f64::NEG_INFINITY, |m, x| {
            if x.is_nan() {
                f64::INFINITY
            } else {
                m.max(x)
            }
        })
}

/// The spread of `P_i/φ_i` relative to its mean, at an interval's end.
fn p_over_phi_spread(s: &IntervalSummary) -> f64 {
    let r: Vec<f64> = s.p.iter().zip(&s.phi).map(|(p, phi)| p / phi).collect();
    let mean = r.iter().sum::<f64>() / r.len() as f64;
    let (lo, hi) = r
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), &x| (l.min(x), h.max(x)));
    (hi - lo) / mean.abs()
}

/// `max |Q_i/ΣQ − P_i/ΣP|` at an interval's end.
fn q_share_gap(s: &IntervalSummary) -> f64 {
    let (sp, sq): (f64, f64) = (s.p.iter().sum(), s.q.iter().sum());
    s.p.iter()
        .zip(&s.q)
        .map(|(p, q)| (q / sq - p / sp).abs())
        .fold(0.0, f64::max)
}

/// Frequency range over a whole run (every recorded row), Hz.
fn f_range(r: &RunResult, n: usize) -> (f64, f64) {
    let mut lo = f64::MAX;
    let mut hi = f64::MIN;
    for k in 1..=n {
        for f in r.trace.column(&format!("f_hz_{k}")).unwrap_or_default() {
            lo = lo.min(f);
            hi = hi.max(f);
        }
    }
    (lo, hi)
}

fn sweep_row(paper: &SweepResult, full: &SweepResult) -> (bool, String) {
    let ok = |s: &SweepResult| s.points.iter().all(|p| p.equilibrium) && s.all_stable();
    let taus = |s: &SweepResult| -> Vec<f64> {
        s.points
            .iter()
            .filter_map(|p| p.slowest.as_ref().and_then(|m| m.time_constant_s))
            .collect()
    };
    let (tp, tf) = (taus(paper), taus(full));
    let gap = tp
        .iter()
        .zip(&tf)
        .map(|(a, b)| ((a - b) / a).abs())
        .fold(0.0, f64::max);
    let range = |t: &[f64]| {
        let lo = t.iter().cloned().fold(f64::MAX, f64::min);
        let hi = t.iter().cloned().fold(f64::MIN, f64::max);
        format!("{lo:.2}–{hi:.2} s")
    };
    let reproduced = ok(paper) && ok(full) && tp.len() == paper.points.len();
    let ours = if reproduced {
        format!(
            "all {} points stable with an equilibrium in both models; slowest mode {} (paper model), the full model within {}",
            paper.points.len(),
            range(&tp),
            e(gap)
        )
    } else {
        let missing = |s: &SweepResult| s.points.iter().filter(|p| !p.equilibrium).count();
        format!(
            "paper model: {} of {} points without a synchronous equilibrium; full model: {}",
            missing(paper),
            paper.points.len(),
            missing(full)
        )
    };
    (reproduced, ours)
}

/// The claims, in the paper's order.
pub fn claims(ev: &Evidence<'_>) -> Vec<Claim> {
    let cfg = ev.cfg;
    let n = cfg.dg.len();
    let (po, pp) = ev.phasor;
    let (eo, ep) = ev.emt;
    let (lp, le) = ev.line_drop;
    let mut out = Vec::new();

    // Eqs. (10)-(13): the dispatch maps of Sec. 6.
    let maps: [fn(f64) -> f64; 3] = [
        |p| 6.0 * p / 31.0 + 3.0 / 310.0,
        |p| 10.0 * p / 31.0 + 1.0 / 62.0,
        |p| 15.0 * p / 31.0 - 4.0 / 155.0,
    ];
    let dispatch_gap = cfg.problem().ok().map(|pb| {
        P_LOAD_W
            .iter()
            .filter_map(|&pl| pb.solve(pl).ok().map(|d| (pl, d)))
            .flat_map(|(pl, d)| {
                d.p_w
                    .iter()
                    .zip(maps)
                    .map(|(p, m)| (p - m(pl)).abs())
                    .collect::<Vec<_>>()
            })
            .fold(0.0, f64::max)
    });
    out.push(Claim {
        source: "Eqs. (10)–(13), Sec. 6",
        paper: "the optimal dispatch P_i* = ξ_i(P_L): P_1* = 6P_L/31 + 3/310, P_2* = 10P_L/31 + 1/62, P_3* = 15P_L/31 − 4/155",
        reproduced: dispatch_gap.is_some_and(|g| g < 1e-9 * 2000.0),
        ours: match dispatch_gap {
            Some(g) => format!("equal incremental costs; largest |P_i − ξ_i(P_L)| at 683, 1350, 2000 W: {} W", e(g)),
            None => "the dispatch problem could not be built".into(),
        },
        model: "offline design".into(),
        command: "cascade-fmu dispatch --config examples/paper.toml --load 1350",
    });

    // Eq. (15): Σ V_i = V_PCC, i.e. the PCC at its rated voltage.
    let v_rated = cfg.grid.v_pcc_v;
    let vp = |r: &RunResult| list(sums(r).iter().map(|s| format!("{:.1}", s.v_pcc_rms_v)));
    let v_err = |r: &RunResult| {
        sums(r)
            .iter()
            .map(|s| (s.v_pcc_rms_v / v_rated - 1.0).abs())
            .fold(0.0, f64::max)
    };
    out.push(Claim {
        source: "Eq. (15), Sec. 6.1, Fig. 7",
        paper: "Σ V_i = V_PCC: the PCC voltage stays around 110 V as the load changes",
        reproduced: v_err(po) <= 0.01 && v_err(eo) <= 0.01,
        ours: format!(
            "V_PCC at the end of each interval: {} V (phasor), {} V (EMT): eq. (15) leaves out the lines' drop",
            vp(po),
            vp(eo)
        ),
        model: both(cfg),
        command: CMD_CASE1,
    });
    let lcfg = {
        let mut c = cfg.clone();
        c.grid.line_drop_compensation = true;
        c
    };
    out.push(Claim {
        source: "Eq. (15) with the lines",
        paper: "(our option) each DG adds its own line's drop: V_PCC within 1 % of 110 V",
        reproduced: v_err(lp) <= 0.01 && v_err(le) <= 0.01,
        ours: format!("{} V (phasor), {} V (EMT)", vp(lp), vp(le)),
        model: both(&lcfg),
        command: CMD_LDC,
    });

    // Figs. 2 and 3: root loci.
    let (ok2, ours2) = sweep_row(ev.load_paper, ev.load_full);
    out.push(Claim {
        source: "Fig. 2",
        paper: "stable root loci as the load resistance falls from 18 to 6 Ω",
        reproduced: ok2,
        ours: ours2,
        model: models(cfg, "small-signal, --model paper and full"),
        command: "cascade-fmu stability --config examples/paper.toml --sweep load --model full --out out/stability",
    });
    let (ok3, ours3) = sweep_row(ev.wc_paper, ev.wc_full);
    out.push(Claim {
        source: "Fig. 3",
        paper: "stable root loci as w_c rises from 80π to 120π rad/s (12 Ω load)",
        reproduced: ok3,
        ours: ours3,
        model: models(cfg, "small-signal, --model paper and full"),
        command: "cascade-fmu stability --config examples/paper.toml --sweep wc --model full --out out/stability",
    });

    // Fig. 5(a): the loads delivered.
    let delivered = |r: &RunResult| list(sums(r).iter().map(|s| format!("{:.0}", s.p_load)));
    let load_err = |r: &RunResult, want: &[f64; 3], q: bool| {
        sums(r)
            .iter()
            .zip(want)
            .map(|(s, w)| ((if q { s.q_load } else { s.p_load }) / w - 1.0).abs())
            .fold(0.0, f64::max)
    };
    out.push(Claim {
        source: "Fig. 5(a)",
        paper: "total active loads of 0.683, 1.35 and 2 p.u. (1 p.u. = 1 kW)",
        reproduced: load_err(po, &P_LOAD_W, false) <= 0.01 && load_err(eo, &P_LOAD_W, false) <= 0.01,
        ours: format!(
            "delivered at the end of each interval: {} W (phasor), {} W (EMT); with the line-drop compensation {} W, {} W",
            delivered(po),
            delivered(eo),
            delivered(lp),
            delivered(le)
        ),
        model: both(cfg),
        command: CMD_CASE1,
    });

    // Fig. 5(b): synchronisation.
    let spreads = |r: &RunResult| list(sums(r).iter().map(|s| e(s.f_spread_hz)));
    out.push(Claim {
        source: "Fig. 5(b)",
        paper: "the DGs' frequencies reach a common value quickly in each interval",
        reproduced: worst(po, eo, |s| s.f_spread_hz) <= SPREAD_HZ,
        ours: format!(
            "frequency spread at the end of each interval: {} Hz (phasor), {} Hz (EMT); criterion ≤ {} Hz",
            spreads(po),
            spreads(eo),
            e(SPREAD_HZ)
        ),
        model: both(cfg),
        command: CMD_CASE1,
    });

    // Fig. 5(c): (h/φ_i) P_i equal.
    out.push(Claim {
        source: "Fig. 5(c)",
        paper: "(h/φ_i)·P_i is the same for every DG in steady state",
        reproduced: worst(po, eo, p_over_phi_spread) <= SHARE_TOL,
        ours: format!(
            "largest relative spread of P_i/φ_i at the interval ends: {}",
            e(worst(po, eo, p_over_phi_spread))
        ),
        model: both(cfg),
        command: CMD_CASE1,
    });

    // Figs. 5(d), 6(d): the shares.
    out.push(Claim {
        source: "Figs. 5(d), 6(d)",
        paper: "the active power is shared as the optimal dispatch: P_i/ΣP = φ_i",
        reproduced: worst(po, eo, |s| s.share_error) <= SHARE_TOL,
        ours: format!(
            "largest |P_i/ΣP − φ_i| at the interval ends: {} (criterion ≤ {})",
            e(worst(po, eo, |s| s.share_error)),
            e(SHARE_TOL)
        ),
        model: both(cfg),
        command: CMD_CASE1,
    });

    // Fig. 6(a)-(c): reactive power.
    let q_delivered = |r: &RunResult| list(sums(r).iter().map(|s| format!("{:.0}", s.q_load)));
    out.push(Claim {
        source: "Fig. 6(a)",
        paper: "reactive loads of 0.185, 0.366 and 0.541 p.u.",
        reproduced: load_err(po, &Q_LOAD_VAR, true) <= 0.01 && load_err(eo, &Q_LOAD_VAR, true) <= 0.01,
        ours: format!(
            "delivered: {} var (phasor), {} var (EMT); with the line-drop compensation {} var, {} var",
            q_delivered(po),
            q_delivered(eo),
            q_delivered(lp),
            q_delivered(le)
        ),
        model: both(cfg),
        command: CMD_CASE1,
    });
    out.push(Claim {
        source: "Figs. 6(b), 6(c)",
        paper: "the reactive power is shared in the same ratio as the active power",
        reproduced: worst(po, eo, q_share_gap) <= SHARE_TOL,
        ours: format!(
            "largest |Q_i/ΣQ − P_i/ΣP| at the interval ends: {}",
            e(worst(po, eo, q_share_gap))
        ),
        model: both(cfg),
        command: CMD_CASE1,
    });

    // Fig. 8, Case 2: TAGC.
    let tagc_gap = worst(po, eo, |s| s.tagc_gap / s.tagc_optimal);
    let below = sums(po)
        .iter()
        .zip(sums(pp))
        .chain(sums(eo).iter().zip(sums(ep)))
        .all(|(o, p)| o.tagc < p.tagc);
    let tagcs = |o: &RunResult, p: &RunResult| {
        list(
            sums(o)
                .iter()
                .zip(sums(p))
                .map(|(a, b)| format!("{:.0} < {:.0}", a.tagc, b.tagc)),
        )
    };
    out.push(Claim {
        source: "Fig. 8, Sec. 6.2",
        paper: "the proposed scheme always has the lowest total active generation cost",
        reproduced: below && tagc_gap <= 1e-3,
        ours: format!(
            "TAGC proposed < proportional at the interval ends: {} (phasor), {} (EMT); above the optimum for the delivered power by at most {} of it",
            tagcs(po, pp),
            tagcs(eo, ep),
            e(tagc_gap)
        ),
        model: both(cfg),
        command: CMD_CASE2,
    });

    // Sec. 6.1 and 7: the ranges.
    let (flo, fhi) = {
        let a = f_range(po, n);
        let b = f_range(eo, n);
        (a.0.min(b.0), a.1.max(b.1))
    };
    let g = &cfg.grid;
    let in_band = flo >= g.f_min_hz && fhi <= g.f_max_hz;
    out.push(Claim {
        source: "Sec. 6.1",
        paper: "the frequency and the voltage at the PCC stay within the allowable ranges",
        reproduced: in_band && v_err(po) <= V_BAND && v_err(eo) <= V_BAND,
        ours: format!(
            "f within [{flo:.3}, {fhi:.3}] Hz over the whole run (band [{}, {}] Hz); V_PCC at most {:.1} % from rated at the interval ends (our band: ±{:.0} %)",
            g.f_min_hz,
            g.f_max_hz,
            100.0 * v_err(po).max(v_err(eo)),
            100.0 * V_BAND
        ),
        model: both(cfg),
        command: CMD_CASE1,
    });

    // Sec. 7: the experiment.
    let (xp, xe) = ev.experiment;
    out.push(Claim {
        source: "Sec. 7.1, Fig. 10",
        paper: "the prototype's two DGs (Table 2) operate synchronously through the load changes",
        reproduced: worst(xp, xe, |s| s.f_spread_hz) <= SPREAD_HZ
            && worst(xp, xe, |s| s.share_error) <= SHARE_TOL,
        ours: format!(
            "spread {} Hz (phasor), {} Hz (EMT); largest |P_i/ΣP − φ_i| {}",
            spreads(xp),
            spreads(xe),
            e(worst(xp, xe, |s| s.share_error))
        ),
        model: both(ev.experiment_cfg),
        command: "cascade-fmu simulate --config examples/paper-experiment.toml --scenario examples/paper-experiment-case.toml --fidelity emt --out out/experiment-emt",
    });
    out
}

/// The table as Markdown: the page `docs/paper-claims.md`.
pub fn to_markdown(claims: &[Claim]) -> String {
    let cell = |s: &str| s.replace('|', "\\|");
    let mut s = String::from(
        "# The paper's claims, reproduced or not\n\n\
         Written by `cascade-fmu demo` (as `OUT/paper-claims.md`) with the built-in paper \
         configuration (`examples/paper.toml`, `examples/paper-case1.toml`, and \
         `examples/paper-experiment*.toml` for Section 7); CI checks that this page is what \
         the demo writes. Each number is measured by the run named in its row, at the end of \
         each of Case 1's three 1-s load intervals unless the row says otherwise. The models \
         are described in `docs/design.md` §3.\n\n\
         | claim | the paper says | reproduced | ours | model | command |\n\
         |---|---|---|---|---|---|\n",
    );
    for c in claims {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | `{}` |\n",
            cell(c.source),
            cell(c.paper),
            if c.reproduced { "yes" } else { "no" },
            cell(&c.ours),
            cell(&c.model),
            c.command
        ));
    }
    s
}

/// The table for the terminal: one block per claim.
pub fn to_text(claims: &[Claim]) -> String {
    let mut s = String::new();
    for c in claims {
        s.push_str(&format!(
            "  {:<4} {}: {}\n       ours: {} [{}]\n",
            if c.reproduced { "yes" } else { "NO" },
            c.source,
            c.paper,
            c.ours,
            c.model
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn interval(p: [f64; 2], q: [f64; 2], phi: [f64; 2]) -> IntervalSummary {
        IntervalSummary {
            t_start: 0.0,
            t_end: 1.0,
            p: p.to_vec(),
            q: q.to_vec(),
            f: vec![49.0, 49.0],
            phi: phi.to_vec(),
            p_load: p[0] + p[1],
            q_load: q[0] + q[1],
            v_pcc_rms_v: 110.0,
            tagc: 1.0,
            tagc_optimal: 1.0,
            tagc_gap: 0.0,
            f_spread_hz: 0.0,
            share_error: 0.0,
            synchronised: true,
        }
    }

    #[test]
    fn shares_and_ratios() {
        // P = 100, 300 with φ = 0.25, 0.75: P/φ equal; Q in the same ratio.
        let s = interval([100.0, 300.0], [10.0, 30.0], [0.25, 0.75]);
        assert!(p_over_phi_spread(&s) < 1e-15);
        assert!(q_share_gap(&s) < 1e-15);
        // Q shared equally instead: |0.5 − 0.25| = 0.25.
        let s = interval([100.0, 300.0], [20.0, 20.0], [0.25, 0.75]);
        assert!((q_share_gap(&s) - 0.25).abs() < 1e-15);
        // P/φ = 400 and 300: spread 100 over a mean of 350.
        let s = interval([100.0, 225.0], [1.0, 1.0], [0.25, 0.75]);
        assert!((p_over_phi_spread(&s) - 100.0 / 350.0).abs() < 1e-12);
    }

    #[test]
    fn an_undefined_interval_fails_its_claim() {
        let mut a = interval([1.0, 1.0], [1.0, 1.0], [0.5, 0.5]);
        a.share_error = f64::NAN;
        let r = RunResult {
            trace: sim::Trace::new(vec!["t_s".into()]),
            summary: vec![a],
        };
        assert_eq!(worst(&r, &r, |s| s.share_error), f64::INFINITY);
    }

    #[test]
    fn markdown_cells_escape_the_bar() {
        let c = Claim {
            source: "Fig. 1",
            paper: "a | b",
            reproduced: true,
            ours: "|x|".into(),
            model: "m".into(),
            command: "cmd",
        };
        let md = to_markdown(&[c]);
        let row = md.lines().last().unwrap();
        assert_eq!(row, "| Fig. 1 | a \\| b | yes | \\|x\\| | m | `cmd` |");
    }
}
