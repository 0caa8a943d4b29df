#!/usr/bin/env bash
# Formatting and linting, as CI checks them (scripts/test.sh calls this; pre-commit runs the
# same tools on a contributor's changes: .pre-commit-config.yaml):
#   ruff check, ruff format --check   Python ([tool.ruff] in pyproject.toml)
#   clang-format --dry-run -Werror    C++ (.clang-format)
# `bash scripts/lint.sh --fix` rewrites the files instead.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
BIN="${VENV:-$ROOT/.venv}/bin"
cxx=$(git ls-files 'cpp/*.cpp' 'cpp/*.hpp' 'bindings/*.cpp' 'bindings/*.hpp' 'tests/cpp/*.cpp' 'tests/cpp/*.hpp' \
  'tests/common/*.hpp' 'benchmarks/*.cpp' 'examples/cpp/*.cpp')
if [ "${1:-}" = "--fix" ]; then
  "$BIN/ruff" check --fix .
  "$BIN/ruff" format .
  "$BIN/clang-format" -i $cxx
  exit 0
fi
"$BIN/ruff" check .
"$BIN/ruff" format --check .
"$BIN/clang-format" --dry-run -Werror $cxx
echo "lint: ruff check, ruff format --check and clang-format --dry-run -Werror passed"
