//! The DG's inner loops: the gains of `controller::InnerLoop` computed from the LC filter and
//! the sampling rate ([`design`]), and the check of any gains ([`check`]): closed-loop poles,
//! loop margins and the Thevenin response (`docs/design.md` §3.5).
//!
//! The procedure ([`design`]), with `T = 1/f_s` and the loop delay `T_d = d·T` (`d = 1.5`: one
//! sample of computation, half a sample of PWM/ZOH):
//!
//! 1. **Current loop**, on the design model `kp_i e^{−sT_d}/(sL_f + R_f)` (the feed-forward of
//!    `v_o` cancels the capacitor voltage seen by the inductor): the crossover `ω_ci` solves
//!    `PM_i = π − ω_ci T_d − atan(ω_ci L_f/R_f)` (the phase-margin target), and
//!    `kp_i = |R_f + jω_ci L_f|` puts `|L_i(jω_ci)| = 1`.
//! 2. **Voltage loop, proportional**: the crossover `ω_cv = ω_ci/r` (`r` the bandwidth ratio)
//!    and `kp_v = 1/|Q(e^{jω_cv T})|`, where `Q` is the exact sampled plant of the voltage
//!    loop (from the current reference to `v_o`, the current loop, the feed-forward of `v_o`
//!    and the delay closed: `network::inverter::Inverter::voltage_plant`), so `|kp_v Q| = 1`
//!    at `ω_cv`.
//! 3. **Voltage loop, resonant**: near `ω₀ = 2π f_nom` the resonant term is
//!    `2 kr H_r(z) ≈ kr/((1 − jc)(s − jω₀))` (`c = tan(ω₀T/2)`), so the closed loop has a pole
//!    pair at `s ≈ jω₀ − kr·Q₀/((1 − jc)(1 + kp_v Q₀))`, `Q₀ = Q(e^{jω₀T})`: the error's
//!    envelope decays with `1/τ_r = kr·Re(Q₀/((1 − jc)(1 + kp_v Q₀)))`. `kr` is set from the
//!    target `τ_r`.
//! 4. `w_r = 0` (ideal resonance: the resonance follows the DG's own frequency, so the
//!    steady-state error is zero at any frequency of the band and no width is needed), the
//!    feed-forwards on (`k_ff_i = k_ff_v = 1`).
//! 5. [`check`]: the poles of the closed sampled loop (`network::inverter`), for the resonator
//!    at `f_min`, `f_nom` and `f_max`, all within `|z| ≤` [`POLE_RADIUS_MAX`]; the design also
//!    asks for the damping of the poles above the band (the LC resonance) and the voltage
//!    loop's phase margin.

use controller::InnerGains;
use nalgebra::{Complex, DMatrix};
use network::inverter::Inverter;
pub use network::inverter::LcFilter;
use std::f64::consts::{PI, TAU};
use std::fmt;

/// The largest closed-loop pole radius accepted: at 12.8 kHz a time constant of 78 ms
/// (`−T/ln|z|`), four cycles of 50 Hz.
pub const POLE_RADIUS_MAX: f64 = 0.999;

/// Log-spaced points per decade of the frequency scan that finds the loops' crossovers (each
/// crossing is then refined by bisection).
const SCAN_PER_DECADE: usize = 200;

/// The frequency band the resonance may be tuned to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    /// Lowest frequency, Hz.
    pub f_min_hz: f64,
    /// Nominal frequency, Hz: the resonant term is designed here.
    pub f_nom_hz: f64,
    /// Highest frequency, Hz.
    pub f_max_hz: f64,
}

impl Band {
    /// The paper's band: 49, 50, 51 Hz.
    pub const PAPER: Band = Band {
        f_min_hz: 49.0,
        f_nom_hz: 50.0,
        f_max_hz: 51.0,
    };

    fn frequencies(&self) -> [f64; 3] {
        [self.f_min_hz, self.f_nom_hz, self.f_max_hz]
    }
}

/// The design targets. Units in the names.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InnerSpec {
    /// Phase margin of the current loop's design model, degrees, in (0, 90). Default 60.
    pub pm_i_deg: f64,
    /// Loop delay of the design model, in samples, > 0: one of computation and half of the
    /// PWM's zero-order hold. Default 1.5.
    pub delay_samples: f64,
    /// Current-loop crossover over voltage-loop crossover, > 1. Default 4.
    pub bandwidth_ratio: f64,
    /// Time constant of the resonant term's error envelope, in cycles of `band.f_nom_hz`, > 0.
    /// Default 0.2 (4 ms at 50 Hz). A slower envelope lets a load step move each DG's output
    /// voltage by the same volts, so the DGs' `P_i/φ_i` part and their phases drift apart
    /// (`docs/design.md` §3.5: the synchronisation spread against `τ_r`).
    pub tau_r_cycles: f64,
    /// Damping of the resonance, rad/s, ≥ 0. Default 0 (ideal: zero steady-state error).
    pub w_r_rad_s: f64,
    /// Feed-forward of the output current into the current reference, in [0, 1]. Default 1.
    pub k_ff_i: f64,
    /// Feed-forward of the output voltage into the bridge command, in [0, 1]. Default 1.
    pub k_ff_v: f64,
    /// Bridge voltage limit, V peak, > 0 (`+∞`: none; not part of the linear design).
    /// Default `+∞`.
    pub u_max_v: f64,
    /// The band the resonance follows. Default 49, 50, 51 Hz.
    pub band: Band,
    /// Least damping ratio of the closed-loop poles above `2·f_max` (the LC resonance under
    /// the current loop), in [0, 1). Default 0.3.
    pub zeta_min: f64,
    /// Least phase margin of the voltage loop, degrees, in [0, 90). Default 30.
    pub pm_v_min_deg: f64,
}

