# Shared by scripts/setup*.sh (source it, do not run it): install missing Debian packages.
#   need_root TAG WHAT        make sure we can act as root (sets sudo_cmd; exits if we cannot)
#   install_missing TAG PKG...  install the packages that are not installed; `missing` holds
#                               them afterwards. Touches no network when nothing is missing.
sudo_cmd=()
need_root() {
  if [ "$(id -u)" -ne 0 ] && [ ${#sudo_cmd[@]} -eq 0 ]; then
    command -v sudo >/dev/null || { echo "$1: need root (or sudo) to $2" >&2; exit 1; }
    sudo_cmd=(sudo)
  fi
}

install_missing() {
  local tag="$1" p
  shift
  missing=()
  for p in "$@"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "$tag: all $# packages present"
    return 0
  fi
  echo "$tag: installing ${#missing[@]} missing packages: ${missing[*]}"
  need_root "$tag" "install ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
}
