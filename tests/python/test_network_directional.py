"""CascadedNetwork for Co-Simulation (fmus/, fmus/fmi3/) in fmpy: it declares directional
derivatives, and fmpy's getDirectionalDerivative gives, in phasor fidelity, the partials of
the outputs along the inputs that central differences of the outputs a step gives show; in
EMT fidelity zero, the outputs having no feed-through (docs/design.md §6.15)."""

import math

import pytest
from fmpy import extract, read_model_description

from conftest import Named

ARCHIVES = {2: "CascadedNetwork.fmu", 3: "fmi3/CascadedNetwork.fmu"}
OUTPUTS = ["I", "i", "V_pcc", "v_pcc", "P_load", "Q_load"] + [
    f"{o}_{k}" for k in (1, 2, 3) for o in ("P", "Q", "v", "i_f")
]
INPUTS = ["R_load", "L_load"] + [
    f"{i}_{k}" for k in (1, 2, 3) for i in ("V_ref", "theta", "omega", "v_ref")
]
STEP = {"R_load": 1e-4, "L_load": 1e-7, "V_ref": 1e-3, "theta": 1e-5, "omega": 1e-3,
        "v_ref": 1e-3}
DT = 1 / 12800


def cs_instance(fmu_dir, fmi, fidelity):
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi3 import FMU3Slave

    path = str(fmu_dir / ARCHIVES[fmi])
    md = read_model_description(path)
    cls = FMU2Slave if fmi == 2 else FMU3Slave
    fmu = cls(guid=md.guid, unzipDirectory=extract(path),
              modelIdentifier=md.coSimulation.modelIdentifier, instanceName="dd")
    fmu.instantiate()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    named = Named(fmu, md)
    put_int = fmu.setInteger if fmi == 2 else fmu.setInt32
    put_int([vr["fidelity"]], [fidelity])
    if fmi == 2:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    else:
        fmu.enterInitializationMode(startTime=0.0)
    w = 2 * math.pi * 50
    for k in (1, 2, 3):
        named.put([f"V_ref_{k}", f"theta_{k}", f"omega_{k}"],
                  [30.0 + 5 * k, 0.02 * k - 0.03, w + 0.1 * k - 0.2])
    named.put(["R_load", "L_load"], [9.0, 4e-3])
    fmu.exitInitializationMode()
    t = 0.0
    for _ in range(256):
        if fidelity == 2:
            named.put([f"v_ref_{k}" for k in (1, 2, 3)],
                      [60 * math.sin(w * t + 0.1 * k) for k in (1, 2, 3)])
        fmu.doStep(t, DT)
        t += DT
    return md, fmu, named, t


@pytest.mark.parametrize("fmi", [2, 3])
def test_phasor_partials_equal_central_differences(fmu_dir, fmi):
    md, fmu, named, t = cs_instance(fmu_dir, fmi, 1)
    get, put = named.get, named.put
    if fmi == 2:
        assert md.coSimulation.providesDirectionalDerivative
    outs = OUTPUTS
    y0 = get(outs)
    rounding = 64 * 2.2e-16 * max(abs(y) for y in y0)
    worst = 0.0
    for name in INPUTS:
        kv = name
        d = named.dd(outs, [kv], [1.0])
        h = STEP[name.rsplit("_", 1)[0] if name[-1].isdigit() else name]
        base = get([kv])[0]

        def at(delta):
            nonlocal t
            put([kv], [base + delta])
            fmu.doStep(t, DT)
            t += DT
            put([kv], [base])
            return get(outs)

        plus, minus = at(h), at(-h)
        for i, dv in enumerate(d):
            fd = (plus[i] - minus[i]) / (2 * h)
            err = abs(fd - dv)
            assert err <= 1e-6 * max(abs(fd), abs(dv)) + rounding / h, (name, OUTPUTS[i], dv, fd)
            if rounding / h < 1e-8 * abs(fd):
                worst = max(worst, err / abs(fd))
        if name.startswith("v_ref"):
            assert all(x == 0.0 for x in d), (name, d)
    print(f"FMI {fmi}, phasor: {len(outs)} outputs x {len(INPUTS)} inputs, worst relative "
          f"error {worst:.2e}")
    fmu.terminate()
    fmu.freeInstance()


@pytest.mark.parametrize("fmi", [2, 3])
def test_emt_outputs_have_no_feedthrough(fmu_dir, fmi):
    md, fmu, named, t = cs_instance(fmu_dir, fmi, 2)
    get, put = named.get, named.put
    outs = OUTPUTS
    y0 = get(outs)
    assert max(abs(y) for y in y0) > 1.0
    for name in INPUTS:
        kv = name
        assert all(x == 0.0 for x in named.dd(outs, [kv], [1.0])), name
        base = get([kv])[0]
        put([kv], [base + 0.01])
        assert get(outs) == y0, name
        put([kv], [base])
    fmu.terminate()
    fmu.freeInstance()
