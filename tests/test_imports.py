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


# --- Each module imports alone, and the package's imports form no cycle ------------------

def _walk_modules() -> list[str]:
    """Every module of the installed package (pkgutil's walk), ``__main__`` aside: importing
    it runs the command line."""
    import pkgutil

    names = [info.name for info in pkgutil.walk_packages(motioncore.__path__, "motioncore.")]
    return ["motioncore"] + sorted(n for n in names if not n.endswith(".__main__"))


MODULES = _walk_modules()


def test_the_walk_finds_the_model_families():
    for name in ("motioncore._core", "motioncore.models", "motioncore.models.base",
                 "motioncore.models.planar", "motioncore.models.aerial",
                 "motioncore.models.reduced", "motioncore.nonholonomic", "motioncore.linear",
                 "motioncore.demos.quadrotor", "motioncore.distributed"):
        assert name in MODULES, name


@pytest.mark.parametrize("name", MODULES)
def test_module_imports_alone(name, tmp_path):
    """``import <name>`` as the first statement of a fresh interpreter (so no other module
    of the package was imported before it to hide an import-order dependency) succeeds,
    and imports this package. A module that needs an optional extra may fail only with the
    ImportError that names the extra (``pip install 'motioncore[extra]'``): then it skips."""
    import subprocess

    code = f"import {name}\nimport motioncore\nprint(motioncore.__file__)\n"
    p = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                       text=True, timeout=300)
    if p.returncode != 0:
        last = p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ""
        m = re.match(r"(ImportError|ModuleNotFoundError): .*motioncore\[([a-z_-]+)\]", last)
        if m and m.group(2) in EXTRAS:
            pytest.skip(f"{name} needs the {m.group(2)!r} extra: {last}")
        raise AssertionError(f"import {name} failed in a fresh interpreter:\n{p.stderr}")
    assert Path(p.stdout.strip()).resolve() == PACKAGE / "__init__.py", p.stdout


def _module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _ancestors(name: str) -> list[str]:
    parts = name.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts))]


def import_graph(package_dir: Path) -> dict[str, set[str]]:
    """Module -> the modules of the package it imports, from the sources (``ast``).

    Every ``import`` statement counts, wherever it is: at module level, inside functions
    (an import deferred into a function to dodge a cycle is still a cycle of the design)
    and under ``if TYPE_CHECKING``; imports by a computed name
    (``importlib.import_module(f"...")``) cannot be read and do not. ``import a.b.c`` and
    ``from a.b import c`` import the module ``a.b.c`` when it exists (else ``a.b``: a name
    from its ``__init__``), and also run ``a.b``'s and ``a``'s ``__init__`` unless these
    are packages of the importing module itself (already importing when it runs). Compiled
    modules (``_core``, known by their binary or their ``.pyi`` stub) are leaves.
    """
    package_dir = Path(package_dir)
    files = {_module_name(f, package_dir): f for f in sorted(package_dir.rglob("*.py"))}
    # compiled modules, by their binary or their stub (a copy of the sources has no binary)
    known = set(files) | {_module_name(f.with_name(f.name.split(".")[0] + ".py"), package_dir)
                          for f in package_dir.rglob("*") if f.suffix in (".so", ".pyd", ".pyi")}
    top = package_dir.name
    graph: dict[str, set[str]] = {name: set() for name in files}
    for name, f in files.items():
        here = name.split(".") if f.name == "__init__.py" else name.split(".")[:-1]
        for node in ast.walk(ast.parse(f.read_text(), str(f))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base_parts = here[: len(here) - (node.level - 1)]
                    base = ".".join(base_parts + ([node.module] if node.module else []))
                else:
                    base = node.module or ""
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base
                           for a in node.names]
            else:
                continue
            for t in targets:
                if t.split(".")[0] != top:
                    continue
                while t not in known and "." in t:
                    t = t.rsplit(".", 1)[0]
                own = set(_ancestors(name))
                for dep in [t] + [a for a in _ancestors(t) if a not in own]:
                    if dep != name and dep in files:
                        graph[name].add(dep)
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of the graph as ``[m0, m1, ..., m0]``, or None (depth-first search)."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state and (found := visit(m)) is not None:
                return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state and (found := visit(n)) is not None:
            return found
    return None


def test_package_import_graph_has_no_cycle():
    graph = import_graph(PACKAGE)
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])
    # the graph sees the package's edges (a graph without them would have no cycle either)
    assert {"motioncore.models", "motioncore.linear"} <= graph["motioncore"]
    assert "motioncore.models.base" in graph["motioncore.models.aerial"]
    assert "motioncore.models.aerial" in graph["motioncore.models"]


