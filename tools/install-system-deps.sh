#!/usr/bin/env bash
# Installs the Debian packages cplace builds against, and only those that are missing.
# Idempotent: when everything is present it exits in well under a second without network.
set -euo pipefail

packages=(
  g++ make pkg-config git ccache clang-format doxygen
  libeigen3-dev libpcl-dev liboctomap-dev libfcl-dev libompl-dev libbullet-dev
  liburdfdom-dev libassimp-dev libgtest-dev
)

# A Debian python3 needs venv and headers; a python built elsewhere (pyenv) brings its own.
python=${PYTHON:-python3}
if ! "$python" -c 'import ensurepip, venv' >/dev/null 2>&1; then
  packages+=(python3-venv)
fi
if ! "$python" -c 'import os, sysconfig; raise SystemExit(not os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h")))' >/dev/null 2>&1; then
  packages+=(python3-dev)
fi

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)
  [ "$status" = "installed" ] || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-system-deps: installing ${missing[*]}"
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
