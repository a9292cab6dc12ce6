#!/usr/bin/env python3
"""The layout's dependency rules, checked against the workspace.

    .ci/check_layout.py [docs/design.md]

The rules are the table of docs/design.md §12 (one source: the document is the rule): each
row names a top-level folder and the folders its packages may depend on. A package may always
depend on packages of its own folder; dev-dependencies (tests, benches, examples) may also use
`testkit/`. Every workspace package must live in a folder of the table. Prints each violation
and exits 1 if there is one.
"""
import json
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def rules(doc: Path) -> dict:
    text = doc.read_text()
    m = re.search(r"^## 12\. .*?$(.*?)^## ", text, re.S | re.M)
    if not m:
        sys.exit(f"{doc}: no section '## 12.'")
    table = {}
    for line in m.group(1).splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 3 or not cells[0].startswith("`"):
            continue
        folder = cells[0].strip("`").rstrip("/")
        deps = cells[-1]
        if deps.lower().startswith("any"):
            table[folder] = None  # anything
        else:
            table[folder] = {d.rstrip("/") for d in re.findall(r"`([^`]+)`", deps)}
    if not table:
        sys.exit(f"{doc}: §12 has no dependency table")
    return table


def main(argv):
    doc = Path(argv[1]) if len(argv) > 1 else ROOT / "docs" / "design.md"
    allowed = rules(doc)
    meta = json.loads(
        subprocess.run(
            ["cargo", "metadata", "--format-version", "1", "--no-deps"],
            cwd=ROOT, capture_output=True, text=True, check=True,
        ).stdout
    )
    folder_of = {}
    for p in meta["packages"]:
        rel = Path(p["manifest_path"]).resolve().parent.relative_to(ROOT)
        folder_of[p["name"]] = rel.parts[0] if rel.parts else "."
    bad = []
    for p in meta["packages"]:
        me = folder_of[p["name"]]
        if me not in allowed:
            bad.append(f"{p['name']}: its folder {me}/ is not in {doc.name} §12")
            continue
        for d in p["dependencies"]:
            if d["name"] not in folder_of:
                continue  # a crate from crates.io
            theirs = folder_of[d["name"]]
            ok = allowed[me] is None or theirs == me or theirs in allowed[me]
            if not ok and d["kind"] == "dev" and theirs == "testkit":
                ok = True
            if not ok:
                kind = d["kind"] or "normal"
                bad.append(f"{p['name']} ({me}/) depends on {d['name']} ({theirs}/), {kind}: "
                           f"not allowed by {doc.name} §12")
    for b in bad:
        print(b)
    n = len(meta["packages"])
    print(f"layout: {n} packages in {len(allowed)} folders, {len(bad)} rule violations")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