impl Default for InnerSpec {
    fn default() -> Self {
        InnerSpec {
            pm_i_deg: 60.0,
            delay_samples: 1.5,
            bandwidth_ratio: 4.0,
            tau_r_cycles: 0.2,
            w_r_rad_s: 0.0,
            k_ff_i: 1.0,
            k_ff_v: 1.0,
            u_max_v: f64::INFINITY,
            band: Band::PAPER,
            zeta_min: 0.3,
            pm_v_min_deg: 30.0,
        }
    }
}

/// Why gains could not be designed or were refused: one line, naming the key or gain.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InnerDesignError(pub String);

impl fmt::Display for InnerDesignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InnerDesignError {}

fn err<T>(msg: String) -> Result<T, InnerDesignError> {
    Err(InnerDesignError(msg))
}

/// One closed-loop pole.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pole {
    pub z: Complex<f64>,
    /// `|z|`.
    pub radius: f64,
    /// Its frequency `|arg z|/(2πT)`, Hz.
    pub f_hz: f64,
    /// Its damping ratio `−ln|z| / |ln z|` (1 for a real positive pole).
    pub zeta: f64,
}

/// The closed-loop poles with the resonator tuned to one frequency, largest radius first.
#[derive(Clone, Debug, PartialEq)]
pub struct BandPoles {
    pub f_res_hz: f64,
    pub poles: Vec<Pole>,
}

/// A crossover of a loop gain: `|L| = 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    pub f_hz: f64,
    /// `180° + ∠L`, degrees, in (−180, 180].
    pub pm_deg: f64,
}

/// The crossovers of one loop gain between 1 Hz and 0.999 of the Nyquist frequency, lowest
/// first.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopMargins {
    pub crossings: Vec<Crossing>,
}

impl LoopMargins {
    /// The highest crossover (the loop's bandwidth), Hz.
    pub fn crossover_hz(&self) -> Option<f64> {
        self.crossings.last().map(|c| c.f_hz)
    }

    /// The least phase margin over the crossovers, degrees.
    pub fn phase_margin_deg(&self) -> Option<f64> {
        self.crossings.iter().map(|c| c.pm_deg).reduce(f64::min)
    }
}

/// The Thevenin response at one frequency, the resonator tuned to it:
/// `V_o = G·V_ref − Z_o·I_o`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Response {
    pub f_hz: f64,
    pub g: Complex<f64>,
    pub z_o_ohm: Complex<f64>,
}

/// What [`check`] finds for a filter and gains.
#[derive(Clone, Debug, PartialEq)]
pub struct InnerReport {
    pub filter: LcFilter,
    pub f_s_hz: f64,
    pub gains: InnerGains<f64>,
    /// The filter's undamped resonance, Hz.
    pub f_lc_hz: f64,
    /// The poles for the resonator at `f_min`, `f_nom`, `f_max`.
    pub poles: Vec<BandPoles>,
    /// The largest pole radius over the band, and the band frequency it occurs at.
    pub max_radius: f64,
    pub max_radius_at_hz: f64,
    /// The current loop's design model (`network::inverter::LoopGains::current`).
    pub current: LoopMargins,
    /// The voltage loop, resonator at `f_nom` (`network::inverter::LoopGains::voltage`).
    pub voltage: LoopMargins,
    /// At `f_min`, `f_nom`, `f_max`.
    pub responses: Vec<Response>,
    /// The least real part of `Z_o(jω)` from 1 Hz to 0.999 of the Nyquist frequency, resonator
    /// at `f_nom` (Ω), and where (Hz): negative where the DG is not passive (the 5×5 poles take
    /// `i_o` as given; a load closes a further loop through `Z_o`).
    pub z_o_min_re_ohm: f64,
    pub z_o_min_re_at_hz: f64,
}

impl InnerReport {
    /// The least damping ratio of the poles above `f_hz` over the band (1 if there are none).
    pub fn zeta_min_above(&self, f_hz: f64) -> f64 {
        self.poles
            .iter()
            .flat_map(|b| b.poles.iter())
            .filter(|p| p.f_hz > f_hz)
            .map(|p| p.zeta)
            .fold(1.0, f64::min)
    }
}

