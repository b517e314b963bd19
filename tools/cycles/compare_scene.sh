#!/usr/bin/env bash
# Renders one of the scenes compared with Blender Cycles 3.4 — scenes/SCENE.xml with `render`,
# tools/cycles/SCENE.py with Cycles — at matching settings and compares them (compare_lib.sh):
# mean per channel of each, their ratio (Cycles / ours), the same per region of the picture,
# exact values where they exist, and exrcompare's per-pixel z-test with Cycles as IMAGE and our
# render (which carries its per-sample variance) as REF. (The Cornell box: compare_cornell.sh.)
#
# Usage: tools/cycles/compare_scene.sh SCENE [--res WxH] [--spp 1024] [--depth D] [--out DIR] [--reuse]
#   SCENE: env_spheres (three spheres under an environment map; --camera-only: the map seen
#          directly, our max_depth 1 against Cycles with the spheres held out) or sun_floor
#          (a sun over a diffuse floor; at --depth 2 beside the exact rho/pi E cos(theta)).
#   --env FILE (env_spheres): another lat-long map for both; --furnace: a constant map of 1 (a
#          furnace: the spheres' BSDFs alone, no map structure to sample); --alpha A: the GGX
#          alpha of both rough spheres (default 0.2).
#   --depth is Mitsuba's max_depth; Cycles gets max_bounces = depth - 2.
#   --reuse: keep renders already in DIR (same settings) and only compare them.
# Needs blender and oiiotool (tools/setup.sh --bench) and build/bin/{render,exrcompare}.
set -euo pipefail

repo=$(cd "$(dirname "$0")/../.." && pwd)
# shellcheck source=tools/cycles/compare_lib.sh
source "$repo/tools/cycles/compare_lib.sh"
scene=${1:-}
[[ $# -gt 0 ]] && shift
case "$scene" in
  env_spheres) depth=12 ;;
  sun_floor) depth=2 ;;
  *) echo "compare_scene.sh: SCENE must be env_spheres or sun_floor (got '$scene')" >&2; exit 2 ;;
esac
res=160x96 spp=1024 out= reuse=0 camera_only=0 env= alpha=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --res) res=$2; shift 2 ;;
    --spp) spp=$2; shift 2 ;;
    --depth) depth=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --reuse) reuse=1; shift ;;
    --camera-only)
      [[ $scene == env_spheres ]] || { echo "compare_scene.sh: --camera-only is for env_spheres" >&2; exit 2; }
      camera_only=1; depth=1; shift ;;
    --env)
      [[ $scene == env_spheres ]] || { echo "compare_scene.sh: --env is for env_spheres" >&2; exit 2; }
      env=$(cd "$(dirname "$2")" && pwd)/$(basename "$2"); shift 2 ;;
    --alpha)
      [[ $scene == env_spheres ]] || { echo "compare_scene.sh: --alpha is for env_spheres" >&2; exit 2; }
      alpha=$2; shift 2 ;;
    --furnace)
      [[ $scene == env_spheres ]] || { echo "compare_scene.sh: --furnace is for env_spheres" >&2; exit 2; }
      env=furnace; shift ;;
    *) echo "compare_scene.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
