"""A Gauss-Seidel co-simulation master in Python over fmpy's low-level FMU2Slave (FMI 2.0) or
FMU3Slave (FMI 3.0) API: the instances and connections of `system.json` (written by
`cascade-fmu build` next to the FMUs), stepped in the order listed there, each seeing the newest
outputs of the ones before it - the order of cascade-fmu's own master, so both give the same
numbers. With `fmi=3` the FMUs are the FMI 3.0 archives in `fmu_dir/fmi3/` (same names, same
binaries, same variables), driven through the fmi3* functions.

    from fmpy_master import Microgrid
    with Microgrid(fmu_dir, parameters={"DG1.h": 0.3}) as mg:
        mg.initialize(0.0, 10.0, inputs={"network.R_load": lambda t: 16.5})
        for _ in range(10_000):
            mg.step(1e-3)
        print(mg.get("DG1.f"))

Nothing here knows the models' variables: names and types come from each modelDescription.
"""

import json
import math
import pathlib
import shutil

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave


def series_rl(p_w, q_var, v_rms, omega):
    """The series R-L load that draws p_w + j q_var at v_rms and omega (the same arithmetic
    as the scenarios' p_w/q_var loads)."""
    s2 = p_w * p_w + q_var * q_var
    v2 = v_rms * v_rms
    return v2 * p_w / s2, v2 * q_var / s2 / omega


def array_elements(md):
    """FMI 3.0 arrays (the network's per-DG variables, X of n elements at X_1's value
    reference): {value reference: size}, and the FMI 2.0 scalar names X_k that system.json
    uses, each as (array variable, 0-based element)."""
    by_vr = {v.valueReference: v for v in md.modelVariables}
    size, elements = {}, {}
    for v in md.modelVariables:
        if not getattr(v, "dimensions", None):
            continue
        (d,) = v.dimensions
        n = int(d.start if d.start is not None else by_vr[d.valueReference].start)
        size[v.valueReference] = n
        for k in range(n):
            elements[f"{v.name}_{k + 1}"] = (v, k)
    return size, elements


def gather(refs, size):
    """One call's value references from (value reference, element or None) pairs: each array
    once and whole, in order of first mention; each ref's position in the call's values; and
    their number (FMI 3.0 nValues)."""
    call, start, pos, total = [], {}, [], 0
    for vr, k in refs:
        if vr not in start:
            start[vr] = total
            call.append(vr)
            total += size.get(vr, 1)
        pos.append(start[vr] + (k or 0))
    return call, pos, total


