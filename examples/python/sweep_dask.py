"""`cascade-fmu sweep` on Dask (dask.distributed): the same grid, each scenario run on a Dask
worker through the FMUs with fmpy (fmpy_master.py, the Gauss-Seidel order of cascade-fmu's
own master), one CSV with the columns of `cascade-fmu sweep` that come from the run.

    python examples/python/sweep_dask.py --config examples/paper.toml \\
        --load 683:185,1350:366 --h 0.1,0.3 --costs config,examples/costs-equal.toml \\
        --out target/sweep-dask [--workers 4 | --scheduler tcp://scheduler:8786] [--upload]

What happens: the CLI builds the FMUs once (OUT/fmus) and writes the scenarios as FMU
parameter values (`cascade-fmu sweep --plan-only`: OUT/plan.json, OUT/tables/); every
scenario becomes one Dask task; OUT/sweep_dask.csv collects the rows in scenario order.
Without --scheduler a LocalCluster with --workers processes runs here. Workers read the FMUs
and tables from the paths in the plan (a shared file system), or, with --upload, from copies
sent to every worker with `client.upload_file`. fmpy_master.py, which the tasks run, is always sent.
"""

import argparse
import csv
import os
import pathlib
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
CLI = ROOT / "target" / "release" / "cascade-fmu"
GRID_FLAGS = ("load", "h", "w_c", "costs", "t_end", "dt", "scheme", "fidelity")


def cli(*args):
    if not CLI.exists():
        subprocess.run(["cargo", "build", "--release", "-q"], cwd=ROOT, check=True)
    r = subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"cascade-fmu {args[0]}: {r.stderr.strip()}")
    return r.stdout


def prepare(config, out, grid):
    """`cascade-fmu build` and `cascade-fmu sweep --plan-only`; returns (plan, fmu_dir)."""
    import json

    out = pathlib.Path(out)
    fmus = out / "fmus"
    cli("build", "--config", config, "--out", fmus)
    flags = []
    for key in GRID_FLAGS:
        if grid.get(key) is not None:
            flags += ["--" + key.replace("_", "-"), grid[key]]
    cli("sweep", "--config", config, *flags, "--plan-only", "--out", out)
    return json.loads((out / "plan.json").read_text()), fmus


def sweep(client, plan, fmus, upload=False, progress=False):
    """Runs every scenario of `plan` on the client's cluster; rows in scenario order."""
    import json

    # Only fmpy_master.py travels (a module uploaded is also re-imported by a scheduler
    # that runs in this process).
    client.upload_file(str(HERE / "fmpy_master.py"))
    if upload:
        for f in ("system.json", "DgController.fmu", "CascadedNetwork.fmu"):
            client.upload_file(str(fmus / f), load=False)
        tables = {v for sc in plan["scenarios"] for k, v in sc["parameters"].items()
                  if k.endswith(".table_file")}
        for t in sorted(tables):
            client.upload_file(t, load=False)
    system = json.loads((pathlib.Path(fmus) / "system.json").read_text())
    dgs = [i["name"] for i in system["instances"] if i["fmu"] == "DgController.fmu"]
    import fmpy_master

    futures = client.map(fmpy_master.run_plan_scenario, plan["scenarios"], fmu_dir=str(fmus),
                         dt=plan["dt_s"], t_end=plan["t_end_s"], dgs=dgs, uploaded=upload,
                         pure=False)
    if progress:
        from distributed import progress as bar

        bar(futures)
        print(file=sys.stderr)
    return client.gather(futures)


def write_csv(rows, path):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: repr(v) if isinstance(v, float) else v for k, v in r.items()})


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", required=True)
    ap.add_argument("--load", required=True)
    for key in GRID_FLAGS[1:]:
        ap.add_argument("--" + key.replace("_", "-"), dest=key)
    ap.add_argument("--out", required=True)
    ap.add_argument("--scheduler", help="address of a running scheduler, e.g. tcp://host:8786")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                    help="LocalCluster worker processes (without --scheduler)")
    ap.add_argument("--upload", action="store_true",
                    help="send the FMUs and tables to every worker (no shared file system)")
    a = ap.parse_args()
    plan, fmus = prepare(a.config, a.out, vars(a))
    from distributed import Client, LocalCluster

    if a.scheduler:
        client = Client(a.scheduler)
    else:
        client = Client(LocalCluster(n_workers=a.workers, threads_per_worker=1))
    with client:
        rows = sweep(client, plan, fmus, upload=a.upload, progress=sys.stderr.isatty())
    path = pathlib.Path(a.out) / "sweep_dask.csv"
    write_csv(rows, path)
    print(path)


if __name__ == "__main__":
    sys.path.insert(0, str(HERE))
    main()
