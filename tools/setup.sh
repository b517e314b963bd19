#!/usr/bin/env bash
# Installs the Debian 12 packages Darkroom builds and tests with; installs nothing when all are there.
# Usage: tools/setup.sh            (build + test dependencies)
#        tools/setup.sh --bench    (also the peers the benchmark scripts measure against)
#        tools/setup.sh --fuzz     (also clang and its libFuzzer/sanitizer runtimes: tools/fuzz.sh)
set -euo pipefail

packages=(
  g++ cmake ninja-build pkg-config
  libopenimageio-dev libopenexr-dev libimath-dev libtbb-dev
  libcli11-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev
  libembree-dev libpugixml-dev libtinyobjloader-dev zlib1g-dev libpng-dev libxxhash-dev
  libjpeg62-turbo-dev
  libfreetype-dev libfontconfig-dev fonts-dejavu-core  # the contact sheet's labels (tonemap --sheet)
  libeigen3-dev  # denoise: the double-precision reference regression
  slurm-wlm munge parallel  # darkroom-submit's backends; the cluster tests run a one-node Slurm
  openimageio-tools  # iinfo: tools/mitsuba_suite.sh reads the references' sizes
)
if [[ "${1:-}" == "--bench" ]]; then
  packages+=(pfstools pfstmo luminance-hdr gnuplot-nox time hyperfine
    blender  # Cycles 3.4: tools/cycles/ (independent reference renders)
    octave octave-image octave-statistics)  # tools/verify_tmqi.sh runs the TMQI reference
fi
if [[ "${1:-}" == "--fuzz" ]]; then
  packages+=(clang libclang-rt-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "installed" ]] || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
