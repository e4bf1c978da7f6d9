"""Every ``import`` of the package is the standard library, a runtime dependency declared in
``pyproject.toml``, ``motioncore`` itself, or an optional extra guarded by an ``ImportError``
handler that names the extra to install (``pip install 'motioncore[extra]'``)."""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

import pytest

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

import motioncore  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
# The package as installed: the files of python/motioncore, also when the tests run from a
# copy outside the source tree (.ci/run).
PACKAGE = Path(motioncore.__file__).resolve().parent
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def _dist_name(requirement: str) -> str:
    return re.split(r"[\s\[<>=!~;]", requirement.strip(), maxsplit=1)[0].lower().replace("-", "_")


RUNTIME = {_dist_name(r) for r in PYPROJECT["project"]["dependencies"]}
EXTRAS = set(PYPROJECT["project"]["optional-dependencies"])
ALLOWED = set(sys.stdlib_module_names) | RUNTIME | {"motioncore", "__future__"}


def _names_extra(handler: ast.ExceptHandler) -> bool:
    """Does the handler catch ImportError and raise an error naming an extra?"""
    caught = handler.type
    kinds = caught.elts if isinstance(caught, ast.Tuple) else [caught]
    if not any(isinstance(k, ast.Name) and k.id in ("ImportError", "ModuleNotFoundError")
               for k in kinds):
        return False
    for node in ast.walk(handler):
        if isinstance(node, ast.Raise):
            text = " ".join(c.value for c in ast.walk(node)
                            if isinstance(c, ast.Constant) and isinstance(c.value, str))
            m = re.search(r"motioncore\[([a-z_-]+)\]", text)
            if m and m.group(1) in EXTRAS:
                return True
    return False


def offending_imports(source: str, filename: str = "<string>") -> list[str]:
    """The imports of ``source`` that are neither allowed nor guarded, as ``file:line name``."""
    tree = ast.parse(source, filename)
    guarded: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Try) and any(_names_extra(h) for h in node.handlers):
            guarded.update(id(n) for stmt in node.body for n in ast.walk(stmt))
        if (isinstance(node, ast.If) and isinstance(node.test, ast.Name)
                and node.test.id == "TYPE_CHECKING"):
            guarded.update(id(n) for stmt in node.body for n in ast.walk(stmt))
    bad = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        else:
            continue
        for name in names:
            top = name.split(".")[0]
            if top in ALLOWED or id(node) in guarded:
                continue
            bad.append(f"{filename}:{node.lineno} {name}")
    return bad


def test_package_imports_only_runtime_dependencies():
    files = sorted(PACKAGE.rglob("*.py"))
    assert len(files) > 15, files
    bad = [b for f in files
           for b in offending_imports(f.read_text(), str(f.relative_to(PACKAGE.parent)))]
    assert not bad, "imports outside the runtime dependencies, unguarded:\n" + "\n".join(bad)


@pytest.mark.parametrize("src", [
    "import scipy\n",
    "from scipy.spatial.transform import Rotation\n",
    "def f():\n    import dask.array as da\n",
    # a guard that does not name an extra is not a guard
    "try:\n    import dask\nexcept ImportError:\n    dask = None\n",
    "try:\n    import dask\nexcept ImportError:\n    raise ImportError('install dask')\n",
    # nor one that names an extra the package does not have
    "try:\n    import dask\nexcept ImportError:\n"
    "    raise ImportError(\"pip install 'motioncore[nothing]'\")\n",
])
def test_stray_import_is_found(src):
    assert offending_imports(src) != []


@pytest.mark.parametrize("src", [
    "import math\nimport numpy as np\nfrom matplotlib import pyplot\nimport motioncore._core\n",
    "from __future__ import annotations\n",
    "def f():\n    try:\n        import dask.array\n    except ImportError as e:\n"
    "        raise ImportError(\"needs dask: pip install 'motioncore[distributed]'\") from e\n",
    "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import scipy\n",
])
def test_allowed_import_passes(src):
    assert offending_imports(src) == []


def test_runtime_dependencies_are_numpy_matplotlib_and_tomli():
    # the main job runs on these alone (.ci/run installs them in a bare environment)
    assert RUNTIME == {"numpy", "matplotlib", "tomli"}
