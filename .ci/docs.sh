#!/usr/bin/env bash
# CI for the documentation: install what the docs need (Debian's chromium for the browser
# test, the `docs` extra of pyproject.toml), build the Rust API reference, then run the docs
# tests, which build the site with warnings as errors, run every snippet, check the API
# reference and render pages in headless Chromium. Run from anywhere; about 3-5 minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v chromium >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ]; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
  else
    echo ".ci/docs.sh: chromium is missing and this is not root: apt-get install chromium" >&2
  fi
fi
# The docs tools only (the `docs` extra); the package itself is installed by the README's test
# command before this script runs, and installed here only when it is missing.
python3 - <<'PY' | xargs python3 -m pip install -q
import tomllib
print(" ".join(tomllib.load(open("pyproject.toml", "rb"))["project"]["optional-dependencies"]["docs"]))
PY
python3 -c "import motioncore" 2>/dev/null || python3 -m pip install -q .
cargo doc --no-deps -q
MOTIONCORE_DOCS_REQUIRED=1 python3 -m pytest -q tests/test_docs.py tests/test_docs_browser.py
