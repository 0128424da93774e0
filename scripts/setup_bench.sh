#!/usr/bin/env bash
# Packages of the scaling study (bench/scaling_study.py, `make scaling`) on top of
# scripts/setup.sh: CalculiX (`ccx`, the reference code it is compared with), GNU time
# (/usr/bin/time -v for peak memory) and matplotlib for the plot. Idempotent.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
bash "$here/setup.sh"
wanted=(calculix-ccx time python3-matplotlib)
missing=()
for p in "${wanted[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup_bench: ${wanted[*]} present"
  exit 0
fi
echo "setup_bench: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup_bench: need root (or sudo) to install packages" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
