"""The Python examples in examples/python run as a user runs them and print the right numbers."""

import csv
import re
import subprocess
import sys

import pytest

from conftest import ROOT

EXAMPLES = ROOT / "examples" / "python"


def run_example(name, fmu_dir, cwd, *args):
    r = subprocess.run([sys.executable, str(EXAMPLES / name), str(fmu_dir), *args], cwd=cwd,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_simulate_controller(fmu_dir, tmp_path):
    out = run_example("simulate_controller.py", fmu_dir, tmp_path)
    rows = re.findall(r"f = ([\d.]+) Hz \(expected ([\d.]+)\)", out)
    assert len(rows) == 3, out
    for got, want in rows:
        assert abs(float(got) - float(want)) < 1e-5, out
    assert (tmp_path / "dg_controller.png").stat().st_size > 10_000


def test_run_microgrid_libcosim(fmu_dir, tmp_path):
    out = run_example("run_microgrid_libcosim.py", fmu_dir, tmp_path)
    last = out.split("load 1.35 p.u.")[1]
    shares = re.findall(r"phi = ([\d.]+), P/sum\(P\) = ([\d.]+)", last)
    assert len(shares) == 3, out
    for phi, share in shares:
        assert abs(float(phi) - float(share)) <= 0.005 * float(phi), out
    freqs = [float(x) for x in re.findall(r"f = ([\d.]+) Hz", last)]
    assert max(freqs) - min(freqs) < 1e-4, out


def test_change_parameters(fmu_dir, tmp_path):
    out = run_example("change_parameters.py", fmu_dir, tmp_path)
    rows = re.findall(r"h = ([\d.]+) Hz/p.u.: f = ([\d.]+) Hz \(f_min \+ h/phi\*P/S_base = ([\d.]+) Hz\)", out)
    assert [r[0] for r in rows] == ["0.05", "0.10", "0.40"], out
    for _, got, want in rows:
        assert abs(float(got) - float(want)) < 1e-6, out


def test_fmpy_master(fmu_dir, tmp_path):
    out = run_example("fmpy_master.py", fmu_dir, tmp_path)
    shares = re.findall(r"phi = ([\d.]+), P/sum\(P\) = ([\d.]+)", out)
    assert len(shares) == 3, out
    for phi, share in shares:
        assert abs(float(phi) - float(share)) <= 0.005 * float(phi), out


def test_run_microgrid_fmpy_ssp(fmu_dir, tmp_path):
    out = run_example("run_microgrid_fmpy_ssp.py", fmu_dir, tmp_path, "10")
    assert re.search(r"1000[01] steps", out), out
    shares = re.findall(r"phi = ([\d.]+), P/sum\(P\) = ([\d.]+)", out)
    assert len(shares) == 3, out
    # After 10 s (about one slow time constant) the shares are within 2 % of phi.
    for phi, share in shares:
        assert abs(float(phi) - float(share)) <= 0.02 * float(phi), out


def test_sweep_dask_command(paper_config, tmp_path):
    """The Dask sweep as a user runs it: its own LocalCluster, the FMUs uploaded."""
    pytest.importorskip("distributed")
    out = tmp_path / "sweep"
    r = subprocess.run([sys.executable, str(EXAMPLES / "sweep_dask.py"), "--config",
                        str(paper_config), "--load", "683:185,2000:541", "--t-end", "1",
                        "--dt", "1e-3", "--workers", "2", "--upload", "--out", str(out)],
                       cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    with open(out / "sweep_dask.csv") as f:
        rows = list(csv.DictReader(f))
    assert [row["load"] for row in rows] == ["683:185", "2000:541"]
    # The larger load delivers more power and runs at a higher frequency (f_min + h*P/phi).
    assert float(rows[1]["p_load_w"]) > float(rows[0]["p_load_w"]) > 400.0
    assert 49.0 < float(rows[0]["f_mean_hz"]) < float(rows[1]["f_mean_hz"]) < 51.0
