#!/usr/bin/env bash
# PNG size and write time of tonemap's outputs for each deflate strategy, zlib level and row
# filter, on the photographs of ../shared/hdr. A benchmark, not a test: it prints a table of file
# sizes relative to the default before --png-strategy sampled (filtered, level 6, avg) and the
# write time tonemap -v reports, and checks that every file decodes to the same pixels.
#
# Usage: tools/bench_png.sh [--op OP] [--no-setup] [PHOTO...]
#   --op OP     the operator whose pictures are written (default drago)
#   --no-setup  skip tools/setup.sh --bench
#   PHOTO...    default: the photographs tools/chart_tmqi.sh charts
# Environment: BUILD_DIR and DARKROOM_SHARED_DIR as for the other benchmarks.
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
script=bench_png.sh
cd "$repo"
source tools/bench/bench_lib.sh

op=drago setup=1 photos=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --op) op=${2:?--op needs an operator}; shift 2 ;;
    --no-setup) setup=0; shift ;;
    -h|--help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "$script: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) photos+=("$(realpath "$1")"); shift ;;
  esac
done
shared=${DARKROOM_SHARED_DIR:-$repo/../shared}
if [[ ${#photos[@]} -eq 0 ]]; then mapfile -t photos < <(bench_default_photos "$shared"); fi
[[ ${#photos[@]} -gt 0 ]] || { echo "$script: no photographs" >&2; exit 1; }
if [[ $setup -eq 1 ]]; then tools/setup.sh --bench; fi
bench_require_tools oiiotool
bench_build tonemap
tm="$bin/tonemap"
bench_workdir "pictures"
echo "load average (1 min) at start: $(load) on $(nproc) cores; commit $(git -C "$repo" rev-parse --short HEAD); operator $op"

configs=("filtered 1 avg" "filtered 3 avg" "filtered 6 avg" "filtered 9 avg" "filtered 6 paeth" "filtered 6 adaptive")
for filter in avg paeth adaptive; do configs+=("rle 6 $filter" "sampled 6 $filter"); done
configs+=("rle 6 sampled" "sampled 6 sampled")  # the default since --png-filter sampled
declare -A ratio_sum write_sum count worst
for photo in "${photos[@]}"; do
  name=$(basename "${photo%.*}")
  "$tm" "$photo" --op $op --png-strategy filtered --png-filter avg -o ref.png 2>/dev/null
  ref=$(stat -c %s ref.png)
  line="$name ($(awk -v b=$ref 'BEGIN { printf "%.2f MB", b / 1e6 }'), load $(load)):"
  for c in "${configs[@]}"; do
    read -r strategy level filter <<<"$c"
    write=$("$tm" "$photo" --op $op --png-strategy $strategy --png-level $level --png-filter $filter -o x.png -v 2>&1 | sed -n 's/.*write \([0-9.]*\) s.*/\1/p')
    oiiotool --diff x.png ref.png >/dev/null 2>&1 || { echo "$script: $name: $c decodes to other pixels" >&2; exit 1; }
    r=$(awk -v a="$(stat -c %s x.png)" -v b=$ref 'BEGIN { printf "%.4f", a / b }')
    ratio_sum[$c]=$(awk -v s="${ratio_sum[$c]:-0}" -v r=$r 'BEGIN { print s + r }')
    write_sum[$c]=$(awk -v s="${write_sum[$c]:-0}" -v w=$write 'BEGIN { print s + w }')
    count[$c]=$(( ${count[$c]:-0} + 1 ))
    worst[$c]=$(awk -v w="${worst[$c]:-0}" -v r=$r 'BEGIN { print (r > w ? r : w) }')
    line+=" [$c] $r ${write}s"
  done
  echo "$line"
done
echo
echo "== $op, ${#photos[@]} photographs: size relative to --png-strategy filtered --png-level 6 --png-filter avg (mean, largest), write time (mean of tonemap -v's)"
echo "| strategy | zlib level | filter | size (mean) | size (largest) | write (mean s) |"
echo "|---|---|---|---|---|---|"
for c in "${configs[@]}"; do
  read -r strategy level filter <<<"$c"
  [[ $strategy == filtered ]] || level=-
  awk -v s="${ratio_sum[$c]}" -v w="${write_sum[$c]}" -v n="${count[$c]}" -v m="${worst[$c]}" -v a=$strategy -v l=$level -v f=$filter \
    'BEGIN { printf "| %s | %s | %s | %.3f | %.3f | %.3f |\n", a, l, f, s / n, m, w / n }'
done
echo
echo "load average (1 min) at the end: $(load) on $(nproc) cores"