def _write(root: Path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return root / "pkg"


@pytest.mark.parametrize("files, cycle", [
    # a base module that imports, at its bottom, the families that subclass it
    ({"pkg/__init__.py": "from pkg import models as _models\nfrom pkg.linear import f\n",
      "pkg/models.py": "class M: ...\nfrom pkg.linear import L  # noqa: E402\n",
      "pkg/linear.py": "from pkg.models import M\nclass L(M): ...\ndef f(): ...\n"},
     ["pkg.linear", "pkg.models", "pkg.linear"]),
    # the same, deferred into a function
    ({"pkg/__init__.py": "", "pkg/a.py": "def g():\n    from pkg.b import y\n",
      "pkg/b.py": "from pkg import a\ny = 1\n"},
     ["pkg.a", "pkg.b", "pkg.a"]),
    # a family module importing a name from its own package's __init__
    ({"pkg/__init__.py": "", "pkg/sub/__init__.py": "from pkg.sub.fam import F\n",
      "pkg/sub/base.py": "class B: ...\n", "pkg/sub/fam.py": "from pkg.sub import B\n"},
     ["pkg.sub", "pkg.sub.fam", "pkg.sub"]),
    # through the __init__ that importing a submodule runs: x -> sub (-> fam) -> x
    ({"pkg/__init__.py": "", "pkg/x.py": "from pkg.sub.base import B\n",
      "pkg/sub/__init__.py": "from .fam import F\n", "pkg/sub/base.py": "class B: ...\n",
      "pkg/sub/fam.py": "from ..x import B\n"},
     ["pkg.sub", "pkg.sub.fam", "pkg.x", "pkg.sub"]),
    # downwards only: the package's __init__ imports its families, which import the base
    ({"pkg/__init__.py": "from pkg import sub\n",
      "pkg/sub/__init__.py": "from pkg.sub.fam import F\nfrom . import base\n",
      "pkg/sub/base.py": "from pkg import _core, _ext\n", "pkg/_core.abi3.so": "",
      "pkg/_ext.pyi": "",
      "pkg/sub/fam.py": "from pkg.sub.base import B\nimport numpy\n",
      "pkg/top.py": "import pkg.sub.fam as f\nfrom pkg import sub\n"},
     None),
])
def test_cycle_finder(tmp_path, files, cycle):
    """The graph and the search see the cycles that an import order can hide (and no cycle
    in a package that imports downwards)."""
    assert find_cycle(import_graph(_write(tmp_path, files))) == cycle


def _sibling_uses(path: Path, siblings: set[str]) -> set[str]:
    """The sibling modules a Rust module names (``super::x``, ``super::{x, y}``,
    ``crate::multibody::x``), outside comments and its ``#[cfg(test)] mod tests``."""
    src = path.read_text()
    cut = src.find("#[cfg(test)]\nmod tests")
    if cut >= 0:
        src = src[:cut]
    src = "\n".join(line.split("//")[0] for line in src.splitlines())
    names = set(re.findall(r"super::(\w+)", src)) | set(re.findall(r"crate::multibody::(\w+)", src))
    for group in re.findall(r"super::\{([^}]*)\}", src, re.S):
        names |= set(re.findall(r"\w+", group))
    return (names & siblings) - {path.stem}


def test_no_module_of_multibody_imports_one_that_imports_it_back():
    """The Rust multibody modules import downwards: the graph of their uses has no cycle
    (test modules left out)."""
    d = ROOT / "rust" / "src" / "multibody"
    if not d.is_dir():
        pytest.skip("no Rust sources beside the tests")
    files = [p for p in d.glob("*.rs") if p.stem != "mod" and "tests" not in p.stem]
    siblings = {p.stem for p in files}
    graph = {p.stem: _sibling_uses(p, siblings) for p in files}
    assert graph["derivatives"] >= {"rnea", "aba", "ltdl"}  # the scan sees real imports

    def reach(a: str) -> set[str]:
        seen, todo = set(), [a]
        while todo:
            for b in graph[todo.pop()] - seen:
                seen.add(b)
                todo.append(b)
        return seen

    cycles = sorted({tuple(sorted((a, b))) for a in graph for b in graph[a] if a in reach(b)})
    assert not cycles, f"modules that import each other (directly or not): {cycles}"
