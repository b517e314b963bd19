#!/usr/bin/env bash
# Quality against time of `denoise`, charted: per scene, renders at each sample count (PARTS
# partial renders with --aov albedo,normal), merged raw and denoised, against a converged
# reference; relMSE = mean((x - ref)^2 / (ref^2 + 0.01)) over pixels and R, G, B, the
# reference's own share subtracted (tools/bench/denoise_quality.cpp), and SSIM after one tone
# curve, against total time (render, plus denoise for the denoised), log-log, raw and denoised.
# Then the timing target: a scene (--time-scene, default the Cornell box) 512 wide, 64 spp,
# render against denoise, alternated.
# A benchmark, not a test.
#
# Usage: tools/chart_denoise.sh [--res 256] [--spps "4 8 16 32 64 128 256"] [--ref-spp 4096]
#          [--parts 4] [--only NAME] [--out DIR] [--time-res 512] [--time-scene cornell]
#          [--no-timing] [--replot] [--save]
#   --ref-spp  samples of the reference, rendered as two seeds of half as many (their
#              difference is the reference's own error)
#   --out      where the CSV, PNGs and renders go (default out/chart_denoise)
#   --replot   render nothing: redraw the charts and the summary from the CSV in --out
#   --save     copy the CSV, the summary and the PNGs to tools/bench/ (the figures of
#              docs/denoise.md)
# Times are CPU seconds (user + system) of the renders and of denoise, each run with 2 threads:
# on a machine others share, CPU time moves far less than wall time; the wall times are in the
# CSV too, with the load average.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
res=256 spps="4 8 16 32 64 128 256" ref_spp=4096 parts=4 only="" out="$repo/out/chart_denoise"
time_res=512 time_scene=cornell timing=1 replot=0 save=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --res) res=$2; shift 2 ;;
    --spps) spps=$2; shift 2 ;;
    --ref-spp) ref_spp=$2; shift 2 ;;
    --parts) parts=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --time-res) time_res=$2; shift 2 ;;
    --time-scene) time_scene=$2; shift 2 ;;
    --no-timing) timing=0; shift ;;
    --replot) replot=1; shift ;;
    --save) save=1; shift ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    *) echo "chart_denoise: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
build=${BUILD:-$repo/build}
bin=$build/bin
for tool in render exrmerge denoise denoise_quality; do
  [[ -x $bin/$tool || $replot == 1 ]] || { echo "chart_denoise: $bin/$tool is not built" >&2; exit 1; }
done
command -v gnuplot >/dev/null || { echo "chart_denoise: gnuplot is missing (tools/setup.sh --bench)" >&2; exit 1; }
mkdir -p "$out"
csv=$out/chart_denoise.csv
summary=$out/chart_denoise_summary.txt

# The scene's -D options at width W (the bathroom is 4:3).
defines_for() {  # defines_for NAME W
  case $1 in
    bathroom) echo "-D res=$2 -D height=$(($2 * 3 / 4))" ;;
    *) echo "-D res=$2" ;;
  esac
}
# name|scene|defines
scenes=(
  "cornell|scenes/cornell_box.xml|$(defines_for cornell "$res")"
  "veach_mis|scenes/veach_mis.xml|$(defines_for veach_mis "$res")"
  "bathroom|scenes/bathroom.xml|$(defines_for bathroom "$res")"
)

# CPU seconds (user + system) and wall seconds of a command, appended to the named variables.
timed() {  # timed CPU_VAR WALL_VAR command...
  local cpu_var=$1 wall_var=$2 t u s e
  shift 2
  t=$(mktemp)
  /usr/bin/time -f "%U %S %e" -o "$t" "$@" > /dev/null
  read -r u s e < "$t"
  rm -f "$t"
  printf -v "$cpu_var" '%s' "$(awk -v a="${!cpu_var}" -v u="$u" -v s="$s" 'BEGIN{print a + u + s}')"
  printf -v "$wall_var" '%s' "$(awk -v a="${!wall_var}" -v e="$e" 'BEGIN{print a + e}')"
}
field() { awk -v k="$1" '{for (i = 1; i < NF; i += 2) if ($i == k) print $(i + 1)}'; }

if [[ $replot == 0 ]]; then
  [[ -f $csv ]] || echo "scene,spp,render_cpu_s,render_wall_s,denoise_cpu_s,denoise_wall_s,raw_relmse,denoised_relmse,raw_ssim,denoised_ssim,ref_relmse,load" > "$csv"
  for entry in "${scenes[@]}"; do
    IFS='|' read -r name scene defines <<< "$entry"
    [[ -n $only && $only != "$name" ]] && continue
    dir=$out/$name
    mkdir -p "$dir"
    for s in 1000 1001; do
      # shellcheck disable=SC2086
      [[ -f $dir/ref_$s.exr ]] || "$bin/render" "$repo/$scene" $defines --seed "$s" \
        --spp $((ref_spp / 2)) -q -o "$dir/ref_$s.exr"
    done
    ref=("$dir/ref_1000.exr" "$dir/ref_1001.exr")
    sed -i "/^$name,/d" "$csv"
    for spp in $spps; do
      rc=0 rw=0 dc=0 dw=0 files=()
      for (( i = 0; i < parts; i++ )); do
        begin=$((spp * i / parts)) end=$((spp * (i + 1) / parts))
        (( end > begin )) || continue
        # shellcheck disable=SC2086
        timed rc rw "$bin/render" "$repo/$scene" $defines --sample-offset "$begin" \
          --spp $((end - begin)) --aov albedo,normal --threads 2 -q -o "$dir/p${spp}_$i.exr"
        files+=("$dir/p${spp}_$i.exr")
      done
      "$bin/exrmerge" "${files[@]}" -o "$dir/raw_$spp.exr"
      timed dc dw "$bin/denoise" "${files[@]}" -o "$dir/denoised_$spp.exr" --threads 2 -q
      raw=$("$bin/denoise_quality" "$dir/raw_$spp.exr" "${ref[@]}")
      den=$("$bin/denoise_quality" "$dir/denoised_$spp.exr" "${ref[@]}")
      load=$(cut -d' ' -f1 /proc/loadavg)
      echo "$name,$spp,$rc,$rw,$dc,$dw,$(field relmse <<< "$raw"),$(field relmse <<< "$den"),$(field ssim <<< "$raw"),$(field ssim <<< "$den"),$(field ref_relmse <<< "$raw"),$load" >> "$csv"
      echo "  $name $spp spp: raw $(field relmse <<< "$raw") denoised $(field relmse <<< "$den"), render ${rc}s denoise ${dc}s CPU; load $load"
      rm -f "${files[@]}"
    done
  done
