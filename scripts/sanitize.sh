#!/usr/bin/env bash
# ASan + UBSan: builds the library, its Catch2 tests and the Python module instrumented
# (-fsanitize=address,undefined, any UB fatal) in build/sanitize, runs ctest, then pytest
# against that instrumented module. The module is placed, with a copy of the package's
# Python files, in build/sanitize/pkg/millipede (never in python/millipede, which keeps
# the normal build), and Python loads libasan first (LD_PRELOAD).
#
#   bash scripts/sanitize.sh                # everything (installs what is needed, like test.sh)
#   bash scripts/sanitize.sh -k fuzz        # extra arguments go to pytest
#   SANITIZE_PYTHON=/path/to/python bash scripts/sanitize.sh   # use that Python, skip setup.sh
#   SANITIZE_SKIP_CTEST=1 / SANITIZE_SKIP_PYTEST=1             # one half only
#   SANITIZE_SKIP_BUILD=1                                      # use build/sanitize as it is
#
# Prints the time of each stage and exits non-zero on the first finding (a sanitizer
# report aborts the process that hit it; ctest or pytest then fails).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ -n "${SANITIZE_PYTHON:-}" ]; then
  PY="$SANITIZE_PYTHON"
  log() { printf '\033[1m[sanitize]\033[0m %s\n' "$*"; }
else
  source "$ROOT/scripts/setup.sh"
  PY="$ROOT/.venv/bin/python"
  log() { printf '\033[1m[sanitize]\033[0m %s\n' "$*"; }
fi
BUILD="$ROOT/build/sanitize"
PKG="$BUILD/pkg"
SAN="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
t0=$(date +%s)
stage() { log "$1 ($(( $(date +%s) - t0 )) s so far)"; }

if [ -z "${SANITIZE_SKIP_BUILD:-}" ]; then
stage "configuring and building with $SAN ($BUILD)"
cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g -DNDEBUG" \
  -DCMAKE_CXX_FLAGS="$SAN" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_MODULE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DMILLIPEDE_TESTS=ON -DMILLIPEDE_PYTHON=ON -DMILLIPEDE_BENCHMARKS=OFF -DMILLIPEDE_EXAMPLES=OFF \
  -DPython_EXECUTABLE="$PY" -Dpybind11_DIR="$("$PY" -m pybind11 --cmakedir)" >/dev/null
cmake --build "$BUILD" -j "$(nproc)"
fi

export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
if [ -z "${SANITIZE_SKIP_CTEST:-}" ]; then
  stage "ctest under ASan+UBSan (leak checking on)"
  # find_package_consumer configures and builds an outside project: packaging, not memory
  ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1" \
    ctest --test-dir "$BUILD" --output-on-failure -j "$(nproc)" -E find_package_consumer
fi

if [ -z "${SANITIZE_SKIP_PYTEST:-}" ]; then
  stage "pytest against the instrumented module ($PKG)"
  rm -rf "$PKG" && mkdir -p "$PKG"
  cp -r "$ROOT/python/millipede" "$PKG/"
  cp -r "$ROOT/examples/scenarios" "$PKG/millipede/scenarios"  # as the wheel ships them
  rm -f "$PKG"/millipede/_core*.so
  find "$PKG" -name __pycache__ -prune -exec rm -rf {} +
  cp "$(find "$BUILD/bindings/python" -maxdepth 1 -name '_core*.so' | head -1)" "$PKG/millipede/"
  # libasan first; libstdc++ too, so that ASan finds the real __cxa_throw for extension
  # modules loaded later (matplotlib's ft2font aborts with "CHECK failed ... real___cxa_throw")
  PRELOAD="$(gcc -print-file-name=libasan.so) $(gcc -print-file-name=libstdc++.so)"
  # Python itself is not instrumented and keeps some memory to the end: leaks off. Its
  # allocator is plain malloc, so that ASan sees every Python buffer the module touches.
  # allocator_may_return_null: a huge request is a std::bad_alloc (MemoryError), as without ASan.
  export ASAN_OPTIONS="detect_leaks=0:abort_on_error=1:allocator_may_return_null=1:max_allocation_size_mb=4096:detect_stack_use_after_return=1"
  export PYTHONMALLOC=malloc
  where="$(LD_PRELOAD="$PRELOAD" PYTHONPATH="$PKG" "$PY" -c 'import millipede; print(millipede._core.__file__)')"
  case "$where" in "$PKG"/*) ;; *) echo "sanitize: imported $where, not the instrumented module" >&2; exit 1 ;; esac
  cd "$ROOT"
  # left out under ASan: the headless-Chromium tests (Chromium does not start with libasan
  # preloaded) and the D14 bound on peak RSS (ASan's shadow memory and quarantine add ~1 GB)
  LD_PRELOAD="$PRELOAD" PYTHONPATH="$PKG" "$PY" -m pytest -p no:cacheprovider -q \
    --deselect tests/python/test_viewer.py::test_millipede_drawn_in_chromium \
    --deselect tests/python/test_viewer.py::test_no_millipede_no_creature_pixels \
    --deselect tests/python/test_hardening.py::test_d14_a_short_blob_claiming_huge_counts_is_refused_without_sizing_anything \
    "$@"
fi
stage "done: no sanitizer finding"
