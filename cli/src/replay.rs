//! `cascade-fmu replay`: one DG's control law over a recorded measurement sequence — the
//! same code path as `DgController.fmu` in phasor fidelity, without the FMU.

use controller::{Curves, DgLaw, Measurement};
use design::Config;

/// Runs DG `dg` (1-based) over `csv` (header `t_s,I_a,P_w,Q_var`, one row per step; row k
/// is what the controller measures over `[t_k, t_k+1]`) and returns the output CSV: the law's
/// outputs at `t_k+1`.
pub fn replay(cfg: &Config, dg: usize, proportional: bool, csv: &str) -> Result<String, String> {
    let n = cfg.dg.len();
    if dg < 1 || dg > n {
        return Err(format!(
            "--dg {dg} is not a DG of the configuration (1..={n})"
        ));
    }
    let mut lines = csv
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or("the input is empty")?;
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    if cols != ["t_s", "I_a", "P_w", "Q_var"] {
        return Err(format!(
            "input header must be `t_s,I_a,P_w,Q_var`, not `{header}`"
        ));
    }
    let mut rows: Vec<[f64; 4]> = Vec::new();
    for (k, line) in lines {
        let v: Result<Vec<f64>, _> = line.split(',').map(|x| x.trim().parse::<f64>()).collect();
        let v = v.map_err(|e| format!("input line {}: {e}", k + 1))?;
        if !v[0].is_finite() {
            return Err(format!("input line {}: time is not finite", k + 1));
        }
        if v.len() != 4 {
            return Err(format!(
                "input line {}: {} values, 4 expected",
                k + 1,
                v.len()
            ));
        }
        if let Some(last) = rows.last() {
            if v[0].partial_cmp(&last[0]) != Some(std::cmp::Ordering::Greater) {
                return Err(format!("input line {}: time does not increase", k + 1));
            }
        }
        rows.push([v[0], v[1], v[2], v[3]]);
    }
    if rows.len() < 2 {
        return Err("the input needs at least two rows (the step is their time difference)".into());
    }
    let dt = rows[1][0] - rows[0][0];
    let table = cfg.table().map_err(|e| e.to_string())?;
    let flat = table.flat::<f64>();
    let curves = Curves::new(&flat.0, &flat.1, &flat.2).map_err(|e| format!("{e:?}"))?;
    let mut law = DgLaw::new(cfg.params(dg - 1, proportional), dt).map_err(|e| format!("{e:?}"))?;
    let mut st = law.initial_state(&curves, 0.0);
    let mut out = String::new();
    trace::csv::push_record(
        &mut out,
        [
            "t_s",
            "f_hz",
            "omega_rad_s",
            "theta_rad",
            "v_ref_rms_v",
            "v_ref_v",
            "phi",
            "p_f_w",
            "q_f_w",
            "flags",
        ],
    );
    for (k, r) in rows.iter().enumerate() {
        let h = rows.get(k + 1).map_or(dt, |next| next[0] - r[0]);
        if h != law.dt_s() {
            law = DgLaw::new(*law.params(), h).map_err(|e| format!("{e:?}"))?;
        }
        let o = law.step(
            &curves,
            &mut st,
            &Measurement {
                i_rms_a: r[1],
                p_w: r[2],
                q_var: r[3],
            },
        );
        let outputs = [
            r[0] + h,
            o.f_hz,
            o.omega_rad_s,
            o.theta_rad,
            o.v_ref_rms_v,
            o.v_ref_v,
            o.phi,
            o.p_f_w,
            o.q_f_w,
        ];
        trace::csv::push_record(
            &mut out,
            outputs
                .iter()
                .map(|x| x.to_string())
                .chain([o.flags.0.to_string()]),
        );
    }
    Ok(out)
}
