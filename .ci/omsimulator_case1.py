#!/usr/bin/env python3
"""microgrid.ssp in OMSimulator against our master, over the paper's Case 1 (by hand).

    .ci/omsimulator_case1.py [--omsimulator PATH] [--work DIR]

Run by hand only: CI cannot build OMSimulator (it is in no package registry; it is built from
its sources, with its 3rdParty submodule, by CMake). PATH is its `bin/OMSimulator` (default:
$OMSIMULATOR, else `OMSimulator` on the PATH); its `lib/x86_64-linux-gnu` must be on
LD_LIBRARY_PATH. Needs `target/release/cascade-fmu` (`cargo build --release`).

What it does, in DIR (default: a temporary folder):
1. `cascade-fmu build --config examples/paper.toml --out DIR/fmus`;
2. our master over examples/paper-case1.toml (`simulate --engine fmu`), once with
   `--master jacobi` (OMSimulator's fixed-step master `oms-ma` steps every FMU from the outputs
   at the step's start) and once with the default Gauss-Seidel master;
3. OMSimulator: a Lua script imports DIR/fmus/microgrid.ssp (its system, connections,
   parameter bindings, master and step all from the SSD), sets the network's R_load and L_load
   before each step as our master does (the scenario's load at the step's midpoint, as
   sim::scenario::to_load converts power to R-L at the rated PCC voltage and nominal
   frequency), and takes round(t_end / dt) steps of the SSD's step; result DIR/oms.csv;
4. OMSimulator's command line: `OMSimulator microgrid.ssp --stopTime=t_end` (the load is the
   SSD's binding of R_load and L_load, held), against our Jacobi master over a scenario of
   that load; and each FMU alone, `OMSimulator X.fmu --stopTime=0.5`.

Checks (exit status 1 if one fails):
- OMSimulator ran the whole of Case 1 (a Discard ends its run early with exit status 0);
- at every time of our Jacobi run's results.csv, the powers (P_k, Q_k, P_f_k, P_load, Q_load),
  voltages (V_ref_k, V_pcc), frequencies (f_k), shares (phi_k) and the string current agree to
  1e-6 relative, and the angles theta_k to 1e-6 rad;
- the Gauss-Seidel run's summary.json (the state at the end of each load interval) agrees to
  1e-6 relative. Its whole time series is only reported: a Jacobi master delays every
  connection by one step, which moves the transients after each load step;
- the command-line run of the SSP reaches t_end and agrees with our Jacobi master as above;
  each FMU alone reaches its stop time.
"""
import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import tomllib
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CLI = ROOT / "target" / "release" / "cascade-fmu"
CONFIG = ROOT / "examples" / "paper.toml"
SCENARIO = ROOT / "examples" / "paper-case1.toml"
TOL = 1e-6


def run(cmd, **kw):
    print("$", " ".join(str(c) for c in cmd), flush=True)
    return subprocess.run([str(c) for c in cmd], check=True, **kw)


def ssd_step(ssp: Path) -> float:
    ssd = zipfile.ZipFile(ssp).read("SystemStructure.ssd").decode()
    m = re.search(r'<oms:FixedStepMaster description="oms-ma" stepSize="([^"]+)"', ssd)
    if not m:
        sys.exit(f"{ssp}: the SSD has no oms:FixedStepMaster")
    return float(m.group(1))


