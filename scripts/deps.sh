#!/usr/bin/env bash
# Installs the Debian 12 packages Lumina needs, and only those that are missing.
# With --bench, also the peers tools/bench compares against: POV-Ray 3.7, Embree's
# viewer (embree-tools) and exrheader (openexr). With --fuzz, clang 14 and its sanitizer
# and libFuzzer runtimes (tools/fuzz).
set -euo pipefail
packages=(
  cmake g++ pkg-config dpkg-dev  # dpkg-dev: dpkg-shlibdeps, for cpack's Depends
  libembree-dev libtbb-dev
  libopenimageio-dev openimageio-tools libopenexr-dev libdeflate-dev libpng-dev libopencolorio-dev
  libtinyobjloader-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev
  libopenmpi-dev openmpi-bin
)
for option in "$@"; do
  case "$option" in
    --bench) packages+=(povray embree-tools openexr) ;;
    --fuzz) packages+=(clang-14 libclang-rt-14-dev) ;;
    *) echo "scripts/deps.sh: unknown option $option (--bench, --fuzz)" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "lumina: installing missing packages: ${missing[*]}" >&2
sudo_cmd=()
[ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
