#!/usr/bin/env bash
# One command for the benchmarks: installs what is needed, builds (Release) and runs them.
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
