#!/usr/bin/env python3
"""Checks that `cascade-fmu bench --json` output has every figure of issue 9 (CI smoke run).

Usage: check_bench_json.py BENCH.json. Asserts presence and finiteness only, never speed; and
that the Python reference, when it ran, reproduced our native results.
"""

import json
import math
import sys


def positive(v, where):
    assert isinstance(v, (int, float)) and math.isfinite(v) and v > 0, f"{where}: {v!r}"


def main(path):
    with open(path) as f:
        d = json.load(f)
    for k in ("cpu", "cores", "rustc"):
        assert d["machine"].get(k), f"machine.{k}"
    assert d["command"].split()[1] == "bench", d["command"]
    for p in ("f32", "f64", "f32_instantaneous", "f64_instantaneous"):
        positive(d["controller"]["ns_per_step"][p], f"controller.{p}")
    strings = d["network"]["strings"]
    assert [s["fidelity"] for s in strings] == ["phasor", "emt", "emt_substeps"]
    for s in strings:
        for n in ("3", "10", "100", "1000"):
            positive(s["ns_per_step"][n], f"network.{s['fidelity']}.{n}")
        positive(s["ratio_1000_over_10"], "ratio_1000_over_10")
    layer = d["fmi_layer"]
    assert "skipped" not in layer, layer["skipped"]
    for name in ("c_reference", "fmi_export"):
        positive(layer["ns_per_call"][name], f"fmi_layer.ns_per_call.{name}")
        positive(layer["instructions_per_call"][name], f"fmi_layer.instructions_per_call.{name}")
    positive(layer["ratio_fmi_export_over_c"], "fmi_layer ratio")
    calls = d["fmu"]["ns_per_call"]
    for name in ("DgController_phasor", "DgController_emt", "CascadedNetwork_phasor",
                 "CascadedNetwork_emt", "Dahlquist_c_reference"):
        positive(calls[name], f"fmu.{name}")
    positive(d["fmu"]["ratio_dg_controller_over_dahlquist"], "ratio")
    runs = d["cosim"]["runs"]
    assert {(r["fidelity"], r["dt_s"]) for r in runs} == {
        ("phasor", 7.8125e-05), ("phasor", 0.001), ("phasor", 0.01), ("emt", 7.8125e-05)}
    for r in runs:
        positive(r["fmu"]["real_time_factor"], "cosim fmu")
        positive(r["native"]["real_time_factor"], "cosim native")
        positive(r["fmu_over_native"], "cosim fmu_over_native")
        assert r["fmu_steps_per_step"] == 4, r
        assert math.isfinite(r["overhead_ns_per_fmu_step"]), r
        dev = r["deviation_from_fine"]
        if r["dt_s"] > 7.8125e-05:
            assert dev["compared_times"] > 0, r
            for k in ("max_abs_df_hz", "max_rel_dp"):
                assert math.isfinite(dev[k]) and dev[k] >= 0, (k, r)
        else:
            assert dev is None, r
    py = d["python_reference"]
    if "skipped" not in py:
        assert "error" not in py, py.get("error")
        positive(py["loop_s"], "python loop_s")
        positive(py["python_over_fmu"], "python_over_fmu")
        assert py["agreement"]["agrees"], py["agreement"]
    eig = d["stability"]["runs"]
    assert {r["n"] for r in eig} >= {3, 100}, eig
    for r in eig:
        positive(r["total_s"], f"eigenvalues n={r['n']}")
        assert r["states"] == 3 * r["n"] and r["stable"], r
    for t in d["targets"]:
        positive(t["measured"], t["what"])
        assert isinstance(t["met"], bool), t
    print(f"{path}: every figure present ({len(d['targets'])} targets reported)")


if __name__ == "__main__":
    main(sys.argv[1])
