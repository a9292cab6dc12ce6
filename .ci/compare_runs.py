#!/usr/bin/env python3
"""Compare simulation runs (folders with results.csv and summary.json) with the first one.

    .ci/compare_runs.py REFERENCE OTHER...

For each OTHER and each file: "identical" when the bytes are equal; otherwise the number of
values that differ, the largest absolute and relative difference and where (column or JSON
path, row). Exit status 1 if a file is missing, the shapes differ, or any value differs: the
physics takes its transcendental functions from the libm crate on every platform
(`network::math`, `controller::Real`; docs/design.md §6.10), so one FMU file gives the same
bits natively, under wine and under qemu. REL_LIMIT > 0 would accept last-bit differences
(what the platforms' C math libraries gave before: up to 4.3e-15 relative).
"""
import csv
import json
import math
import sys
from pathlib import Path

REL_LIMIT = 0.0
FILES = ("results.csv", "summary.json")


def rel(a: float, b: float) -> float:
    if a == b or (math.isnan(a) and math.isnan(b)):
        return 0.0
    scale = max(abs(a), abs(b))
    return abs(a - b) / scale if scale > 0 else math.inf


def csv_values(p: Path):
    with p.open(newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    for r, row in enumerate(body):
        for c, cell in enumerate(row):
            yield f"{header[c] if c < len(header) else c}, row {r + 1}", cell


def json_values(v, path="$"):
    if isinstance(v, dict):
        for k in v:
            yield from json_values(v[k], f"{path}.{k}")
    elif isinstance(v, list):
        for i, x in enumerate(v):
            yield from json_values(x, f"{path}[{i}]")
    else:
        yield path, v


def values(p: Path):
    if p.suffix == ".csv":
        return list(csv_values(p))
    return list(json_values(json.loads(p.read_text())))


def number(x):
    if isinstance(x, bool):
        return None
    if isinstance(x, (int, float)):
        return float(x)
    try:
        return float(x)
    except (TypeError, ValueError):
        return None


def compare(ref: Path, other: Path) -> bool:
    ok = True
    for name in FILES:
        a, b = ref / name, other / name
        if not b.is_file():
            print(f"  {other.name}/{name}: missing")
            ok = False
            continue
        if a.read_bytes() == b.read_bytes():
            print(f"  {other.name}/{name}: identical to {ref.name} (every bit)")
            continue
        va, vb = values(a), values(b)
        if [k for k, _ in va] != [k for k, _ in vb]:
            print(f"  {other.name}/{name}: a different shape from {ref.name}")
            ok = False
            continue
        n, worst_abs, worst_rel, where = 0, 0.0, 0.0, ""
        for (k, x), (_, y) in zip(va, vb):
            if x == y:
                continue
            fx, fy = number(x), number(y)
            if fx is None or fy is None:
                print(f"  {other.name}/{name}: {k}: {x!r} against {y!r}")
                ok = False
                continue
            n += 1
            d = rel(fx, fy)
            worst_abs = max(worst_abs, abs(fx - fy))
            if d > worst_rel:
                worst_rel, where = d, f"{k}: {fx!r} against {fy!r}"
        print(
            f"  {other.name}/{name}: {n} of {len(va)} values differ; largest absolute "
            f"difference {worst_abs:.3e}, largest relative {worst_rel:.3e} ({where})"
        )
        if worst_rel > REL_LIMIT:
            print(f"  ... above {REL_LIMIT:g} relative")
            ok = False
    return ok


def main(argv):
    if len(argv) < 3:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    ref = Path(argv[1])
    ok = all([compare(ref, Path(o)) for o in argv[2:]])
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