def lua_script(ssp: Path, result: Path, loads, v_pcc, omega, dt, steps) -> str:
    rows = ",\n".join(f"  {{{t!r}, {p!r}, {q!r}}}" for t, p, q in loads)
    return f"""-- Written by .ci/omsimulator_case1.py: Case 1 on {ssp.name}.
local loads = {{
{rows}
}}
local v, w, h, steps = {v_pcc!r}, {omega!r}, {dt!r}, {steps}
local function rl(t)  -- sim::scenario::load_at and network::Load::from_power
  local p, q = loads[1][2], loads[1][3]
  for _, l in ipairs(loads) do if t >= l[1] then p, q = l[2], l[3] end end
  local s2, v2 = p * p + q * q, v * v
  return v2 * p / s2, v2 * q / s2 / w
end
local function check(what, status)
  if status ~= 0 then error(what .. " returned status " .. tostring(status)) end
end
local model, status = oms_importFile("{ssp}")
check("oms_importFile", status)
local r_load, l_load = model .. ".microgrid.network.R_load", model .. ".microgrid.network.L_load"
check("oms_setResultFile", oms_setResultFile(model, "{result}", 1))
local r, l = rl(0.5 * h)
check("oms_setReal", oms_setReal(r_load, r))
check("oms_setReal", oms_setReal(l_load, l))
check("oms_instantiate", oms_instantiate(model))
check("oms_initialize", oms_initialize(model))
local t = 0.0
for k = 1, steps do
  r, l = rl(t + 0.5 * h)
  check("oms_setReal", oms_setReal(r_load, r))
  check("oms_setReal", oms_setReal(l_load, l))
  t = t + h
  check("oms_stepUntil", oms_stepUntil(model, t))
end
print(string.format("case1: %d steps, t = %.17g", steps, t))
check("oms_terminate", oms_terminate(model))
check("oms_delete", oms_delete(model))
"""


def omsimulator(oms_bin, args, work: Path, name: str):
    """Runs OMSimulator in `work`; prints the command, its exit status and its errors."""
    tmp = work / "oms-tmp"
    tmp.mkdir(exist_ok=True)
    cmd = [oms_bin, f"--tempDir={tmp}", *map(str, args)]
    p = subprocess.run(cmd, cwd=work, capture_output=True, text=True)
    log = p.stdout + p.stderr
    (work / f"{name}.log").write_text(log)
    print(f"$ {' '.join(cmd)}\n  exit status {p.returncode}; log {work / (name + '.log')}")
    seen = {}
    for line in log.splitlines():
        if line.startswith(("error:", "warning:")):
            seen[line] = seen.get(line, 0) + 1
        elif line.startswith("case1:") or re.match(r"info:\s+\d+ (warnings|errors)", line):
            print("  " + line)
    for line, k in seen.items():
        print(f"  {line}" + (f"   (x{k})" if k > 1 else ""))
    return p.returncode, log


def read_oms(path: Path):
    """OMSimulator's CSV: {time rounded to 1e-9: {signal: value}}. It writes each time twice
    (before and after it passes outputs to inputs; the outputs are the same) and prints 12
    digits; the first row of a time is kept, so that a last step its command line shortens to
    end exactly at --stopTime (1.6e-12 s after 38400 steps of 1/12800 s) does not replace the
    step before it."""
    with open(path) as f:
        r = csv.reader(f)
        head = [h.strip().strip('"') for h in next(r)]
        rows = {}
        for row in r:
            vals = [float(x) for x in row]
            rows.setdefault(round(vals[0], 9), dict(zip(head, vals)))
    return rows


def pairs(n: int):
    """(our results.csv column, OMSimulator signal, kind) for n DGs."""
    sys_ = "microgrid.microgrid."
    out = []
    for k in range(1, n + 1):
        out += [
            (f"f_hz_{k}", f"{sys_}DG{k}.f", "rel"),
            (f"p_w_{k}", f"{sys_}network.P_{k}", "rel"),
            (f"q_var_{k}", f"{sys_}network.Q_{k}", "rel"),
            (f"p_f_w_{k}", f"{sys_}DG{k}.P_f", "rel"),
            (f"v_ref_rms_v_{k}", f"{sys_}DG{k}.V_ref", "rel"),
            (f"phi_{k}", f"{sys_}DG{k}.phi", "rel"),
            (f"theta_rad_{k}", f"{sys_}DG{k}.theta", "angle"),
        ]
    out += [
        ("i_rms_a", f"{sys_}network.I", "rel"),
        ("p_load_w", f"{sys_}network.P_load", "rel"),
        ("q_load_var", f"{sys_}network.Q_load", "rel"),
        ("v_pcc_v", f"{sys_}network.V_pcc", "rel"),
    ]
    return out


