"""Build the documentation site once per test session (shared by test_docs.py and
test_docs_browser.py). The build is Sphinx with warnings as errors (``-W``) and every
reference checked (``-n``); see docs/conf.py."""

from __future__ import annotations

import atexit
import functools
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"


# Set by .ci/docs.sh: there a missing tool fails the tests instead of skipping them.
REQUIRED = os.environ.get("MOTIONCORE_DOCS_REQUIRED") == "1"


def missing(what: str) -> None:
    """Skip with ``what`` to install, or fail under ``MOTIONCORE_DOCS_REQUIRED=1``."""
    if REQUIRED:
        pytest.fail(f"{what} (MOTIONCORE_DOCS_REQUIRED=1)")
    pytest.skip(what)


def require_sphinx() -> None:
    """Skip (with the command that installs them) when the docs tools are missing."""
    import importlib.util

    for mod in ("sphinx", "myst_parser", "furo"):
        if importlib.util.find_spec(mod) is None:
            missing(f"{mod} is missing: python3 -m pip install '.[docs]'")


@functools.lru_cache(maxsize=1)
def _build() -> tuple[Path, int, str]:
    # MOTIONCORE_DOCS_OUT: build (incrementally) there and keep it, e.g. docs/_build/html.
    keep = os.environ.get("MOTIONCORE_DOCS_OUT")
    out = Path(keep or tempfile.mkdtemp(prefix="mc-docs-"))
    if not keep:
        atexit.register(shutil.rmtree, out, ignore_errors=True)
    cmd = [sys.executable, "-m", "sphinx", "-W", "-n", "--keep-going", "-q", "-b", "html",
           str(DOCS), str(out)]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    return out, p.returncode, p.stdout + p.stderr


def site() -> Path:
    """The built site (built on first use); fails with Sphinx's output if the build failed."""
    require_sphinx()
    out, rc, log = _build()
    if rc != 0:
        pytest.fail(f"sphinx-build -W -n failed (exit {rc}):\n{log}")
    return out


def build_log() -> tuple[int, str]:
    require_sphinx()
    _, rc, log = _build()
    return rc, log
