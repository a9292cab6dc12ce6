#!/usr/bin/env python3
"""Every citation of a design section names a heading of docs/design.md.

    .ci/check_design_refs.py

Looks in every tracked text file for `docs/design.md` followed (within a few characters) by
§N or §N.M, and in docs/design.md itself for its own (§N.M) references, and checks that a
heading `## N.` or `### N.M` exists. Also refuses any citation of a DESIGN.md that is not
docs/design.md. Prints each bad citation; exit status 1 if there is one.
"""
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
doc = (ROOT / "docs" / "design.md").read_text()
headings = set(re.findall(r"^#{2,4} (\d+(?:\.\d+)*)\.? ", doc, re.M))

files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                       check=True).stdout.split()
cite = re.compile(r"docs/design\.md`?\)?,?\s*(?:§\s*)(\d+(?:\.\d+)*)")
also = re.compile(r"§(\d+(?:\.\d+)*)(?:'s)?(?:,?\s*(?:and|or)?\s*§(\d+(?:\.\d+)*))?")
stray = re.compile(r"(?<![A-Za-z/])DESIGN\.md")
bad, n = [], 0
for f in files:
    p = ROOT / f
    if (p.suffix in (".svg", ".json", ".lock", ".bin") or f.startswith("fuzz/corpus/fmu_state")
            or f == ".ci/check_design_refs.py"):  # this file names what it looks for
        continue
    try:
        text = p.read_text()
    except (UnicodeDecodeError, IsADirectoryError):
        continue
    for i, line in enumerate(text.splitlines(), 1):
        if stray.search(line):
            bad.append(f"{f}:{i}: cites DESIGN.md, which is not a file of the repository "
                       "(the design is docs/design.md)")
        refs = [m.group(1) for m in cite.finditer(line)]
        if f == "docs/design.md":
            # Its own references; "FMI 2.0 §4.2.4" cites the standard, not this page.
            refs = [r for m in also.finditer(line) for r in m.groups()
                    if r and "FMI" not in line[max(0, m.start() - 10):m.start()]]
        for r in refs:
            n += 1
            if r not in headings:
                bad.append(f"{f}:{i}: §{r} is not a heading of docs/design.md")
for b in bad:
    print(b)
print(f"design references: {n} checked, {len(bad)} bad")
sys.exit(1 if bad else 0)
