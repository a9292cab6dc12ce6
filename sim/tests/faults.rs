//! Physical faults in the native simulation of the paper's string: open circuit, short
//! circuit, a DG at its limit, every DG saturated, overload, frequency at its limit
//! (README "Faults and limits").

use controller::Flags;
use sim::{run, Fidelity, Loop, Plant, Scenario, SchemeKind, Snapshot};
use std::path::PathBuf;

fn paper_text() -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/paper.toml");
    std::fs::read_to_string(p).unwrap()
}

fn plant(text: &str) -> Plant {
    Plant::new(design::Config::from_toml_str(text).unwrap()).unwrap()
}

/// `[run]` of `t_end` s at step `dt` and the given `[[load]]` tables (`t_start_s` and the load).
fn scenario(t_end: f64, dt: f64, loads: &[(f64, &str)]) -> Scenario {
    let mut s = format!("[run]\nt_end_s = {t_end}\ndt_s = {dt}\nrecord_dt_s = 0.01\n");
    for (t, l) in loads {
        s += &format!("[[load]]\nt_start_s = {t:?}\n{l}\n");
    }
    Scenario::from_toml_str(&s).unwrap()
}

/// Runs the loop and returns the snapshot at the end and the union of the flags seen in the
/// last `tail` steps, checking that every number on the way is finite.
fn run_loop(p: &Plant, sc: &Scenario, fid: Fidelity, tail: u64) -> (Snapshot, u32) {
    let flat = p.table.flat::<f64>();
    let mut lp = Loop::new(p, sc, &flat, SchemeKind::Optimal, fid).unwrap();
    let steps = (sc.run.t_end_s / sc.run.dt_s).round() as u64;
    let mut flags = 0;
    for k in 1..=steps {
        lp.advance().unwrap();
        let s = lp.snapshot();
        let nums = s
            .out
            .iter()
            .flat_map(|o| [o.f_hz, o.v_ref_rms_v, o.phi, o.theta_rad]);
        let nums = nums
            .chain([s.i_rms_a, s.p_load_w, s.v_pcc_v])
            .chain(s.p_w.clone());
        assert!(nums.into_iter().all(f64::is_finite), "step {k}: {s:?}");
        if k + tail > steps {
            flags |= s.out.iter().fold(0, |a, o| a | o.flags.0);
        }
    }
    (lp.snapshot().clone(), flags)
}

const DT: f64 = controller::SAMPLE_PERIOD_S;

#[test]
fn open_circuit_no_load_low_current_guard_and_f_min() {
    let p = plant(&paper_text());
    let cfg = &p.cfg;
    for fid in [Fidelity::Phasor, Fidelity::Emt] {
        let sc = scenario(0.5, DT, &[(0.0, "r_ohm = inf")]);
        let (s, flags) = run_loop(&p, &sc, fid, 100);
        assert_eq!(s.i_rms_a, 0.0, "{}", fid.name());
        assert_eq!(s.p_load_w, 0.0);
        assert!(flags & Flags::LOW_CURRENT != 0, "flags {flags:#x}");
        assert!(
            flags & !Flags::LOW_CURRENT == 0,
            "only the low-current guard: {flags:#x}"
        );
        let (x, g, sum) = p.table.flat::<f64>();
        let curves = controller::Curves::new(&x, &g, &sum).unwrap();
        for (k, o) in s.out.iter().enumerate() {
            // φ is evaluated at I_min, the filtered power decays to 0, f to f_min.
            assert_eq!(o.phi, curves.phi(k, cfg.i_min_a()));
            assert!(o.p_f_w.abs() < 1e-3, "P_f = {}", o.p_f_w);
            assert!((o.f_hz - cfg.grid.f_min_hz).abs() < 1e-6, "f = {}", o.f_hz);
        }
    }
}

#[test]
fn load_disconnected_and_reconnected() {
    let p = plant(&paper_text());
    let loaded = "p_w = 1350.0\nq_var = 366.0";
    let sc = scenario(
        1.5,
        DT,
        &[(0.0, loaded), (0.5, "r_ohm = inf"), (1.0, loaded)],
    );
    for fid in [Fidelity::Phasor, Fidelity::Emt] {
        let r = run(&p, &sc, SchemeKind::Optimal, fid, &mut |_| {}).unwrap();
        assert_eq!(r.summary.len(), 3);
        let (on, off, back) = (&r.summary[0], &r.summary[1], &r.summary[2]);
        assert!(off.p_load.abs() < 1e-3 && off.p.iter().all(|x| x.abs() < 1e-3));
        // No power flows: the share error is undefined, and said so (phasor: exactly 0 W).
        if fid == Fidelity::Phasor {
            assert!(off.share_error.is_nan());
        }
        // Back on load the string delivers what it did before.
        assert!(
            (back.p_load - on.p_load).abs() < 0.02 * on.p_load,
            "{} vs {}",
            back.p_load,
            on.p_load
        );
        for row in r.trace.rows() {
            assert!(row.iter().all(|x| x.is_finite()), "{row:?}");
        }
    }
}