/// A design: the gains, what [`check`] says of them, and the targets they came from.
#[derive(Clone, Debug, PartialEq)]
pub struct InnerDesign {
    pub gains: InnerGains<f64>,
    pub report: InnerReport,
    /// The current-loop crossover of the continuous design model (step 1), Hz.
    pub f_ci_model_hz: f64,
    /// The voltage-loop crossover aimed at (step 2), Hz.
    pub f_cv_target_hz: f64,
    /// The envelope time constant aimed at (step 3), s.
    pub tau_r_target_s: f64,
}

fn check_f_s(f_s_hz: f64) -> Result<f64, InnerDesignError> {
    if !(f_s_hz.is_finite() && f_s_hz > 0.0) {
        return err(format!("f_s_hz = {f_s_hz}: must be finite and > 0"));
    }
    Ok(1.0 / f_s_hz)
}

fn check_band(b: &Band, f_s_hz: f64) -> Result<(), InnerDesignError> {
    let ok = |x: f64| x.is_finite() && x > 0.0;
    if !ok(b.f_min_hz) {
        return err(format!(
            "band.f_min_hz = {}: must be finite and > 0",
            b.f_min_hz
        ));
    }
    if !(ok(b.f_nom_hz) && b.f_nom_hz >= b.f_min_hz) {
        return err(format!(
            "band.f_nom_hz = {}: must be finite and >= f_min_hz = {}",
            b.f_nom_hz, b.f_min_hz
        ));
    }
    if !(ok(b.f_max_hz) && b.f_max_hz >= b.f_nom_hz) {
        return err(format!(
            "band.f_max_hz = {}: must be finite and >= f_nom_hz = {}",
            b.f_max_hz, b.f_nom_hz
        ));
    }
    // The controller pre-warps its resonator with a series for tan (`controller`'s front
    // end): within 2e-6 up to a tenth of the sampling rate.
    if b.f_max_hz >= 0.1 * f_s_hz {
        return err(format!(
            "band.f_max_hz = {}: must be below a tenth of f_s_hz = {f_s_hz}",
            b.f_max_hz
        ));
    }
    Ok(())
}

fn filter_err(e: network::inverter::InverterError) -> InnerDesignError {
    InnerDesignError(e.0)
}

/// One line for a gain that `InnerGains::validate` refuses.
fn gain_error(g: &InnerGains<f64>, name: &str) -> InnerDesignError {
    let (value, rule) = match name {
        "kp_v_a_per_v" => (g.kp_v_a_per_v, "must be finite and >= 0"),
        "kr_v_a_per_vs" => (g.kr_v_a_per_vs, "must be finite and >= 0"),
        "w_r_rad_s" => (g.w_r_rad_s, "must be finite and >= 0"),
        "kp_i_v_per_a" => (g.kp_i_v_per_a, "must be finite and > 0"),
        "k_ff_i" => (g.k_ff_i, "must be in [0, 1]"),
        "k_ff_v" => (g.k_ff_v, "must be in [0, 1]"),
        "u_max_v" => (g.u_max_v, "must be > 0 (+inf: no limit)"),
        _ => (f64::NAN, "refused"),
    };
    InnerDesignError(format!("{name} = {value}: {rule}"))
}

