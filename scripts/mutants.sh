#!/usr/bin/env bash
# Mutation audit: do the tests bite? Applies each mutation below, one at a time, to a COPY of
# the source tree (the checkout is never touched), rebuilds it incrementally (the C++ tests
# and the Python module), runs ctest (but the slow find_package_consumer) and pytest
# (MUTANTS_PYTESTS: a subset), and prints for each mutant the tests that fail on it. Exits non-zero if a mutant
# survives (no test fails) or a mutation no longer applies to the source (each is an exact
# text that must occur exactly once in its file: if the code moved, the script says so
# instead of testing an unmutated build).
#
#   bash scripts/mutants.sh            # all mutants
#   bash scripts/mutants.sh W E        # some, by name
#   MUTANTS_DIR=/tmp/m bash scripts/mutants.sh   # keep the copy and its builds there
#
# Not in CI: a build and a test run per mutant, 35 min on 2 shared cores from scratch (the
# first run's builds), 16 min with MUTANTS_DIR kept; the run time is printed.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PY="${PYTHON:-}"
if [[ -z "$PY" ]]; then
  for c in "$ROOT/.venv/bin/python" /work/main/.venv/bin/python "$(command -v python3)"; do
    [[ -x "$c" ]] && PY="$c" && break
  done
fi
WORK="${MUTANTS_DIR:-$(mktemp -d /tmp/millipede-mutants.XXXXXX)}"
TREE="$WORK/tree"
JOBS="${JOBS:-2}"
PYTESTS=(${MUTANTS_PYTESTS:-tests/python})  # the whole suite: ~70 s
start=$(date +%s)
log() { printf '\033[1m[mutants]\033[0m %s\n' "$*"; }

# name | file | exact original text | replacement | what it breaks
MUTANTS=(
  "W|cpp/src/legs.cpp|const bool released = legs.wait && has_posterior ? early : true;|const bool released = true;|rule W off: a leg at its rear limit no longer waits for E"
  "E|cpp/src/legs.cpp|const int post = k + behind;|const int post = k - behind;|rule E reads the anterior neighbour instead of the posterior one"
  "hf_friction_jacobian|cpp/src/contacts.cpp|C += ct * (Eigen::Matrix3d::Identity() - P);|/* friction Jacobian dropped */|the height field's friction Jacobian dropped (friction taken explicitly there)"
  "geometric_stiffness|cpp/src/integrators.cpp|const double t = g.length > 0.0 ? std::max(0.0, 1.0 - rest / g.length) : 0.0;  // clamped: SPD|const double t = 0.0;|the links' geometric stiffness k_s (1 - L/l)(I - d^d^T) dropped"
  "link_dt2_Kv|cpp/src/integrators.cpp|(dt * f + dt2 * model.k_s * (1.0 - t) * rate) * g.dir + (dt2 * model.k_s * t) * dv}|(dt * f) * g.dir}|the link's dt^2 K v term of the implicit right-hand side dropped"
)

