#!/usr/bin/env bash
# What a user gets from pip: builds the wheel (incrementally, in the persistent build folder),
# installs it with every extra into a fresh virtual environment, runs the command line from
# there, then builds examples/cpp against the pip-installed C++ package
# (-Dmillipede_DIR=$(python -c 'import millipede; print(millipede.cmake_dir())')) and runs it.
# Called by scripts/test.sh after setup.sh (which provides .venv and the Debian packages).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PY="${PY:-$ROOT/.venv/bin/python}"
WORK="$ROOT/build/pip-test"
log() { printf '\033[1m[pip-test]\033[0m %s\n' "$*"; }
start=$(date +%s)

rm -rf "$WORK/wheel" "$WORK/venv" "$WORK/app" "$WORK/run"
mkdir -p "$WORK"
log "building the wheel (reuses build/python)"
"$PY" -m pip wheel -q --no-build-isolation --no-deps -w "$WORK/wheel" "$ROOT"
wheel=$(ls "$WORK"/wheel/millipede-*.whl)
log "the wheel: $(basename "$wheel") ($(du -k "$wheel" | cut -f1) kB)"
"$PY" - "$wheel" <<'PYEOF'
import sys, zipfile
names = zipfile.ZipFile(sys.argv[1]).namelist()
need = ["millipede/include/millipede/millipede.hpp", "millipede/include/millipede/version.hpp",
        "millipede/lib/cmake/millipede/millipedeConfig.cmake", "millipede/lib/libmillipede.a",
        "millipede/scenarios/walk.toml"]
missing = [n for n in need if not any(x.endswith(n) for x in names)]
stray = [x for x in names if x.endswith(".in")]
if missing or stray:
    sys.exit(f"wheel: missing {missing}, stray templates {stray}")
PYEOF

log "a fresh virtual environment: pip install millipede[all]"
"$PY" -m venv "$WORK/venv"
VPY="$WORK/venv/bin/python"
"$VPY" -m pip install -q --upgrade pip
"$VPY" -m pip install -q "${wheel}[all]"
t_install=$(( $(date +%s) - start ))

log "the command line from the fresh install"
(cd "$WORK" && "$WORK/venv/bin/millipede" info && "$WORK/venv/bin/millipede" run walk --seconds 2 --out "$WORK/run" --quiet)
test -s "$WORK/run/summary.json" && test -s "$WORK/run/gait.png" && test -s "$WORK/run/recording.npz"

log "examples/cpp against the pip-installed package"
cmake_dir=$("$VPY" -c 'import millipede; print(millipede.cmake_dir())')
cmake -S "$ROOT/examples/cpp" -B "$WORK/app" -G Ninja -DCMAKE_BUILD_TYPE=Release -Dmillipede_DIR="$cmake_dir" >/dev/null
cmake --build "$WORK/app" -j "$(nproc)" >/dev/null
"$WORK/app/drop_on_ground"
"$WORK/app/walk"
"$WORK/app/readme_snippet"   # the README's C++ block (examples/cpp extracts it)
log "done in $(( $(date +%s) - start )) s (wheel + fresh venv with [all]: ${t_install} s)"
