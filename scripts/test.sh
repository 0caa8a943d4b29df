#!/usr/bin/env bash
# Every test: installs what is needed, checks the formatting and linting (scripts/lint.sh), builds the C++ library and its Catch2 tests, runs
# them with ctest, installs the wheel with every extra into a fresh venv and builds
# examples/cpp against it (scripts/test_pip_install.sh), runs the Python tests with pytest,
# then builds the documentation site with warnings as errors (scripts/docs.sh).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
log "formatting and linting (scripts/lint.sh: ruff, clang-format)"
bash "$ROOT/scripts/lint.sh"
log "building the C++ library, tests, benchmarks and examples (build/cpp)"
cmake -S "$ROOT" -B "$ROOT/build/cpp" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DMILLIPEDE_TESTS=ON -DMILLIPEDE_WARNINGS_AS_ERRORS=ON >/dev/null
cmake --build "$ROOT/build/cpp" -j "$(nproc)"
log "C++ tests (ctest)"
ctest --test-dir "$ROOT/build/cpp" --output-on-failure -j "$(nproc)"
log "pip install into a fresh venv, then examples/cpp against it (scripts/test_pip_install.sh)"
PY="$VENV/bin/python" bash "$ROOT/scripts/test_pip_install.sh"
log "Python tests (pytest)"
cd "$ROOT"
python -m pytest "$@"
log "documentation site (scripts/docs.sh: Sphinx, the gallery executed, warnings as errors)"
MILLIPEDE_VENV="$VENV" bash "$ROOT/scripts/docs.sh"
