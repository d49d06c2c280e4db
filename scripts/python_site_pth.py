#!/usr/bin/env python3
"""`cmake --install` (make install PREFIX=...): makes the installed package importable by the
interpreter that runs this script (Debian's /usr/bin/python3) by asking it where it looks.

usage: python_site_pth.py PREFIX PACKAGE_PARENT

PACKAGE_PARENT (PREFIX/lib/python3/dist-packages, holding granshock/) already on the
interpreter's path (PREFIX = /usr): nothing to do. Otherwise the first of the interpreter's site
directories under PREFIX (for /usr/local: /usr/local/lib/python3.N/dist-packages; for ~/.local the
user site) gets granshock.pth naming PACKAGE_PARENT. A PREFIX the interpreter does not search is
said, with the PYTHONPATH to set. (Debian's interpreter does not search
/usr/local/lib/python3/dist-packages, where the package used to land unseen.)"""
import os
import site
import sys


def main():
    prefix, parent = (os.path.realpath(a) for a in sys.argv[1:3])
    if parent in (os.path.realpath(p) for p in sys.path if p):
        print(f"[python] {parent} is on {sys.executable}'s path: import granshock works")
        return 0
    sites = site.getsitepackages() + ([site.getusersitepackages()] if site.ENABLE_USER_SITE else [])
    under = [s for s in sites if os.path.realpath(s).startswith(prefix + os.sep)]
    if not under:
        print(f"[python] {sys.executable} searches no site directory under {prefix}: "
              f"use PYTHONPATH={parent}")
        return 0
    target = under[0]
    os.makedirs(target, exist_ok=True)
    pth = os.path.join(target, "granshock.pth")
    old = open(pth).read().strip() if os.path.exists(pth) else None
    with open(pth + ".tmp", "w") as f:
        f.write(parent + "\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(pth + ".tmp", pth)
    was = f" (it named {old})" if old and old != parent else ""
    print(f"[python] import granshock: {pth} -> {parent}{was}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
