#!/usr/bin/env bash
# Renders SCENE as PARTS partial renders in parallel (disjoint --sample-offset ranges of one
# seed, SPP samples per pixel in all) and merges them exactly with exrmerge into OUT.exr.
# The parts stay in OUT.parts/ (beside OUT.exr, as darkroom-submit keeps them) with the albedo
# and normal AOVs, so that `denoise OUT.parts/part_*.exr -o clean.exr` can split them into its
# two halves (PARTS >= 2; an even PARTS gives halves of equal samples).
# Usage: tools/render_parts.sh SCENE.xml PARTS SPP OUT.exr [render options, e.g. -D res=512]
#   (--aov LIST among them replaces the default --aov albedo,normal)
# Environment: BUILD (default build) = the build folder with bin/render and bin/exrmerge;
#              SEED (default 0); KEEP_PARTS=0 removes the parts after the merge.
set -euo pipefail

if [[ $# -lt 4 ]]; then
  echo "usage: $0 SCENE.xml PARTS SPP OUT.exr [render options...]" >&2
  exit 2
fi
scene=$1 parts=$2 spp=$3 out=$4
shift 4
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-$root/build}
seed=${SEED:-0}
render=$build/bin/render
exrmerge=$build/bin/exrmerge
for tool in "$render" "$exrmerge"; do
  [[ -x $tool ]] || { echo "render_parts: $tool is not built" >&2; exit 1; }
done
[[ $parts =~ ^[1-9][0-9]*$ ]] || { echo "render_parts: PARTS '$parts' is not a positive integer" >&2; exit 2; }
[[ $spp =~ ^[1-9][0-9]*$ ]] || { echo "render_parts: SPP '$spp' is not a positive integer" >&2; exit 2; }
(( parts <= spp )) || { echo "render_parts: more PARTS ($parts) than SPP ($spp)" >&2; exit 2; }

# The parts share the cores; each gets its share of threads (the image does not depend on it).
cores=$(nproc)
threads=$(( cores / parts > 0 ? cores / parts : 1 ))
out_dir=$(dirname "$out")
mkdir -p "$out_dir"
work=$(mktemp -d "$out_dir/.render_parts.XXXXXX")
trap 'rm -rf "$work"' EXIT
aov=(--aov albedo,normal)
for option in "$@"; do [[ $option == --aov ]] && aov=(); done

pids=() files=()
offset=0
for (( i = 0; i < parts; i++ )); do
  # Split SPP as evenly as possible: the first SPP % PARTS parts take one sample more.
  n=$(( spp / parts + (i < spp % parts ? 1 : 0) ))
  file=$work/part_$i.exr
  files+=("$file")
  "$render" "$scene" --spp "$n" --sample-offset "$offset" --seed "$seed" --threads "$threads" -q \
    -o "$file" "${aov[@]}" "$@" &
  pids+=($!)
  offset=$(( offset + n ))
done
status=0
for pid in "${pids[@]}"; do
  wait "$pid" || status=1
done
if (( status != 0 )); then
  echo "render_parts: a partial render failed (parts kept in $work)" >&2
  trap - EXIT
  exit 1
fi
"$exrmerge" "${files[@]}" -o "$out"
if [[ ${KEEP_PARTS:-1} == 1 ]]; then
  kept=${out%.exr}.parts
  # A previous run's parts would mix with these: they go first.
  [[ -d $kept ]] && rm -f "$kept"/part_*.exr && rmdir "$kept"
  chmod 755 "$work"
  mv "$work" "$kept"
  echo "render_parts: $parts parts, $spp samples per pixel -> $out (parts in $kept/)"
else
  echo "render_parts: $parts parts, $spp samples per pixel -> $out"
fi
