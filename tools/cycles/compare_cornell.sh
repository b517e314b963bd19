#!/usr/bin/env bash
# Renders scenes/cornell_box.xml with `render` and with Blender Cycles 3.4 (tools/cycles/cornell_box.py)
# at matching settings and compares them: mean per channel of each, their ratio (Cycles / ours), the
# same per region of the picture, and exrcompare's per-pixel z-test with Cycles as IMAGE and our
# render (which carries its per-sample variance) as REF.
#
# Usage: tools/cycles/compare_cornell.sh [--res 128] [--spp 1024] [--depth 8] [--out DIR]
#   --depth is Mitsuba's max_depth (2 = direct light only); Cycles gets max_bounces = depth - 2.
# Needs blender and oiiotool (tools/setup.sh --bench) and build/bin/{render,exrcompare}.
set -euo pipefail

repo=$(cd "$(dirname "$0")/../.." && pwd)
res=128 spp=1024 depth=8 out=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --res) res=$2; shift 2 ;;
    --spp) spp=$2; shift 2 ;;
    --depth) depth=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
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
cycles="$out/cycles_${res}_${spp}_b${bounces}.exr"
for tool in blender oiiotool; do
  command -v "$tool" >/dev/null || { echo "compare_cornell.sh: needs $tool (tools/setup.sh --bench)" >&2; exit 2; }
done

echo "== ${res}x${res}, ${spp} spp, Mitsuba max_depth ${depth} = Cycles max_bounces ${bounces}; files in $out"
start=$(date +%s.%N)
"$repo/build/bin/render" "$repo/scenes/cornell_box.xml" -D "res=$res" -D "depth=$depth" \
  --spp "$spp" -q -o "$ours"
mid=$(date +%s.%N)
blender -b --factory-startup --python "$repo/tools/cycles/cornell_box.py" -- \
  --out "$cycles" --spp "$spp" --res "$res" --max-bounces "$bounces" >"$out/cycles.log" 2>&1 ||
  { tail -20 "$out/cycles.log" >&2; exit 1; }
end=$(date +%s.%N)
awk -v a="$start" -v b="$mid" -v c="$end" \
  'BEGIN { printf "wall time: ours %.1f s, Cycles %.1f s (machine shared: indicative only)\n", b - a, c - b }'

# Mean of R, G, B over pixels [x0, x1) x [y0, y1) (fractions of the resolution, y from the top).
mean() {
  local file=$1 fx0=$2 fy0=$3 fx1=$4 fy1=$5
  local x0 y0 x1 y1
  x0=$(awk -v f="$fx0" -v r="$res" 'BEGIN { printf "%d", f * r + 0.5 }')
  y0=$(awk -v f="$fy0" -v r="$res" 'BEGIN { printf "%d", f * r + 0.5 }')
  x1=$(awk -v f="$fx1" -v r="$res" 'BEGIN { printf "%d", f * r + 0.5 }')
  y1=$(awk -v f="$fy1" -v r="$res" 'BEGIN { printf "%d", f * r + 0.5 }')
  oiiotool "$file" --ch R,G,B --cut "$((x1 - x0))x$((y1 - y0))+$x0+$y0" --printstats 2>/dev/null |
    awk '/Stats Avg/ { print $3, $4, $5 }'
}

# Regions, as fractions of the picture (x0 y0 x1 y1). The light's interior shows its emitted
# radiance alone in both renders: it checks the light's RGB and the emission strength convention.
regions=(
  "whole-image     0.00 0.00 1.00 1.00"
  "light-interior  0.44 0.135 0.56 0.15"
  "back-wall       0.55 0.25 0.75 0.55"
  "floor-front     0.20 0.88 0.45 0.95"
  "red-wall        0.03 0.30 0.18 0.70"
  "green-wall      0.82 0.30 0.97 0.70"
  "ceiling         0.30 0.03 0.70 0.10"
  "tall-front      0.33 0.45 0.50 0.80"
  "short-front     0.50 0.70 0.72 0.90"
)
printf '%-15s %-30s %-30s %s\n' region "ours R G B" "Cycles R G B" "Cycles/ours - 1 (R G B, %)"
for r in "${regions[@]}"; do
  read -r name x0 y0 x1 y1 <<<"$r"
  o=$(mean "$ours" "$x0" "$y0" "$x1" "$y1")
  c=$(mean "$cycles" "$x0" "$y0" "$x1" "$y1")
  awk -v n="$name" -v o="$o" -v c="$c" 'BEGIN {
    split(o, a, " "); split(c, b, " "); s = ""
    for (i = 1; i <= 3; ++i) s = s sprintf(" %+7.2f", a[i] > 0 ? (b[i] / a[i] - 1) * 100 : 0)
    printf "%-15s %-30s %-30s%s\n", n, o, c, s }'
done
echo "-- exrcompare (IMAGE = Cycles, REF = ours):"
"$repo/build/bin/exrcompare" --spp "$spp" "$cycles" "$ours" || true
