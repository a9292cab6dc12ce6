#!/usr/bin/env python3
"""SHA-256 of what `cascade-fmu demo` writes that a redesign must not change.

    .ci/demo_digests.py OUT               print the digests of OUT (the demo's folder)
    .ci/demo_digests.py OUT --check FILE  compare with FILE; exit 1 naming every difference

Covered: every results.csv and summary.json under OUT, the stability JSON, system.json, the
modelDescription.xml inside each OUT/fmus/*.fmu and the SystemStructure.ssd inside microgrid.ssp. Paths are printed relative to OUT, so the file does not depend on where the demo
ran. The figures (SVG) are not covered: they are drawings of these numbers.
"""
import hashlib
import sys
import zipfile
from pathlib import Path


def digests(out: Path) -> dict:
    found = {}
    for p in sorted(out.rglob("*")):
        rel = p.relative_to(out).as_posix()
        if p.name in ("results.csv", "summary.json", "system.json") or (
            rel.startswith("stability/") and p.suffix == ".json"
        ):
            found[rel] = hashlib.sha256(p.read_bytes()).hexdigest()
        elif p.suffix in (".fmu", ".ssp"):
            member = "modelDescription.xml" if p.suffix == ".fmu" else "SystemStructure.ssd"
            with zipfile.ZipFile(p) as z:
                data = z.read(member)
            found[f"{rel}:{member}"] = hashlib.sha256(data).hexdigest()
    return found


def main(argv):
    if len(argv) not in (2, 4) or (len(argv) == 4 and argv[2] != "--check"):
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    out = Path(argv[1])
    if not out.is_dir():
        print(f"{out}: not a folder", file=sys.stderr)
        return 2
    have = digests(out)
    if len(argv) == 2:
        for rel, h in have.items():
            print(f"{h}  {rel}")
        return 0
    want = {}
    for line in Path(argv[3]).read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            h, rel = line.split(None, 1)
            want[rel] = h
    bad = 0
    for rel in sorted(set(want) | set(have)):
        if rel not in have:
            print(f"missing: {rel}")
        elif rel not in want:
            print(f"not in {argv[3]}: {rel}")
        elif want[rel] != have[rel]:
            print(f"differs: {rel}")
        else:
            continue
        bad += 1
    print(f"demo digests: {bad} of {len(set(want) | set(have))} differ" if bad else
          f"demo digests: all {len(want)} equal")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
