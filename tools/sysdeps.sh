#!/usr/bin/env bash
# Make sure the Debian packages inkedu needs are installed.
#   tools/sysdeps.sh gl        Mesa EGL + OSMesa (offscreen OpenGL, no GPU or display needed)
#   tools/sysdeps.sh browser   Debian's Chromium (for the JupyterLab browser test)
# Missing packages are installed with apt-get when running as root; otherwise the
# exact command is printed and the script exits with status 1.
set -euo pipefail

pkgs=()
for group in "$@"; do
  case "$group" in
    gl) pkgs+=(libegl1 libegl-mesa0 libgl1-mesa-dri libosmesa6) ;;
    browser) pkgs+=(chromium) ;;
    *) echo "sysdeps.sh: unknown group '$group' (use gl, browser)" >&2; exit 2 ;;
  esac
done
[ ${#pkgs[@]} -gt 0 ] || exit 0

if ! command -v dpkg-query >/dev/null 2>&1; then
  echo "sysdeps.sh: not a Debian/Ubuntu system; make sure these (or your distribution's equivalents) are installed: ${pkgs[*]}" >&2
  exit 0
fi

missing=()
for p in "${pkgs[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

if [ "$(id -u)" -eq 0 ]; then
  echo "sysdeps.sh: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  echo "inkedu needs these Debian packages: ${missing[*]}" >&2
  echo "Install them with:" >&2
  echo "    sudo apt-get update && sudo apt-get install -y ${missing[*]}" >&2
  exit 1
fi