#[test]
fn short_circuit_at_the_pcc_is_beyond_the_table_and_finite() {
    let p = plant(&paper_text());
    let rated_i = p.cfg.rated_load_w() / p.cfg.grid.v_pcc_v;
    for fid in [Fidelity::Phasor, Fidelity::Emt] {
        let sc = scenario(
            0.3,
            DT,
            &[(0.0, "p_w = 1350.0\nq_var = 366.0"), (0.1, "r_ohm = 0.0")],
        );
        let (s, flags) = run_loop(&p, &sc, fid, 100);
        assert!(s.i_rms_a > rated_i, "I = {} A", s.i_rms_a);
        assert!(
            s.p_load_w.abs() < 1e-6 * s.i_rms_a.powi(2),
            "P_load = {}",
            s.p_load_w
        );
        assert!(flags & Flags::ABOVE_TABLE != 0, "flags {flags:#x}");
        let g = &p.cfg.grid;
        for o in &s.out {
            assert!((g.f_min_hz..=g.f_max_hz).contains(&o.f_hz));
            // Every unit at its limit: φ_i = P_max,i / Σ P_max.
            assert!((o.phi - 1.0 / 3.0).abs() < 1e-12, "phi {}", o.phi);
        }
    }
}

/// 20 s of phasor simulation at step 2e-4 s with an R–L load of `r` Ω at power factor 0.965
/// (the paper's Case 1): the steady state and the flags of its last 50 steps.
fn steady(p: &Plant, r: f64) -> (Snapshot, u32) {
    let l = r * (0.965f64.acos().tan()) / (2.0 * std::f64::consts::PI * 50.0);
    let sc = scenario(20.0, 2e-4, &[(0.0, &format!("r_ohm = {r:?}\nl_h = {l:?}"))]);
    run_loop(p, &sc, Fidelity::Phasor, 50)
}

/// The dispatch curves of a plant.
fn curves(p: &Plant) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    p.table.flat::<f64>()
}

// The table is a function of the string current I (P_L = V_PCC·I); in the paper's string the
// PCC voltage sags under load, so the controllers meet the ends of their tables at currents
// where the load draws less than the table's power. The tests are stated in I.

#[test]
fn a_dg_at_p_max_holds_its_limit_and_the_others_share_the_rest() {
    let p = plant(&paper_text());
    // DG2 (the cheapest at high load) reaches p_max_w from I = 23.6 A on; the table ends at
    // Σ p_max_w / V_PCC = 27.3 A. A 3.7 Ω load at power factor 0.965 draws a current in between.
    let (s, flags) = steady(&p, 3.7);
    assert!((23.6..27.2).contains(&s.i_rms_a), "I = {} A", s.i_rms_a);
    assert_eq!(
        flags & Flags::ABOVE_TABLE,
        0,
        "inside the table: {flags:#x}"
    );
    let (x, g, sum) = curves(&p);
    let c = controller::Curves::new(&x, &g, &sum).unwrap();
    assert_eq!(
        c.g(1, s.i_rms_a),
        p.cfg.dg[1].p_max_w,
        "DG2 on its limit at {} A",
        s.i_rms_a
    );
    assert!(c.g(0, s.i_rms_a) < p.cfg.dg[0].p_max_w);
    let total: f64 = s.p_w.iter().sum();
    for (k, o) in s.out.iter().enumerate() {
        // The steady state of the scheme: P_k / ΣP = φ_k(I) ...
        assert!(
            (s.p_w[k] / total - o.phi).abs() < 1e-4,
            "DG{}: {} / {total} vs {}",
            k + 1,
            s.p_w[k],
            o.phi
        );
        // ... so no DG exceeds its limit.
        assert!(s.p_w[k] <= p.cfg.dg[k].p_max_w, "P = {:?}", s.p_w);
    }
}

#[test]
fn beyond_the_table_every_dg_saturates_and_shares_by_rating() {
    let p = plant(&paper_text());
    let (s, flags) = steady(&p, 1.0);
    let rated_i = p.cfg.rated_load_w() / p.cfg.grid.v_pcc_v;
    assert!(s.i_rms_a > rated_i, "I = {} A", s.i_rms_a);
    assert!(flags & Flags::ABOVE_TABLE != 0, "flags {flags:#x}");
    let total: f64 = s.p_w.iter().sum();
    let g = &p.cfg.grid;
    for (k, o) in s.out.iter().enumerate() {
        // φ_i = P_max,i / Σ P_max (equal ratings: 1/3), and the powers follow it ...
        assert!((o.phi - 1.0 / 3.0).abs() < 1e-12);
        assert!((s.p_w[k] / total - 1.0 / 3.0).abs() < 1e-4, "{:?}", s.p_w);
        // ... with the frequency law f = f_min + h ΣP / S_base.
        let f = g.f_min_hz + g.h_hz_per_pu * total / g.s_base_va;
        assert!((o.f_hz - f).abs() < 1e-4, "f {} vs {f}", o.f_hz);
    }
}

#[test]
fn an_overload_that_drives_f_to_f_max_is_clamped_there() {
    // Ideal inner voltage loops (only the lines limit the power) and h = 0.6 Hz/p.u.: f = 49 +
    // 0.6·3 = 50.8 Hz at rated load (accepted); a 1.35 Ω load draws 3.3 kW, beyond 51 Hz.
    let text = paper_text()
        .replace("h_hz_per_pu = 0.1", "h_hz_per_pu = 0.6")
        .replace("w_c_rad_s", "dg_model = \"ideal\"\nw_c_rad_s");
    let p = plant(&text);
    let (s, flags) = steady(&p, 1.35);
    assert!(flags & Flags::FREQ_HIGH != 0, "flags {flags:#x}");
    let f_max = p.cfg.grid.f_max_hz;
    assert!(s.out.iter().all(|o| o.f_hz <= f_max));
    assert!(s.out.iter().any(|o| o.f_hz == f_max), "{:?}", s.out);
}
