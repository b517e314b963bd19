# Shell functions shared by the comparisons with Blender Cycles 3.4 (compare_cornell.sh,
# compare_scene.sh): sourced, not run. Region statistics read EXRs through oiiotool; exrcompare
# tests per pixel with our render (which carries its per-sample variance) as REF.

# Exits unless every named tool is on PATH.
cmp_need_tools() {
  local tool
  for tool in "$@"; do
    command -v "$tool" >/dev/null ||
      { echo "$(basename "$0"): needs $tool (tools/setup.sh --bench)" >&2; exit 2; }
  done
}

# Runs a command, its output to LOG (the log's tail shown if it fails), and adds its wall time in
# seconds to the global CMP_SECONDS.
cmp_timed() {
  local log=$1 start end
  shift
  start=$(date +%s.%N)
  "$@" >"$log" 2>&1 || { tail -20 "$log" >&2; exit 1; }
  end=$(date +%s.%N)
  CMP_SECONDS=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }')
}

# The pixel rectangle WxH+X+Y of fractions x0 y0 x1 y1 of a W x H picture (y from the top).
cmp_rect() {
  awk -v w="$1" -v h="$2" -v a="$3" -v b="$4" -v c="$5" -v d="$6" 'BEGIN {
    x0 = int(a * w + 0.5); y0 = int(b * h + 0.5); x1 = int(c * w + 0.5); y1 = int(d * h + 0.5)
    printf "%dx%d+%d+%d\n", x1 - x0, y1 - y0, x0, y0 }'
}

# Mean of R, G, B over a rectangle (scaled up for printstats' six decimals, then back).
cmp_mean() {
  oiiotool "$1" --ch R,G,B --cut "$2" --mulc 1000 --printstats 2>/dev/null |
    awk '/Stats Avg/ { printf "%.6g %.6g %.6g\n", $3 / 1000, $4 / 1000, $5 / 1000 }'
}

# Standard error of our rectangle's mean "R G B" ($3), relative, in % (R G B), at $4 samples a
# pixel: the per-sample variance moment2 - mean^2 averaged over the pixels, divided by samples x
# pixels. Cycles' own error is smaller (its PMJ samples are stratified), so the error of the
# ratio is at most ~1.4x this.
cmp_stderr_rel() {
  local w h
  w=${2%%x*}; h=${2#*x}; h=${h%%+*}
  oiiotool "$1" --ch moment2.R,moment2.G,moment2.B --cut "$2" "$1" --ch R,G,B --cut "$2" \
    --dup --mul --sub --mulc 1e8 --printstats 2>/dev/null |
    awk '/Stats Avg/ { print $3 / 1e8, $4 / 1e8, $5 / 1e8 }' |
    awk -v m="$3" -v n="$4" -v p="$((w * h))" '{
      split(m, a, " "); s = ""
      for (i = 1; i <= 3; ++i) s = s sprintf(" %.3f", a[i] > 0 ? sqrt($i / (n * p)) / a[i] * 100 : 0)
      print s }'
}

# The table of region means: OURS CYCLES SPP WIDTH HEIGHT, then regions "name x0 y0 x1 y1"
# (fractions of the picture).
cmp_region_table() {
  local ours=$1 cycles=$2 spp=$3 width=$4 height=$5 r name x0 y0 x1 y1 box o c e
  shift 5
  printf '%-15s %-30s %-30s %-24s %s\n' region "ours R G B" "Cycles R G B" \
    "Cycles/ours - 1 (%)" "ours' std. error (%)"
  for r in "$@"; do
    read -r name x0 y0 x1 y1 <<<"$r"
    box=$(cmp_rect "$width" "$height" "$x0" "$y0" "$x1" "$y1")
    o=$(cmp_mean "$ours" "$box")
    c=$(cmp_mean "$cycles" "$box")
    e=$(cmp_stderr_rel "$ours" "$box" "$o" "$spp")
    awk -v n="$name" -v o="$o" -v c="$c" -v e="$e" 'BEGIN {
      split(o, a, " "); split(c, b, " "); s = ""
      for (i = 1; i <= 3; ++i) s = s sprintf(" %+7.2f", a[i] > 0 ? (b[i] / a[i] - 1) * 100 : 0)
      printf "%-15s %-30s %-30s%-25s%s\n", n, o, c, s, e }'
  done
}

# One region's means against exact values: NAME "exact R G B" OURS CYCLES BOX.
cmp_exact_row() {
  awk -v n="$1" -v x="$2" -v o="$(cmp_mean "$3" "$5")" -v c="$(cmp_mean "$4" "$5")" 'BEGIN {
    split(x, e, " "); split(o, a, " "); split(c, b, " "); s = ""; t = ""
    for (i = 1; i <= 3; ++i) {
      s = s sprintf(" %+7.3f", (a[i] / e[i] - 1) * 100); t = t sprintf(" %+7.3f", (b[i] / e[i] - 1) * 100)
    }
    printf "%-15s %-30s%-25s%s\n", n, x, s, t }'
}
cmp_exact_header() {
  printf '%-15s %-30s %-24s %s\n' region "exact R G B" "ours/exact - 1 (%)" "Cycles/exact - 1 (%)"
}

# exrcompare's verdict, Cycles (no variance of its own) as IMAGE, ours as REF: REPO SPP CYCLES OURS.
cmp_exrcompare() {
  echo "-- exrcompare (IMAGE = Cycles, REF = ours):"
  "$1/build/bin/exrcompare" --spp "$2" "$3" "$4" || true
}

# exrcompare's verdict on one region: REPO SPP CYCLES OURS DIR NAME BOX (crops written to DIR).
cmp_exrcompare_region() {
  local c="$5/crop_$6_cycles.exr" o="$5/crop_$6_ours.exr" verdict
  oiiotool "$3" --cut "$7" -o "$c"
  oiiotool "$4" --cut "$7" -o "$o"
  verdict=$("$1/build/bin/exrcompare" --spp "$2" "$c" "$o" | head -1 || true)
  printf '%-15s %s\n' "$6" "${verdict%% at alpha*}"
}
