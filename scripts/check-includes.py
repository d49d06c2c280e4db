#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The module boundaries of docs/architecture.md, enforced: every `#include "MODULE/..."` in
src/MODULE (and apps/) must name the module itself or one that its row of the module table lists
under "depends on", directly or through those modules' own rows. `granshock/` (the generated
version header) counts as core.

    python3 scripts/check-includes.py [ROOT]

Reads the table from ROOT/docs/architecture.md; exit status 1 with one line per forbidden include.
"""
import pathlib
import re
import sys

MODULES = {"core", "md", "dsmc", "fields", "continuum", "wedge", "parallel", "track"}


def allowed_from_table(doc):
    """{module: set of modules it may include} from the architecture table's rows."""
    allowed = {}
    for line in doc.split("\n"):
        m = re.match(r"\|\s*`(src/\w+|apps/granshock)`\s*\|[^|]*\|([^|]*)\|", line)
        if not m:
            continue
        name = m.group(1).split("/")[1]
        deps = m.group(2)
        words = set(re.findall(r"[a-z]+", deps))
        mods = {w for w in words if w in MODULES}
        if "all" in words:
            mods = set(MODULES)
        allowed[name] = mods | {name}
    # the arrows compose: a module may include what its dependencies may
    changed = True
    while changed:
        changed = False
        for name, mods in allowed.items():
            more = set().union(*(allowed.get(m, {m}) for m in mods)) - mods
            if more:
                mods |= more
                changed = True
    return allowed


def main(argv):
    root = pathlib.Path(argv[1]) if len(argv) > 1 else pathlib.Path(".")
    allowed = allowed_from_table((root / "docs" / "architecture.md").read_text(encoding="utf-8"))
    missing = [m for m in sorted(MODULES) if m not in allowed]
    if missing:
        print(f"check-includes: docs/architecture.md's module table has no row for {missing}")
        return 1
    bad = []
    dirs = [(root / "src" / m, m) for m in sorted(MODULES)] + [(root / "apps" / "granshock", "granshock")]
    for d, mod in dirs:
        for path in sorted(d.rglob("*")):
            if path.suffix not in (".cpp", ".hpp", ".h", ".cc"):
                continue
            for n, line in enumerate(path.read_text(encoding="utf-8").split("\n"), 1):
                m = re.match(r'\s*#\s*include\s+"(\w+)/', line)
                if not m:
                    continue
                target = "core" if m.group(1) == "granshock" else m.group(1)
                if target not in MODULES:
                    continue
                if target not in allowed.get(mod, set()):
                    bad.append(f"{path.relative_to(root)}:{n}: module '{mod}' includes "
                               f"'{m.group(1)}/' (docs/architecture.md allows "
                               f"{', '.join(sorted(allowed.get(mod, set())))})")
    for b in bad:
        print(b)
    if bad:
        print(f"check-includes: {len(bad)} include(s) across module boundaries")
        return 1
    print("check-includes: every include stays within docs/architecture.md's module dependencies")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
