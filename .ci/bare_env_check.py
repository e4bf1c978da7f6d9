"""Run in a virtual environment holding only motioncore and its runtime dependencies, after
the README's first command: every module of the installed package imports, and the demo
folder holds every file ``motioncore demo`` promises (non-empty).

    python .ci/bare_env_check.py DEMO_FOLDER
"""

from __future__ import annotations

import importlib
import pkgutil
import subprocess
import sys
from pathlib import Path


def main(demo_dir: str) -> int:
    import motioncore
    from motioncore.demos import expected_files

    passed, failed = 0, 0
    src = Path(__file__).resolve().parents[1] / "python"
    where = Path(motioncore.__file__).resolve()
    if src in where.parents:
        print(f"motioncore was imported from the source tree ({where}), not the install")
        return 1
    names = ["motioncore"] + [m.name for m in pkgutil.walk_packages(motioncore.__path__,
                                                                     "motioncore.")]
    for name in names:
        try:
            if name.endswith(".__main__"):  # importing it runs the command: run it instead
                subprocess.run([sys.executable, "-m", name.rsplit(".", 1)[0], "--version"],
                               check=True, capture_output=True)
            else:
                importlib.import_module(name)
            passed += 1
        except Exception as e:  # report every failing module, then fail
            print(f"import {name}: {type(e).__name__}: {e}")
            failed += 1
    demos = [n for n in names if n.startswith("motioncore.demos.")]
    if len(demos) < 5:
        print(f"expected the demo modules among the imports, found {demos}")
        failed += 1
    out = Path(demo_dir)
    for f in expected_files():
        p = out / f
        if p.is_file() and p.stat().st_size > 0:
            passed += 1
        else:
            print(f"motioncore demo did not write {p}")
            failed += 1
    print(f"bare environment: {len(names)} modules imported, {len(expected_files())} demo files "
          f"expected in {out}")
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
