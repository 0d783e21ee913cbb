#!/usr/bin/env bash
# Make sure the Debian packages inkedu needs are installed.
#   tools/sysdeps.sh gl        Mesa EGL + OSMesa (offscreen OpenGL, no GPU or display needed)
#   tools/sysdeps.sh browser   Debian's Chromium (for the JupyterLab browser test)
#   tools/sysdeps.sh xvfb      Xvfb + Mesa GLX (the pyglet backend's tests, under xvfb-run)
# Missing packages are installed with apt-get when running as root; otherwise the
# exact command is printed and the script exits with status 1.
# Without apt-get/dpkg (macOS, Fedora, ...), or with INKEDU_NO_APT=1, the Debian
# step is skipped with one line and the script exits 0: `python -m inkedu doctor`
# then says what, if anything, is missing for rendering.
set -euo pipefail

pkgs=()
for group in "$@"; do
  case "$group" in
    gl) pkgs+=(libegl1 libegl-mesa0 libgl1-mesa-dri libosmesa6) ;;
    browser) pkgs+=(chromium) ;;
    xvfb) pkgs+=(xvfb xauth libgl1 libglx-mesa0 libgl1-mesa-dri) ;;
    *) echo "sysdeps.sh: unknown group '$group' (use gl, browser, xvfb)" >&2; exit 2 ;;
  esac
done
[ ${#pkgs[@]} -gt 0 ] || exit 0

if [ "${INKEDU_NO_APT:-0}" != "0" ]; then
  echo "sysdeps.sh: INKEDU_NO_APT is set: skipping the Debian packages ($*); run 'python -m inkedu doctor' if rendering fails" >&2
  exit 0
fi
if ! command -v dpkg-query >/dev/null 2>&1 || ! command -v apt-get >/dev/null 2>&1; then
  echo "sysdeps.sh: no apt-get/dpkg here: skipping the Debian packages ($*); run 'python -m inkedu doctor' if rendering fails" >&2
  exit 0
fi

missing=()
for p in "${pkgs[@]}"; do
  case " ${missing[*]-} " in *" $p "*) continue ;; esac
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
