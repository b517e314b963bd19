#!/usr/bin/env bash
# Error per sample of `render` (MIS, Sobol) against Blender Cycles 3.4 on the chart scenes
# (tools/bench/chart_scenes.sh), at equal samples per pixel. A benchmark, not a test.
#
# Usage: tools/bench_error_per_sample.sh [--res 128] [--spps "16 64 256"] [--pairs 2]
#                                        [--only NAME,...] [--out DIR] [--reuse-cycles | --no-cycles]
#   --pairs N       renders per renderer, scene and spp: 2N, seeds 1 .. 2N
#   --reuse-cycles  keep Cycles' renders already in DIR (same settings): measure ours alone
#   --no-cycles     ours only (to hold variants of ours against one run's Cycles figures)
# Environment: BUILD_DIR as for the other benchmarks (tools/bench/bench_lib.sh).
#
# The error of one render is measured without a reference: two renders of other seeds have
# independent errors of equal size, so MSE(a, b) / 2 is the mean squared error of one about its
# expectation (noise only: a bias, the same in both, cancels). Averaged over N pairs; relative to the
# image mean. Prints, per scene and spp, ours, Cycles' and their ratio (< 1: ours has less error
# at equal samples), and writes them to DIR/error_per_sample.csv.
set -euo pipefail
export LC_NUMERIC=C
repo=$(cd "$(dirname "$0")/.." && pwd)
script=bench_error_per_sample.sh
source "$repo/tools/bench/bench_lib.sh"
source "$repo/tools/bench/chart_scenes.sh"

res=128 spps="16 64 256" pairs=2 only="" out="$repo/out/error_per_sample" reuse=0 cycles=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --res) res=${2:?}; shift 2 ;;
    --spps) spps=${2:?}; shift 2 ;;
    --pairs) pairs=${2:?}; shift 2 ;;
    --only) only=${2:?}; shift 2 ;;
    --out) out=${2:?}; shift 2 ;;
    --reuse-cycles) reuse=1; shift ;;
    --no-cycles) cycles=0; shift ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "$script: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ $cycles -eq 1 ]] && bench_require_tools blender oiiotool
bench_build render bench_rmse
mkdir -p "$out"
out=$(cd "$out" && pwd)
csv=$out/error_per_sample.csv
echo "scene,renderer,spp,error,rel_error,mean,seconds,load" > "$csv"
echo "$script: $(nproc) cores; $(uptime); commit $(git -C "$repo" rev-parse --short HEAD)"
chart_scenes "$res"

# seconds "MM:SS.cc" -> seconds
to_seconds() { awk -F: '{ s = 0; for (i = 1; i <= NF; ++i) s = s * 60 + $i; printf "%.3f", s }' <<< "$1"; }

# error_of PREFIX SPP: appends the mean error over the pairs PREFIX_SPP_{1,2}, {3,4}, ...
error_of() {
  local renderer=$1 spp=$2 mse=0 mean=0 rmse mean_b i
  for ((i = 1; i <= pairs; ++i)); do
    read -r _ rmse _ _ _ _ _ _ _ mean_b _ _ <<< \
      "$("$bin/bench_rmse" "${renderer}_${spp}_$((2 * i - 1)).exr" "${renderer}_${spp}_$((2 * i)).exr" \
        "${renderer}_${spp}_$((2 * i)).exr")"
    mse=$(awk -v a="$mse" -v r="$rmse" 'BEGIN { printf "%.10g", a + r * r / 2 }')
    mean=$(awk -v a="$mean" -v m="$mean_b" 'BEGIN { printf "%.10g", a + m }')
  done
  awk -v s="$mse" -v m="$mean" -v n="$pairs" 'BEGIN { e = sqrt(s / n); printf "%.6g %.6g %.6g", e, e / (m / n), m / n }'
}

for entry in "${scenes[@]}"; do
  IFS='|' read -r name xml cycles_script depth defines cycles_options <<< "$entry"
  [[ -n "$only" && ",$only," != *",$name,"* ]] && continue
  work="$out/$name"
  mkdir -p "$work"
  cd "$work"
  if [[ $xml == @torrey ]]; then
    xml=$(chart_torrey_xml "$res" "$work") || { echo "== $name: ../shared is absent: left out"; continue; }
  else
    xml=$repo/$xml
  fi
  echo "== $name: ${res}x$res, Mitsuba max_depth $depth; $(uptime)"
  for spp in $spps; do
    times_ours="" times_cycles=""
    for ((seed = 1; seed <= 2 * pairs; ++seed)); do
      # shellcheck disable=SC2086  # $defines: several words
      t=$("$bin/render" "$xml" $defines --max-depth "$depth" --sampler sobol --strategy mis \
        --spp "$spp" --seed "$seed" -q --stats -o "ours_${spp}_$seed.exr" |
        awk '$1 == "render_s" { print $2 }')
      times_ours="$times_ours $t"
      [[ $cycles -eq 1 ]] || continue
      if [[ $reuse -eq 0 || ! -f "cycles_${spp}_$seed.exr" ]]; then
        # shellcheck disable=SC2086  # $cycles_options: several words
        blender -b --factory-startup --python "$repo/$cycles_script" -- --out "cycles_${spp}_$seed.exr" \
          --spp "$spp" --res "$res" --max-bounces "$((depth - 2))" --seed "$seed" $cycles_options \
          > cycles.log 2>&1 || { tail -n 5 cycles.log >&2; echo "$script: Cycles failed on $name" >&2; exit 1; }
      fi
      t=$(to_seconds "$(oiiotool --info -v "cycles_${spp}_$seed.exr" |
        sed -n 's/.*cycles\.ViewLayer\.render_time: "\(.*\)".*/\1/p')")
      times_cycles="$times_cycles $t"
    done
    l=$(load)
    read -r e_ours rel_ours mean_ours <<< "$(error_of ours "$spp")"
    e_cy=n/a rel_cy=n/a mean_cy=n/a
    [[ $cycles -eq 1 ]] && read -r e_cy rel_cy mean_cy <<< "$(error_of cycles "$spp")"
    median() { tr ' ' '\n' <<< "$1" | sed '/^$/d' | sort -g | awk '{ a[NR] = $1 } END { print (NR % 2 ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2) }'; }
    t_ours=$(median "$times_ours") t_cy=$(median "$times_cycles")
    [[ $cycles -eq 1 ]] || t_cy=n/a
    echo "$name,ours,$spp,$e_ours,$rel_ours,$mean_ours,$t_ours,$l" >> "$csv"
    [[ $cycles -eq 1 ]] && echo "$name,cycles,$spp,$e_cy,$rel_cy,$mean_cy,$t_cy,$l" >> "$csv"
    printf "  %5s spp  error ours %-10s Cycles %-10s ours/Cycles %s  (rel. %s, %s; means %s, %s; tracing s %s, %s; load %s)\n" \
      "$spp" "$e_ours" "$e_cy" "$(ratio "$e_ours" "$e_cy")" \
      "$rel_ours" "$rel_cy" "$mean_ours" "$mean_cy" "$t_ours" "$t_cy" "$l"
  done
done
echo "$script: done; $(uptime)"
