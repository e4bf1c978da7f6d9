"""The public names of motioncore, and the API pages generated from them.

One walk of the package, used twice: ``docs/conf.py`` writes one API page per module from it
(each name documented once, in the module that defines it; re-exports link there), and
``tests/test_docs.py`` checks that the built site's object inventory holds every name it
finds. A public name is one listed in the module's ``__all__`` (``motioncore.models`` lists
there the classes it gathers from its family modules); a module without ``__all__`` exports
its names that do not start with ``_`` and are defined in it (classes and functions whose
``__module__`` is the module, and data that is not an imported module, typing alias or
``__future__`` feature).
"""

from __future__ import annotations
import __future__

import importlib
import inspect
import pkgutil
import types
import typing
from pathlib import Path

PACKAGE = "motioncore"
# Imported only when asked: needs the optional ``distributed`` extra.
OPTIONAL = {"motioncore.distributed"}


def modules() -> list[str]:
    """Every public module of the package (no ``_``-prefixed part, no ``__main__``)."""
    pkg = importlib.import_module(PACKAGE)
    names = [PACKAGE]
    for info in pkgutil.walk_packages(pkg.__path__, PACKAGE + "."):
        if any(p.startswith("_") for p in info.name.split(".")[1:]):
            continue
        names.append(info.name)
    return sorted(names)


def _is_data(obj: object) -> bool:
    return not (
        isinstance(obj, (types.ModuleType, types.GenericAlias, __future__._Feature))
        or type(obj).__module__ in ("typing", "typing_extensions")
        or obj is typing.Any
    )


def public_names(modname: str) -> list[str]:
    """The public names of one module: its ``__all__`` and every class or function it
    defines whose name does not start with ``_`` (a class returned by a public function is
    public even when ``__all__`` forgets it); without ``__all__``, also its data."""
    mod = importlib.import_module(modname)
    explicit = getattr(mod, "__all__", None)
    out = set(explicit or ())
    for name, obj in vars(mod).items():
        if name.startswith("_"):
            continue
        if inspect.isclass(obj) or inspect.isfunction(obj) or inspect.isbuiltin(obj):
            if getattr(obj, "__module__", None) == modname:
                out.add(name)
        elif explicit is None and _is_data(obj) and not callable(obj):
            out.add(name)
    return sorted(out)


def home(modname: str, name: str) -> str:
    """Where ``modname.name`` is documented: the module that defines it (for a class or
    function whose ``__module__`` is another public module), else ``modname`` itself."""
    obj = getattr(importlib.import_module(modname), name)
    owner = getattr(obj, "__module__", None)
    if (inspect.isclass(obj) or inspect.isroutine(obj)) and owner != modname:
        if owner in modules() and name in public_names(owner):
            return f"{owner}.{name}"
    return f"{modname}.{name}"


def class_members(cls: type) -> list[str]:
    """The public attributes of a class that the API page documents: defined by the class
    or by a motioncore base, not by a builtin base (``object``, ``tuple``, exceptions)."""
    out = []
    for name in dir(cls):
        if name.startswith("_"):
            continue
        for base in cls.__mro__:
            if name in vars(base):
                if base.__module__.split(".")[0] == PACKAGE:
                    out.append(name)
                break
    return sorted(out)


def _summary(obj: object) -> str:
    """One line on a module constant: its keys or items, or its value."""
    def lit(v: object) -> str:
        return f"``{v!r}``" if not inspect.isclass(v) else f"``{v.__name__}``"

    if isinstance(obj, dict):
        keys = ", ".join(lit(k) for k in obj)
        return f"A ``dict`` of {len(obj)} entries, keyed by {keys}."
    if isinstance(obj, (list, tuple)):
        return f"A ``{type(obj).__name__}`` of {len(obj)}: {', '.join(lit(v) for v in obj)}."
    return f"Value {lit(obj)}."


def write_pages(outdir: Path) -> list[str]:
    """Write ``outdir/<module>.rst`` for every public module; returns the page names."""
    outdir.mkdir(parents=True, exist_ok=True)
    pages = []
    for modname in modules():
        names = public_names(modname)
        own = [n for n in names if home(modname, n) == f"{modname}.{n}"]
        reexp = [n for n in names if n not in own]
        title = f"``{modname}``"
        lines = [title, "=" * len(title), "", f".. automodule:: {modname}", "   :no-members:", ""]
        mod = importlib.import_module(modname)
        if reexp:
            lines += ["Also importable from here (documented where they are defined):", ""]
            for n in reexp:
                obj = getattr(mod, n)
                kind = "class" if inspect.isclass(obj) else "function"
                lines += [f".. py:{kind}:: {n}", f"   :module: {modname}",
                          "   :no-index-entry:", "   :no-contents-entry:", "",
                          f"   Alias of :py:obj:`{home(modname, n)}`.", ""]
        for n in own:
            obj = getattr(mod, n)
            if not (inspect.isclass(obj) or inspect.isroutine(obj)):
                lines += [f".. py:data:: {n}", f"   :module: {modname}", "",
                          f"   {_summary(obj)}", ""]
            elif inspect.isclass(obj):
                lines += [f".. autoclass:: {modname}::{n}", "   :members:",
                          "   :inherited-members: tuple, dict, list, BaseException",
                          "   :undoc-members:",
                          "   :show-inheritance:", ""]
            else:
                lines += [f".. autofunction:: {modname}::{n}", ""]
        (outdir / f"{modname}.rst").write_text("\n".join(lines))
        pages.append(modname)
    return pages
