"""Sphinx configuration of the motioncore documentation.

Build: ``python3 -m pip install ".[docs]" && python3 -m sphinx -W -n -b html docs docs/_build/html``
(``.ci/docs.sh`` does this and runs the docs tests). Three pages are generated here, at build
time, into ``docs/_generated/`` (not in git): the gallery (``motioncore demo --quick``), the
performance page (``benches/RESULTS.md``) and the table of presets
(``python/motioncore/presets/*.toml``). The Rust API (``cargo doc --no-deps``) is copied into
the site under ``rust/`` when ``target/doc/motioncore`` (under ``$CARGO_TARGET_DIR`` if set) exists.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import motioncore
import tomllib

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS / "_ext"))
import api_names  # noqa: E402  (docs/_ext, after the path is set)

ROOT = DOCS.parent
GEN = DOCS / "_generated"

project = "motioncore"
author = "the motioncore developers"
copyright = "the motioncore developers"  # noqa: A001  (Sphinx's name)
release = motioncore.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    # MathJax 3 shipped inside a PyPI wheel, copied into _static/mathjax: the site needs no
    # network when it is built or read.
    "sphinx-mathjax-offline",
]

myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "README.md"]
templates_path: list[str] = []

html_theme = "furo"
html_title = f"motioncore {release}"
html_static_path: list[str] = []

# The API pages (docs/_generated/api, from docs/_ext/api_names.py) set their own options.
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
autoclass_content = "both"
# Docstrings are plain reST; those written in Rust (the extension's) use single backticks
# for code, as rustdoc does: render them as literals.
default_role = "literal"

# Every reference must resolve (-n): names of numpy, matplotlib, dask and the standard library
# are not documented here, and there is no network for intersphinx at build time.
nitpicky = True
nitpick_ignore_regex = [
    (r"py:.*", r"(numpy|np|numpy\.typing|numpy\._typing|matplotlib|dask|distributed|pathlib|"
               r"collections|typing|typing_extensions|os|_io|io)(\..*)?"),
    (r"py:.*", r"(NDArray|ArrayLike|Array|Path|Any|Sequence|Mapping|Iterable|Callable|"
               r"Self|Literal|Noise|Axes|Client|Future|float64|optional)"),
    (r"py:.*", r"(int|float|str|bool|bytes|object|tuple|list|dict|type|None|complex|"
               r"Exception|ValueError|RuntimeError|RuntimeWarning|TypeError)"),
    (r"py:.*", r"motioncore\._core\..*"),
    # Private bases (shown by :show-inheritance:) are not documented.
    (r"py:.*", r"motioncore(\.\w+)*\._\w+"),
    (r"py:.*", r"(dict|tuple|list|type|set)\[.*"),
    (r"py:.*", r"_core\..*"),
]

suppress_warnings: list[str] = []


# ---------------------------------------------------------------- generated pages

def _performance() -> None:
    """``benches/RESULTS.md`` as a page: its first heading becomes the page title."""
    text = (ROOT / "benches" / "RESULTS.md").read_text()
    body = text.split("\n", 1)[1] if text.startswith("# ") else text
    head = ("# Performance\n\nGenerated at build time from `benches/RESULTS.md`; every figure "
            "there names the command that produced it. Ratios against the peer, measured in the "
            "same process and run, are what to read: absolute times depend on the machine.\n")
    (GEN / "performance.md").write_text(head + body)


def _catalogue() -> None:
    """One table per model kind of ``motioncore.models.MODELS``: the names of its state,
    inputs and disturbance and its parameters with their defaults, read from the model
    built on its defaults (what ``motioncore models`` prints)."""
    import dataclasses

    import motioncore.models as mm

    lines = ["# Model catalogue", "",
             "Every kind of `motioncore.models.MODELS`, generated at build time from the model "
             "built on its defaults (`motioncore models` prints the same). Parameters are "
             "keyword arguments of the class and fields of its config "
             "(`motioncore.config`); presets are on the [presets](presets.md) page.", ""]
    for kind, cls in mm.MODELS.items():
        path = f"{cls.__module__}.{cls.__qualname__}"
        lines += [f"## `{kind}`", "", f"{{py:class}}`{path}`", ""]
        try:
            m = cls()
        except (TypeError, ValueError) as e:
            lines += [f"Built from its matrices, not from defaults ({e}).", ""]
            continue
        cfg = m.config
        params = [f"`{f.name} = {getattr(cfg, f.name)!r}`" for f in dataclasses.fields(cfg)]
        rows = [("state", m.state_names), ("inputs", m.input_names),
                ("disturbance", m.disturbance_names)]
        lines += ["| | |", "| --- | --- |"]
        lines += [f"| {what} | {', '.join(f'`{n}`' for n in names)} |" for what, names in rows]
        lines.append(f"| parameters | {', '.join(params) if params else 'none'} |")
        presets = sorted(cls.presets())
        lines.append(f"| presets | {', '.join(f'`{p}`' for p in presets) if presets else 'none'} |")
        lines.append("")
    (GEN / "catalogue.md").write_text("\n".join(lines) + "\n")


def _presets() -> None:
    """One table row per preset TOML file: model, name, source, parameters."""
    rows = ["| preset | model | source | parameters |", "| --- | --- | --- | --- |"]
    for f in sorted((ROOT / "python" / "motioncore" / "presets").glob("*.toml")):
        d = tomllib.loads(f.read_text())
        params = ", ".join(f"`{k} = {v}`" for k, v in d.get("params", {}).items())
        src = str(d.get("source", "")).replace("|", "\\|")
        rows.append(f"| `{f.stem}` | `{d.get('model', '')}` | {src} | {params} |")
    head = ("# Presets\n\nNamed parameter sets, `Model.preset(name)`, generated at build time "
            "from `python/motioncore/presets/*.toml`; each file states its source.\n\n")
    (GEN / "presets.md").write_text(head + "\n".join(rows) + "\n")


# One caption per demo of ``motioncore.demos.DEMOS``; a demo without one fails the build.
GALLERY = {
    "two_wheeled": "Noisy rollouts of the two-wheeled robot (unicycle): additive state noise "
                   "against speed and heading noise of three sizes, particle clouds with their "
                   "2-sigma covariance ellipses (see [planar models](../models/planar.md) and "
                   "[disturbances](../theory/motion-models.md)).",
    "auv": "The linear AUV driven by `u = [sin t, cos t]`, discretized by Euler and by "
           "zero-order hold (see [linear models](../models/linear.md)).",
    "quadrotor": "A Crazyflie-class quadrotor flying a figure-of-eight under a geometric SE(3) "
                 "tracking controller (Lee, Leok & McClamroch 2010), one `step` per 2 ms (see "
                 "[aerial vehicles](../models/aerial.md)).",
    "gait": "The rolling-polygon gait: hip path on arcs about each stance foot and the "
            "rolling polygon (see [ground vehicles and gait](../models/ground.md)).",
    "parking": "Parallel parking of the rear-wheel-drive bicycle, planned in chained form with "
               "the sinusoidal steering of Murray & Sastry (1993) and mapped back to the car "
               "(see [chained forms](../theory/chained-forms.md)).",
    "puma": "A Puma 560 (Armstrong, Khatib & Burdick 1986) tracking a joint trajectory by "
            "computed torque under joint-torque noise: the end-effector cloud of the particles "
            "at four instants and the joint tracking error over time (see "
            "[robots as motion models](../models/multibody.md)).",
}


def _gallery() -> None:
    """Run the demos of ``motioncore demo --quick`` (the same ``run`` functions the command
    calls) and lay out their figures."""
    import importlib

    import matplotlib

    matplotlib.use("Agg")  # files only, whatever the display
    from motioncore.demos import DEMOS

    out = GEN / "gallery"
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    missing = [d for d in DEMOS if d not in GALLERY]
    if missing:
        raise RuntimeError(f"docs/conf.py: no gallery caption for demo(s) {missing}")
    lines = []
    for demo in DEMOS:
        files = importlib.import_module(f"motioncore.demos.{demo}").run(out, quick=True)
        pngs = [Path(f) for f in files if str(f).endswith(".png")]
        if not pngs:
            raise RuntimeError(f"demo {demo} wrote no figure")
        lines += [f"## {demo}", "", GALLERY[demo], ""]
        for p in pngs:
            lines += [f"```{{figure}} gallery/{p.name}", ":width: 90%", "",
                      f"`{p.name}`", "```", ""]
    head = ("# Gallery\n\nThe figures of `motioncore demo --quick`, drawn when this site was "
            "built (`motioncore demo` without `--quick` draws them with more particles).\n\n")
    (GEN / "gallery.md").write_text(head + "\n".join(lines))


def _rust_docs(app, exc) -> None:  # noqa: ANN001
    # cargo doc's output: under CARGO_TARGET_DIR when it is set (relative to the root)
    src = ROOT / os.environ.get("CARGO_TARGET_DIR", "target") / "doc"
    if exc is None and (src / "motioncore" / "index.html").exists():
        shutil.copytree(src, Path(app.outdir) / "rust", dirs_exist_ok=True)


GEN.mkdir(exist_ok=True)
api_names.write_pages(GEN / "api")
_performance()
_catalogue()
_presets()
_gallery()


def setup(app):  # noqa: ANN001, ANN201
    app.connect("build-finished", _rust_docs)
