#!/usr/bin/env bash
# Install the tools that scripts/pictures.sh needs to render the example pictures headless:
# ParaView's Python (pvbatch, python3-paraview) and a virtual X server (xvfb, xvfb-run).
# PIL (python3-pil) is used for the side-by-side montage. This is a large install (about 180
# Debian packages), kept out of scripts/packages.txt and the test suite on purpose.
# Idempotent: does nothing (and touches no network) when everything is present.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# shellcheck source=apt_packages.sh
source "$here/apt_packages.sh"
install_missing setup_pictures python3-paraview xvfb python3-pil