class Instance:
    """One FMU instance: its variables by name and typed get/set, through FMI 2.0 or 3.0."""

    def __init__(self, name, md, unzipdir):
        self.name = name
        self.vars = {v.name: v for v in md.modelVariables}
        self.fmi3 = md.fmiVersion.startswith("3")
        self.size, self.elements = array_elements(md)
        cls = FMU3Slave if self.fmi3 else FMU2Slave
        self.fmu = cls(guid=md.guid, unzipDirectory=unzipdir,
                       modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        f = self.fmu
        # (get, set) of each FMI type name of both versions.
        if self.fmi3:
            real = (f.getFloat64, f.setFloat64)
            self.access = {"Float64": real, "Int32": (f.getInt32, f.setInt32),
                           "Boolean": (f.getBoolean, f.setBoolean),
                           "String": (f.getString, f.setString)}
        else:
            real = (f.getReal, f.setReal)
            integer = (f.getInteger, f.setInteger)
            self.access = {"Real": real, "Integer": integer, "Enumeration": integer,
                           "Boolean": (f.getBoolean, f.setBoolean),
                           "String": (f.getString, f.setString)}
        self.real_type = "Float64" if self.fmi3 else "Real"

    def var(self, name):
        if name in self.vars:
            return self.vars[name]
        if name in self.elements:
            return self.elements[name][0]
        raise KeyError(f"{self.name} has no variable {name!r}")

    def ref(self, name):
        """(value reference, element index or None) of a variable or array element."""
        if name in self.elements and name not in self.vars:
            v, k = self.elements[name]
            return (v.valueReference, k)
        return (self.var(name).valueReference, None)

    def _gather(self, refs):
        return gather(refs, self.size)

    def read(self, type_, refs):
        call, pos, total = self._gather(refs)
        get = self.access[type_][0]
        x = get(call, nValues=total) if self.fmi3 else get(call)
        return [x[p] for p in pos]

    def write(self, type_, refs, values):
        """Whole arrays in one call: an array of which `refs` names only some elements is
        read first, so that the others keep their values."""
        call, pos, total = self._gather(refs)
        if len(set(pos)) < total:
            get = self.access[type_][0]
            buf = list(get(call, nValues=total) if self.fmi3 else get(call))
        else:
            buf = [None] * total
        for p, x in zip(pos, values):
            buf[p] = x
        self.access[type_][1](call, buf)

    def vr(self, name):
        return self.var(name).valueReference

    def set(self, name, value):
        v = self.var(name)
        if v.type in ("Real", "Float64"):
            value = float(value)
        elif v.type == "Boolean":
            value = bool(value)
        elif v.type == "String":
            value = str(value)
        else:
            value = int(value)
        self.write(v.type, [self.ref(name)], [value])

    def get(self, name):
        v = self.var(name)
        return self.read(v.type, [self.ref(name)])[0]

    def get_reals(self, refs):
        return self.read(self.real_type, refs)

    def set_reals(self, refs, values):
        self.write(self.real_type, refs, values)

    def setup(self, start_time, stop_time):
        """FMI 2.0: fmi2SetupExperiment, then initialisation mode; FMI 3.0:
        fmi3EnterInitializationMode carries the experiment (called in `enter`)."""
        self.experiment = (start_time, stop_time)
        if not self.fmi3:
            self.fmu.setupExperiment(startTime=start_time, stopTime=stop_time)

    def enter(self):
        if self.fmi3:
            start, stop = self.experiment
            self.fmu.enterInitializationMode(startTime=start, stopTime=stop)
        else:
            self.fmu.enterInitializationMode()


class Microgrid:
    """The system of `fmu_dir/system.json`. `parameters`: {"instance.variable": value} set
    before initialisation, after system.json's own (e.g. each controller's dg_index). `fmi`:
    2 (the archives in fmu_dir) or 3 (those in fmu_dir/fmi3)."""

    def __init__(self, fmu_dir, parameters=None, fmi=2):
        fmu_dir = pathlib.Path(fmu_dir)
        system = json.loads((fmu_dir / "system.json").read_text())
        archives = fmu_dir / {2: ".", 3: "fmi3"}[fmi]
        self._unzipped = {}
        self.instances = []
        self.starts = {}
        for inst in system["instances"]:
            path = str(archives / inst["fmu"])
            if path not in self._unzipped:
                self._unzipped[path] = (read_model_description(path), extract(path))
            md, unzipdir = self._unzipped[path]
            self.instances.append(Instance(inst["name"], md, unzipdir))
            for kind in ("integer_parameters", "real_parameters", "parameters"):
                for var, value in inst.get(kind, {}).items():
                    self.starts[f"{inst['name']}.{var}"] = value
        self.starts.update(parameters or {})
        self.by_name = {i.name: i for i in self.instances}
        for path in self.starts:
            self._split(path)
        # Connections into each instance, grouped by source: (source, [source refs], [refs]),
        # a ref (value reference, element index or None) as Instance.ref gives it.
        groups = {}
        for c in system["connections"]:
            src, src_var = self._split(c["from"])
            dst, dst_var = self._split(c["to"])
            g = groups.setdefault((dst.name, src.name), (src, [], []))
            g[1].append(src.ref(src_var))
            g[2].append(dst.ref(dst_var))
        self.into = {i.name: [g for (d, _), g in groups.items() if d == i.name]
                     for i in self.instances}
        self.inputs = {}
        self.time = 0.0
        for i in self.instances:
            i.fmu.instantiate()

    def _split(self, path):
        name, _, var = path.partition(".")
        if name not in self.by_name:
            raise KeyError(f"no instance {name!r} in system.json ({path})")
        inst = self.by_name[name]
        inst.var(var)
        return inst, var

    def get(self, path):
        inst, var = self._split(path)
        return inst.get(var)

    def _apply_inputs(self, inst, t):
        for (name, var), f in self.inputs.items():
            if name == inst.name:
                inst.set(var, f(t))

    def _transfer_into(self, inst):
        for src, src_vrs, dst_vrs in self.into[inst.name]:
            inst.set_reals(dst_vrs, src.get_reals(src_vrs))

    def initialize(self, start_time, stop_time, inputs=None):
        """Parameters, the experiment and initialisation mode, the inputs at start_time and
        one Gauss-Seidel pass of the connections, the exit of initialisation mode.
        `inputs`: {"instance.variable": f(t)}, applied before every step at its start."""
        self.inputs = {}
        for path, f in (inputs or {}).items():
            inst, var = self._split(path)
            self.inputs[(inst.name, var)] = f
        for inst in self.instances:
            for path, value in self.starts.items():
                name, _, var = path.partition(".")
                if name == inst.name:
                    inst.set(var, value)
            inst.setup(start_time, stop_time)
        for inst in self.instances:
            inst.enter()
        for inst in self.instances:
            self._apply_inputs(inst, start_time)
        for inst in self.instances:
            self._transfer_into(inst)
        for inst in self.instances:
            inst.fmu.exitInitializationMode()
        self.time = start_time

    def step(self, h):
        """One macro step t -> t + h: each instance in order gets its inputs and the newest
        outputs of its sources, then steps."""
        t = self.time
        for inst in self.instances:
            self._apply_inputs(inst, t)
            self._transfer_into(inst)
            inst.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        self.time = t + h

    def close(self):
        for inst in self.instances:
            try:
                inst.fmu.terminate()
            finally:
                inst.fmu.freeInstance()
        for _, unzipdir in self._unzipped.values():
            shutil.rmtree(unzipdir, ignore_errors=True)
        self._unzipped = {}

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def run_constant_load(fmu_dir, r_ohm, l_h, t_end, dt, parameters=None, record=(), fmi=2):
    """One constant load for t_end with step dt; returns {path: value} of `record` at the end."""
    steps = round(t_end / dt)
    with Microgrid(fmu_dir, parameters, fmi=fmi) as mg:
        mg.initialize(0.0, t_end, inputs={"network.R_load": lambda t: r_ohm,
                                          "network.L_load": lambda t: l_h})
        for _ in range(steps):
            mg.step(dt)
        return {p: mg.get(p) for p in record}


def run_plan_scenario(sc, fmu_dir, dt, t_end, dgs, uploaded):
    """One scenario of `cascade-fmu sweep`'s plan.json through the FMUs (a Dask task in
    sweep_dask.py); returns its row with the column names of sweep.csv. `uploaded`: the FMUs,
    system.json and tables are in the Dask worker's local directory."""

    params = dict(sc["parameters"])
    if uploaded:
        from distributed import get_worker

        local = pathlib.Path(get_worker().local_directory)
        fmu_dir = local
        for k, v in params.items():
            if k.endswith(".table_file"):
                params[k] = str(local / pathlib.Path(v).name)
    n = len(dgs)
    record = [f"{g}.{v}" for g in dgs for v in ("f", "phi")]
    record += [f"network.{v}_{k}" for k in range(1, n + 1) for v in ("P", "Q")]
    record += ["network.P_load", "network.Q_load"]
    out = run_constant_load(fmu_dir, sc["inputs"]["network.R_load"],
                            sc["inputs"]["network.L_load"], t_end, dt, params, record)
    f = [out[f"{g}.f"] for g in dgs]
    p = [out[f"network.P_{k}"] for k in range(1, n + 1)]
    phi = [out[f"{g}.phi"] for g in dgs]
    row = {key: sc[key] for key in ("scenario", "load", "r_ohm", "l_h", "h", "w_c", "costs")}
    row.update({
        "t_end_s": t_end,
        "p_load_w": out["network.P_load"],
        "q_load_var": out["network.Q_load"],
        "f_mean_hz": sum(f) / n,
        "f_spread_hz": max(f) - min(f),
        "share_error": max(abs(a / sum(p) - b) for a, b in zip(p, phi)),
    })
    row.update({f"f_hz_{k}": f[k - 1] for k in range(1, n + 1)})
    row.update({f"p_w_{k}": p[k - 1] for k in range(1, n + 1)})
    row.update({f"q_var_{k}": out[f"network.Q_{k}"] for k in range(1, n + 1)})
    row.update({f"phi_{k}": phi[k - 1] for k in range(1, n + 1)})
    return row



def main():
    """Case 1's first load for 30 s: each controller's frequency and share."""
    from common import fmu_dir

    d = fmu_dir()
    system = json.loads((d / "system.json").read_text())
    dgs = [i["name"] for i in system["instances"] if i["fmu"] == "DgController.fmu"]
    r, l = series_rl(683.0, 185.0, 110.0, 2 * math.pi * 50.0)
    record = [f"{g}.{v}" for g in dgs for v in ("f", "phi")]
    record += [f"network.P_{k}" for k in range(1, len(dgs) + 1)]
    out = run_constant_load(d, r, l, 30.0, 1e-3, record=record)
    total = sum(out[f"network.P_{k}"] for k in range(1, len(dgs) + 1))
    for k, g in enumerate(dgs, start=1):
        print(f"{g}: f = {out[f'{g}.f']:.6f} Hz, phi = {out[f'{g}.phi']:.5f}, "
              f"P/sum(P) = {out[f'network.P_{k}'] / total:.5f}")


if __name__ == "__main__":
    main()
