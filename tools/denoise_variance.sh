#!/usr/bin/env bash
# How honest is each estimate of a render's noise that denoise could use? Per scene and sample
# count, the variance of the mean that each estimate predicts, summed over the image with
# relMSE's weights, against the squared error the mean really has (against a converged two-seed
# reference, its own share subtracted), over several seeds: from the halves' difference and from
# the moment2 channels (what one merged file offers); and the relMSE of denoise on each kind of
# halves under each --variance estimate. Rows of earlier runs for other scenes are kept.
#   sobol-halves   samples [0, N/2) and [N/2, N) of one Sobol sequence (contiguous parts)
#   sobol-evenodd  even and odd samples (N parts of 1 sample, interleaved into the halves)
#   two-seeds      [0, N/2) of two seeds (merged, the image is their mean: other noise)
#   independent    contiguous halves under --sampler independent (the control: honest by
#                  construction)
# A benchmark, not a test. Prints a table; writes OUT/variance.tsv.
#
# Usage: tools/denoise_variance.sh [--res 128] [--spps "16 64"] [--seeds 4] [--ref-spp 8192]
#          [--only NAME] [--out DIR]
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
res=128 spps="16 64" seeds=4 ref_spp=8192 only="" out="$repo/out/denoise_variance"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --res) res=$2; shift 2 ;;
    --spps) spps=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --ref-spp) ref_spp=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    -h|--help) sed -n '2,18p' "$0"; exit 0 ;;
    *) echo "denoise_variance: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
build=${BUILD:-$repo/build}
bin=$build/bin
for tool in render exrmerge denoise denoise_quality; do
  [[ -x $bin/$tool ]] || { echo "denoise_variance: $bin/$tool is not built" >&2; exit 1; }
done
mkdir -p "$out"
tsv=$out/variance.tsv
[[ -f $tsv ]] || echo -e "scene\tspp\tseed\thalves\tmeasured\thalves_ratio\tmoments_ratio\traw\tdenoised_halves\tdenoised_moments\tdenoised_scaled" > "$tsv"

# name|scene|defines (the chart's scenes, at --res)
scenes=(
  "cornell|scenes/cornell_box.xml|-D res=$res"
  "veach_mis|scenes/veach_mis.xml|-D res=$res"
  "bathroom|scenes/bathroom.xml|-D res=$res -D height=$((res * 3 / 4))"
)

render() {  # render SCENE DEFINES SAMPLER SEED OFFSET SPP OUT
  # shellcheck disable=SC2086
  "$bin/render" "$repo/$1" $2 --sampler "$3" --seed "$4" --sample-offset "$5" --spp "$6" \
    --aov albedo,normal -q -o "$7"
}
quality() { "$bin/denoise_quality" "$@"; }
field() { awk -v k="$1" '{for (i = 1; i < NF; i += 2) if ($i == k) print $(i + 1)}'; }

