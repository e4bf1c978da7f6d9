"""The documentation site (docs/): it builds with warnings as errors, every ```python block of
its pages runs, every public name of motioncore is in the API reference, and the pages cite
only what a reader can open."""

from __future__ import annotations

import contextlib
import importlib
import inspect
import os
import re
import sys
from pathlib import Path

import pytest
from _docs_site import DOCS, REQUIRED, ROOT, build_log, require_sphinx, site

sys.path.insert(0, str(DOCS / "_ext"))
import api_names  # noqa: E402

PAGES = sorted(p for p in DOCS.rglob("*.md")
               if "_build" not in p.parts and "_generated" not in p.parts)
FENCE = re.compile(r"^```python\n(.*?)^```", re.S | re.M)
FORBIDDEN = re.compile(r"note 00[0-9]|SPEC\.md|issue [0-9]+|seeds/", re.I)


def snippets(page: Path) -> list[str]:
    return FENCE.findall(page.read_text())


def test_pages_have_snippets():
    """Every model and theory page carries at least one runnable snippet (and the fence
    pattern finds them: a page whose blocks stopped matching would run nothing)."""
    for page in PAGES:
        if page.parent.name in ("models", "theory"):
            assert snippets(page), f"{page.relative_to(ROOT)} has no ```python block"


@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(DOCS)) for p in PAGES])
def test_snippets_run(page, monkeypatch):
    """The ```python blocks of a page, in order, in one namespace, from the repository root
    (as a reader who cloned it would run them)."""
    blocks = snippets(page)
    if not blocks:
        pytest.skip("no python blocks")
    if any("distributed" in b for b in blocks):
        pytest.importorskip("distributed", reason="the distributed extra is not installed")
    import matplotlib

    matplotlib.use("Agg")
    monkeypatch.chdir(ROOT)
    import motioncore

    ns: dict = {"__name__": "__main__"}
    try:
        for i, code in enumerate(blocks):
            try:
                with open(os.devnull, "w") as null, contextlib.redirect_stdout(null):
                    exec(compile(code, f"{page.name}[block {i}]", "exec"), ns)
            except Exception as e:
                raise AssertionError(f"{page.relative_to(ROOT)}, python block {i} failed: "
                                     f"{type(e).__name__}: {e}\n{code}") from e
    finally:
        motioncore.set_num_threads(0)


def test_build_has_no_warnings():
    rc, log = build_log()
    assert rc == 0, log
    assert "WARNING" not in log and "ERROR" not in log, log


def _inventory() -> set[str]:
    from sphinx.util.inventory import InventoryFile

    with open(site() / "objects.inv", "rb") as f:
        inv = InventoryFile.load(f, "", os.path.join)
    names = set()
    for role, entries in inv.items():
        if role.startswith("py:"):
            names.update(entries)
    return names


def test_every_public_name_is_in_the_api_reference():
    require_sphinx()
    documented = _inventory()
    missing = []
    modules = api_names.modules()
    assert "motioncore.models" in modules and "motioncore.dynamics" in modules
    for mod in modules:
        if mod in api_names.OPTIONAL:
            pytest.importorskip("distributed")
        if mod not in documented:
            missing.append(mod)
        for name in api_names.public_names(mod):
            where = api_names.home(mod, name)
            if where not in documented:
                missing.append(f"{mod}.{name}")
                continue
            obj = getattr(importlib.import_module(mod), name)
            if inspect.isclass(obj):
                missing += [f"{where}.{m}" for m in api_names.class_members(obj)
                            if f"{where}.{m}" not in documented]
    assert not missing, f"{len(missing)} public names missing from the API reference: {missing}"


def test_api_walk_finds_the_catalogue():
    """The walk that the coverage test relies on sees what a user imports."""
    names = {f"{m}.{n}" for m in api_names.modules() for n in api_names.public_names(m)}
    for expected in ("motioncore.Robot", "motioncore.discretize", "motioncore.models.Unicycle",
                     "motioncore.models.MODELS", "motioncore.nonholonomic.BicycleChained",
                     "motioncore.filters.ekf_predict", "motioncore.noise.Additive"):
        assert expected in names, expected
    private = [n for n in names if re.match(r"_(?!_)", n.split(".")[-1])]
    assert not private, private


def test_generated_pages_exist():
    out = site()
    for page in ("index", "conventions", "models/multibody", "theory/errata",
                 "_generated/gallery", "_generated/performance", "_generated/presets",
                 "_generated/catalogue",
                 "_generated/api/motioncore.models"):
        assert (out / f"{page}.html").is_file(), page
    gallery = (out / "_generated" / "gallery.html").read_text()
    imgs = re.findall(r'<img[^>]+src="([^"]+)"', gallery)
    assert len(imgs) >= 5, imgs
    for src in imgs:
        assert (out / "_generated" / src).is_file(), src
    assert (out / "_static" / "mathjax" / "tex-chtml.js").is_file()   # served locally
    # The Rust reference (cargo doc --no-deps, run by .ci/docs.sh) is copied into the site.
    rust_doc = ROOT / os.environ.get("CARGO_TARGET_DIR", "target") / "doc"
    if REQUIRED or (rust_doc / "motioncore" / "index.html").is_file():
        assert (out / "rust" / "motioncore" / "index.html").is_file()
        assert 'href="rust/motioncore/index.html"' in (out / "rust.html").read_text()
    assert "cdn.jsdelivr" not in (out / "index.html").read_text()


def test_no_raw_tex_in_built_pages():
    """Every formula of every page reached the math role (MathJax typesets only those): no
    ``$...$`` left in the text of a page, outside code."""
    out = site()
    bad = []
    for page in out.rglob("*.html"):
        if page.is_relative_to(out / "rust") or page.is_relative_to(out / "_modules"):
            continue
        html = re.sub(r"<(pre|script|style|code)\b.*?</\1>", " ", page.read_text(), flags=re.S)
        html = re.sub(r'<(span|div) class="math[^"]*">.*?</\1>', " ", html, flags=re.S)
        text = re.sub(r"<[^>]+>", " ", html)
        bad += [f"{page.relative_to(out)}: {m.group(0)[:60]}"
                for m in re.finditer(r"\$[^$\s][^$]*?\$|\\begin\{", text)]
    assert not bad, "\n".join(bad[:30])


def test_docs_cite_what_a_reader_can_open():
    """The hand-written pages never point at documents outside the repository."""
    bad = [f"{p.relative_to(ROOT)}:{i + 1}: {line.strip()}"
           for p in PAGES + [DOCS / "conf.py", DOCS / "_ext" / "api_names.py"]
           for i, line in enumerate(p.read_text().splitlines()) if FORBIDDEN.search(line)]
    assert not bad, "\n".join(bad)


def test_built_site_cites_what_a_reader_can_open():
    """No page of the built site, generated ones included (API pages from the docstrings,
    presets, performance from benches/RESULTS.md), points at documents outside the
    repository."""
    out = site()
    bad = []
    for page in out.rglob("*.html"):
        if page.is_relative_to(out / "rust"):
            continue
        text = re.sub(r"<[^>]+>", " ", page.read_text())
        bad += [f"{page.relative_to(out)}: {m.group(0)}" for m in FORBIDDEN.finditer(text)]
    assert not bad, "\n".join(bad[:50])
