"""The built site in a real browser (headless Chromium): on the home page, a model page with
equations, the gallery and an API page, MathJax typesets every formula without a TeX error,
no raw ``$...$`` is left, code blocks are highlighted, and every image loads.

Chromium is Debian's ``chromium`` package (``.ci/docs.sh`` installs it); without it the test
skips with that message. Each page is copied next to itself with a probe script that waits
for MathJax and the images, then writes what it found into the DOM, which ``--dump-dom``
prints (``--virtual-time-budget`` lets the page's scripts finish first)."""

from __future__ import annotations

import json
import re
import shutil
import subprocess

import pytest
from _docs_site import missing, site

# Page: the least number of formulas, highlighted code tokens, images and API entries it shows.
PAGES = {
    "index.html": {"math": 5, "code": 20, "images": 0, "objects": 0},
    "models/multibody.html": {"math": 20, "code": 100, "images": 0, "objects": 0},
    "theory/discretization.html": {"math": 20, "code": 100, "images": 0, "objects": 0},
    "_generated/gallery.html": {"math": 0, "code": 0, "images": 5, "objects": 0},
    "_generated/api/motioncore.models.planar.html": {"math": 0, "code": 0, "images": 0,
                                                     "objects": 50},
}

PROBE = """
<script>
window.addEventListener("load", function () {
  var done = function () {
    var imgs = Array.from(document.images);
    var math = document.querySelectorAll(".math");
    var r = {
      images: imgs.length,
      broken: imgs.filter(function (i) { return !i.complete || i.naturalWidth === 0; })
                  .map(function (i) { return i.getAttribute("src"); }),
      math: math.length,
      typeset: document.querySelectorAll(".math mjx-container").length,
      errors: document.querySelectorAll("mjx-merror, [data-mjx-error]").length,
      highlighted: document.querySelectorAll("div.highlight pre span").length,
      objects: document.querySelectorAll("dl.py").length,
      mathjax: typeof MathJax !== "undefined" && !!MathJax.startup,
      error_tex: [],
    };
    if (r.mathjax && MathJax.startup.document) {
      Array.from(MathJax.startup.document.math).forEach(function (m) {
        if (MathJax.startup.toMML(m.root).indexOf("merror") >= 0) { r.error_tex.push(m.math); }
      });
    }
    var el = document.createElement("pre");
    el.id = "mc-probe";
    el.textContent = JSON.stringify(r);
    document.body.appendChild(el);
  };
  if (typeof MathJax !== "undefined" && MathJax.startup && MathJax.startup.promise) {
    MathJax.startup.promise.then(done, done);
  } else { done(); }
});
</script>
"""


def chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    missing("chromium is not installed (apt-get install -y chromium; .ci/docs.sh does it)")
    raise AssertionError("unreachable")


def render(browser: str, page) -> tuple[dict, str]:
    probe_page = page.with_name(f"_probe_{page.name}")
    html = page.read_text()
    probe_page.write_text(html.replace("</body>", PROBE + "</body>"))
    try:
        p = subprocess.run(
            [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
             "--allow-file-access-from-files", "--virtual-time-budget=20000",
             "--dump-dom", probe_page.as_uri()],
            capture_output=True, text=True, timeout=120)
    finally:
        probe_page.unlink()
    m = re.search(r'<pre id="mc-probe">(.*?)</pre>', p.stdout, re.S)
    assert m, f"the probe did not run in {page.name}: {p.stderr[-2000:]}"
    return json.loads(m.group(1).replace("&quot;", '"')), p.stdout


@pytest.mark.parametrize("name", sorted(PAGES))
def test_page_renders(name):
    browser = chromium()
    out = site()
    want = PAGES[name]
    r, dom = render(browser, out / name)
    if r["math"]:
        assert r["mathjax"], f"{name}: MathJax did not load (served from _static/mathjax)"
    assert r["errors"] == 0, f"{name}: formulas with TeX errors: {r['error_tex']}"
    assert r["typeset"] == r["math"], f"{name}: {r['math'] - r['typeset']} formulas not typeset"
    assert r["math"] >= want["math"], f"{name}: expected equations, found {r['math']}"
    body = re.sub(r"<(pre|script|style|code)\b.*?</\1>", " ", dom, flags=re.S)
    body = re.sub(r"<[^>]+>", " ", body)
    raw = re.findall(r"\$[^$\s][^$]{0,80}\$|\\\(|\\\[", body)
    assert not raw, f"{name}: raw TeX left on the page: {raw[:5]}"
    assert r["highlighted"] >= want["code"], f"{name}: code blocks not highlighted"
    assert not r["broken"], f"{name}: missing images {r['broken']}"
    assert r["images"] >= want["images"], f"{name}: expected figures, found {r['images']}"
    assert r["objects"] >= want["objects"], f"{name}: expected API entries, found {r['objects']}"
