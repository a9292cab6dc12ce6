#!/usr/bin/env python3
"""The paper's Case 1 closed loop in phasor fidelity, written the way a user would without
cascade-fmu: SciPy for the economic dispatch behind the dispatch curves, NumPy for the
controllers and the network phasors, one Python loop over the samples.

It is the reference that `cascade-fmu bench --python PY` times against our FMUs and our native
simulation on the same scenario, and whose results it compares with ours. The model is the
one cascade-fmu documents (README, "Choices where the paper is ambiguous or silent"):

* dispatch curves g_i(I) = P_i*(V_PCC * I) from the economic dispatch at every load (equal
  incremental cost within the limits), tabulated from the guard current I_min (default 1 % of
  the rated current) to the rated current and interpolated linearly; phi_i = g_i / sum_j g_j;
* per DG and sample dt: P_f, Q_f filtered exactly (alpha = 1 - exp(-w_c dt)); the phase
  advances by the exact integral of f over the sample, f = f_min + h/(max(phi, phi_min) S_base)
  * P_f clamped to [f_min, f_max]; V_i = phi_i V_PCC;
* the network: each DG an LC filter (L_f, R_f; C_f with R_d) behind its line, a series R-L load
  that draws the scenario's P, Q at rated voltage and nominal frequency, reactances at the mean
  of the DGs' frequencies; I = sum_k V_k k_k / (z_load + sum_k (z_th,k + z_line,k));
* the loop in the order of a Gauss-Seidel master: the controllers step with what they measured,
  then the network follows their new references (the load at the middle of the step).

Only quadratic costs {a, b, c} are read (the paper's). Usage:

    phasor_closed_loop.py --config examples/paper.toml --scenario examples/paper-case1.toml \
        [--dt S] [--t-end S]

prints one JSON object: dt_s, steps, setup_s (dispatch curves), loop_s (the time loop), and the
state at the end: f_hz, p_w, q_var per DG, i_a.
"""

import argparse
import json
import sys
import time
import tomllib

import numpy as np
from scipy.optimize import brentq


