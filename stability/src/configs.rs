//! Derived configurations: the lossless-filter variant (the paper's modelling assumption) and
//! synthetic strings of any length.

use design::config::{CostSpec, DgSpec, FilterSpec};
use design::Config;

use crate::Error;

/// `cfg` with every DG's filter resistances `R_f` and `R_d` set to zero (inductors and
/// capacitors kept).
///
/// The paper's eqs. (3)–(7) have no resistive element inside a DG: then `P_i ∝ V_i ∝ φ_i`
/// whenever the phases are equal, and the synchronous equilibrium sits at equal phases for
/// every load. A filter resistance takes the same loss `R·I²` from every DG whatever its share,
/// which the phases must make up for — and under purely resistive loads, where the powers hardly
/// depend on the phases, they cannot: with Table 1's `R_f = 0.4 Ω` there is no synchronous
/// equilibrium at 18, 12 or 6 Ω ([`crate::equilibrium::equilibrium`] says where the branch
/// folds), and the native simulation slips. This variant is the system the paper's root loci
/// describe.
pub fn lossless(cfg: &Config) -> Config {
    let mut c = cfg.clone();
    let zero = |f: &mut FilterSpec| {
        if f.r_f_ohm.is_some() {
            f.r_f_ohm = Some(0.0);
        }
        if f.r_d_ohm.is_some() {
            f.r_d_ohm = Some(0.0);
        }
    };
    zero(&mut c.grid.filter);
    for d in &mut c.dg {
        zero(&mut d.filter);
    }
    c
}

/// `cfg` with every line resistance set to `r_ohm`.
pub fn with_line_resistance(cfg: &Config, r_ohm: f64) -> Config {
    let mut c = cfg.clone();
    for d in &mut c.dg {
        d.r_line_ohm = r_ohm;
    }
    c
}

/// A string of `n` DGs made of `base`'s DGs repeated in order (`DG1, DG2, DG3, DG1, …`), each
/// copy scaled so that the string as a whole is `base`'s: with `m` base DGs and a factor
/// `s = m/n`, ratings and limits scale by `s`, impedances (line and filter `L`, `R`) by `s`
/// and filter capacitances by `1/s` (so every filter's Thevenin impedance scales by `s` and
/// its voltage ratio is unchanged), and costs so that the incremental cost at the scaled power
/// is unchanged (`C'(P) = s·C(P/s)`: quadratic `a/s`, `b`, `c·s`). The total rating, the total
/// impedance and the economic dispatch (up to the split among copies) stay those of `base`;
/// the floor `phi_min` of the frequency law scales with the shares.
/// For `n` a multiple of `m` the copies of a DG are interchangeable, so `base`'s eigenvalues
/// are among the long string's.
pub fn synthetic_string(base: &Config, n: usize) -> Result<Config, Error> {
    let m = base.dg.len();
    if n == 0 {
        return Err(Error::Request("a string needs at least one DG".into()));
    }
    let s = m as f64 / n as f64;
    let mut c = base.clone();
    let scale_filter = |f: &FilterSpec| FilterSpec {
        l_f_h: f.l_f_h.map(|x| x * s),
        r_f_ohm: f.r_f_ohm.map(|x| x * s),
        c_f_f: f.c_f_f.map(|x| x / s),
        r_d_ohm: f.r_d_ohm.map(|x| x * s),
    };
    c.grid.filter = scale_filter(&base.grid.filter);
    // The shares scale with s too: the floor of φ in the frequency law must follow, or it
    // would cap the gains h/φ of the small copies.
    c.grid.phi_min = base.grid.phi_min * s.min(1.0);
    c.dg = (0..n)
        .map(|k| {
            let d = &base.dg[k % m];
            let cost = scale_cost(&d.cost, s, k % m)?;
            Ok(DgSpec {
                name: format!("{}#{}", d.name, k + 1),
                cost,
                p_min_w: d.p_min_w * s,
                p_max_w: d.p_max_w * s,
                q_max_var: d.q_max_var.map(|q| q * s),
                l_line_h: d.l_line_h * s,
                r_line_ohm: d.r_line_ohm * s,
                dg_model: d.dg_model,
                filter: scale_filter(&d.filter),
            })
        })
        .collect::<Result<Vec<_>, Error>>()?;
    c.validate()?;
    Ok(c)
}

/// `C'(P) = s·C(P/s)`.
fn scale_cost(c: &CostSpec, s: f64, k: usize) -> Result<CostSpec, Error> {
    if let Some(points) = &c.piecewise {
        return Ok(CostSpec {
            piecewise: Some(points.iter().map(|p| [p[0] * s, p[1] * s]).collect()),
            ..CostSpec::default()
        });
    }
    if let Some(coeffs) = &c.poly {
        // Σ c_j (P/s)^j · s = Σ c_j s^{1−j} P^j
        return Ok(CostSpec {
            poly: Some(
                coeffs
                    .iter()
                    .enumerate()
                    .map(|(j, cj)| cj * s.powi(1 - j as i32))
                    .collect(),
            ),
            ..CostSpec::default()
        });
    }
    match c.a {
        Some(a) => Ok(CostSpec {
            a: Some(a / s),
            b: c.b,
            c: c.c.map(|x| x * s),
            ..CostSpec::default()
        }),
        None => Err(Error::Config(format!(
            "dg[{k}].cost: no quadratic coefficient to scale"
        ))),
    }
}
