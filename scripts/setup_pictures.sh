#!/usr/bin/env bash
# Install the tools that scripts/pictures.sh needs to render the example pictures headless:
# ParaView's Python (pvbatch, python3-paraview) and a virtual X server (xvfb, xvfb-run).
# PIL (python3-pil) is used for the side-by-side montage. This is a large install (about 180
# Debian packages), kept out of scripts/packages.txt and the test suite on purpose.
# Idempotent: does nothing (and touches no network) when everything is present.
set -euo pipefail
wanted=(python3-paraview xvfb python3-pil)

missing=()
for p in "${wanted[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup_pictures: all ${#wanted[@]} packages present"
  exit 0
fi
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null ||
    { echo "setup_pictures: need root (or sudo) to install ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
echo "setup_pictures: installing ${#missing[@]} missing packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup_pictures: done"
