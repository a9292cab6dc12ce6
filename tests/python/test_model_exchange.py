"""CascadedNetwork for Model Exchange (fmus/me/, fmus/fmi3/me/: `cascade-fmu build`'s default)
in fmpy: the validator finds nothing; the directional derivatives equal central differences
of the FMU's own derivatives and outputs; and over the paper's Case 1 the network integrated
by fmpy's CVode from the inputs our Co-Simulation run gave the network FMU (recorded step by
step from fmpy_master.py's Case 1, held over each step as the Co-Simulation network holds
them) reproduces that run's network: instantaneous outputs and cycle-mean powers.

The metered P_k of the two differ more (about 3-4e-4 of |S_k|): the Co-Simulation meter is a
SOGI sampled at 12.8 kHz, whose reading of a sinusoid is high by tan^2(w T/2) = 1.5e-4 at
50 Hz, plus the aliases of the held sources; the Model Exchange meter is the continuous SOGI.
That difference is the sampled meter's, printed, and bounded loosely (docs/design.md §6.14)."""

import math

import numpy as np
import pytest
from conftest import Named
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from fmpy_master import Microgrid
from test_fmpy_master import CASE1, load_fn

ARCHIVES = {2: ("me", "CascadedNetwork.fmu"), 3: ("fmi3/me", "CascadedNetwork.fmu")}


def archive(fmu_dir, fmi):
    folder, name = ARCHIVES[fmi]
    return fmu_dir / folder / name


@pytest.mark.parametrize("fmi", [2, 3])
def test_fmpy_validate_finds_no_problems(fmu_dir, fmi):
    path = archive(fmu_dir, fmi)
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path), validate=True)
    assert md.modelExchange is not None and md.coSimulation is None
    states = [v for v in md.modelVariables if v.name.startswith("x_")]
    derivatives = [v for v in md.modelVariables if v.name.startswith("der(x_")]
    assert len(states) == len(derivatives) == 17
    assert len(md.derivatives) == 17
    if fmi == 2:
        assert md.modelExchange.providesDirectionalDerivative
    else:
        # fmpy 0.3.32 reads FMI 3.0's flag under FMI 2.0's name; the file has FMI 3.0's.
        import zipfile

        xml = zipfile.ZipFile(path).read("modelDescription.xml").decode()
        assert 'providesDirectionalDerivatives="true"' in xml


def me_instance(fmu_dir, fmi, name="me"):
    from fmpy.fmi2 import FMU2Model
    from fmpy.fmi3 import FMU3Model

    path = str(archive(fmu_dir, fmi))
    md = read_model_description(path)
    cls = FMU2Model if fmi == 2 else FMU3Model
    fmu = cls(guid=md.guid, unzipDirectory=extract(path),
              modelIdentifier=md.modelExchange.modelIdentifier, instanceName=name)
    fmu.instantiate()
    return md, fmu


@pytest.mark.parametrize("fmi", [2, 3])
def test_directional_derivatives_equal_central_differences(fmu_dir, fmi):
    md, fmu = me_instance(fmu_dir, fmi)
    # by name; an FMI 3.0 array's elements as X_k, gathered into whole arrays (conftest.Named)
    named = Named(fmu, md)
    get, put = named.get, named.put
    if fmi == 2:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    else:
        fmu.enterInitializationMode(startTime=0.0)
    put([f"v_ref_{k}" for k in (1, 2, 3)], [30.0, -12.0, 55.0])
    put(["R_load", "L_load"], [14.0, 5e-3])
    fmu.exitInitializationMode()
    if fmi == 2:
        fmu.newDiscreteStates()
    else:
        fmu.updateDiscreteStates()
    fmu.enterContinuousTimeMode()
    import ctypes

    states = [v for v in md.modelVariables if v.name.startswith("x_")]
    x = [3.0 * math.sin(0.7 * j) + 0.5 for j in range(len(states))]

    def set_states(xs):
        fmu.setContinuousStates((len(xs) * ctypes.c_double)(*xs), len(xs))

    set_states(x)
    unknowns = [v.name for v in md.modelVariables if v.name.startswith("der(x_")]
    unknowns += ["I", "i", "V_pcc", "P_load", "P_2", "Q_3", "v_1"]
    knowns = [v.name for v in states]
    knowns += ["v_ref_1", "omega_2", "R_load", "L_load"]
    worst = 0.0
    for j, kv in enumerate(knowns):
        d = named.dd(unknowns, [kv], [1.0])
        base = get([kv])[0]
        step = 1e-6 * max(abs(base), 1e-3)

        def at(delta):
            # A state through fmi2SetContinuousStates, an input through fmi2SetReal.
            if j < len(states):
                set_states([xi + (delta if i == j else 0.0) for i, xi in enumerate(x)])
            else:
                put([kv], [base + delta])
            r = get(unknowns)
            set_states(x)
            put([kv], [base]) if j >= len(states) else None
            return r

        plus, minus = at(step), at(-step)
        for i, dv in enumerate(d):
            fd = (plus[i] - minus[i]) / (2 * step)
            floor = 1e-12 * max(abs(plus[i]), abs(minus[i])) / step
            rel = abs(fd - dv) / max(abs(fd), abs(dv), floor, 1e-300)
            worst = max(worst, rel)
            assert rel <= 1e-6, (kv, unknowns[i], dv, fd)
    print(f"\nFMI {fmi}.0: {len(unknowns)} unknowns x {len(knowns)} knowns, "
          f"largest relative difference to central differences {worst:.2e}")
    fmu.terminate()
    fmu.freeInstance()


