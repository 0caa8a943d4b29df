#!/usr/bin/env bash
# The documentation site: installs what is needed (scripts/setup.sh: .venv and the package;
# then requirements-docs.txt), writes the generated reference pages (docs/_ext/docgen.py,
# through the Sphinx extension docs/_ext/millipede_docs.py), runs the gallery's examples and
# builds docs/ with Sphinx into build/docs/html, warnings as errors.
#   bash scripts/docs.sh                  # the whole site
#   MILLIPEDE_VENV=/path/to/venv bash scripts/docs.sh
#                                         # use that environment as it is (millipede importable
#                                         # there or through PYTHONPATH): no setup, no build
# Extra arguments go to sphinx-build (e.g. -E to read every page again).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ -n "${MILLIPEDE_VENV:-}" ]; then
  VENV="$MILLIPEDE_VENV"
  log() { printf '\033[1m[docs]\033[0m %s\n' "$*"; }
else
  source "$ROOT/scripts/setup.sh"
fi
cd "$ROOT"
start=$(date +%s)
stamp="$VENV/.docs-requirements-installed"
if [ ! -f "$stamp" ] || ! cmp -s "$ROOT/requirements-docs.txt" "$stamp"; then
  log "installing the documentation tools (requirements-docs.txt)"
  "$VENV/bin/python" -m pip install -q -r "$ROOT/requirements-docs.txt"
  cp "$ROOT/requirements-docs.txt" "$stamp"
fi
log "building the site (sphinx-build -W --keep-going): build/docs/html"
MPLBACKEND=Agg "$VENV/bin/python" -m sphinx -W --keep-going -b html -d "$ROOT/build/docs/doctrees" "$@" \
  "$ROOT/docs" "$ROOT/build/docs/html"
log "done in $(( $(date +%s) - start )) s: build/docs/html/index.html"
