#!/usr/bin/env bash
# Renders scenes/cornell_box.xml with `render` and with Blender Cycles 3.4 (tools/cycles/cornell_box.py)
# at matching settings and compares them: mean per channel of each, their ratio (Cycles / ours), the
# same per region of the picture, and exrcompare's per-pixel z-test with Cycles as IMAGE and our
# render (which carries its per-sample variance) as REF.
#
# Usage: tools/cycles/compare_cornell.sh [--res 128] [--spp 1024] [--depth 8] [--out DIR] [--reuse]
#   --depth is Mitsuba's max_depth (2 = direct light only); Cycles gets max_bounces = depth - 2.
#   --reuse: keep renders already in DIR (same settings) and only compare them.
#   --light-casts-no-shadow: diagnostic, passed to cornell_box.py (the light hidden from Cycles'
#   shadow rays; neutral for this scene, it measures what Cycles' shadow rays cost).
# Needs blender and oiiotool (tools/setup.sh --bench) and build/bin/{render,exrcompare}.
set -euo pipefail

repo=$(cd "$(dirname "$0")/../.." && pwd)
res=128 spp=1024 depth=8 out= reuse=0 cycles_extra=() tag=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --res) res=$2; shift 2 ;;
    --spp) spp=$2; shift 2 ;;
    --depth) depth=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --reuse) reuse=1; shift ;;
    --light-casts-no-shadow) cycles_extra=(--light-casts-no-shadow); tag=_noshadow; shift ;;
    *) echo "compare_cornell.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
if [[ "$depth" -lt 2 ]]; then
  echo "compare_cornell.sh: --depth must be at least 2 (Cycles has no emission-only mode)" >&2
  exit 2
fi
bounces=$((depth - 2))
out=${out:-$(mktemp -d)}
mkdir -p "$out"
ours="$out/ours_${res}_${spp}_d${depth}.exr"
cycles="$out/cycles_${res}_${spp}_b${bounces}${tag}.exr"
# shellcheck source=tools/cycles/compare_lib.sh
source "$repo/tools/cycles/compare_lib.sh"
cmp_need_tools blender oiiotool

echo "== ${res}x${res}, ${spp} spp, Mitsuba max_depth ${depth} = Cycles max_bounces ${bounces}; files in $out"
if [[ $reuse -eq 1 && -f "$ours" && -f "$cycles" ]]; then
  echo "reusing $ours and $cycles"
else
  cmp_timed "$out/ours.log" "$repo/build/bin/render" "$repo/scenes/cornell_box.xml" \
    -D "res=$res" -D "depth=$depth" --spp "$spp" -q -o "$ours"
  t_ours=$CMP_SECONDS
  cmp_timed "$out/cycles.log" blender -b --factory-startup --python "$repo/tools/cycles/cornell_box.py" -- \
    --out "$cycles" --spp "$spp" --res "$res" --max-bounces "$bounces" "${cycles_extra[@]}"
  echo "wall time: ours $t_ours s, Cycles $CMP_SECONDS s (machine shared: indicative only; load $(cut -d' ' -f1-3 /proc/loadavg))"
fi

# Regions, as fractions of the picture (x0 y0 x1 y1). The light's interior shows its emitted
# radiance alone in both renders: it checks the light's RGB and the emission strength convention.
# The top of the green wall, near the ceiling, sees the light almost edge-on (grazing emission).
regions=(
  "whole-image     0.00 0.00 1.00 1.00"
  "light-interior  0.44 0.135 0.56 0.15"
  "back-wall       0.55 0.25 0.75 0.55"
  "floor-front     0.20 0.88 0.45 0.95"
  "red-wall        0.03 0.30 0.18 0.70"
  "green-wall      0.82 0.30 0.97 0.70"
  "green-wall-top  0.88 0.14 0.97 0.22"
  "ceiling         0.30 0.03 0.70 0.10"
  "tall-front      0.33 0.45 0.50 0.80"
  "short-front     0.50 0.70 0.72 0.90"
)
cmp_region_table "$ours" "$cycles" "$spp" "$res" "$res" "${regions[@]}"
if [[ "$depth" -eq 2 ]]; then
  echo "-- direct light against the exact value (Lambert's polygon formula, cornell_direct_exact.py):"
  cmp_exact_header
  for r in "back back-wall 0.55 0.25 0.75 0.55" "green green-wall 0.82 0.30 0.97 0.70" \
    "green green-wall-top 0.88 0.14 0.97 0.22"; do
    read -r wall name x0 y0 x1 y1 <<<"$r"
    x=$(python3 "$repo/tools/cycles/cornell_direct_exact.py" --res "$res" --wall "$wall" \
      --rect "$x0" "$y0" "$x1" "$y1")
    cmp_exact_row "$name" "$x" "$ours" "$cycles" "$(cmp_rect "$res" "$res" "$x0" "$y0" "$x1" "$y1")"
  done
fi
cmp_exrcompare "$repo" "$spp" "$cycles" "$ours"
