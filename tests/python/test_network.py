"""CascadedNetwork.fmu in fmpy: the validator finds nothing, the phasor solution for given
source voltages equals an independent complex-number computation of the same circuit, and an
EMT state serialized through fmpy continues bit for bit in another instance."""

import cmath
import json
import math
import zipfile

from fmpy import simulate_fmu
from fmpy.validation import validate_fmu


def test_fmpy_validate_finds_no_problems(fmu_dir):
    problems = validate_fmu(str(fmu_dir / "CascadedNetwork.fmu"))
    assert problems == [], problems


def expected_phasor(branches, v, th, w, r_load, l_load):
    """Each DG: Thevenin of the LC filter (R_d in series with C_f), then its line."""
    z_total = complex(r_load, w * l_load)
    e = 0
    ths = []
    for b, vk, tk in zip(branches, v, th):
        z_l = complex(b["r_f_ohm"], w * b["l_f_h"])
        z_c = complex(b["r_d_ohm"], -1.0 / (w * b["c_f_f"]))
        k = z_c / (z_l + z_c)
        z_th = z_l * z_c / (z_l + z_c)
        e += cmath.rect(vk, tk) * k
        z_total += z_th + complex(b["r_line_ohm"], w * b["l_line_h"])
        ths.append((k, z_th))
    i = e / z_total
    p = []
    for (k, z_th), vk, tk in zip(ths, v, th):
        v_out = cmath.rect(vk, tk) * k - z_th * i
        p.append((v_out * i.conjugate()).real)
    return abs(i), p


def test_phasor_solution_matches_an_independent_computation(fmu_dir):
    """With each DG's source the command (source_k = 1: its passive LC filter; the default
    double loop is the closed loop's Thevenin equivalent, checked in the Rust tests)."""
    fmu = str(fmu_dir / "CascadedNetwork.fmu")
    with zipfile.ZipFile(fmu) as z:
        d = json.loads(z.read("resources/network.json"))
    v = [21.0, 35.0, 54.0]
    th = [0.05, 0.0, -0.02]
    w = 2 * math.pi * 49.1
    start = {"R_load": 14.0, "L_load": 6e-3}
    for k in range(3):
        start[f"V_ref_{k + 1}"] = v[k]
        start[f"theta_{k + 1}"] = th[k]
        start[f"omega_{k + 1}"] = w
        start[f"source_{k + 1}"] = 1
    res = simulate_fmu(fmu, start_values=start, output=["I", "P_1", "P_2", "P_3", "P_load"],
                       step_size=1e-3, stop_time=0.01, validate=True)
    i_rms, p = expected_phasor(d["branches"], v, th, w, 14.0, 6e-3)
    last = res[-1]
    assert abs(last["I"] - i_rms) < 1e-9 * i_rms
    for k in range(3):
        assert abs(last[f"P_{k + 1}"] - p[k]) < 1e-9 * abs(p[k]), (k, last[f"P_{k + 1}"], p[k])
    assert abs(last["P_load"] - 14.0 * i_rms ** 2) < 1e-9 * last["P_load"]


def test_emt_state_serialized_in_fmpy_continues_bit_for_bit(fmu_dir):
    """EMT fidelity through fmpy's FMU2Slave: after 200 steps at one load (long enough for
    the network to switch to the composed map of its substeps), fmi2SerializeFMUstate, then
    fmi2DeSerializeFMUstate + fmi2SetFMUstate in a second instance; both continue with the
    same inputs (a load step in between) and give the same bits."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    fmu = str(fmu_dir / "CascadedNetwork.fmu")
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(fmu)
    dt = 1.0 / 12800.0

    def slave(name):
        s = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        s.instantiate()
        return s

    def drive(s, t, r_load):
        ins = [vr[f"v_ref_{k}"] for k in (1, 2, 3)] + [vr["R_load"]]
        vals = [40.0 * math.sin(2 * math.pi * 50.0 * t + k) for k in (1, 2, 3)] + [r_load]
        s.setReal(ins, vals)
        s.doStep(currentCommunicationPoint=t, communicationStepSize=dt)

    outs = [vr[n] for n in ("i", "v_pcc", "v_1", "v_3", "P_2")]
    a = slave("a")
    a.setupExperiment(startTime=0.0)
    a.setInteger([vr["fidelity"]], [2])
    a.enterInitializationMode()
    a.exitInitializationMode()
    t = 0.0
    for _ in range(200):
        drive(a, t, 16.0)
        t += dt
    state = a.getFMUstate()
    data = a.serializeFMUstate(state)
    a.freeFMUstate(state)

    b = slave("b")
    b.setupExperiment(startTime=0.0)
    b.enterInitializationMode()
    b.exitInitializationMode()
    restored = b.deSerializeFMUstate(data)
    b.setFMUstate(restored)
    b.freeFMUstate(restored)
    for j in range(60):
        r_load = 16.0 if j < 30 else 9.0
        drive(a, t, r_load)
        drive(b, t, r_load)
        t += dt
        ya, yb = a.getReal(outs), b.getReal(outs)
        assert [x.hex() for x in ya] == [x.hex() for x in yb], (j, ya, yb)
    for s in (a, b):
        s.terminate()
        s.freeInstance()