@pytest.fixture(scope="module")
def case1_network_run(fmu_dir, paper_config):
    """Case 1 through fmpy_master.py (FMI 2.0 Co-Simulation, EMT fidelity, our master's
    algorithm), recording the network's inputs of every step and its outputs after it."""
    import tomllib

    sc = tomllib.loads(CASE1.read_text())
    cfg = tomllib.loads(paper_config.read_text())
    dt, t_end = sc["run"]["dt_s"], sc["run"]["t_end_s"]
    g = cfg["grid"]
    omega = math.tau * g.get("f_nom_hz", 0.5 * (g["f_min_hz"] + g["f_max_hz"]))
    r_fn, l_fn = load_fn(sc["load"], g["v_pcc_v"], omega, dt)
    ins = [f"v_ref_{k}" for k in (1, 2, 3)] + [f"omega_{k}" for k in (1, 2, 3)]
    ins += ["R_load", "L_load"]
    outs = ["i", "v_1", "v_2", "v_3", "P_1", "P_2", "P_3"]
    steps = round(t_end / dt)
    u = np.zeros((steps, len(ins)))
    y = np.zeros((steps, len(outs)))
    import json

    system = json.loads((fmu_dir / "system.json").read_text())
    # EMT, as `simulate --fidelity emt`: the network's ODE, each controller's double loop.
    fidelity = {f"{i['name']}.fidelity": 3 for i in system["instances"]
                if i["fmu"] == "DgController.fmu"}
    fidelity["network.fidelity"] = 2
    with Microgrid(fmu_dir, parameters=fidelity) as mg:
        mg.initialize(0.0, t_end, inputs={"network.R_load": r_fn, "network.L_load": l_fn})
        for k in range(steps):
            mg.step(dt)
            u[k] = [mg.get(f"network.{n}") for n in ins]
            y[k] = [mg.get(f"network.{n}") for n in outs]
    return dt, steps, ins, outs, u, y


def array_input_class():
    """fmpy 0.3.32's simulate_fmu input (`fmpy.simulation.Input`) stacks every continuous
    Float64 input signal into one table (`np.stack`), which fails ("all input arrays must have
    the same shape") for the FMI 3.0 network's array inputs `v_ref` and `omega` (3 elements)
    beside the scalars `R_load` and `L_load` (docs/design.md §13.8). This subclass gives
    fmpy's own class the scalars and adds the arrays as a second group of the same kind, which
    fmpy's `apply` then sets with one `fmi3SetFloat64` (nValues = the elements)."""
    from ctypes import c_int, c_uint32

    from fmpy import fmi3, simulation

    class ArrayInput(simulation.Input):
        def __init__(self, fmu, md, signals, set_input_derivatives=False):
            import contextlib
            import io

            names = signals.dtype.names
            scalars = [n for n in names if signals[n][0].size == 1]
            arrays = [v for v in md.modelVariables if v.causality == "input"
                      and v.name in names and signals[v.name][0].size > 1]
            # fmpy warns of every input without a signal; the arrays have theirs below.
            said = io.StringIO()
            with contextlib.redirect_stdout(said):
                super().__init__(fmu, md, signals[scalars], set_input_derivatives)
            for line in said.getvalue().splitlines():
                if not any(f'"{v.name}"' in line for v in arrays):
                    print(line)
            if not arrays:
                return
            vrs = [v.valueReference for v in arrays]
            size = sum(signals[v.name][0].size for v in arrays)
            info = type(self.continuous[0])
            self.continuous.append(info(
                vrs=(c_uint32 * len(vrs))(*vrs),
                values=(fmi3.fmi3Float64 * size)(),
                order=(c_int * len(vrs))(*([1] * len(vrs))),
                derivatives=(fmi3.fmi3Float64 * 9)(),
                table=np.asarray(np.stack([signals[v.name] for v in arrays]),
                                 dtype=fmi3.fmi3Float64),
                setter=fmu.fmi3SetFloat64))

    return ArrayInput