def diff(ours: float, theirs: float, kind: str) -> float:
    if kind == "angle":
        d = (theirs - ours) % (2 * math.pi)
        return min(d, 2 * math.pi - d)
    if ours == theirs:
        return 0.0
    return abs(theirs - ours) / max(abs(ours), 1e-300)


def compare_series(results: Path, oms, n: int):
    """The worst difference per column at every common time: {column: (d, t, ours, theirs)}."""
    worst, common, total = {}, 0, 0
    with open(results) as f:
        for row in csv.DictReader(f):
            total += 1
            t = round(float(row["t_s"]), 9)
            if t not in oms:
                continue
            common += 1
            for col, sig, kind in pairs(n):
                a, b = float(row[col]), oms[t][sig]
                d = diff(a, b, kind)
                if d > worst.get(col, (-1.0,))[0]:
                    worst[col] = (d, t, a, b)
    return worst, common, total


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--omsimulator", default=os.environ.get("OMSIMULATOR", "OMSimulator"))
    ap.add_argument("--work", type=Path)
    a = ap.parse_args(argv[1:])
    oms_bin = shutil.which(a.omsimulator) or a.omsimulator
    if not Path(oms_bin).exists():
        sys.exit(f"no OMSimulator at {a.omsimulator} (give --omsimulator or $OMSIMULATOR)")
    if not CLI.exists():
        sys.exit(f"{CLI} is missing: cargo build --release")
    work = a.work or Path(tempfile.mkdtemp(prefix="omsimulator-case1-"))
    work = work.resolve()
    work.mkdir(parents=True, exist_ok=True)

    fmus = work / "fmus"
    run([CLI, "build", "--config", CONFIG, "--out", fmus], stdout=subprocess.DEVNULL)
    for master in ("jacobi", "gauss-seidel"):
        run([CLI, "simulate", "--config", CONFIG, "--scenario", SCENARIO, "--engine", "fmu",
             "--fmus", fmus, "--master", master, "--out", work / master],
            stdout=subprocess.DEVNULL)

    cfg = tomllib.loads(CONFIG.read_text())
    sc = tomllib.loads(SCENARIO.read_text())
    grid = cfg["grid"]
    f_nom = grid.get("f_nom_hz", 0.5 * (grid["f_min_hz"] + grid["f_max_hz"]))
    omega = 2 * math.pi * f_nom
    dt = sc["run"]["dt_s"]
    ssp = fmus / "microgrid.ssp"
    if ssd_step(ssp) != dt:
        sys.exit(f"the SSD's step {ssd_step(ssp)} is not the scenario's {dt}")
    steps = round(sc["run"]["t_end_s"] / dt)
    loads = [(l["t_start_s"], l["p_w"], l.get("q_var", 0.0)) for l in sc["load"]]
    lua = work / "case1.lua"
    result = work / "oms.csv"
    lua.write_text(lua_script(ssp, result, loads, grid["v_pcc_v"], omega, dt, steps))
    status, log = omsimulator(oms_bin, [lua], work, "oms")

    failures = []
    if status != 0 or "case1:" not in log:
        failures.append("OMSimulator did not finish the Lua script")
    oms = read_oms(result)
    t_last = max(oms)
    if abs(t_last - sc["run"]["t_end_s"]) > 0.5 * dt:
        failures.append(f"OMSimulator's run ended at t = {t_last} s")
    n = len(cfg["dg"])

    worst, common, total = compare_series(work / "jacobi" / "results.csv", oms, n)
    print(f"\nvs our Jacobi master, {common} of {total} recorded times:")
    for col, (d, t, x, y) in sorted(worst.items(), key=lambda kv: -kv[1][0]):
        unit = "rad" if col.startswith("theta") else "relative"
        print(f"  {col:16} {d:.2e} {unit} at t = {t} s (ours {x!r}, OMSimulator {y!r})")
    if common != total:
        failures.append(f"only {common} of {total} times in OMSimulator's result")
    bad = [c for c, (d, *_) in worst.items() if d > TOL]
    if bad:
        failures.append(f"vs Jacobi: {bad} differ by more than {TOL}")

    gs, common_gs, _ = compare_series(work / "gauss-seidel" / "results.csv", oms, n)
    c, (d, t, x, y) = max(gs.items(), key=lambda kv: kv[1][0] if kv[0][:5] != "theta" else 0)
    print(f"\nvs our Gauss-Seidel master (reported only): worst {c} {d:.2e} relative at "
          f"t = {t} s (the one-step delay of a Jacobi master, in the transients)")

    summary = json.loads((work / "gauss-seidel" / "summary.json").read_text())
    sys_ = "microgrid.microgrid."
    worst_end = (0.0, None)
    for iv in summary:
        row = oms[round(iv["t_end"], 9)]
        checks = []
        for k in range(n):
            checks += [(iv["p"][k], f"network.P_{k + 1}"), (iv["q"][k], f"network.Q_{k + 1}"),
                       (iv["f"][k], f"DG{k + 1}.f"), (iv["phi"][k], f"DG{k + 1}.phi")]
        checks += [(iv["p_load"], "network.P_load"), (iv["q_load"], "network.Q_load"),
                   (iv["v_pcc_rms_v"], "network.V_pcc")]
        for ours, sig in checks:
            d = diff(ours, row[sys_ + sig], "rel")
            if d > worst_end[0]:
                worst_end = (d, f"{sig} at t = {iv['t_end']} s")
    print(f"vs our Gauss-Seidel master's summary.json (each interval's end): worst "
          f"{worst_end[0]:.2e} relative ({worst_end[1]})")
    if worst_end[0] > TOL:
        failures.append(f"summary.json differs by {worst_end[0]:.2e}")

    # The command line: the SSP with its own (bound) load, and each FMU alone.
    print()
    t_end = sc["run"]["t_end_s"]
    ssd = zipfile.ZipFile(ssp).read("SystemStructure.ssd").decode()
    bound = {k: float(re.search(rf'<ssv:Parameter name="{k}"><ssv:Real value="([^"]+)"', ssd)
                      .group(1)) for k in ("R_load", "L_load")}
    held = work / "held-load.toml"
    held.write_text(f"[run]\nt_end_s = {t_end!r}\ndt_s = {dt!r}\n[[load]]\nt_start_s = 0.0\n"
                    f"r_ohm = {bound['R_load']!r}\nl_h = {bound['L_load']!r}\n")
    run([CLI, "simulate", "--config", CONFIG, "--scenario", held, "--engine", "fmu",
         "--fmus", fmus, "--master", "jacobi", "--out", work / "held-jacobi"],
        stdout=subprocess.DEVNULL)
    status, _ = omsimulator(oms_bin, [ssp, f"--stopTime={t_end!r}", "--resultFile=cli.csv"],
                            work, "cli")
    cli = read_oms(work / "cli.csv")
    if status != 0 or abs(max(cli) - t_end) > 0.5 * dt:
        failures.append(f"OMSimulator {ssp.name}: exit status {status}, ended at {max(cli)} s")
    worst_cli, common, total = compare_series(work / "held-jacobi" / "results.csv", cli, n)
    c, (d, t, x, y) = max(((c, v) for c, v in worst_cli.items() if not c.startswith("theta")),
                          key=lambda kv: kv[1][0])
    print(f"  vs our Jacobi master at the bound load (R_load {bound['R_load']!r} ohm, L_load "
          f"{bound['L_load']!r} H), {common} of {total} times: worst {c} {d:.2e} relative")
    if common != total or d > TOL or max(v[0] for v in worst_cli.values()) > TOL:
        failures.append(f"the command-line run differs from our Jacobi master by {d:.2e}")
    for name in ("DgController", "CascadedNetwork"):
        status, _ = omsimulator(oms_bin, [fmus / f"{name}.fmu", "--stopTime=0.5",
                                          f"--resultFile={name}.csv"], work, name)
        last = max(read_oms(work / f"{name}.csv"))
        print(f"  {name}.fmu alone: last time {last} s")
        if status != 0 or abs(last - 0.5) > 1e-9:
            failures.append(f"{name}.fmu alone: exit status {status}, ended at {last} s")

    for f in failures:
        print("FAIL:", f)
    print("OK" if not failures else "FAILED", f"(work folder {work})")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
