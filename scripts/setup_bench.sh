#!/usr/bin/env bash
# Packages of the scaling study (bench/scaling_study.py, `make scaling`) on top of
# scripts/setup.sh: CalculiX (`ccx`, the reference code it is compared with), GNU time
# (/usr/bin/time -v for peak memory) and matplotlib for the plot. Idempotent.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
bash "$here/setup.sh"
# shellcheck source=apt_packages.sh
source "$here/apt_packages.sh"
install_missing setup_bench calculix-ccx time python3-matplotlib
