"""The FMI 3.0 Co-Simulation archives (fmus/fmi3/, `cascade-fmu build`'s default) in fmpy: the
validator finds nothing; each FMU simulated alone gives the same bits as its FMI 2.0 archive
(same binary, entered through fmi3* instead of fmi2*); the independent variable `time` reads
the FMU's time; an EMT state serialized through fmi3SerializeFMUState continues bit for bit in
another instance; and what the FMU does not offer is refused with fmi3Error or NULL, not a
crash. (Case 1 through FMI 3.0: test_fmpy_master.py.)"""

import math

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Slave, fmi3Error
from fmpy.validation import validate_fmu

TIME_VR = 2**31 - 1
SIZE_VR = 2**31 - 2
NAMES = ["DgController", "CascadedNetwork"]


@pytest.mark.parametrize("name", NAMES)
def test_fmpy_validate_finds_no_problems(fmu_dir, name):
    path = fmu_dir / "fmi3" / f"{name}.fmu"
    problems = validate_fmu(str(path))
    assert problems == [], problems
    md = read_model_description(str(path), validate=True)
    assert md.fmiVersion == "3.0"
    md2 = read_model_description(str(fmu_dir / f"{name}.fmu"))
    # One table: every FMI 2.0 variable, by name and value reference, plus `time`; the
    # network's per-DG scalars X_1 ... X_n are one array X at X_1's value reference, sized by
    # the UInt64 constant n, and the token then hashes the grouping in.
    arrays = {v.name: v for v in md.modelVariables if v.dimensions}
    expected = {("time", TIME_VR)}
    for v in md2.modelVariables:
        base, _, k = v.name.rpartition("_")
        if base in arrays and k.isdigit():
            if k == "1":
                expected.add((base, v.valueReference))
        else:
            expected.add((v.name, v.valueReference))
    if arrays:
        expected.add(("n", SIZE_VR))
        assert md.guid != md2.guid, "the token covers the arrays"
        n = len([v for v in md2.modelVariables if v.name.startswith("V_ref_")])
        for a in arrays.values():
            assert [d.valueReference for d in a.dimensions] == [SIZE_VR], a.name
            assert "DG " not in (a.description or ""), a.description
        start = arrays["V_ref"].start.split()
        assert len(start) == n, start
    else:
        assert md.guid == md2.guid, "instantiationToken = the FMI 2.0 GUID"
    v3 = {(v.name, v.valueReference) for v in md.modelVariables}
    assert v3 == expected


@pytest.mark.parametrize("name", NAMES)
def test_simulated_alone_equals_the_fmi2_archive(fmu_dir, name):
    kw = dict(stop_time=0.05, output_interval=1 / 12800, step_size=1 / 12800)
    r2 = simulate_fmu(str(fmu_dir / f"{name}.fmu"), **kw)
    r3 = simulate_fmu(str(fmu_dir / "fmi3" / f"{name}.fmu"), **kw)
    assert len(r2) == len(r3) == 641

    # An FMI 2.0 column X_k is element k of the FMI 3.0 array X (recorded with its shape).
    def column3(col):
        if col in r3.dtype.names:
            return r3[col]
        base, _, k = col.rpartition("_")
        assert r3[base].shape == (641, 3), (col, r3[base].shape)
        return r3[base][:, int(k) - 1]

    arrays = [c for c in r3.dtype.names if r3[c].ndim == 2]
    assert len(r3.dtype.names) + 2 * len(arrays) == len(r2.dtype.names)
    for col in r2.dtype.names:
        a, b = r2[col].astype(float), column3(col).astype(float)
        assert np.array_equal(a, b), (col, np.max(np.abs(a - b)))


def slave(md, unzipped, name):
    s = FMU3Slave(guid=md.guid, unzipDirectory=unzipped,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    s.instantiate()
    return s


def test_time_and_emt_state_serialized_continue_bit_for_bit(fmu_dir):
    fmu = str(fmu_dir / "fmi3" / "CascadedNetwork.fmu")
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(fmu)
    dt = 1.0 / 12800.0

    def drive(s, t, r_load):
        # the array v_ref (all three elements) and the scalar R_load: nValues = 4
        ins = [vr["v_ref"], vr["R_load"]]
        vals = [40.0 * math.sin(2 * math.pi * 50.0 * t + k) for k in (1, 2, 3)] + [r_load]
        s.setFloat64(ins, vals)
        s.doStep(currentCommunicationPoint=t, communicationStepSize=dt)

    # i, v_pcc, then the arrays v (3 elements) and P (3): nValues = 8
    outs = [vr[n] for n in ("i", "v_pcc", "v", "P")]
    a = slave(md, unzipped, "a")
    a.setInt32([vr["fidelity"]], [2])
    a.enterInitializationMode(startTime=0.25)
    a.exitInitializationMode()
    assert a.getFloat64([TIME_VR]) == [0.25]
    t = 0.25
    for _ in range(200):
        drive(a, t, 16.0)
        t += dt
    assert a.getFloat64([TIME_VR])[0] == t
    state = a.getFMUState()
    data = a.serializeFMUState(state)
    a.freeFMUState(state)

    b = slave(md, unzipped, "b")
    b.enterInitializationMode(startTime=0.0)
    b.exitInitializationMode()
    restored = b.deserializeFMUState(data)
    b.setFMUState(restored)
    b.freeFMUState(restored)
    assert b.getFloat64([TIME_VR])[0] == t, "the time travels with the state"
    for j in range(60):
        r_load = 16.0 if j < 30 else 9.0
        drive(a, t, r_load)
        drive(b, t, r_load)
        t += dt
        ya, yb = a.getFloat64(outs, nValues=8), b.getFloat64(outs, nValues=8)
        assert len(ya) == 8
        assert [x.hex() for x in ya] == [x.hex() for x in yb], (j, ya, yb)
    for s in (a, b):
        s.terminate()
        s.freeInstance()


def test_what_is_not_offered_is_refused(fmu_dir):
    from fmpy.fmi1 import FMICallException

    fmu = str(fmu_dir / "fmi3" / "DgController.fmu")
    md = read_model_description(fmu)
    unzipped = extract(fmu)
    messages = []

    def log(env, status, category, message):
        messages.append((status, message.decode()))

    s = FMU3Slave(guid=md.guid, unzipDirectory=unzipped,
                  modelIdentifier="DgController", instanceName="x")
    # Model Exchange: DgController (a sampled controller) has no <ModelExchange>; the binary
    # refuses with NULL and says so.
    from fmpy.fmi3 import fmi3LogMessageCallback
    cb = fmi3LogMessageCallback(log)
    inst = s.fmi3InstantiateModelExchange(b"x", md.guid.encode(), None, False, False, None, cb)
    assert not inst
    assert any("does not offer ModelExchange" in m for _, m in messages), messages
    s.instantiate()
    s.enterInitializationMode(startTime=0.0)
    s.exitInitializationMode()
    with pytest.raises(FMICallException):
        s.enterEventMode()
    # A refused call moves the instance to Terminated: DoStep is refused, reading is not.
    with pytest.raises(FMICallException):
        s.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    real = next(v for v in md.modelVariables if v.type == "Float64" and v.name != "time")
    assert len(s.getFloat64([real.valueReference])) == 1
    s.reset()
    s.enterInitializationMode(startTime=0.0)
    s.exitInitializationMode()
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=1 / 12800)
    s.terminate()
    s.freeInstance()
    assert fmi3Error == 3