selected=("$@")
want() {
  [[ ${#selected[@]} -eq 0 ]] && return 0
  local s
  for s in "${selected[@]}"; do [[ "$s" == "$1" ]] && return 0; done
  return 1
}

# replace FILE ORIGINAL REPLACEMENT: exactly one occurrence, else fail loudly
replace() {
  "$PY" - "$1" "$2" "$3" <<'EOF'
import sys
path, old, new = sys.argv[1:4]
text = open(path).read()
n = text.count(old)
if n != 1:
    sys.exit(f"mutation does not apply: {n} occurrences (want 1) in {path} of:\n{old}")
open(path, "w").write(text.replace(old, new))
EOF
}

log "copy of $ROOT in $TREE"
# The sources into $TREE, keeping its build/ for incremental builds: a file is copied only if
# it differs from the copy's (with a fresh mtime, so that the build sees it), never with the
# checkout's own mtime (older than objects a previous run built from a mutant).
STAGE="$WORK/stage"
rm -rf "$STAGE"
mkdir -p "$STAGE" "$TREE"
tar -C "$ROOT" --exclude=./build --exclude=./.git --exclude=./.venv --exclude='*.so' --exclude=./results \
  --exclude=__pycache__ -cf - . | tar -C "$STAGE" -xf -
(cd "$STAGE" && find . -type f) | while read -r f; do
  if ! cmp -s "$STAGE/$f" "$TREE/$f"; then
    mkdir -p "$(dirname "$TREE/$f")"
    cp "$STAGE/$f" "$TREE/$f"
    touch "$TREE/$f"
  fi
done
(cd "$TREE" && find . -path ./build -prune -o -type f -print) | while read -r f; do
  [[ "$f" == *.so || "$f" == */__pycache__/* ]] && continue
  [[ -e "$STAGE/$f" ]] || rm -f "$TREE/$f"  # gone from the checkout
done

# check that every mutation applies before spending time on builds
for m in "${MUTANTS[@]}"; do
  IFS='|' read -r name file old new what <<<"$m"
  want "$name" || continue
  tmp="$WORK/check.txt"
  cp "$TREE/$file" "$tmp"
  replace "$tmp" "$old" "$new" || { log "FAIL: mutant $name: the source changed; update scripts/mutants.sh"; exit 2; }
done

build() {
  cmake -S "$TREE" -B "$TREE/build/cpp" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMILLIPEDE_TESTS=ON \
    -DMILLIPEDE_BENCHMARKS=OFF -DMILLIPEDE_EXAMPLES=OFF >/dev/null
  cmake --build "$TREE/build/cpp" -j "$JOBS" >/dev/null
  cmake -S "$TREE" -B "$TREE/build/py" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMILLIPEDE_PYTHON=ON \
    -DMILLIPEDE_TESTS=OFF -DMILLIPEDE_BENCHMARKS=OFF -DMILLIPEDE_EXAMPLES=OFF \
    -DPython_EXECUTABLE="$PY" -Dpybind11_DIR="$("$PY" -m pybind11 --cmakedir)" >/dev/null
  cmake --build "$TREE/build/py" -j "$JOBS" >/dev/null
  cp "$(find "$TREE/build/py" -name '_core*.so' | head -1)" "$TREE/python/millipede/"
}

# the failing tests' names, one a line: "ctest: <name>" and "pytest: <node id>"; the full
# outputs in $WORK/logs/<label>.{ctest,pytest}.txt
run_tests() {
  local label="$1" out
  mkdir -p "$WORK/logs"
  out="$WORK/logs/$label.ctest.txt"
  (ctest --test-dir "$TREE/build/cpp" -j "$JOBS" -E find_package_consumer >"$out" 2>&1) || true
  awk '/The following tests FAILED/ {f = 1; next}
       f && match($0, /^[ \t]*[0-9]+ - /) {s = substr($0, RLENGTH + 1); sub(/ \([^)]*\)$/, "", s); print "ctest: " s}' "$out"
  out="$WORK/logs/$label.pytest.txt"
  (cd "$TREE" && PYTHONPATH=python "$PY" -m pytest -q -p no:cacheprovider -rf --tb=no "${PYTESTS[@]}" >"$out" 2>&1) || true
  sed -n 's/^FAILED \([^ ]*\).*/pytest: \1/p; s/^ERROR \([^ ]*\).*/pytest: \1 (error)/p' "$out"
}

log "baseline: the unmutated copy must pass"
build
base="$(run_tests baseline)"
if [[ -n "$base" ]]; then
  log "FAIL: the unmutated tree already fails:"
  echo "$base"
  exit 2
fi

survivors=0
summary=()
for m in "${MUTANTS[@]}"; do
  IFS='|' read -r name file old new what <<<"$m"
  want "$name" || continue
  t0=$(date +%s)
  cp "$TREE/$file" "$WORK/original.txt"
  replace "$TREE/$file" "$old" "$new"
  log "mutant $name: $what ($file)"
  if ! build 2>"$WORK/build.err"; then
    log "  the mutant does not build:"; tail -5 "$WORK/build.err"
    cp "$WORK/original.txt" "$TREE/$file"
    survivors=$((survivors + 1)); summary+=("$name: DOES NOT BUILD"); continue
  fi
  caught="$(run_tests "$name")"
  cp "$WORK/original.txt" "$TREE/$file"  # a fresh mtime: the next build recompiles it
  touch "$TREE/$file"
  if [[ -z "$caught" ]]; then
    log "  SURVIVED: no test fails"
    survivors=$((survivors + 1)); summary+=("$name: SURVIVED")
  else
    echo "$caught" | sed 's/^/    caught by /'
    summary+=("$name: caught by $(echo "$caught" | wc -l) tests ($(($(date +%s) - t0)) s)")
  fi
done

log "summary"
printf '  %s\n' "${summary[@]}"
log "run time $(($(date +%s) - start)) s"
if [[ $survivors -gt 0 ]]; then
  log "FAIL: $survivors mutant(s) survived"
  exit 1
fi
log "every mutant is caught"
