#!/usr/bin/env bash
# Installs every Debian 12 (bookworm) package relume needs to build, test and run.
# Runs apt-get as root, or through sudo otherwise. Does nothing (quickly) when all are present.
set -euo pipefail

PACKAGES=(
  cmake ninja-build g++ pkg-config
  colmap
  libceres-dev libembree-dev libopenimageio-dev openimageio-tools libopenmesh-dev
  libglm-dev libopencv-dev libtbb-dev libcli11-dev nlohmann-json3-dev
  libspdlog-dev libfmt-dev libgtest-dev libeigen3-dev libopenexr-dev libtomlplusplus-dev
  libsqlite3-dev  # relume matches SIFT descriptors read from COLMAP's database
  # relume report's test opens the report in headless Chromium
  chromium
  # export_test imports the .glb with Blender, whose glTF importer needs numpy (not a Depends)
  blender python3-numpy
  # relight --video encodes MP4 through the ffmpeg program (and relight_test probes it)
  ffmpeg
  # the Snakemake workflow for collections of shoots (workflow/) and its test
  snakemake
  clang libclang-rt-14-dev  # libFuzzer for scripts/fuzz.sh
)

missing=()
for pkg in "${PACKAGES[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$pkg")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#PACKAGES[@]} packages are installed"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
if [[ $(id -u) -eq 0 ]]; then
  SUDO=()
elif command -v sudo >/dev/null 2>&1; then
  SUDO=(sudo)
else
  echo "install-deps: not root and sudo is not available; install as root: ${missing[*]}" >&2
  exit 1
fi
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive \
  apt-get install -y --no-install-recommends "${missing[@]}"