width=${res%%x*} height=${res#*x}
if [[ $camera_only -eq 0 && "$depth" -lt 2 ]]; then
  echo "compare_scene.sh: --depth must be at least 2 (Cycles has no emission-only mode)" >&2
  exit 2
fi
cmp_need_tools blender oiiotool
bounces=$((depth < 2 ? 0 : depth - 2))
out=${out:-$(mktemp -d)}
mkdir -p "$out"
if [[ $env == furnace ]]; then
  env=$out/furnace.exr
  oiiotool --pattern constant:color=1,1,1 16x8 3 -d float -o "$env"
fi
cycles_extra=() ours_extra=() tag=
[[ $camera_only -eq 1 ]] && { cycles_extra=(--camera-only); tag=_camera_only; }
if [[ -n $env ]]; then
  cycles_extra+=(--env "$env"); ours_extra=(-D "envmap=$env"); tag+=_$(basename "$env" .exr)
fi
if [[ -n $alpha ]]; then
  cycles_extra+=(--alpha "$alpha"); ours_extra+=(-D "alpha=$alpha"); tag+=_a$alpha
fi
ours="$out/${scene}_ours_${res}_${spp}_d${depth}${tag}.exr"
cycles="$out/${scene}_cycles_${res}_${spp}_b${bounces}${tag}.exr"

if [[ $camera_only -eq 1 ]]; then
  echo "== $scene ${res}, ${spp} spp, the map seen directly: our max_depth 1, Cycles' spheres held out; files in $out"
else
  echo "== $scene ${res}, ${spp} spp, Mitsuba max_depth ${depth} = Cycles max_bounces ${bounces}; files in $out"
fi
if [[ $reuse -eq 1 && -f "$ours" && -f "$cycles" ]]; then
  echo "reusing $ours and $cycles"
else
  cmp_timed "$out/${scene}_ours.log" "$repo/build/bin/render" "$repo/scenes/$scene.xml" \
    -D "resx=$width" -D "resy=$height" -D "depth=$depth" "${ours_extra[@]}" --spp "$spp" -q -o "$ours"
  t_ours=$CMP_SECONDS
  cmp_timed "$out/${scene}_cycles.log" blender -b --factory-startup --python "$repo/tools/cycles/$scene.py" -- \
    --out "$cycles" --spp "$spp" --res "$res" --max-bounces "$bounces" "${cycles_extra[@]}"
  echo "wall time: ours $t_ours s, Cycles $CMP_SECONDS s (machine shared: indicative only; load $(cut -d' ' -f1-3 /proc/loadavg))"
fi

# Regions, as fractions of the picture (x0 y0 x1 y1), for the scenes' cameras at any resolution
# of their aspect ratio 5:3.
case "$scene" in
  env_spheres) regions=(
    # Squares inside each sphere's disc (centres at x = 0.199, 0.5, 0.801 of the width, y = 0.5;
    # radii 0.13-0.14 of the width), and sky seen directly.
    "whole-image     0.00 0.00 1.00 1.00"
    "glass           0.119 0.365 0.280 0.635"
    "rough-glass     0.419 0.365 0.581 0.635"
    "rough-mirror    0.720 0.365 0.882 0.635"
    "sky             0.00 0.00 0.25 0.20"
    "ground          0.00 0.80 1.00 1.00") ;;
  sun_floor) regions=(
    "whole-image     0.00 0.00 1.00 1.00"
    "floor-left      0.00 0.50 0.30 1.00"
    "floor-far       0.00 0.00 1.00 0.20"
    "floor-near-right 0.75 0.75 1.00 1.00"
    "floor-by-cube   0.36 0.52 0.42 0.62"
    "shadow          0.62 0.552 0.644 0.604"
    "cube-top        0.49 0.34 0.57 0.38"
    "cube-lit-side   0.45 0.42 0.475 0.55"
    "cube-dark-side  0.51 0.47 0.60 0.58") ;;
esac
cmp_region_table "$ours" "$cycles" "$spp" "$width" "$height" "${regions[@]}"
if [[ $scene == sun_floor && "$depth" -eq 2 ]]; then
  # rho = 0.5, E = (4, 3, 2), direction (-1, -2, -1)/sqrt(6): cos(theta) = 2/sqrt(6).
  exact=$(awk 'BEGIN { c = 2 / sqrt(6); k = 0.5 / 3.14159265358979 * c
    printf "%.6g %.6g %.6g\n", k * 4, k * 3, k * 2 }')
  echo "-- direct light against the exact value rho/pi E cos(theta):"
  cmp_exact_header
  for r in "floor-left 0.00 0.50 0.30 1.00" "floor-far 0.00 0.00 1.00 0.20" \
    "floor-near-right 0.75 0.75 1.00 1.00"; do
    read -r name x0 y0 x1 y1 <<<"$r"
    cmp_exact_row "$name" "$exact" "$ours" "$cycles" "$(cmp_rect "$width" "$height" "$x0" "$y0" "$x1" "$y1")"
  done
fi
cmp_exrcompare "$repo" "$spp" "$cycles" "$ours"
if [[ $scene == env_spheres ]]; then
  echo "-- exrcompare per sphere (its bounding square, background corners included):"
  for r in "glass 0.061 0.271 0.338 0.729" "rough-glass 0.363 0.271 0.638 0.729" \
    "rough-mirror 0.663 0.271 0.940 0.729"; do
    read -r name x0 y0 x1 y1 <<<"$r"
    cmp_exrcompare_region "$repo" "$spp" "$cycles" "$ours" "$out" "$name" \
      "$(cmp_rect "$width" "$height" "$x0" "$y0" "$x1" "$y1")"
  done
fi
