#!/usr/bin/env bash
# End to end as users run both programs: `tonemap IN --op OP -o OUT.png` against
# `luminance-hdr-cli -l IN --tmo OP -o OUT.png`, each at its own defaults (luminance-hdr-cli then
# writes uncompressed PNGs), for reinhard, drago and durand at about 1, 4 and 16.8 Mpx. A
# benchmark, not a test: it prints times, ratios, file sizes and PASS/MISS against 1.5x.
#
# Usage: tools/bench_e2e_defaults.sh [--runs N] [--sizes LIST] [--no-setup] [PHOTO...]
#   --runs N      runs of every command (default 3); the minimum is reported
#   --sizes LIST  comma-separated: 1, 4, 16 (default 1,4,16)
#   --no-setup    skip tools/setup.sh --bench (luminance-hdr-cli must then be installed already)
#   PHOTO...      default: oei_GoldenGate.exr of ../shared/hdr
# Environment: BUILD_DIR and DARKROOM_SHARED_DIR as for tools/bench_e2e.sh.
#
# Each photograph is resized by oiiotool (triangle filter, RGB, float EXR, in a temporary folder)
# to 1.1, 4.2 and 16.8 Mpx at its own aspect ratio. Within one loop the commands alternate (ours,
# the peer's, ours with --png-filter avg, the former default), so that other work on the machine
# slows them alike; the load average is printed beside every figure, and the CPU seconds (user +
# system) of our runs. Each of our PNGs is decoded and compared with the --png-filter avg one
# (oiiotool --diff): the pixels must be identical, and its size is printed against that one's.
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
script=bench_e2e_defaults.sh
cd "$repo"
source tools/bench/bench_lib.sh

runs=3 sizes=1,4,16 setup=1 photos=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs) runs=${2:?--runs needs a number}; shift 2 ;;
    --sizes) sizes=${2:?--sizes needs a list}; shift 2 ;;
    --no-setup) setup=0; shift ;;
    -h|--help) sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "$script: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) photos+=("$(realpath "$1")"); shift ;;
  esac
done
[[ "$runs" =~ ^[1-9][0-9]*$ ]] || { echo "$script: --runs must be a positive integer" >&2; exit 2; }
[[ "$sizes" =~ ^(1|4|16)(,(1|4|16))*$ ]] || { echo "$script: --sizes takes 1, 4 and 16, comma-separated" >&2; exit 2; }
shared=${DARKROOM_SHARED_DIR:-$repo/../shared}
[[ ${#photos[@]} -gt 0 ]] || photos=("$shared/hdr/oei_GoldenGate.exr")
for p in "${photos[@]}"; do [[ -f $p ]] || { echo "$script: no photograph $p" >&2; exit 1; }; done

if [[ $setup -eq 1 ]]; then tools/setup.sh --bench; fi
bench_require_tools luminance-hdr-cli oiiotool
bench_build tonemap
tm="$bin/tonemap"
bench_workdir "images and outputs"
export QT_QPA_PLATFORM=offscreen  # luminance-hdr-cli is a Qt program
echo "load average (1 min) at start: $(load) on $(nproc) cores; commit $(git -C "$repo" rev-parse --short HEAD)"

# seconds COMMAND...: wall time of one run (the shell's microsecond clock), output discarded.
seconds() {
  local t0=$EPOCHREALTIME
  "$@" >/dev/null 2>&1 || { echo fail; return; }
  awk -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.3f", b - a }'
}
# timed COMMAND...: "wall cpu" of one run: the shell's microsecond clock, and user + system CPU
# seconds (GNU time), output discarded.
timed() {
  local t0=$EPOCHREALTIME
  /usr/bin/time -f '%U %S' -o cpu.txt "$@" >/dev/null 2>&1 || { echo "fail fail"; return; }
  awk -v a="$t0" -v b="$EPOCHREALTIME" '{ printf "%.3f %.2f\n", b - a, $1 + $2 }' cpu.txt
}
least() { tr ' ' '\n' | grep -v '^$' | sort -g | head -n 1; }
mb() { awk -v b="$(stat -c %s "$1")" 'BEGIN { printf "%.2f", b / 1e6 }'; }
rows=()
for photo in "${photos[@]}"; do
  name=$(basename "${photo%.*}")
  read -r w0 h0 < <(oiiotool --info "$photo" | sed -E 's/.*: *([0-9]+) x +([0-9]+).*/\1 \2/')
  for s in ${sizes//,/ }; do
    mpx=$([[ $s == 1 ]] && echo 1.1 || { [[ $s == 4 ]] && echo 4.2 || echo 16.8; })
    read -r w h < <(awk -v w=$w0 -v h=$h0 -v m=$mpx 'BEGIN { k = sqrt(m * 1e6 / (w * h)); printf "%d %d\n", w * k + 0.5, h * k + 0.5 }')
    oiiotool "$photo" --ch R,G,B --resize:filter=triangle ${w}x${h} -d float -o in.exr
    echo
    echo "== $name at ${w}x${h} ($(awk -v p=$((w * h)) 'BEGIN { printf "%.1f", p / 1e6 }') Mpx), $runs runs each, alternated"
    for op in reinhard drago durand; do
      peer_op=$([[ $op == reinhard ]] && echo reinhard02 || echo $op)
      ours="" peer="" former="" loads="" ours_cpu="" former_cpu=""
      for ((r = 0; r < runs; ++r)); do
        read -r t c < <(timed "$tm" in.exr --op $op -o ours.png); ours+=" $t" ours_cpu+=" $c"
        peer+=" $(seconds luminance-hdr-cli -l in.exr --tmo $peer_op -o peer.png)"
        read -r t c < <(timed "$tm" in.exr --op $op --png-filter avg -o former.png); former+=" $t" former_cpu+=" $c"
        loads+=" $(load)"
      done
      o=$(least <<<"$ours") p=$(least <<<"$peer") f=$(least <<<"$former")
      oc=$(least <<<"$ours_cpu") fc=$(least <<<"$former_cpu")
      same=$(oiiotool --diff ours.png former.png >/dev/null 2>&1 && echo identical || echo DIFFERENT)
      r=$(ratio "$p" "$o")
      echo "  $op: ours$ours | luminance-hdr-cli$peer | ours --png-filter avg$former s; CPU s ours$ours_cpu | avg$former_cpu (load$loads)"
      rows+=("$name|${w}x${h}|$op|$o|$p|$r|$(verdict "$r" ge 1.5)|$f|$(ratio "$p" "$f")|$oc / $fc|$(mb ours.png) / $(mb former.png) / $(mb peer.png)|$same|${loads# }")
    done
  done
done

echo
echo "== summary: minimum of $runs runs (s); ratio = luminance-hdr-cli / tonemap; CPU s and sizes MB (ours / ours --png-filter avg [/ peer])"
echo "| photograph | size | operator | tonemap | luminance-hdr-cli | ratio | >= 1.5x | tonemap --png-filter avg | its ratio | CPU s | PNG sizes | pixels | load average |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for row in "${rows[@]}"; do echo "| ${row//|/ | } |"; done
echo
echo "load average (1 min) at the end: $(load) on $(nproc) cores"