@pytest.mark.parametrize("fmi", [2, 3])
def test_cvode_on_the_recorded_inputs_reproduces_the_co_simulation_network(
        fmu_dir, case1_network_run, fmi, monkeypatch):
    dt, steps, ins, outs, u, y = case1_network_run
    # The inputs held over each step: two samples per step, the second at the next step's
    # time (fmpy makes a time event of each repeated time).
    t = np.arange(steps + 1) * dt
    held = np.repeat(u, 2, axis=0)
    times = np.column_stack([t[:-1], t[1:]]).reshape(-1)
    if fmi == 2:
        fields = [("time", np.float64)] + [(n, np.float64) for n in ins]
        columns = [held[:, j] for j in range(len(ins))]
        record = outs
    else:
        # FMI 3.0: one array per DG quantity (v_ref, omega), the load's scalars.
        from fmpy import simulation

        monkeypatch.setattr(simulation, "Input", array_input_class())
        fields = [("time", np.float64), ("v_ref", np.float64, (3,)),
                  ("omega", np.float64, (3,)), ("R_load", np.float64), ("L_load", np.float64)]
        columns = [held[:, 0:3], held[:, 3:6], held[:, 6], held[:, 7]]
        record = ["i", "v", "P"]
    signals = np.zeros(len(times), dtype=fields)
    signals["time"] = times
    for (name, *_), col in zip(fields[1:], columns):
        signals[name] = col
    res = simulate_fmu(str(archive(fmu_dir, fmi)), fmi_type="ModelExchange", solver="CVode",
                       relative_tolerance=1e-10, stop_time=t[-1], output_interval=dt,
                       input=signals, output=record, start_values={"fidelity": 2})
    # fmpy records each output time once (after its event); sample at the step ends.
    idx = np.searchsorted(res["time"], t[1:] - 1e-12)
    assert np.allclose(res["time"][idx], t[1:], rtol=0, atol=1e-9)
    if fmi == 2:
        me = np.column_stack([res[n][idx] for n in outs])
    else:
        me = np.column_stack([res["i"][idx], res["v"][idx], res["P"][idx]])
    # Instantaneous i, v_k: relative to the peak of each over the run.
    inst = {n: j for j, n in enumerate(outs) if not n.startswith("P_")}
    for n, j in inst.items():
        rel = np.max(np.abs(me[:, j] - y[:, j])) / np.max(np.abs(y[:, j]))
        print(f"FMI {fmi}.0 ME vs CS, {n}: max difference {rel:.2e} of its peak")
        assert rel < 2e-4, (n, rel)
    # Powers: the mean of v_k * i over the last cycle (20 ms) before each interval's end.
    per_cycle = round(0.02 / dt)
    worst = 0.0
    for end in (1.0, 2.0, 3.0):
        k1 = round(end / dt)
        window = slice(k1 - per_cycle, k1)
        for k in (1, 2, 3):
            pv, pi = inst[f"v_{k}"], inst["i"]
            p_cs = np.mean(y[window, pv] * y[window, pi])
            p_me = np.mean(me[window, pv] * me[window, pi])
            rel = abs(p_me - p_cs) / abs(p_cs)
            worst = max(worst, rel)
            assert rel < 1e-4, (end, k, p_cs, p_me)
            j = outs.index(f"P_{k}")
            metered = abs(me[k1 - 1, j] - y[k1 - 1, j]) / abs(y[k1 - 1, j])
            print(f"t = {end} s, DG {k}: cycle-mean power CS {p_cs:.4f} W, ME {p_me:.4f} W "
                  f"({rel:.2e}); metered P_k differ by {metered:.2e} (the sampled meter)")
            assert metered < 1e-3
    print(f"FMI {fmi}.0: largest relative difference of the cycle-mean powers {worst:.2e}")
