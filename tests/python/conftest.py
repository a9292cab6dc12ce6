"""Shared fixtures: the packaged FMUs (built once per session with the release CLI)."""

import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
# The Python master and sweep of examples/python, which the tests use as a user would.
sys.path.insert(0, str(ROOT / "examples" / "python"))
CLI = ROOT / "target" / "release" / "cascade-fmu"

from fmpy_master import array_elements, gather  # noqa: E402


def run_cli(*args):
    """Runs the release CLI; fails the test with its stderr if it fails."""
    r = subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, f"cascade-fmu {' '.join(map(str, args))}: {r.stderr}"
    return r.stdout


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    """`cascade-fmu build` of the paper's configuration."""
    if not CLI.exists():
        subprocess.run(["cargo", "build", "--release", "-q"], cwd=ROOT, check=True)
    out = tmp_path_factory.mktemp("fmus")
    run_cli("build", "--config", ROOT / "examples" / "paper.toml", "--out", out)
    return out


@pytest.fixture(scope="session")
def paper_config():
    return ROOT / "examples" / "paper.toml"


class Named:
    """Float64/Real access by variable name to an fmpy FMU2/FMU3 slave or model `fmu` with
    description `md`. An FMI 3.0 array X (the network's per-DG variables) is also addressed by
    the FMI 2.0 names of its elements, X_1 ... X_n; each call gathers whole arrays into one
    FMI 3.0 call whose nValues (nSeed, nSensitivity) is the sum of the sizes, as FMI 3.0
    counts elements."""

    def __init__(self, fmu, md):
        self.fmu = fmu
        self.fmi3 = md.fmiVersion.startswith("3")
        self.vars = {v.name: v for v in md.modelVariables}
        self.size, self.elements = array_elements(md)

    def ref(self, name):
        if name in self.vars:
            return (self.vars[name].valueReference, None)
        v, k = self.elements[name]
        return (v.valueReference, k)

    def _gather(self, names):
        return gather(map(self.ref, names), self.size)

    def _get(self, call, total):
        if self.fmi3:
            return list(self.fmu.getFloat64(call, nValues=total))
        return list(self.fmu.getReal(call))

    def get(self, names):
        call, pos, total = self._gather(names)
        x = self._get(call, total)
        return [x[p] for p in pos]

    def put(self, names, values):
        """An array of which `names` has only some elements is read first, so that the
        others keep their values."""
        call, pos, total = self._gather(names)
        buf = self._get(call, total) if len(set(pos)) < total else [0.0] * total
        for p, x in zip(pos, values):
            buf[p] = x
        (self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal)(call, buf)

    def dd(self, unknowns, knowns, seed):
        """Directional derivative of `unknowns` along `knowns` with `seed` (per name; an
        array's elements not named get seed 0)."""
        cu, pu, tu = self._gather(unknowns)
        ck, pk, tk = self._gather(knowns)
        s = [0.0] * tk
        for p, x in zip(pk, seed):
            s[p] += x
        if self.fmi3:
            r = list(self.fmu.getDirectionalDerivative(cu, ck, s, tu))
        else:
            r = list(self.fmu.getDirectionalDerivative(cu, ck, s))
        return [r[p] for p in pu]
