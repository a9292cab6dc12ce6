"""microgrid.ssp (SSP 1.0, written by `cascade-fmu build`) loads and runs in libcosim: four
components, the parameter bindings applied (each controller knows its DG), and the run
shares the load by the dispatch curves."""

import zipfile

from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver


def test_ssp_archive_holds_the_system_and_both_fmus(fmu_dir):
    with zipfile.ZipFile(fmu_dir / "microgrid.ssp") as z:
        names = set(z.namelist())
        ssd = z.read("SystemStructure.ssd").decode()
    assert {"SystemStructure.ssd", "resources/DgController.fmu", "resources/CascadedNetwork.fmu"} <= names
    # The full wiring (fmus/cascaded-network/src/wiring.rs): 10 connections per DG, the
    # commands V_cmd, theta_cmd, v_cmd and omega to the network, I, P, Q, v, i and i_f back.
    assert ssd.count("<ssd:Connection ") == 10 * 3
    assert ssd.count('source="resources/DgController.fmu"') == 3


def test_ssp_runs_in_libcosim(fmu_dir):
    ex = CosimExecution.from_ssp_file(str(fmu_dir / "microgrid.ssp"))
    assert ex.num_slaves() == 4
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    idx = {s.name.decode(): s.index for s in ex.slave_infos()}
    assert ex.simulate_until(int(0.5e9))
    vr = {n: {v.name.decode(): v.reference for v in ex.slave_variables(i)} for n, i in idx.items()}
    net = idx["network"]
    p = obs.last_real_values(net, [vr["network"][f"P_{k}"] for k in (1, 2, 3)])
    for k, name in enumerate(["DG1", "DG2", "DG3"], start=1):
        dg_index = obs.last_integer_values(idx[name], [vr[name]["dg_index"]])[0]
        assert dg_index == k, (name, dg_index)
        f, phi = obs.last_real_values(idx[name], [vr[name]["f"], vr[name]["phi"]])
        assert 49.0 <= f <= 51.0
        assert abs(p[k - 1] / sum(p) - phi) < 0.05, (p, phi)
