# Sourced by scripts/main.sh and scripts/test.sh: installs what the project needs, once.
#   - Debian packages (as root, or through sudo): the C++ dependencies, and the Python
#     headers and venv module where the system Python lacks them
#   - a project virtual environment .venv with the Python build and test tools
#   - the package itself, built by scikit-build-core into a persistent build folder
# A second run finds everything in place and only rebuilds what changed.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
PYTHON="${PYTHON:-python3}"
VENV="$ROOT/.venv"

log() { printf '\033[1m[setup]\033[0m %s\n' "$*"; }

# --- Debian packages ---------------------------------------------------------------
# (libegl1, libegl-mesa0, libgl1-mesa-dri: the EGL and Mesa software rasteriser that VTK's
# wheels load at run time for millipede.render's offscreen frames, with no X server or GPU)
apt_packages="libeigen3-dev libfcl-dev libbullet-dev catch2 pkg-config chromium ffmpeg libegl1 libegl-mesa0 libgl1-mesa-dri"
if ! "$PYTHON" -c 'import ensurepip, venv' >/dev/null 2>&1; then
  apt_packages="$apt_packages python3-venv"
fi
if ! "$PYTHON" -c 'import sysconfig, os, sys; sys.exit(not os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h")))'; then
  apt_packages="$apt_packages python3-dev"
fi
missing=""
for p in $apt_packages; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null; then SUDO="sudo"; else
      echo "setup: need root (or sudo) to install Debian packages:$missing" >&2; exit 1
    fi
  fi
  log "installing Debian packages:$missing"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing >/dev/null
fi

# --- the project virtual environment ------------------------------------------------
if [ ! -x "$VENV/bin/python" ]; then
  log "creating the virtual environment $VENV"
  "$PYTHON" -m venv "$VENV"
fi
stamp="$VENV/.requirements-installed"
if [ ! -f "$stamp" ] || ! cmp -s "$ROOT/requirements-dev.txt" "$stamp"; then
  log "installing Python packages (requirements-dev.txt)"
  "$VENV/bin/python" -m pip install -q --upgrade pip
  "$VENV/bin/python" -m pip install -q -r "$ROOT/requirements-dev.txt"
  cp "$ROOT/requirements-dev.txt" "$stamp"
fi
export PATH="$VENV/bin:$PATH"

# --- the package (incremental: the build folder build/python persists) -------------
log "building and installing millipede into .venv"
"$VENV/bin/python" -m pip install -q --no-build-isolation --no-deps "$ROOT"
