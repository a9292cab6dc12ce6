"""examples/python/sweep_dask.py on a dask.distributed LocalCluster (2 worker processes):
every scenario run by a worker through the FMUs with fmpy equals the same row of
`cascade-fmu sweep`, which runs the native simulation.

Why they agree to the last bit: the native simulation steps the laws and the network in the
order of a Gauss-Seidel master and equals our own co-simulation of the FMUs exactly (README);
fmpy_master.py makes the same FMI calls in the same order with the same values (parameters
and loads from plan.json, written with round-trip numbers; each cost set's dispatch table as
the JSON file the FMU reads), so the tolerance is zero. Both file-sharing modes are checked:
paths on a shared file system, and copies sent with client.upload_file."""

import csv

import pytest

from conftest import ROOT, run_cli

distributed = pytest.importorskip("distributed")
import sweep_dask  # noqa: E402

GRID = {"load": "683:185,1350:366", "h": "0.1,0.3",
        "costs": f"config,{ROOT / 'examples' / 'costs-equal.toml'}",
        "t_end": "2", "dt": "1e-3"}


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


@pytest.mark.parametrize("upload", [False, True])
def test_dask_sweep_equals_the_cli_sweep(client, paper_config, tmp_path, upload):
    plan, fmus = sweep_dask.prepare(paper_config, tmp_path / "dask", GRID)
    rows = sweep_dask.sweep(client, plan, fmus, upload=upload)
    assert len(client.scheduler_info()["workers"]) == 2
    sweep_dask.write_csv(rows, tmp_path / "dask" / "sweep_dask.csv")
    flags = [x for k, v in GRID.items() for x in ("--" + k.replace("_", "-"), v)]
    run_cli("sweep", "--config", paper_config, *flags, "--out", tmp_path / "cli")
    cli = read(tmp_path / "cli" / "sweep.csv")
    dask = read(tmp_path / "dask" / "sweep_dask.csv")
    assert len(cli) == len(dask) == 2 * 2 * 2
    compared = 0
    for a, b in zip(cli, dask):
        assert (a["scenario"], a["load"], a["costs"]) == (b["scenario"], b["load"], b["costs"])
        for col in b:
            if col in ("scenario", "load", "costs"):
                continue
            assert float(a[col]) == float(b[col]), (a["scenario"], col, a[col], b[col])
            compared += 1
    assert compared >= 8 * 20
    # Not a vacuous match: the grid moves the results.
    assert len({r["f_mean_hz"] for r in dask}) == 8
