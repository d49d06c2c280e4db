#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The module boundaries of src/modules.toml, enforced. Every `#include "MODULE/..."` in a
module's folder must name the module itself or one its row lists under `deps`, and every
granshock_* target its CMakeLists.txt links must be the target of such a module. The arrows do
not compose: what a dependency may include is not thereby allowed. `granshock/` (the generated
version header) counts as core.

    python3 scripts/check-includes.py [ROOT]

Exit status 1 with one line per forbidden include or link.
"""
import pathlib
import re
import sys
import tomllib


def load_table(root):
    with open(root / "src" / "modules.toml", "rb") as f:
        table = tomllib.load(f)
    for name, row in table.items():
        for key in ("dir", "target", "deps"):
            if key not in row:
                raise SystemExit(f"check-includes: src/modules.toml: [{name}] has no '{key}'")
        unknown = [d for d in row["deps"] if d not in table]
        if unknown:
            raise SystemExit(f"check-includes: src/modules.toml: [{name}] deps {unknown} "
                             f"are not modules (known: {', '.join(sorted(table))})")
    return table


def include_violations(root, table):
    bad = []
    for mod, row in sorted(table.items()):
        allowed = set(row["deps"]) | {mod}
        for path in sorted((root / row["dir"]).rglob("*")):
            if path.suffix not in (".cpp", ".hpp", ".h", ".cc"):
                continue
            for n, line in enumerate(path.read_text(encoding="utf-8").split("\n"), 1):
                m = re.match(r'\s*#\s*include\s+"(\w+)/', line)
                if not m:
                    continue
                target = "core" if m.group(1) == "granshock" else m.group(1)
                if target in table and target not in allowed:
                    bad.append(f"{path.relative_to(root)}:{n}: module '{mod}' includes "
                               f"'{m.group(1)}/' (src/modules.toml allows "
                               f"{', '.join(sorted(allowed))})")
    return bad


def link_violations(root, table):
    by_target = {row["target"]: name for name, row in table.items()}
    bad = []
    for mod, row in sorted(table.items()):
        allowed = set(row["deps"]) | {mod}
        for cm in sorted((root / row["dir"]).rglob("CMakeLists.txt")):
            text = cm.read_text(encoding="utf-8")
            for block in re.findall(r"target_link_libraries\(([^)]*)\)", text):
                words = block.split()
                for w in words[1:]:
                    if w in by_target and by_target[w] not in allowed:
                        bad.append(f"{cm.relative_to(root)}: module '{mod}' links {w} "
                                   f"(module '{by_target[w]}'; src/modules.toml allows "
                                   f"{', '.join(sorted(allowed))})")
    return bad


def main(argv):
    root = pathlib.Path(argv[1]) if len(argv) > 1 else pathlib.Path(".")
    table = load_table(root)
    missing = [row["dir"] for row in table.values() if not (root / row["dir"]).is_dir()]
    if missing:
        print(f"check-includes: src/modules.toml names folders that do not exist: {missing}")
        return 1
    orphans = [p.name for p in sorted((root / "src").iterdir())
               if p.is_dir() and not any(row["dir"].split("/")[1] == p.name
                                         for row in table.values() if row["dir"].startswith("src/"))]
    if orphans:
        print(f"check-includes: src/ folders with no row in src/modules.toml: {orphans}")
        return 1
    bad = include_violations(root, table) + link_violations(root, table)
    for b in bad:
        print(b)
    if bad:
        print(f"check-includes: {len(bad)} include(s) or link(s) across module boundaries")
        return 1
    print(f"check-includes: {len(table)} modules; every include and link stays within "
          "src/modules.toml")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