def read_toml(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


def dispatch(p_load, a, b, p_min, p_max):
    """Economic dispatch of p_load W over quadratic costs a P^2 + b P (+ c)."""

    def mismatch(lam):
        return np.clip((lam - b) / (2 * a), p_min, p_max).sum() - p_load

    lo = np.min(b + 2 * a * p_min) - 1.0
    hi = np.max(b + 2 * a * p_max) + 1.0
    lam = brentq(mismatch, lo, hi, xtol=1e-14, rtol=1e-15, maxiter=500)
    return np.clip((lam - b) / (2 * a), p_min, p_max)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", required=True)
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--dt", type=float, help="sample period, s (default: the scenario's)")
    ap.add_argument("--t-end", type=float, help="end time, s (default: the scenario's)")
    ap.add_argument("--points", type=int, default=2001, help="dispatch curve points")
    args = ap.parse_args()

    cfg = read_toml(args.config)
    sc = read_toml(args.scenario)
    g = cfg["grid"]
    dgs = cfg["dg"]
    n = len(dgs)
    run = sc["run"]
    dt = args.dt or run.get("dt_s", 1.0 / 12800.0)
    t_end = args.t_end or run["t_end_s"]
    steps = int(round(t_end / dt))

    v_pcc = g["v_pcc_v"]
    f_min, f_max = g["f_min_hz"], g["f_max_hz"]
    h, s_base, w_c = g["h_hz_per_pu"], g["s_base_va"], g["w_c_rad_s"]
    phi_min = g.get("phi_min", 1e-3)
    f_nom = g.get("f_nom_hz", 0.5 * (f_min + f_max))
    w_nom = 2 * np.pi * f_nom
    p_min = np.array([d.get("p_min_w", 0.0) for d in dgs])
    p_max = np.array([d["p_max_w"] for d in dgs])
    a = np.array([d["cost"]["a"] for d in dgs])
    b = np.array([d["cost"].get("b", 0.0) for d in dgs])
    i_min = g.get("i_min_a", 0.01 * p_max.sum() / v_pcc)

    def per_dg(key, default=0.0):
        return np.array([d.get(key, g.get(key, default)) for d in dgs], dtype=float)

    ideal = g.get("inner_voltage_loop", False)
    l_f, r_f, c_f, r_d = (per_dg(k) * (0.0 if ideal else 1.0)
                          for k in ("l_f_h", "r_f_ohm", "c_f_f", "r_d_ohm"))
    cap = c_f > 0
    c_safe = np.where(cap, c_f, 1.0)
    l_line = np.array([d.get("l_line_h", 0.0) for d in dgs])
    r_line = np.array([d.get("r_line_ohm", 0.0) for d in dgs])

    # Loads: series R-L that draw (P, Q) at the rated voltage and nominal frequency.
    loads = []
    for ld in sc["load"]:
        if "r_ohm" in ld:
            r, l = ld["r_ohm"], ld.get("l_h", 0.0)
        else:
            p, q = ld["p_w"], ld.get("q_var", 0.0)
            s2 = p * p + q * q
            r, l = v_pcc**2 * p / s2, v_pcc**2 * q / s2 / w_nom
        loads.append((ld["t_start_s"], r, l))

    def load_at(t):
        for t0, r, l in reversed(loads):
            if t >= t0:
                return r, l
        return loads[0][1], loads[0][2]

    t0 = time.perf_counter()
    # Offline: the dispatch curves on a grid of currents.
    i_grid = np.linspace(i_min, p_max.sum() / v_pcc, args.points)
    g_grid = np.array([dispatch(v_pcc * i, a, b, p_min, p_max) for i in i_grid]).T
    setup_s = time.perf_counter() - t0

    alpha = -np.expm1(-w_c * dt)
    beta = alpha / (w_c * dt)

    def share(i_a):
        i_eval = max(i_a, i_min)
        gi = np.array([np.interp(i_eval, i_grid, g_grid[k]) for k in range(n)])
        return np.clip(gi / gi.sum(), 0.0, 1.0)

    def frequency(phi, p_f):
        return np.clip(f_min + h / (np.maximum(phi, phi_min) * s_base) * p_f, f_min, f_max)

    def network(v, theta, omega, r_load, l_load):
        w = omega.mean()
        z_l = r_f + 1j * w * l_f
        # Thevenin equivalent of each filter (without a capacitor: just its inductor).
        z_c = r_d - 1j / (w * c_safe)
        k = np.where(cap, z_c / (z_l + z_c), 1.0)
        z_th = np.where(cap, z_l * z_c / (z_l + z_c), z_l)
        src = v * np.exp(1j * theta) * k
        z_load = r_load + 1j * w * l_load
        cur = src.sum() / (z_load + (z_th + r_line + 1j * w * l_line).sum())
        s = (src - z_th * cur) * np.conj(cur)
        return abs(cur), s.real, s.imag

    theta0 = np.array(run.get("theta0_turns", [0.0] * n), dtype=float)
    theta = theta0 - np.floor(theta0)  # turns in [0, 1)
    p_f = np.zeros(n)
    q_f = np.zeros(n)
    phi = share(0.0)
    f = frequency(phi, p_f)
    i_a, p, q = network(phi * v_pcc, 2 * np.pi * theta, 2 * np.pi * f, *load_at(0.0))

    t0 = time.perf_counter()
    for step in range(1, steps + 1):
        phi = share(i_a)
        p_f0 = p_f
        p_f = p_f0 + alpha * (p - p_f0)
        q_f = q_f + alpha * (q - q_f)
        f_mean = frequency(phi, p + (p_f0 - p) * beta)
        theta = theta + f_mean * dt
        theta -= np.floor(theta)
        f = frequency(phi, p_f)
        t = step * dt
        i_a, p, q = network(phi * v_pcc, 2 * np.pi * theta, 2 * np.pi * f, *load_at(t - 0.5 * dt))
    loop_s = time.perf_counter() - t0

    json.dump({
        "dt_s": dt,
        "t_end_s": steps * dt,
        "steps": steps,
        "setup_s": setup_s,
        "loop_s": loop_s,
        "f_hz": f.tolist(),
        "p_w": p.tolist(),
        "q_var": q.tolist(),
        "i_a": float(i_a),
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "scipy": __import__("scipy").__version__,
    }, sys.stdout)
    print()


if __name__ == "__main__":
    main()
