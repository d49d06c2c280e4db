#!/usr/bin/python3
"""Every document the code and docs cite lives in the repository.

usage: citations.py ROOT [--expect-failure]

Scans the text files under ROOT (src, apps, python, configs, docs, tests, bench, scripts and the
top-level Markdown files) for references to a Markdown file under docs/, optionally followed by a
section number N or N.M, and checks that the file exists under ROOT/docs and that it has a heading
numbered N. (`## N.`) or N.M (`### N.M`). The two design notes kept outside the repository (named
in OUTSIDE below) must not be cited at all. Prints every bad reference with file and line; exit 1
if there is one.
With --expect-failure the exit codes are swapped (the test that the check can fail).
"""
import os
import re
import sys

DIRS = ("src", "apps", "python", "configs", "docs", "tests", "bench", "scripts", ".ci")
EXTS = (".cpp", ".hpp", ".h", ".py", ".toml", ".md", ".sh", ".txt", ".cmake")
REF = re.compile(r"docs/([A-Za-z0-9_-]+\.md)(?:[ ,]+(\d+)(?:\.(\d+))?(?![\d.]*\d))?")
# the project's design notes outside the repository (their names assembled here so that this file
# does not itself cite them)
OUTSIDE = re.compile(r"(?<![\w/-])(" + "|".join(("phys" + "ics", "valid" + "ation")) + r")\.md")


def files(root):
    for name in os.listdir(root):
        if name.endswith(".md") and os.path.isfile(os.path.join(root, name)):
            yield os.path.join(root, name)
    for d in DIRS:
        for base, subdirs, names in os.walk(os.path.join(root, d)):
            subdirs[:] = [s for s in subdirs if not s.startswith(("build", "."))]
            for n in names:
                if n.endswith(EXTS):
                    yield os.path.join(base, n)


def headings(path):
    nums = set()
    with open(path, encoding="utf-8") as f:
        for line in f:
            m = re.match(r"#{1,6}\s+(\d+)(?:\.(\d+))?[.\s]", line)
            if m:
                nums.add((m.group(1), m.group(2)))
                nums.add((m.group(1), None))
    return nums


def main():
    root = sys.argv[1]
    expect_failure = "--expect-failure" in sys.argv[2:]
    docs = os.path.join(root, "docs")
    cache, bad, seen = {}, [], 0
    here = os.path.dirname(os.path.abspath(__file__))  # the check and its test hold bad examples on purpose
    for path in files(root):
        if os.path.dirname(os.path.abspath(path)) == here:
            continue
        try:
            text = open(path, encoding="utf-8").read()
        except (UnicodeDecodeError, OSError):
            continue
        for no, line in enumerate(text.splitlines(), 1):
            for m in REF.finditer(line):
                seen += 1
                name, major, minor = m.group(1), m.group(2), m.group(3)
                target = os.path.join(docs, name)
                where = f"{os.path.relpath(path, root)}:{no}"
                if not os.path.isfile(target):
                    bad.append(f"{where}: cites docs/{name}, which does not exist")
                    continue
                if major is None:
                    continue
                if target not in cache:
                    cache[target] = headings(target)
                if (major, minor) not in cache[target]:
                    sec = major + ("." + minor if minor else "")
                    bad.append(f"{where}: cites docs/{name} {sec}, which has no heading numbered {sec}")
            for m in OUTSIDE.finditer(line):
                bad.append(f"{os.path.relpath(path, root)}:{no}: cites {m.group(0)}, a document kept outside the repository")
    for b in bad:
        print(b)
    print(f"citations: {seen} references to docs/ checked, {len(bad)} bad")
    failed = bool(bad)
    if expect_failure:
        sys.exit(0 if failed else 1)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
