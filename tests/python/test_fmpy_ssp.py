"""microgrid.ssp in fmpy's SSP master (fmpy.ssp.simulate_ssp, through
examples/python/run_microgrid_fmpy_ssp.py): the paper's first Case 1 load held for 90 s
reaches our own master's steady state.

Why the tolerance is tight: fmpy steps every FMU, then copies outputs to inputs, so every
connection is delayed by one step. In a synchronous steady state all DGs rotate at one
frequency: the delayed theta_k lag by the same angle (a common phase shift, which moves no
power), and the delayed P, Q, I are constant. So the delay does not move the steady state;
what is left is the transient, which after 90 s has decayed by exp(-90/9.3) (slowest mode
9.3 s). Measured: |dP|/P 1.3e-9, |df| 7e-11 Hz. Asserted: 1e-6 relative, 1e-8 Hz."""

import json
import zipfile

from conftest import run_cli
from run_microgrid_fmpy_ssp import run, ssp_parameter_set

DT = 1e-3
T_END = 90.0
P_L, Q_L = 683.0, 185.0


def test_every_input_connector_is_connected_and_bindings_reach_fmpy(fmu_dir):
    ssp = fmu_dir / "microgrid.ssp"
    ssd = zipfile.ZipFile(ssp).read("SystemStructure.ssd").decode()
    # fmpy.ssp wires an input connector without a connection to the last one it saw: the
    # load is therefore a binding (a start value), not a connector.
    assert ssd.count('kind="input"') == ssd.count("<ssd:Connection ")
    ps = {p.name: p.value for p in ssp_parameter_set(ssp).parameters}
    system = json.loads((fmu_dir / "system.json").read_text())
    for inst in system["instances"]:
        for var, value in inst.get("integer_parameters", {}).items():
            assert int(ps[f"{inst['name']}.{var}"]) == value
    assert float(ps["network.R_load"]) > 0.0


def test_fmpy_ssp_reaches_our_masters_steady_state(fmu_dir, paper_config, tmp_path):
    res = run(fmu_dir / "microgrid.ssp", T_END, DT, P_L, Q_L)
    # fmpy accumulates t += dt while t < stop_time: one step more is possible.
    assert len(res) in (round(T_END / DT), round(T_END / DT) + 1)
    last = res[-1]
    sc = tmp_path / "one-load.toml"
    sc.write_text(f"[run]\nt_end_s = {T_END}\ndt_s = {DT}\n[[load]]\nt_start_s = 0.0\n"
                  f"p_w = {P_L}\nq_var = {Q_L}\n")
    out = tmp_path / "ours"
    run_cli("simulate", "--engine", "fmu", "--fmus", fmu_dir, "--config", paper_config,
            "--scenario", sc, "--out", out)
    ours = json.loads((out / "summary.json").read_text())[-1]
    system = json.loads((fmu_dir / "system.json").read_text())
    dgs = [i["name"] for i in system["instances"] if i["fmu"] == "DgController.fmu"]
    p = [last[f"network.P_{k}"] for k in range(1, len(dgs) + 1)]
    f = [last[f"{g}.f"] for g in dgs]
    phi = [last[f"{g}.phi"] for g in dgs]
    for a, b in zip(p, ours["p"]):
        assert abs(a - b) <= 1e-6 * b, (p, ours["p"])
    for a, b in zip(f, ours["f"]):
        assert abs(a - b) <= 1e-8, (f, ours["f"])
    # The scheme's steady state in fmpy itself: shares = phi, one frequency.
    for a, b in zip(p, phi):
        assert abs(a / sum(p) - b) <= 1e-5 * b, (p, phi)
    assert max(f) - min(f) <= 1e-6
    assert abs((max(f) - min(f)) - ours["f_spread_hz"]) <= 1e-9