fi

# ---- the charts ----
for entry in "${scenes[@]}"; do
  IFS='|' read -r name _ _ <<< "$entry"
  grep -q "^$name," "$csv" || continue
  data=$out/$name.dat
  grep "^$name," "$csv" | tr ',' ' ' | sort -k2,2n > "$data"
  gnuplot <<EOF
set terminal pngcairo size 1100,450 font ",10"
set output "$out/chart_denoise_$name.png"
set multiplot layout 1,2 title "denoise: $name, ${res}px wide (CPU seconds, 2 threads)"
set logscale xy
set grid
set xlabel "total CPU time (s): render, + denoise"
set ylabel "relMSE"
set key top right
plot "$data" using 3:7 with linespoints title "raw", \
     "$data" using (\$3+\$5):8 with linespoints title "denoised", \
     "$data" using 3:7:2 with labels offset 0,1 notitle
unset logscale y
set logscale x
set ylabel "SSIM after tone curve"
set key bottom right
plot "$data" using 3:9 with linespoints title "raw", \
     "$data" using (\$3+\$5):10 with linespoints title "denoised"
unset multiplot
EOF
  echo "  chart: ${out#"$repo"/}/chart_denoise_$name.png"
done

# ---- the targets ----
{
  echo "relMSE raw / denoised (the gain), per scene and spp; denoise CPU time / render CPU time"
  awk -F, 'NR > 1 { printf "%-10s %4d spp: raw %.4g denoised %.4g gain %.1fx, ssim %.4f -> %.4f, denoise/render time %.2f\n",
    $1, $2, $7, $8, $7 / $8, $9, $10, $5 / $3 }' "$csv"
  echo "the Cornell box: denoised at N spp against raw at 16 N spp"
  awk -F, 'NR > 1 && $1 == "cornell" { raw[$2] = $7; den[$2] = $8 }
    END { for (n in den) if ((16 * n) in raw) printf "  %d spp denoised %.4g, %d spp raw %.4g: %s\n", n, den[n], 16 * n, raw[16 * n], den[n] < raw[16 * n] ? "lower" : "higher" }' "$csv" | sort -n -k1
} > "$summary"
cat "$summary"

# ---- the timing target: render 64 spp time_res wide, denoise it, alternated ----
if [[ $timing == 1 && $replot == 0 ]]; then
  time_entry=""
  for entry in "${scenes[@]}"; do [[ ${entry%%|*} == "$time_scene" ]] && time_entry=$entry; done
  [[ -n $time_entry ]] || { echo "chart_denoise: --time-scene $time_scene is not a chart scene" >&2; exit 2; }
  IFS='|' read -r _ time_file _ <<< "$time_entry"
  time_defines=$(defines_for "$time_scene" "$time_res")
  dir=$out/timing
  mkdir -p "$dir"
  {
    echo "$time_scene, $time_defines, 64 spp in 4 parts, --threads 2; two rounds alternated"
    for round in 1 2; do
      rc=0 rw=0 dc=0 dw=0 files=()
      for i in 0 1 2 3; do
        # shellcheck disable=SC2086
        timed rc rw "$bin/render" "$repo/$time_file" $time_defines \
          --sample-offset $((16 * i)) --spp 16 --aov albedo,normal --threads 2 -q -o "$dir/p$i.exr"
        files+=("$dir/p$i.exr")
      done
      timed dc dw "$bin/denoise" "${files[@]}" -o "$dir/denoised.exr" --threads 2 -q
      echo "round $round: render ${rc} CPU-s ${rw} s wall; denoise ${dc} CPU-s ${dw} s wall; ratio CPU $(awk -v a="$dc" -v b="$rc" 'BEGIN{printf "%.3f", a/b}') wall $(awk -v a="$dw" -v b="$rw" 'BEGIN{printf "%.3f", a/b}'); load $(cut -d' ' -f1-3 /proc/loadavg)"
    done
    "$bin/denoise" "${files[@]}" -o "$dir/denoised.exr" --threads 2 -q -v | grep '^time'
  } | tee "$out/chart_denoise_timing_$time_scene.txt"
fi

if [[ $save == 1 ]]; then
  cp "$csv" "$summary" "$out"/chart_denoise_*.png "$repo/tools/bench/"
  cp "$out"/chart_denoise_timing_*.txt "$repo/tools/bench/" 2>/dev/null || true
  echo "saved: tools/bench/chart_denoise.csv, chart_denoise_summary.txt, chart_denoise_*.png"
fi
echo "chart_denoise: $(uptime)"
