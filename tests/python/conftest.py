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
