#!/usr/bin/env bash
# Mitsuba 3's render-test suite (mitsuba-data's tests/scenes, judged as Mitsuba's
# src/render/tests/test_renders.py judges them): every surface scene rendered with the
# independent sampler at spp = 2e6 / pixels of its reference and Mitsuba 3's uniform choice of
# emitters (render --light-selection uniform: Mitsuba's noise, which the test's variance is),
# compared by `exrcompare --mitsuba`
# (X, Y, Z; variance floored at 1e-4; two-sided z-test Sidak-corrected at 1%; pass at >= 99.75%
# of the pixel channels) with the rgb variant's refs/NAME_ref_rgb.exr and its _var.exr, where
# NAME is the scene file's name without its _INTEGRATOR suffix. Prints one table row per scene:
# pass fraction, mean ratio ours / reference (sums over all pixel channels, X, Y, Z) with its
# standard error (from the reference's variance and our sample count), result.
# The participating_media folder is left out (render refuses media in one line).
#
# Usage: tools/mitsuba_suite.sh [MITSUBA_DATA_DIR] [--only REGEX] [--outdir DIR] [--bin DIR]
#   MITSUBA_DATA_DIR  a copy of mitsuba-data, holding tests/scenes/ and common/ (default: the
#                     environment's MITSUBA_DATA_DIR); exit 77 (skipped) when it has no scenes
#   --only            only the scenes whose path under tests/scenes matches this extended regex
#   --outdir          renders and logs (default build/mitsuba_suite)
#   --bin             the folder holding render and exrcompare (default: build/bin, built first)
# Exit status: 0 when every scene passes, 1 when one fails or is refused, 2 usage error,
# 77 without the data.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)

data=${MITSUBA_DATA_DIR:-} only='' outdir=$repo/build/mitsuba_suite bin=''
while [[ $# -gt 0 ]]; do
  case "$1" in
    --only) only=$2; shift 2 ;;
    --outdir) outdir=$2; shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    -h|--help) sed -n '2,21p' "$0"; exit 0 ;;
    -*) echo "mitsuba_suite: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) data=$1; shift ;;
  esac
done
if [[ -z "$data" || ! -d "$data/tests/scenes" ]]; then
  echo "mitsuba_suite: skipped: no mitsuba-data copy (tests/scenes) at '${data:-<unset>}'" \
    "(give MITSUBA_DATA_DIR)"
  exit 77
fi
command -v iinfo >/dev/null || { echo "mitsuba_suite: needs iinfo (tools/setup.sh)" >&2; exit 2; }
if [[ -z "$bin" ]]; then
  (cd "$repo" && cmake --preset release >/dev/null &&
    cmake --build --preset release -j2 --target render exrcompare >/dev/null)
  bin=$repo/build/bin
fi
bin=$(cd "$bin" && pwd) data=$(cd "$data" && pwd)
mkdir -p "$outdir"
outdir=$(cd "$outdir" && pwd)
scenes=$data/tests/scenes

printf '| scene | pass fraction | mean ratio ± its standard error | result |\n|---|---|---|---|\n'
total=0 passed=0
while IFS= read -r scene; do
  rel=${scene#"$scenes"/}
  [[ "$rel" == participating_media/* ]] && continue
  [[ -n "$only" && ! "$rel" =~ $only ]] && continue
  stem=$(basename "$scene" .xml)
  name=${stem%_*}  # test_foo_path -> test_foo
  ref=$(dirname "$scene")/refs/${name}_ref_rgb.exr var=$(dirname "$scene")/refs/${name}_ref_rgb_var.exr
  id=${rel%.xml}
  log=$outdir/${id//\//_}.log out=$outdir/${id//\//_}.exr
  total=$((total + 1))
  if [[ ! -f "$ref" || ! -f "$var" ]]; then
    printf '| %s | | | no reference |\n' "$id"
    continue
  fi
  # "NAME.exr : W x H, 3 channel, ..." -> W * H pixels, as Mitsuba's dr.prod(ref_bmp.size()).
  read -r width height < <(iinfo "$ref" | sed -E 's/.*: *([0-9]+) x +([0-9]+),.*/\1 \2/')
  spp=$((2000000 / (width * height)))
  if ! (cd "$(dirname "$scene")" && "$bin/render" "$scene" --spp "$spp" --sampler independent \
        --light-selection uniform \
        --seed 0 -q -o "$out") >"$log" 2>&1; then
    # render's one-line error, "render: FILE:LINE: why", with the data folder left out.
    reason=$(grep '^render: ' "$log" | tail -1 | sed -E "s|^render: (error: )?||; s|$scenes/||g; s|$data/||g" |
      cut -c1-140 | sed -E 's/\|/\\|/g' || true)
    printf '| %s | | | refused: %s |\n' "$id" "${reason:-render failed (see $log)}"
    continue
  fi
  status=0
  "$bin/exrcompare" --mitsuba "$out" "$ref" --reference-variance "$var" >>"$log" 2>&1 || status=$?
  verdict=$(grep -E '^(PASS|FAIL): ' "$log" | tail -1 || true)
  if [[ $status -gt 1 || -z "$verdict" ]]; then
    printf '| %s | | | compare error (see %s) |\n' "$id" "$log"
    continue
  fi
  fraction=$(sed -E 's/.*pass \(([0-9.]+%).*/\1/' <<<"$verdict")
  ratio=$(sed -E 's/.*mean ratio ([0-9.eE+-]+|nan|inf) \+- ([0-9.eE+-]+|nan|inf).*/\1 ± \2/' <<<"$verdict")
  if [[ $status -eq 0 ]]; then
    passed=$((passed + 1))
    printf '| %s | %s | %s | pass |\n' "$id" "$fraction" "$ratio"
  else
    printf '| %s | %s | %s | fail |\n' "$id" "$fraction" "$ratio"
  fi
done < <(find "$scenes" -mindepth 2 -maxdepth 2 -name '*.xml' | LC_ALL=C sort)
echo
echo "$passed of $total scenes pass (spp = 2e6 / pixels, independent sampler; logs in $outdir)"
[[ $passed -eq $total ]]