for entry in "${scenes[@]}"; do
  IFS='|' read -r name scene defines <<< "$entry"
  [[ -n $only && $only != "$name" ]] && continue
  dir=$out/$name
  mkdir -p "$dir"
  sed -i "/^$name\t/d" "$tsv"
  # The reference: two seeds of ref_spp / 2 samples each.
  for s in 1000 1001; do
    [[ -f $dir/ref_$s.exr ]] || render "$scene" "$defines" sobol "$s" 0 $((ref_spp / 2)) "$dir/ref_$s.exr"
  done
  ref=("$dir/ref_1000.exr" "$dir/ref_1001.exr")
  for spp in $spps; do
    half=$((spp / 2))
    for (( seed = 1; seed <= seeds; seed++ )); do
      w=$dir/s$spp-$seed
      mkdir -p "$w"
      row() {  # KIND HALF_A HALF_B IMAGE: the check, then denoise of the halves per estimate
        local kind=$1 a=$2 b=$3 image=$4 check line v
        check=$(quality "$image" "${ref[@]}" --variance-check "$a" "$b")
        line="$name\t$spp\t$seed\t$kind\t$(field measured <<< "$check")"
        line+="\t$(field halves_ratio <<< "$check")\t$(field moments_ratio <<< "$check")"
        line+="\t$(quality "$image" "${ref[@]}" | field relmse)"
        for v in halves moments scaled-moments; do
          # denoise refuses --variance moments on sobol parts (docs/denoise.md): "-".
          if "$bin/denoise" "$a" "$b" --variance "$v" -o "$w/$kind.$v.exr" -q --force \
            --allow-overlap --allow-gaps 2>/dev/null; then
            line+="\t$(quality "$w/$kind.$v.exr" "${ref[@]}" | field relmse)"
          else
            line+="\t-"
          fi
        done
        echo -e "$line" >> "$tsv"
      }
      # Sobol, one sequence, contiguous halves.
      render "$scene" "$defines" sobol "$seed" 0 "$half" "$w/a.exr"
      render "$scene" "$defines" sobol "$seed" "$half" "$half" "$w/b.exr"
      "$bin/exrmerge" "$w/a.exr" "$w/b.exr" -o "$w/ab.exr"
      row sobol-halves "$w/a.exr" "$w/b.exr" "$w/ab.exr"
      # Even and odd samples of the same sequence.
      evens=() odds=()
      for (( j = 0; j < spp; j++ )); do
        render "$scene" "$defines" sobol "$seed" "$j" 1 "$w/one_$j.exr"
        if (( j % 2 == 0 )); then evens+=("$w/one_$j.exr"); else odds+=("$w/one_$j.exr"); fi
      done
      "$bin/exrmerge" "${evens[@]}" -o "$w/even.exr" --allow-gaps 2>/dev/null
      "$bin/exrmerge" "${odds[@]}" -o "$w/odd.exr" --allow-gaps 2>/dev/null
      row sobol-evenodd "$w/even.exr" "$w/odd.exr" "$w/ab.exr"
      rm -f "$w"/one_*.exr
      # Two seeds, [0, N/2) each.
      render "$scene" "$defines" sobol $((seed + 500)) 0 "$half" "$w/c.exr"
      "$bin/exrmerge" "$w/a.exr" "$w/c.exr" -o "$w/ac.exr" --force --allow-overlap 2>/dev/null
      row two-seeds "$w/a.exr" "$w/c.exr" "$w/ac.exr"
      # The control: independent samples, contiguous halves.
      render "$scene" "$defines" independent "$seed" 0 "$half" "$w/ia.exr"
      render "$scene" "$defines" independent "$seed" "$half" "$half" "$w/ib.exr"
      "$bin/exrmerge" "$w/ia.exr" "$w/ib.exr" -o "$w/iab.exr"
      row independent "$w/ia.exr" "$w/ib.exr" "$w/iab.exr"
    done
  done
done

# Per scene, spp and kind of halves: the estimates' ratio to the measured error (ratio of sums
# over seeds), the raw and denoised relMSE (means over seeds).
awk -F'\t' 'NR > 1 { k = $1 "\t" $2 "\t" $4; m[k] += $5; h[k] += $5 * $6; o[k] += $5 * $7;
    raw[k] += $8; dh[k] += $9; dm[k] += $10; ds[k] += $11; n[k]++ }
  END { printf "scene\tspp\tkind\thalves/measured\tmoments/measured\traw\tdenoised:halves\tmoments\tscaled-moments\n";
        for (k in m) printf "%s\t%.3f\t%.3f\t%.4g\t%.4g\t%.4g\t%.4g\n", k, h[k] / m[k], o[k] / m[k],
          raw[k] / n[k], dh[k] / n[k], dm[k] / n[k], ds[k] / n[k] }' "$tsv" |
  sort -t$'\t' -k1,1 -k2,2n -k3,3 | column -t -s$'\t'
echo "denoise_variance: $(uptime)"
