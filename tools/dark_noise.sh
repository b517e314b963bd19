#!/usr/bin/env bash
# The noise of each operator's picture where its input is darkest (tools/bench/dark_noise.cpp):
# over the darkest 10% of the input's pixels, the mean 8-bit code and the rms high-pass of the
# codes (code minus its 3x3 mean, R, G and B), for tonemap's operators and luminance-hdr-cli's,
# with each figure's ratio to tonemap's reinhard ("x rein") and the fraction of those pixels
# whose signal is at least ten times its noise ("snr10"); and for durand's smoothing of lifted
# noise (on by default; the default against --noise-snr 0), over the pixels whose signal is at
# least ten times its noise, how many they are, the largest 8-bit code by which it changes them and
# how many change by more than 2 codes. The SNR (tools/bench/dark_noise.cpp): for a photograph the local estimate, a lower bound
# where the image is textured; for a render, the noise of its sample count from a 128-sample
# render of the same scene with another seed. A benchmark, not a test: it prints a table and
# exits 0 whenever it could measure.
#
# Usage: tools/dark_noise.sh [--renders] [--no-setup] [IMAGE...]
#   IMAGE...    HDR inputs (default: every photograph of ../shared/hdr)
#   --renders   also scenes/cornell_box.xml, veach_mis.xml and sun_floor.xml rendered at 4 and
#               16 spp with independent samples (seed 0; the 128-sample reference: seed 1)
#   --no-setup  skip tools/setup.sh --bench (luminance-hdr-cli and oiiotool must be installed)
# Environment: BUILD_DIR as in tools/bench/bench_lib.sh; DARKROOM_SHARED_DIR as for the tests.
#
# Every input is first made plain float RGB (dark_noise --write-rgb: alpha dropped, the colour
# left associated, NaN/Inf -> 0, negatives -> 0), so that both tools read the same pixels. Peers: luminance-hdr-cli at its defaults
# (--tmo durand, reinhard02, drago), and its durand with the paper's parameters as
# tools/bench_e2e.sh runs it (sigma_s 2% of the larger side, sigma_r 0.921 and base contrast 1.609
# in its natural-log units); no -G (its -G 2.2 encodes a second time and flattens the darks).
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
script=dark_noise.sh
cd "$repo"
source tools/bench/bench_lib.sh

renders=0 setup=1 images=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --renders) renders=1; shift ;;
    --no-setup) setup=0; shift ;;
    -h|--help) sed -n '2,26p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "dark_noise.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) images+=("$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"); shift ;;
  esac
done
shared=${DARKROOM_SHARED_DIR:-$repo/../shared}
if [[ ${#images[@]} -eq 0 ]]; then
  for f in "$shared"/hdr/*.exr "$shared"/hdr/*.hdr; do [[ -f $f ]] && images+=("$f"); done
fi
[[ ${#images[@]} -gt 0 || $renders -eq 1 ]] || { echo "dark_noise.sh: no input (../shared/hdr is empty or absent)" >&2; exit 1; }

if [[ $setup -eq 1 ]]; then tools/setup.sh --bench; fi
bench_require_tools luminance-hdr-cli oiiotool
targets=(tonemap dark_noise)
[[ $renders -eq 1 ]] && targets+=(render)
bench_build "${targets[@]}"
bench_workdir "inputs and outputs"
export QT_QPA_PLATFORM=offscreen  # luminance-hdr-cli is a Qt program
echo "load average (1 min) at start: $(load) on $(nproc) cores"

declare -A reference spp_of
if [[ $renders -eq 1 ]]; then
  for scene in cornell_box veach_mis sun_floor; do
    "$bin/render" "$repo/scenes/$scene.xml" --sampler independent --seed 1 --spp 128 -o "$PWD/$scene.ref.exr" >/dev/null
    for spp in 4 16; do
      "$bin/render" "$repo/scenes/$scene.xml" --sampler independent --seed 0 --spp $spp -o "$PWD/${scene}_${spp}spp.exr" >/dev/null
      images+=("$PWD/${scene}_${spp}spp.exr")
      reference[${scene}_${spp}spp]="$PWD/$scene.ref.exr" spp_of[${scene}_${spp}spp]=$spp
    done
  done
fi

ours=("reinhard|--op reinhard" "reinhard-local|--op reinhard-local" "durand|--op durand"
      "durand --noise-snr 0|--op durand --noise-snr 0"
      "durand --paper|--op durand --paper"
      "former default|--op durand --paper --base-floor 12" "drago|--op drago")
printf "%-22s %-30s %6s %6s %6s %6s | %8s %5s %6s\n" image operator level noise "x rein" "snr10" \
  "SNR>=10" "max" ">2"
for input in "${images[@]}"; do
  name=$(basename "${input%.*}")
  "$bin/dark_noise" --hdr "$input" --write-rgb "$name.rgb.exr" || continue
  size=$(oiiotool --info "$name.rgb.exr" | grep -o '[0-9]* x [0-9]*' | head -n 1)
  sigma=$(awk -v s="$size" 'BEGIN { split(s, d, " x "); m = d[1] > d[2] ? d[1] : d[2]; printf "%.4f", 0.02 * m }')
  labels=() files=()
  for entry in "${ours[@]}"; do
    label=${entry%%|*} options=${entry#*|}
    out="$name.${#files[@]}.png"
    # shellcheck disable=SC2086  # the options are words
    "$bin/tonemap" "$name.rgb.exr" $options -o "$out" 2>/dev/null && { labels+=("$label"); files+=("$out"); }
  done
  for peer in "durand (defaults)|--tmo durand" \
              "durand (paper's parameters)|--tmo durand --tmoDurSigmaS $sigma --tmoDurSigmaR 0.921 --tmoDurBase 1.609" \
              "reinhard02 (defaults)|--tmo reinhard02" "drago (defaults)|--tmo drago"; do
    label="lhdr ${peer%%|*}" options=${peer#*|}
    out="$name.${#files[@]}.png"
    # shellcheck disable=SC2086
    if luminance-hdr-cli -l "$name.rgb.exr" $options -o "$out" >/dev/null 2>&1 && [[ -s $out ]]; then
      labels+=("$label"); files+=("$out")
    else
      echo "  $name: luminance-hdr-cli $options failed"
    fi
  done
  # The smoothing's changes where SNR >= 10: durand (file 2) against --noise-snr 0 (file 3).
  snr=()
  [[ -n ${reference[$name]:-} ]] && snr=(--reference "${reference[$name]}" --spp "${spp_of[$name]}")
  "$bin/dark_noise" --hdr "$name.rgb.exr" "${snr[@]}" "${files[@]}" > "$name.txt"
  change=$("$bin/dark_noise" --hdr "$name.rgb.exr" --against "$name.3.png" "${snr[@]}" "$name.2.png" | cut -f6-8)
  base=$(awk -F'\t' 'NR == 1 { print $4 }' "$name.txt")
  i=0
  while IFS=$'\t' read -r _ _ level noise clean; do
    extra=("" "" "")
    [[ ${labels[$i]} == "durand" ]] && read -r -a extra <<< "$change"
    printf "%-22s %-30s %6s %6s %6s %6s | %8s %5s %6s\n" "$name" "${labels[$i]}" "$level" "$noise" \
      "$(ratio "$noise" "$base")" "$clean" "${extra[0]}" "${extra[1]}" "${extra[2]}"
    i=$((i + 1))
  done < "$name.txt"
  rm -f "$name".*.png
done
echo "load average (1 min) at end: $(load)"
