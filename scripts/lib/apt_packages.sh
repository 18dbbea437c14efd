# Sourced by the setup scripts: apt_install_missing LABEL PACKAGE... installs, with apt-get, the
# Debian packages of the list that are not installed yet (one `apt-get update` first), and does
# nothing when all are present. Root needs no sudo; anyone else gets it.
apt_install_missing() {
  local label="$1"; shift
  local missing=() pkg
  for pkg in "$@"; do
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$pkg")
    fi
  done
  if ((${#missing[@]} == 0)); then
    echo "$label: all $# Debian packages present"
    return 0
  fi
  echo "$label: installing missing Debian packages: ${missing[*]}"
  local sudo=()
  if [[ "$(id -u)" -ne 0 ]]; then sudo=(sudo); fi
  "${sudo[@]}" apt-get update
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y "${missing[@]}"
}