/// Designs the gains for `filter` sampled at `f_s_hz` (the procedure of the module docs) and
/// checks them ([`check`]); refuses a design whose poles, LC damping or voltage-loop phase
/// margin miss the spec.
pub fn design(
    filter: &LcFilter,
    f_s_hz: f64,
    spec: &InnerSpec,
) -> Result<InnerDesign, InnerDesignError> {
    filter.validate().map_err(filter_err)?;
    let t = check_f_s(f_s_hz)?;
    check_spec(spec, f_s_hz)?;
    let (l, r) = (filter.l_f_h, filter.r_f_ohm);

    // 1. The current loop: π − PM_i = ω T_d + atan(ωL/R), increasing in ω.
    let t_d = spec.delay_samples * t;
    let target = PI - spec.pm_i_deg.to_radians();
    let phase = |w: f64| w * t_d + (w * l).atan2(r);
    // phase(0) = 0 < target ≤ phase(target/T_d): the root lies between.
    let (mut lo, mut hi) = (0.0, target / t_d);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if phase(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let w_ci = 0.5 * (lo + hi);
    let kp_i = (r * r + (w_ci * l).powi(2)).sqrt();

    // 2. The voltage loop's proportional gain on the exact sampled plant.
    let w_cv = w_ci / spec.bandwidth_ratio;
    let band = &spec.band;
    if w_cv <= TAU * 2.0 * band.f_max_hz {
        return err(format!(
            "bandwidth_ratio = {}: the voltage-loop crossover {:.1} Hz is not above twice \
             band.f_max_hz ({} Hz); lower the ratio or the current loop's phase margin",
            spec.bandwidth_ratio,
            w_cv / TAU,
            2.0 * band.f_max_hz
        ));
    }
    let mut gains = InnerGains {
        kp_v_a_per_v: 0.0,
        kr_v_a_per_vs: 0.0,
        w_r_rad_s: spec.w_r_rad_s,
        kp_i_v_per_a: kp_i,
        k_ff_i: spec.k_ff_i,
        k_ff_v: spec.k_ff_v,
        u_max_v: spec.u_max_v,
    };
    let inv = Inverter::new(*filter, gains, t).map_err(filter_err)?;
    let kp_v = 1.0 / inv.voltage_plant(w_cv).norm();

    // 3. The resonant gain from the envelope's time constant.
    let w0 = TAU * band.f_nom_hz;
    let q0 = inv.voltage_plant(w0);
    let c = (0.5 * w0 * t).tan();
    let rate = (q0 / (Complex::new(1.0, -c) * (1.0 + kp_v * q0))).re;
    let tau_r = spec.tau_r_cycles / band.f_nom_hz;
    if !(rate.is_finite() && rate > 0.0 && kp_v.is_finite() && kp_v > 0.0) {
        return err(format!(
            "bandwidth_ratio = {}: the resonant term cannot damp its error at {} Hz \
             (Re of its closed-loop plant = {rate:.3e} V/A); try another ratio",
            spec.bandwidth_ratio, band.f_nom_hz
        ));
    }
    gains.kp_v_a_per_v = kp_v;
    gains.kr_v_a_per_vs = 1.0 / (tau_r * rate);

    let report = check(filter, f_s_hz, &gains, band)?;
    let zeta = report.zeta_min_above(2.0 * band.f_max_hz);
    if zeta < spec.zeta_min {
        return err(format!(
            "pm_i_deg = {}: the least damping ratio of the poles above {} Hz is {zeta:.3} \
             < zeta_min = {}",
            spec.pm_i_deg,
            2.0 * band.f_max_hz,
            spec.zeta_min
        ));
    }
    match report.voltage.phase_margin_deg() {
        Some(pm) if pm >= spec.pm_v_min_deg => {}
        pm => {
            return err(format!(
                "bandwidth_ratio = {}: voltage-loop phase margin {} < pm_v_min_deg = {}",
                spec.bandwidth_ratio,
                pm.map_or("(no crossover)".to_string(), |p| format!("{p:.1}°")),
                spec.pm_v_min_deg
            ))
        }
    }
    Ok(InnerDesign {
        gains,
        report,
        f_ci_model_hz: w_ci / TAU,
        f_cv_target_hz: w_cv / TAU,
        tau_r_target_s: tau_r,
    })
}

fn check_spec(s: &InnerSpec, f_s_hz: f64) -> Result<(), InnerDesignError> {
    let within = |x: f64, lo: f64, hi: f64, lo_open: bool, hi_open: bool| {
        x.is_finite()
            && if lo_open { x > lo } else { x >= lo }
            && if hi_open { x < hi } else { x <= hi }
    };
    let rules: [(&str, f64, bool, &str); 9] = [
        (
            "pm_i_deg",
            s.pm_i_deg,
            within(s.pm_i_deg, 0.0, 90.0, true, true),
            "must be in (0, 90)",
        ),
        (
            "delay_samples",
            s.delay_samples,
            within(s.delay_samples, 0.0, f64::MAX, true, false),
            "must be finite and > 0",
        ),
        (
            "bandwidth_ratio",
            s.bandwidth_ratio,
            within(s.bandwidth_ratio, 1.0, f64::MAX, true, false),
            "must be finite and > 1",
        ),
        (
            "tau_r_cycles",
            s.tau_r_cycles,
            within(s.tau_r_cycles, 0.0, f64::MAX, true, false),
            "must be finite and > 0",
        ),
        (
            "w_r_rad_s",
            s.w_r_rad_s,
            within(s.w_r_rad_s, 0.0, f64::MAX, false, false),
            "must be finite and >= 0",
        ),
        (
            "k_ff_i",
            s.k_ff_i,
            within(s.k_ff_i, 0.0, 1.0, false, false),
            "must be in [0, 1]",
        ),
        (
            "k_ff_v",
            s.k_ff_v,
            within(s.k_ff_v, 0.0, 1.0, false, false),
            "must be in [0, 1]",
        ),
        (
            "zeta_min",
            s.zeta_min,
            within(s.zeta_min, 0.0, 1.0, false, true),
            "must be in [0, 1)",
        ),
        (
            "pm_v_min_deg",
            s.pm_v_min_deg,
            within(s.pm_v_min_deg, 0.0, 90.0, false, true),
            "must be in [0, 90)",
        ),
    ];
    if let Some((name, x, _, rule)) = rules.iter().find(|r| !r.2) {
        return err(format!("{name} = {x}: {rule}"));
    }
    let u_ok = s.u_max_v > 0.0; // false for NaN; +∞ allowed
    if !u_ok {
        return err(format!(
            "u_max_v = {}: must be > 0 (+inf: no limit)",
            s.u_max_v
        ));
    }
    check_band(&s.band, f_s_hz)
}

/// The closed-loop poles with the resonator at `f_res_hz`, largest radius first. With
/// `kr = 0` the resonator's own two modes (which then feed nothing back) are left out.
fn poles_at(inv: &Inverter, f_res_hz: f64) -> Result<Vec<Pole>, InnerDesignError> {
    let cl = inv.closed_loop(TAU * f_res_hz);
    let keep: &[usize] = if inv.gains().kr_v_a_per_vs == 0.0 {
        &[0, 1, 4]
    } else {
        &[0, 1, 2, 3, 4]
    };
    let n = keep.len();
    let mut m = DMatrix::from_fn(n, n, |r, c| cl.a[keep[r]][keep[c]]);
    if !m.iter().all(|x| x.is_finite()) {
        return err("the closed-loop matrix is not finite (gains too large)".into());
    }
    nalgebra::linalg::balancing::balance_parlett_reinsch(&mut m);
    let schur = nalgebra::Schur::try_new(m, f64::EPSILON, 10_000)
        .ok_or_else(|| InnerDesignError("the closed-loop eigenvalues did not converge".into()))?;
    let t = inv.dt_s();
    let mut poles: Vec<Pole> = schur
        .complex_eigenvalues()
        .iter()
        .map(|&z| {
            let ln = z.ln();
            let radius = z.norm();
            Pole {
                z,
                radius,
                f_hz: ln.im.abs() / (TAU * t),
                zeta: if ln.norm() > 0.0 {
                    -ln.re / ln.norm()
                } else {
                    0.0
                },
            }
        })
        .collect();
    poles.sort_by(|a, b| {
        b.radius
            .total_cmp(&a.radius)
            .then(b.z.im.total_cmp(&a.z.im))
    });
    Ok(poles)
}

/// The largest pole radius over the band and where.
fn radius_over(
    inv: &Inverter,
    band: &Band,
) -> Result<(f64, f64, Vec<BandPoles>), InnerDesignError> {
    let mut all = Vec::with_capacity(3);
    let (mut worst, mut at) = (0.0, band.f_nom_hz);
    for f in band.frequencies() {
        let poles = poles_at(inv, f)?;
        if poles[0].radius > worst {
            worst = poles[0].radius;
            at = f;
        }
        all.push(BandPoles { f_res_hz: f, poles });
    }
    Ok((worst, at, all))
}

/// The scan's grid: `n` and the frequency (Hz) of the fractional index `k ∈ [0, n]`, log-spaced
/// from 1 Hz to 0.999·f_s/2.
fn grid(f_s_hz: f64) -> (usize, impl Fn(f64) -> f64) {
    let (f_lo, f_hi) = (1.0f64, 0.999 * 0.5 * f_s_hz);
    let decades = (f_hi / f_lo).log10();
    let n = (decades * SCAN_PER_DECADE as f64).ceil() as usize;
    (n, move |k: f64| f_lo * 10f64.powf(decades * k / n as f64))
}

/// Calls `visit(f)` at every frequency of the grid.
fn scan(f_s_hz: f64, mut visit: impl FnMut(f64)) {
    let (n, at) = grid(f_s_hz);
    for k in 0..=n {
        visit(at(k as f64));
    }
}

/// The crossovers of `gain(ω)` between 1 Hz and 0.999·f_s/2.
fn margins(f_s_hz: f64, gain: impl Fn(f64) -> Complex<f64>) -> LoopMargins {
    let (n, at) = grid(f_s_hz);
    // Whether |L| ≥ 1; NaN (at an ideal resonance) counts as above.
    let above = |f: f64| {
        let m = gain(TAU * f).norm();
        m >= 1.0 || m.is_nan()
    };
    let mut crossings = Vec::new();
    let mut prev = above(at(0.0));
    for k in 1..=n {
        let now = above(at(k as f64));
        if now != prev {
            let (mut a, mut b) = ((k - 1) as f64, k as f64);
            for _ in 0..60 {
                let m = 0.5 * (a + b);
                if above(at(m)) == prev {
                    a = m;
                } else {
                    b = m;
                }
            }
            let f = at(0.5 * (a + b));
            let l = gain(TAU * f);
            let mut pm = 180.0 + l.arg().to_degrees();
            if pm > 180.0 {
                pm -= 360.0;
            }
            crossings.push(Crossing {
                f_hz: f,
                pm_deg: pm,
            });
        }
        prev = now;
    }
    LoopMargins { crossings }
}

/// Checks gains given by a user (or by [`design`]) for `filter` sampled at `f_s_hz`, with the
/// resonator following `band`: refused (one line, naming a gain) if a value is out of range or
/// a closed-loop pole lies beyond [`POLE_RADIUS_MAX`]; otherwise the report.
pub fn check(
    filter: &LcFilter,
    f_s_hz: f64,
    gains: &InnerGains<f64>,
    band: &Band,
) -> Result<InnerReport, InnerDesignError> {
    filter.validate().map_err(filter_err)?;
    let t = check_f_s(f_s_hz)?;
    check_band(band, f_s_hz)?;
    if let Err(controller::InnerError(name)) = gains.validate() {
        return Err(gain_error(gains, name));
    }
    if gains.kp_v_a_per_v == 0.0 {
        return err(
            "kp_v_a_per_v = 0: must be > 0 (without it the capacitor voltage integrates: \
             a closed-loop pole at z = 1)"
                .into(),
        );
    }
    let inv = Inverter::new(*filter, *gains, t).map_err(filter_err)?;
    let (worst, at, poles) = radius_over(&inv, band)?;
    if worst.is_nan() || worst > POLE_RADIUS_MAX {
        let (name, value, lower) = most_sensitive(filter, t, gains, band);
        let why = if worst >= 1.0 {
            "unstable".to_string()
        } else {
            format!(
                "above {POLE_RADIUS_MAX}: slower than {:.0} ms",
                -t / POLE_RADIUS_MAX.ln() * 1e3
            )
        };
        return err(format!(
            "{name} = {value}: closed-loop pole |z| = {worst:.5} at {at} Hz ({why}; {} it \
             moves the pole inward fastest)",
            if lower { "lowering" } else { "raising" }
        ));
    }
    let w_nom = TAU * band.f_nom_hz;
    let current = margins(f_s_hz, |w| inv.loop_gains(w, w_nom).current);
    let voltage = margins(f_s_hz, |w| inv.loop_gains(w, w_nom).voltage);
    let responses = band
        .frequencies()
        .iter()
        .map(|&f| {
            let th = inv.response(TAU * f, TAU * f);
            Response {
                f_hz: f,
                g: th.k,
                z_o_ohm: th.z_th,
            }
        })
        .collect();
    let (mut z_o_min_re_ohm, mut z_o_min_re_at_hz) = (f64::INFINITY, 0.0);
    scan(f_s_hz, |f| {
        let re = inv.response(TAU * f, w_nom).z_th.re;
        if re < z_o_min_re_ohm {
            (z_o_min_re_ohm, z_o_min_re_at_hz) = (re, f);
        }
    });
    Ok(InnerReport {
        filter: *filter,
        f_s_hz,
        gains: *gains,
        f_lc_hz: filter.resonance_hz(),
        poles,
        max_radius: worst,
        max_radius_at_hz: at,
        current,
        voltage,
        responses,
        z_o_min_re_ohm,
        z_o_min_re_at_hz,
    })
}

/// The gain whose relative change moves the largest pole radius most, its value, and whether
/// lowering it moves the pole inward. Among the non-zero gains that enter the poles.
fn most_sensitive(
    filter: &LcFilter,
    t: f64,
    gains: &InnerGains<f64>,
    band: &Band,
) -> (&'static str, f64, bool) {
    type Get = fn(&mut InnerGains<f64>) -> &mut f64;
    let knobs: [(&str, Get); 5] = [
        ("kp_i_v_per_a", |g| &mut g.kp_i_v_per_a),
        ("kp_v_a_per_v", |g| &mut g.kp_v_a_per_v),
        ("kr_v_a_per_vs", |g| &mut g.kr_v_a_per_vs),
        ("k_ff_v", |g| &mut g.k_ff_v),
        ("w_r_rad_s", |g| &mut g.w_r_rad_s),
    ];
    let radius = |g: &InnerGains<f64>| -> f64 {
        Inverter::new(*filter, *g, t)
            .ok()
            .and_then(|inv| radius_over(&inv, band).ok())
            .map_or(f64::NAN, |r| r.0)
    };
    let mut best = ("kp_i_v_per_a", gains.kp_i_v_per_a, true, -1.0);
    for (name, get) in knobs {
        let mut g = *gains;
        let v = *get(&mut g);
        if v == 0.0 {
            continue;
        }
        let mut up = *gains;
        *get(&mut up) = v * 1.01;
        let mut down = *gains;
        *get(&mut down) = v / 1.01;
        let (ru, rd) = (radius(&up), radius(&down));
        if !(ru.is_finite() && rd.is_finite()) {
            continue;
        }
        let slope = (ru - rd).abs();
        if slope > best.3 {
            best = (name, v, ru > rd, slope);
        }
    }
    (best.0, best.1, best.2)
}

impl fmt::Display for InnerReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let g = &self.gains;
        let fl = &self.filter;
        writeln!(
            f,
            "filter L_f = {} mH, R_f = {} Ω, C_f = {} µF, R_d = {} Ω (f_LC = {:.1} Hz), f_s = {} Hz",
            fl.l_f_h * 1e3,
            fl.r_f_ohm,
            fl.c_f_f * 1e6,
            fl.r_d_ohm,
            self.f_lc_hz,
            self.f_s_hz
        )?;
        writeln!(
            f,
            "gains kp_v = {:.5} A/V, kr = {:.4} A/(V·s), w_r = {} rad/s, kp_i = {:.4} V/A, \
             k_ff_i = {}, k_ff_v = {}",
            g.kp_v_a_per_v, g.kr_v_a_per_vs, g.w_r_rad_s, g.kp_i_v_per_a, g.k_ff_i, g.k_ff_v
        )?;
        for (what, m) in [
            ("current loop (design model)", &self.current),
            ("voltage loop", &self.voltage),
        ] {
            write!(f, "{what}:")?;
            if m.crossings.is_empty() {
                write!(f, " no crossover")?;
            }
            for c in &m.crossings {
                write!(f, " crossover {:.1} Hz, PM {:.1}°;", c.f_hz, c.pm_deg)?;
            }
            writeln!(f)?;
        }
        writeln!(
            f,
            "largest |z| = {:.5} (τ = {:.2} ms) at {} Hz",
            self.max_radius,
            -1e3 / (self.f_s_hz * self.max_radius.ln()),
            self.max_radius_at_hz
        )?;
        for b in &self.poles {
            write!(f, "poles, resonance at {} Hz:", b.f_res_hz)?;
            // One line per pair: the pole of the pair with Im z ≥ 0.
            for p in b.poles.iter().filter(|p| p.z.im >= 0.0) {
                let pair = if p.z.im > 0.0 { " pair" } else { "" };
                write!(
                    f,
                    " |z| {:.5} at {:.1} Hz (ζ {:.3}{pair});",
                    p.radius, p.f_hz, p.zeta
                )?;
            }
            writeln!(f)?;
        }
        for r in &self.responses {
            writeln!(
                f,
                "{} Hz: G = {:.6} ∠ {:+.4}°, Z_o = {:.3e} Ω ∠ {:+.1}°",
                r.f_hz,
                r.g.norm(),
                r.g.arg().to_degrees(),
                r.z_o_ohm.norm(),
                r.z_o_ohm.arg().to_degrees()
            )?;
        }
        writeln!(
            f,
            "least Re Z_o = {:.4} Ω at {:.1} Hz (resonator at {} Hz)",
            self.z_o_min_re_ohm,
            self.z_o_min_re_at_hz,
            self.poles.get(1).map_or(f64::NAN, |b| b.f_res_hz)
        )
    }
}

