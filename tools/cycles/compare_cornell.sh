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
for tool in blender oiiotool; do
  command -v "$tool" >/dev/null || { echo "compare_cornell.sh: needs $tool (tools/setup.sh --bench)" >&2; exit 2; }
done

echo "== ${res}x${res}, ${spp} spp, Mitsuba max_depth ${depth} = Cycles max_bounces ${bounces}; files in $out"
if [[ $reuse -eq 1 && -f "$ours" && -f "$cycles" ]]; then
  echo "reusing $ours and $cycles"
else
  start=$(date +%s.%N)
  "$repo/build/bin/render" "$repo/scenes/cornell_box.xml" -D "res=$res" -D "depth=$depth" \
    --spp "$spp" -q -o "$ours"
  mid=$(date +%s.%N)
  blender -b --factory-startup --python "$repo/tools/cycles/cornell_box.py" -- \
    --out "$cycles" --spp "$spp" --res "$res" --max-bounces "$bounces" \
    "${cycles_extra[@]}" >"$out/cycles.log" 2>&1 ||
    { tail -20 "$out/cycles.log" >&2; exit 1; }
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$mid" -v c="$end" \
    'BEGIN { printf "wall time: ours %.1f s, Cycles %.1f s (machine shared: indicative only)\n", b - a, c - b }'
fi

# The pixel rectangle WxH+X+Y of fractions x0 y0 x1 y1 of the resolution (y from the top).
rect() {
  awk -v r="$res" -v a="$1" -v b="$2" -v c="$3" -v d="$4" 'BEGIN {
    x0 = int(a * r + 0.5); y0 = int(b * r + 0.5); x1 = int(c * r + 0.5); y1 = int(d * r + 0.5)
    printf "%dx%d+%d+%d\n", x1 - x0, y1 - y0, x0, y0 }'
}
# Mean of R, G, B over a rectangle (scaled up for printstats' six decimals, then back).
mean() {
  oiiotool "$1" --ch R,G,B --cut "$2" --mulc 1000 --printstats 2>/dev/null |
    awk '/Stats Avg/ { printf "%.6g %.6g %.6g\n", $3 / 1000, $4 / 1000, $5 / 1000 }'
}
# Standard error of our rectangle's mean, relative, in % (R G B): the per-sample variance
# moment2 - mean^2 averaged over the pixels, divided by samples x pixels. Cycles' own error is
# smaller (its PMJ samples are stratified), so the error of the ratio is at most ~1.4x this.
stderr_rel() {
  local w h
  w=${2%%x*}; h=${2#*x}; h=${h%%+*}
  oiiotool "$1" --ch moment2.R,moment2.G,moment2.B --cut "$2" "$1" --ch R,G,B --cut "$2" \
    --dup --mul --sub --mulc 1e8 --printstats 2>/dev/null |
    awk '/Stats Avg/ { print $3 / 1e8, $4 / 1e8, $5 / 1e8 }' |
    awk -v m="$3" -v n="$spp" -v p="$((w * h))" '{
      split(m, a, " "); s = ""
      for (i = 1; i <= 3; ++i) s = s sprintf(" %.3f", a[i] > 0 ? sqrt($i / (n * p)) / a[i] * 100 : 0)
      print s }'
}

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
printf '%-15s %-30s %-30s %-24s %s\n' region "ours R G B" "Cycles R G B" \
  "Cycles/ours - 1 (%)" "ours' std. error (%)"
for r in "${regions[@]}"; do
  read -r name x0 y0 x1 y1 <<<"$r"
  box=$(rect "$x0" "$y0" "$x1" "$y1")
  o=$(mean "$ours" "$box")
  c=$(mean "$cycles" "$box")
  e=$(stderr_rel "$ours" "$box" "$o")
  awk -v n="$name" -v o="$o" -v c="$c" -v e="$e" 'BEGIN {
    split(o, a, " "); split(c, b, " "); s = ""
    for (i = 1; i <= 3; ++i) s = s sprintf(" %+7.2f", a[i] > 0 ? (b[i] / a[i] - 1) * 100 : 0)
    printf "%-15s %-30s %-30s%-25s%s\n", n, o, c, s, e }'
done
if [[ "$depth" -eq 2 ]]; then
  echo "-- direct light against the exact value (Lambert's polygon formula, cornell_direct_exact.py):"
  printf '%-15s %-30s %-24s %s\n' region "exact R G B" "ours/exact - 1 (%)" "Cycles/exact - 1 (%)"
  for r in "back back-wall 0.55 0.25 0.75 0.55" "green green-wall 0.82 0.30 0.97 0.70" \
    "green green-wall-top 0.88 0.14 0.97 0.22"; do
    read -r wall name x0 y0 x1 y1 <<<"$r"
    box=$(rect "$x0" "$y0" "$x1" "$y1")
    x=$(python3 "$repo/tools/cycles/cornell_direct_exact.py" --res "$res" --wall "$wall" \
      --rect "$x0" "$y0" "$x1" "$y1")
    awk -v n="$name" -v x="$x" -v o="$(mean "$ours" "$box")" -v c="$(mean "$cycles" "$box")" 'BEGIN {
      split(x, e, " "); split(o, a, " "); split(c, b, " "); s = ""; t = ""
      for (i = 1; i <= 3; ++i) {
        s = s sprintf(" %+7.3f", (a[i] / e[i] - 1) * 100); t = t sprintf(" %+7.3f", (b[i] / e[i] - 1) * 100)
      }
      printf "%-15s %-30s%-25s%s\n", n, x, s, t }'
  done
fi
echo "-- exrcompare (IMAGE = Cycles, REF = ours):"
"$repo/build/bin/exrcompare" --spp "$spp" "$cycles" "$ours" || true
