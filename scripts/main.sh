#!/usr/bin/env bash
# The main job: installs what is needed, builds, runs the default scenario (walk: a
# millipede walking from a random leg start) and writes its results and a picture into results/;
# then the foraging scenario (obstacles and food, brain on) into results/forage/.
# Arguments go to the first run (e.g. --seed 3).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
millipede run --out "$ROOT/results" "$@"
millipede run forage --out "$ROOT/results/forage"