impl fmt::Display for InnerDesign {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "targets: current crossover {:.1} Hz (continuous model), voltage crossover {:.1} Hz, \
             τ_r = {:.1} ms",
            self.f_ci_model_hz,
            self.f_cv_target_hz,
            self.tau_r_target_s * 1e3
        )?;
        write!(f, "{}", self.report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FS: f64 = 12_800.0;

    fn designed(f: &LcFilter) -> InnerDesign {
        design(f, FS, &InnerSpec::default()).unwrap()
    }

    #[test]
    fn the_paper_filters_meet_the_targets() {
        // With a slow resonant term (one cycle) the voltage crossover is the proportional
        // part's within 2 %; the default (0.2 cycles) adds gain there and moves it up by about
        // 10 % (Table 1: 216 Hz against 196 Hz).
        for (tau_r_cycles, tol_cv) in [(1.0, 0.02), (InnerSpec::default().tau_r_cycles, 0.12)] {
            for f in [LcFilter::TABLE_1, LcFilter::TABLE_2] {
                let spec = InnerSpec {
                    tau_r_cycles,
                    ..InnerSpec::default()
                };
                meets_the_targets(&design(&f, FS, &spec).unwrap(), tol_cv);
            }
        }
    }

    fn meets_the_targets(d: &InnerDesign, tol_cv: f64) {
        {
            let r = &d.report;
            assert!(r.max_radius < POLE_RADIUS_MAX, "{r}");
            // The exact sampled model against the continuous one of step 1.
            let pm_i = r.current.phase_margin_deg().unwrap();
            assert!((pm_i - 60.0).abs() < 1.0, "PM_i {pm_i}");
            let f_cv = r.voltage.crossover_hz().unwrap();
            assert!(
                (f_cv / d.f_cv_target_hz - 1.0).abs() < tol_cv,
                "f_cv {f_cv}"
            );
            // The envelope's time constant against its first-order prediction.
            let tau = -1.0 / (FS * r.max_radius.ln());
            assert!((tau / d.tau_r_target_s - 1.0).abs() < 0.1, "τ {tau}");
            assert!(r.zeta_min_above(102.0) > 0.5);
            for resp in &r.responses {
                assert!((resp.g - 1.0).norm() < 2e-3, "{resp:?}");
                assert!(resp.z_o_ohm.norm() < 1e-3, "{resp:?}");
            }
        }
    }

    /// `|det(zI − A)|` by Gaussian elimination, over the product of its rows' 1-norms.
    #[allow(clippy::needless_range_loop)]
    fn relative_det(a: &[[f64; 5]; 5], z: Complex<f64>) -> f64 {
        let mut m: Vec<Vec<Complex<f64>>> = (0..5)
            .map(|r| {
                (0..5)
                    .map(|c| {
                        if r == c {
                            z - a[r][c]
                        } else {
                            (-a[r][c]).into()
                        }
                    })
                    .collect()
            })
            .collect();
        let scale: f64 = m
            .iter()
            .map(|row| row.iter().map(|x| x.norm()).sum::<f64>())
            .product();
        let mut det = Complex::new(1.0, 0.0);
        for c in 0..5 {
            let p = (c..5)
                .max_by(|&i, &j| m[i][c].norm().total_cmp(&m[j][c].norm()))
                .unwrap();
            m.swap(c, p);
            if p != c {
                det = -det;
            }
            det *= m[c][c];
            for r in c + 1..5 {
                let k = m[r][c] / m[c][c];
                for j in c..5 {
                    let x = m[c][j];
                    m[r][j] -= k * x;
                }
            }
        }
        det.norm() / scale
    }

    #[test]
    fn the_poles_are_eigenvalues_of_the_closed_loop() {
        let d = designed(&LcFilter::TABLE_1);
        let inv = Inverter::new(LcFilter::TABLE_1, d.gains, 1.0 / FS).unwrap();
        for b in &d.report.poles {
            let a = inv.closed_loop(TAU * b.f_res_hz).a;
            assert_eq!(b.poles.len(), 5);
            for p in &b.poles {
                let r = relative_det(&a, p.z);
                assert!(r < 1e-10, "pole {} at {} Hz: det {r}", p.z, b.f_res_hz);
            }
        }
    }

    #[test]
    fn unstable_gains_are_refused_naming_the_gain() {
        let mut g = designed(&LcFilter::TABLE_1).gains;
        g.kp_i_v_per_a = 40.0;
        let e = check(&LcFilter::TABLE_1, FS, &g, &Band::PAPER).unwrap_err();
        assert!(
            e.0.starts_with("kp_i_v_per_a = 40: closed-loop pole |z| = ")
                && e.0.contains("(unstable; lowering it"),
            "{e}"
        );
        let mut g = designed(&LcFilter::TABLE_1).gains;
        g.kr_v_a_per_vs = 0.01;
        let e = check(&LcFilter::TABLE_1, FS, &g, &Band::PAPER).unwrap_err();
        assert!(
            e.0.starts_with("kr_v_a_per_vs = 0.01: closed-loop pole |z| = 0.999"),
            "{e}"
        );
        assert!(
            e.0.contains("above 0.999: slower than 78 ms; raising it"),
            "{e}"
        );
    }

    #[test]
    fn bad_values_are_refused_naming_the_key() {
        let g = designed(&LcFilter::TABLE_1).gains;
        let f = LcFilter::TABLE_1;
        let c = |f: &LcFilter, fs: f64, g: &InnerGains<f64>, b: &Band| {
            check(f, fs, g, b).unwrap_err().0
        };
        let mut bad = g;
        bad.k_ff_v = 1.5;
        assert_eq!(
            c(&f, FS, &bad, &Band::PAPER),
            "k_ff_v = 1.5: must be in [0, 1]"
        );
        let mut bad = g;
        bad.kp_v_a_per_v = 0.0;
        assert!(c(&f, FS, &bad, &Band::PAPER).starts_with("kp_v_a_per_v = 0: must be > 0"));
        let mut bad = g;
        bad.kp_i_v_per_a = f64::NAN;
        assert_eq!(
            c(&f, FS, &bad, &Band::PAPER),
            "kp_i_v_per_a = NaN: must be finite and > 0"
        );
        let mut bf = f;
        bf.l_f_h = -1e-3;
        assert_eq!(
            c(&bf, FS, &g, &Band::PAPER),
            "l_f_h = -0.001: must be finite and > 0"
        );
        assert_eq!(
            c(&f, 0.0, &g, &Band::PAPER),
            "f_s_hz = 0: must be finite and > 0"
        );
        let band = Band {
            f_min_hz: 51.0,
            ..Band::PAPER
        };
        assert!(
            c(&f, FS, &g, &band).starts_with("band.f_nom_hz = 50: must be finite and >= f_min_hz")
        );

        let d = |s: InnerSpec| design(&f, FS, &s).unwrap_err().0;
        let base = InnerSpec::default();
        assert_eq!(
            d(InnerSpec {
                pm_i_deg: 95.0,
                ..base
            }),
            "pm_i_deg = 95: must be in (0, 90)"
        );
        assert_eq!(
            d(InnerSpec {
                bandwidth_ratio: 1.0,
                ..base
            }),
            "bandwidth_ratio = 1: must be finite and > 1"
        );
        assert!(d(InnerSpec {
            bandwidth_ratio: 20.0,
            ..base
        })
        .starts_with("bandwidth_ratio = 20: the voltage-loop crossover"));
        assert_eq!(
            d(InnerSpec {
                u_max_v: 0.0,
                ..base
            }),
            "u_max_v = 0: must be > 0 (+inf: no limit)"
        );
    }

    #[test]
    fn a_proportional_voltage_loop_is_checked_without_the_resonator() {
        let mut g = designed(&LcFilter::TABLE_2).gains;
        g.kr_v_a_per_vs = 0.0;
        let r = check(&LcFilter::TABLE_2, FS, &g, &Band::PAPER).unwrap();
        assert_eq!(r.poles[0].poles.len(), 3);
        // No resonance: a steady-state error.
        assert!((r.responses[1].g - 1.0).norm() > 0.1, "{r}");
    }

    #[test]
    fn the_report_prints_one_line_per_item() {
        let text = designed(&LcFilter::TABLE_1).to_string();
        assert!(
            text.contains("current loop (design model): crossover 789"),
            "{text}"
        );
        assert!(text.contains("50 Hz: G = 0.99999"), "{text}");
        assert_eq!(text.lines().count(), 13, "{text}");
    }
}
