"""The hand-written stubs of the compiled core stay true to it (mypy.stubtest)."""

import shutil
import subprocess
import sys

import pytest


def test_stubtest_core():
    pytest.importorskip("mypy")
    r = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "motioncore._core", "--ignore-missing-stub"],
        capture_output=True, text=True,
    )
    assert r.returncode == 0, r.stdout + r.stderr


def test_py_typed_is_shipped():
    from pathlib import Path

    import motioncore

    assert (Path(motioncore.__file__).parent / "py.typed").exists()
    assert shutil.which(sys.executable)
