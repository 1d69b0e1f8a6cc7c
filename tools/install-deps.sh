#!/usr/bin/env bash
# Installs what Talus needs to build, test and plot, from Debian 12's own packages only.
# Idempotent: packages already present are left alone, so CI can run it every time.
set -euo pipefail
packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libfftw3-dev libvtk9-dev
  libgtest-dev libgmock-dev
  python3-numpy python3-matplotlib
  xvfb xauth
)
missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
echo "install-deps: installing ${missing[*]}"
"${sudo_cmd[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
