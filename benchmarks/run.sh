#!/usr/bin/env bash
# One command for the benchmarks: installs what is needed, builds (Release) and runs them:
# the C++ benchmarks (integrators, walking, perception), then the suite (benchmarks/suite.py:
# implicit vs implicit_scalar vs explicit vs Bullet, MuJoCo as an outside peer), which writes
# CSV, suite.md and PNG plots into results/benchmarks/ and its section of docs/benchmarks.md
# (the full run only: --quick, as CI runs it, leaves the docs alone).
#   bash benchmarks/run.sh [--quick]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../scripts/setup.sh"
cmake -S "$ROOT" -B "$ROOT/build/bench" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DMILLIPEDE_TESTS=OFF -DMILLIPEDE_BENCHMARKS=ON -DMILLIPEDE_EXAMPLES=OFF >/dev/null
cmake --build "$ROOT/build/bench" --target bench_integrators bench_walk bench_perception
"$ROOT/build/bench/benchmarks/bench_integrators" "$@"
echo
"$ROOT/build/bench/benchmarks/bench_walk" "$@"
echo
"$ROOT/build/bench/benchmarks/bench_perception" "$@"
echo
docs=()
if [ "${1:-}" != "--quick" ]; then docs=(--docs "$ROOT/docs/benchmarks.md"); fi
"$ROOT/.venv/bin/python" "$ROOT/benchmarks/suite.py" "$@" --out "$ROOT/results/benchmarks" "${docs[@]}"
