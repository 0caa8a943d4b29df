#!/usr/bin/env bash
# The main job: installs what is needed, builds, runs the default scene and writes its
# results and a picture into results/.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
millipede run --out "$ROOT/results" "$@"
