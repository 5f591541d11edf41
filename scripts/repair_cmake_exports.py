"""Repair the ROS 2 wheels' CMake exports and ament index so they name this machine's paths.

The ros-* wheels are built in a manylinux container whose interpreter lives in
/opt/python/cp311-cp311; their exported CMake targets (Python and NumPy include directories) and
the ament index's parent-prefix entries keep naming it. This rewrites those paths to the
interpreter and the virtual environment given on the command line. Idempotent: a second run finds
nothing to change.

Usage: python scripts/repair_cmake_exports.py VENV
"""

from __future__ import annotations

import sys
import sysconfig
from pathlib import Path

FOREIGN_PREFIX = "/opt/python/cp311-cp311"


def replacements(venv: Path) -> list[tuple[str, str]]:
    """The (foreign, local) path pairs, most specific first."""
    import numpy

    python_include = sysconfig.get_paths()["include"]
    return [
        (f"{FOREIGN_PREFIX}/lib/python3.11/site-packages/numpy/_core/include", numpy.get_include()),
        (f"{FOREIGN_PREFIX}/include/python3.11", python_include),
        (FOREIGN_PREFIX, str(venv)),
    ]


def repair(venv: Path) -> list[Path]:
    """Rewrite every file under VENV/share that names the foreign prefix; returns those files."""
    pairs = replacements(venv)
    changed = []
    for path in (venv / "share").rglob("*"):
        if not path.is_file() or path.is_symlink():
            continue
        try:
            text = path.read_text()
        except (UnicodeDecodeError, OSError):
            continue
        if FOREIGN_PREFIX not in text:
            continue
        for foreign, local in pairs:
            text = text.replace(foreign, local)
        path.write_text(text)
        changed.append(path)
    return changed


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    venv = Path(sys.argv[1]).resolve()
    changed = repair(venv)
    print(
        f"fb set-up: repaired {len(changed)} CMake/ament file(s) naming {FOREIGN_PREFIX}",
        file=sys.stderr,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
