#!/usr/bin/env bash
# Install the Debian packages listed in scripts/packages.txt that are missing, then select
# OpenBLAS (libopenblas0-pthread) as the system's libblas.so.3 / liblapack.so.3: Debian's
# default is the unoptimised reference BLAS, on which CHOLMOD's supernodal factorisation is
# several times slower (docs/performance.md, "Linear algebra: BLAS").
# Idempotent: does nothing (and touches no network) when everything is present and selected.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
blas_package=libopenblas0-pthread  # also listed in packages.txt

# shellcheck source=apt_packages.sh
source "$here/apt_packages.sh"

mapfile -t wanted < <(grep -v '^\s*#' "$here/packages.txt" | sed 's/\s.*//' | grep -v '^$')
install_missing setup "${wanted[@]}"

# Select the OpenBLAS alternatives explicitly, all three: Debian picks each by priority on its
# own ("auto" mode), so another BLAS installed later could take over some of them (a mix of
# libblas.so.3 from one build and libopenblas.so.0 from another). The alternative names carry
# the multiarch triplet: libblas.so.3-x86_64-linux-gnu, liblapack.so.3-x86_64-linux-gnu, ...
blas_files="$(dpkg-query -L "$blas_package")"
for lib in libblas.so.3 liblapack.so.3 libopenblas.so.0; do
  target="$(grep -m 1 "/$lib\$" <<<"$blas_files")" ||
    { echo "setup: $blas_package ships no $lib" >&2; exit 1; }
  triplet="$(basename "$(dirname "$(dirname "$target")")")"
  alternative="$lib-$triplet"
  current="$( (update-alternatives --query "$alternative" 2>/dev/null || true) |
    sed -n 's/^Value: //p')"
  if [ "$current" != "$target" ]; then
    echo "setup: selecting $target for $alternative (was: ${current:-none})"
    need_root setup "select the BLAS with update-alternatives"
    "${sudo_cmd[@]}" update-alternatives --set "$alternative" "$target"
  fi
done
if [ ${#missing[@]} -gt 0 ]; then echo "setup: done"; fi
