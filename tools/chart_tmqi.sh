#!/usr/bin/env bash
# Quality against speed of every tonemap operator and of its peers: TMQI (tonemap --tmqi-of, all
# pictures scored the same way) against the wall time of the command that made the picture, over
# a sweep of each operator's main parameter, on the photographs of ../shared/hdr. A benchmark, not
# a test: it writes a CSV and a PNG (gnuplot) and prints the table of the defaults' Q.
#
# Usage: tools/chart_tmqi.sh [--out DIR] [--resize WxH] [--no-setup] [--plot-only] [PHOTO...]
#   --out DIR     where chart_tmqi.csv and chart_tmqi.png go (default docs/)
#   --resize WxH  every photograph resized to exactly W x H first (oiiotool --resize, aspect not
#                 kept); the files are then chart_tmqi_WxH.csv and .png
#   --no-setup    skip tools/setup.sh --bench (the peers must then be installed already)
#   --plot-only   redraw the PNG and the table from the CSV already in DIR
#   PHOTO...      default: the shared photographs below
# Environment: BUILD_DIR as for the benchmarks; DARKROOM_SHARED_DIR as for the tests.
#
# Sweeps (the default marked *): ours reinhard and reinhard-local --key 0.09 0.18* 0.36 0.72, durand
# --contrast 3 5* 8 12, drago --bias 0.7 0.85* 0.95, agx, pbr-neutral and aces --view-exposure -4
# -2 0* 2 4; luminance-hdr-cli reinhard02 --tmoR02Key 0.09 0.18* 0.36, durand --tmoDurBase 3 5* 8,
# drago --tmoDrgBias 0.7 0.85* 0.95 (-G 2.2, as tools/bench_e2e.sh runs it); pfstmo reinhard02
# --key 0.09 0.18* 0.36, drago03 -b 0.7 0.85* 0.95 and durand02 at its defaults (it takes seconds),
# through pfsgamma -g 2.2 into an 8-bit PNG. Every tool reads the same float EXR, the photograph's
# RGB (a luminance-only file's Y in all three) with negative samples set to 0 (luminance-hdr-cli
# aborts on them); where oiiotool cannot read the photograph (subsampled chroma), every tool gets
# the original file. A command that fails or writes nothing is a CSV row with Q "failed" (and is
# counted so in the table). Time: one run, wall clock
# of the whole command (read, operator, 8-bit PNG write), from the shell's microsecond clock; the
# load average is printed beside it. TMQI rewards over-enhancement: read the chart beside the
# pictures, and never tune on it alone.
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
script=chart_tmqi.sh
cd "$repo"
source tools/bench/bench_lib.sh

out="$repo/docs" setup=1 plot_only=0 photos=() resize=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out=$(realpath "${2:?--out needs a folder}"); shift 2 ;;
    --no-setup) setup=0; shift ;;
    --plot-only) plot_only=1; shift ;;
    --resize) resize=${2:?--resize needs WxH}; shift 2
      [[ $resize =~ ^[1-9][0-9]*x[1-9][0-9]*$ ]] || { echo "$script: --resize takes WxH, e.g. 704x462" >&2; exit 2; } ;;
    -h|--help) sed -n '2,29p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "$script: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) photos+=("$(realpath "$1")"); shift ;;
  esac
