"""The whole microgrid from microgrid.ssp in fmpy's SSP master (`fmpy.ssp.simulate_ssp`), one
load held until the DGs synchronise; prints each DG's share and frequency.

    python examples/python/run_microgrid_fmpy_ssp.py [FMU_DIR] [T_END_S]

fmpy 0.3.32 reads the SSD's parameter bindings but does not apply them: it applies only the
`parameter_set` it is given, with names "Component.variable". `ssp_parameter_set` turns the
bindings of every component (each controller's dg_index, the network's load) into that.
fmpy steps every FMU and then copies outputs to inputs: a one-step delay on every connection,
which does not move the steady state.
"""

import math
import sys

from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

from common import fmu_dir
from fmpy_master import series_rl


def ssp_parameter_set(ssp, overrides=None):
    """The SSD's component parameter bindings as one fmpy ParameterSet; `overrides`:
    {"Component.variable": value} replacing or adding values."""
    values = {}
    for c in read_ssd(str(ssp)).system.elements:
        for binding in c.parameterBindings:
            for pset in binding.parameterValues:
                for p in pset.parameters:
                    values[f"{c.name}.{p.name}"] = (p.type, p.value)
    for name, value in (overrides or {}).items():
        kind = "Integer" if isinstance(value, int) else "Real"
        values[name] = (values.get(name, (kind, None))[0], str(value))
    ps = ParameterSet(name="bindings")
    ps.parameters = [Parameter(name=n, type=t, value=v) for n, (t, v) in values.items()]
    return ps


def run(ssp, t_end, dt, p_w, q_var, v_rms=110.0, f_hz=50.0):
    """simulate_ssp with the load p_w + j q_var (series R-L at v_rms, f_hz); returns the
    structured array fmpy records (one row per step, every connector)."""
    r, l = series_rl(p_w, q_var, v_rms, 2 * math.pi * f_hz)
    ps = ssp_parameter_set(ssp, {"network.R_load": r, "network.L_load": l})
    return simulate_ssp(str(ssp), stop_time=t_end, step_size=dt, parameter_set=ps)


def main():
    t_end = float(sys.argv[2]) if len(sys.argv) > 2 else 30.0
    ssp = fmu_dir() / "microgrid.ssp"
    res = run(ssp, t_end, 1e-3, 683.0, 185.0)
    last = res[-1]
    dgs = sorted({n.split(".")[0] for n in res.dtype.names if n.endswith(".phi")})
    p = [last[f"network.P_{k}"] for k in range(1, len(dgs) + 1)]
    # fmpy accumulates time: it may take one step more than t_end / dt.
    print(f"fmpy.ssp, load 0.683 p.u., {len(res)} steps of 1 ms:")
    for k, g in enumerate(dgs, start=1):
        print(f"  {g}: f = {last[g + '.f']:.6f} Hz, phi = {last[g + '.phi']:.5f}, "
              f"P/sum(P) = {p[k - 1] / sum(p):.5f}")


if __name__ == "__main__":
    main()