done
shared=${DARKROOM_SHARED_DIR:-$repo/../shared}
if [[ ${#photos[@]} -eq 0 ]]; then mapfile -t photos < <(bench_default_photos "$shared"); fi
[[ ${#photos[@]} -gt 0 ]] || { echo "$script: no photographs (../shared/hdr is absent and none were named)" >&2; exit 1; }
mkdir -p "$out"

stem=chart_tmqi${resize:+_$resize}
csv="$out/$stem.csv"
if [[ $plot_only -eq 0 ]]; then
if [[ $setup -eq 1 ]]; then tools/setup.sh --bench; fi
bench_require_tools oiiotool luminance-hdr-cli pfsin pfstmo_durand02 pfstmo_drago03 pfstmo_reinhard02 pfsgamma pfsoutimgmagick gnuplot
bench_build tonemap
tm="$bin/tonemap"
bench_workdir "inputs and pictures"
export QT_QPA_PLATFORM=offscreen  # luminance-hdr-cli is a Qt program
echo "load average (1 min) at start: $(load) on $(nproc) cores; commit $(git -C "$repo" rev-parse --short HEAD)"

echo "photo,tool,operator,parameter,value,default,seconds,load,Q,S,N" > "$csv"
# run TOOL OPERATOR PARAMETER VALUE DEFAULT PICTURE COMMAND...: times COMMAND, remembers the picture.
declare -a pending=() failed=()
run() {
  local tool=$1 op=$2 param=$3 value=$4 default=$5 picture=$6; shift 6
  local t0=$EPOCHREALTIME
  if "$@" >/dev/null 2>&1 && [[ -s $picture ]]; then
    local t1=$EPOCHREALTIME
    pending+=("$tool,$op,$param,$value,$default,$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }'),$(load),$picture")
  else
    echo "  $tool $op $param=$value failed"; rm -f "$picture"
    failed+=("$tool,$op,$param,$value,$default,,$(load),failed,,")
  fi
}

for src in "${photos[@]}"; do
  name=$(basename "${src%.*}")
  channels=R,G,B
  [[ $(oiiotool --info -v "$src" 2>/dev/null | sed -n 's/^ *channel list: //p') == Y ]] && channels=R=Y,G=Y,B=Y
  input="$name.exr"
  # Negatives set to 0 after the resize (its filter's lobes make new ones).
  if ! oiiotool "$src" --ch $channels ${resize:+--resize $resize} --clamp:min=0 -d float -o "$input" 2>/dev/null; then
    [[ -z $resize ]] || { echo "== $name: oiiotool cannot read it, so it cannot be resized: left out"; continue; }
    input=$src
    echo "  oiiotool cannot read $name: every tool gets the original file"
  fi
  echo "== $name (load $(load))"
  pending=() failed=()
  for key in 0.09 0.18 0.36 0.72; do
    d=$([[ $key == 0.18 ]] && echo 1 || echo 0)
    for op in reinhard reinhard-local; do
      run ours "$op" key $key $d "$name.$op.k$key.png" "$tm" "$input" --op $op --key $key -o "$name.$op.k$key.png"
    done
  done
  for c in 3 5 8 12; do
    run ours durand contrast $c $([[ $c == 5 ]] && echo 1 || echo 0) "$name.durand.c$c.png" "$tm" "$input" --op durand --contrast $c -o "$name.durand.c$c.png"
  done
  for b in 0.7 0.85 0.95; do
    run ours drago bias $b $([[ $b == 0.85 ]] && echo 1 || echo 0) "$name.drago.b$b.png" "$tm" "$input" --op drago --bias $b -o "$name.drago.b$b.png"
  done
  for ev in -4 -2 0 2 4; do
    for op in agx pbr-neutral aces; do
      run ours "$op" view-exposure $ev $([[ $ev == 0 ]] && echo 1 || echo 0) "$name.$op.e$ev.png" "$tm" "$input" --op $op --view-exposure $ev -o "$name.$op.e$ev.png"
    done
  done
  for key in 0.09 0.18 0.36; do
    d=$([[ $key == 0.18 ]] && echo 1 || echo 0)
    run luminance-hdr reinhard tmoR02Key $key $d "$name.lhdr_reinhard.k$key.png" luminance-hdr-cli -l "$input" --tmo reinhard02 --tmoR02Key $key -G 2.2 -o "$name.lhdr_reinhard.k$key.png"
    run pfstmo reinhard key $key $d "$name.pfstmo_reinhard.k$key.png" bash -c "pfsin '$input' | pfstmo_reinhard02 --key $key | pfsgamma -g 2.2 | pfsoutimgmagick --bit-depth 8 '$name.pfstmo_reinhard.k$key.png'"
  done
  for c in 3 5 8; do
    run luminance-hdr durand tmoDurBase $c $([[ $c == 5 ]] && echo 1 || echo 0) "$name.lhdr_durand.c$c.png" luminance-hdr-cli -l "$input" --tmo durand --tmoDurBase $c -G 2.2 -o "$name.lhdr_durand.c$c.png"
  done
  for b in 0.7 0.85 0.95; do
    d=$([[ $b == 0.85 ]] && echo 1 || echo 0)
    run luminance-hdr drago tmoDrgBias $b $d "$name.lhdr_drago.b$b.png" luminance-hdr-cli -l "$input" --tmo drago --tmoDrgBias $b -G 2.2 -o "$name.lhdr_drago.b$b.png"
    run pfstmo drago bias $b $d "$name.pfstmo_drago.b$b.png" bash -c "pfsin '$input' | pfstmo_drago03 -b $b | pfsgamma -g 2.2 | pfsoutimgmagick --bit-depth 8 '$name.pfstmo_drago.b$b.png'"
  done
  run pfstmo durand defaults - 1 "$name.pfstmo_durand.png" bash -c "pfsin '$input' | pfstmo_durand02 | pfsgamma -g 2.2 | pfsoutimgmagick --bit-depth 8 '$name.pfstmo_durand.png'"
  pictures=()
  for p in "${pending[@]}"; do pictures+=("${p##*,}"); done
  "$tm" "$input" --tmqi-of "${pictures[@]}" > scores.txt || true
  for p in "${pending[@]}"; do
    picture=${p##*,}
    score=$(grep -F "$picture: " scores.txt | sed -E 's/.*Q=([0-9.]+) S=([0-9.]+) N=([0-9.]+)/\1,\2,\3/' || true)
    [[ -n $score ]] && echo "$name,${p%,*},$score" >> "$csv"
  done
  for f in "${failed[@]}"; do echo "$name,$f" >> "$csv"; done
  rm -f "$name".*.png
done
echo "wrote $csv (load average now $(load))"
else
  work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
fi
# The panels: the photographs the CSV has rows for.
photos=()
for name in $(awk -F, 'NR > 1 { print $1 }' "$csv" | uniq); do photos+=("$name.exr"); done

# The chart: one panel per photograph, Q against seconds (log scale), one colour per tool and
# operator (ours circles, luminance-hdr-cli squares, pfstmo triangles), the defaults filled.
gp="$work/chart.gp"
n=${#photos[@]}
cols=$(( n < 2 ? n : (n <= 4 ? 2 : 4) )); rows=$(( (n + cols - 1) / cols ))
{
  echo "set terminal pngcairo size $((cols * 640)),$((rows * 480)) font 'DejaVu Sans,9' noenhanced"
  echo "set output '$out/$stem.png'"
  echo "set datafile separator ','"
  echo "set multiplot layout $rows,$cols title 'TMQI Q against wall time per picture (sweeps of each operator''s main parameter; filled: default)'"
  echo "set logscale x; set xlabel 'seconds (whole command)'; set ylabel 'TMQI Q'; set key bottom right font ',7'; set grid"
  for src in "${photos[@]}"; do
    name=$(basename "${src%.*}")
    series=$(awk -F, -v p="$name" 'NR > 1 && $1 == p { print $2 "/" $3 }' "$csv" | sort -u)
    plots=()
    i=0
    while read -r s; do
      [[ -z $s ]] && continue
      i=$((i + 1))
      tool=${s%%/*} op=${s#*/}
      sel="(strcol(1) eq '$name' && strcol(2) eq '$tool' && strcol(3) eq '$op')"
      case $tool in ours) pt=6 ;; luminance-hdr) pt=4 ;; *) pt=8 ;; esac  # circles, squares, triangles
      plots+=("'$csv' using ($sel ? \$7 : 1/0):9 with points lc $i pt $pt title '$tool $op'")
      plots+=("'$csv' using ($sel && \$6 == 1 ? \$7 : 1/0):9 with points lc $i pt $((pt + 1)) ps 1.6 notitle")
    done <<< "$series"
    echo "set title '$name'"
    (IFS=,; echo "plot ${plots[*]}")
  done
  echo "unset multiplot"
} > "$gp"
gnuplot "$gp"
echo "wrote $out/$stem.png"

echo
echo "== TMQI Q of each tool's default, per photograph (ours | luminance-hdr-cli | pfstmo)"
awk -F, 'NR > 1 && $6 == 1 { q[$1, $2, $3] = $9; photos[$1] = 1; ops[$3] = 1 }
  END {
    printf "| photograph |"; for (o in ops) printf " %s |", o; printf "\n|---|"; for (o in ops) printf "---|"; printf "\n"
    for (p in photos) {
      printf "| %s |", p
      for (o in ops) {
        cell = ""
        split("ours luminance-hdr pfstmo", tools, " ")
        for (t = 1; t <= 3; ++t) {
          k = (p SUBSEP tools[t] SUBSEP o)
          cell = cell (t > 1 ? " / " : "") (!(k in q) ? "-" : q[k] == "failed" ? "failed" : sprintf("%.3f", q[k]))
        }
        printf " %s |", cell
      }
      printf "\n"
    }
  }' "$csv"
