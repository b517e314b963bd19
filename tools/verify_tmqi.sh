#!/usr/bin/env bash
# Holds tonemap's TMQI (tonemap/tmqi.h) against the authors' reference implementation, run in GNU
# Octave. A verification script, not a test: the reference code is not part of Darkroom (its
# licence allows no adaptation), so the user names their own copy of it, and this script only runs
# it. It prints, per HDR image and picture, our Q, S, N, the reference's, and their differences,
# then the largest |difference| per image and overall; it exits 1 when any exceeds --tolerance.
#
# Usage: tools/verify_tmqi.sh --reference TMQI.m [--size WxH] [--tolerance T] [--no-setup] [HDR...]
#   --reference F  the authors' TMQI.m (Yeganeh & Wang's TMQI version 1.0)
#   --size WxH     resize every HDR to WxH first (oiiotool, triangle filter); default: as they are
#   --tolerance T  the largest |ΔQ|, |ΔS|, |ΔN| accepted (default 1e-3)
#   --no-setup     skip tools/setup.sh --bench (octave, its image and statistics packages, the peers)
#   HDR...         default: the photographs of ../shared/hdr that OpenImageIO reads as RGB
# Environment: BUILD_DIR as for the benchmarks; DARKROOM_SHARED_DIR as for the tests.
#
# Pictures scored per HDR: tonemap --op all (scored by --tmqi while written, and again by
# --tmqi-of from the files: the two must agree exactly), luminance-hdr-cli's durand, drago and
# reinhard02 at their defaults, and pfstmo's durand02 and drago03 (pfsgamma 2.2, 8-bit PNG by
# pfsoutimgmagick). Every tool reads the same float EXR (negative samples set to 0), and Octave an
# uncompressed scanline copy of it written by oiiotool (a reader for it is written here). Octave's
# image package no longer has blkproc, which the reference calls: a stand-in written here follows
# MATLAB's documented blkproc (blocks from the top-left corner, zero padding of partial blocks,
# output cropped to the image's size).
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
script=verify_tmqi.sh
cd "$repo"
source tools/bench/bench_lib.sh

reference="" size="" tolerance=1e-3 setup=1 inputs=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --reference) reference=${2:?--reference needs the path of TMQI.m}; shift 2 ;;
    --size) size=${2:?--size needs WxH}; shift 2 ;;
    --tolerance) tolerance=${2:?--tolerance needs a number}; shift 2 ;;
    --no-setup) setup=0; shift ;;
    -h|--help) sed -n '2,25p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "$script: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) inputs+=("$(realpath "$1")"); shift ;;
  esac
done
[[ -f "$reference" ]] || { echo "$script: --reference TMQI.m is required (the authors' code is not part of Darkroom)" >&2; exit 2; }
reference=$(realpath "$reference")
[[ -z "$size" || "$size" =~ ^[0-9]+x[0-9]+$ ]] || { echo "$script: --size must be WxH" >&2; exit 2; }
shared=${DARKROOM_SHARED_DIR:-$repo/../shared}
if [[ ${#inputs[@]} -eq 0 ]]; then
  for f in ph_forest.exr ph_quarry_01_1k.hdr ph_moonless_golf_1k.hdr ph_venice_sunset_1k.hdr \
           oei_MtTamWest.exr oei_Desk.exr oei_CandleGlass.exr oei_Cannon.exr oei_GoldenGate.exr \
           exr_comp_none.exr; do
    [[ -f "$shared/hdr/$f" ]] && inputs+=("$shared/hdr/$f")
  done
fi
[[ ${#inputs[@]} -gt 0 ]] || { echo "$script: no HDR images (../shared/hdr is absent and none were named)" >&2; exit 1; }

if [[ $setup -eq 1 ]]; then tools/setup.sh --bench; fi
bench_require_tools octave oiiotool luminance-hdr-cli pfsin pfstmo_durand02 pfstmo_drago03 pfsout
bench_build tonemap
tm="$bin/tonemap"
bench_workdir "converted HDRs, pictures, Octave scripts"
export QT_QPA_PLATFORM=offscreen  # luminance-hdr-cli is a Qt program
echo "load average (1 min) at start: $(load) on $(nproc) cores"

cp "$reference" TMQI.m
cat > blkproc.m <<'EOF'
% MATLAB's blkproc as documented: FUN on each distinct M-by-N block from the top-left corner, a
% partial block padded with zeros, the result cropped to the size of A.
function b = blkproc(a, block, fun)
  [m, n] = size(a);
  mm = m + mod(-m, block(1)); nn = n + mod(-n, block(2));
  padded = zeros(mm, nn); padded(1:m, 1:n) = a;
  b = zeros(mm, nn);
  for i = 1:block(1):mm
    for j = 1:block(2):nn
      rows = i:i + block(1) - 1; cols = j:j + block(2) - 1;
      b(rows, cols) = fun(padded(rows, cols));
    end
  end
  b = b(1:m, 1:n);
end
EOF
cat > read_exr.m <<'EOF'
% R, G, B of an uncompressed scanline EXR of float channels (oiiotool --compression none -d float)
% as an H-by-W-by-3 array: the header's channel list and data window, then one block per row.
function img = read_exr(path)
  f = fopen(path, 'rb', 'ieee-le');
  if fread(f, 1, 'uint32') ~= 20000630, error('%s: not an EXR', path); end
  fread(f, 1, 'uint32');  % version and flags
  names = {}; window = []; compression = -1;
  while true
    name = read_string(f);
    if isempty(name), break; end
    type = read_string(f); bytes = fread(f, 1, 'int32'); start = ftell(f);
    if strcmp(name, 'channels')
      while true
        channel = read_string(f);
        if isempty(channel), break; end
        pixel_type = fread(f, 1, 'int32'); fread(f, 12, 'uint8');
        if pixel_type ~= 2, error('%s: channel %s is not float', path, channel); end
        names{end + 1} = channel;
      end
    elseif strcmp(name, 'dataWindow')
      window = fread(f, 4, 'int32');
    elseif strcmp(name, 'compression')
      compression = fread(f, 1, 'uint8');
    end
    fseek(f, start + bytes, 'bof');
  end
  if compression ~= 0, error('%s: compressed', path); end
  w = window(3) - window(1) + 1; h = window(4) - window(2) + 1;
  fread(f, h, 'uint64');  % the offset table: the rows follow in order
  img = zeros(h, w, 3);
  planes = containers.Map({'R', 'G', 'B'}, {1, 2, 3});
  for r = 1:h
    y = fread(f, 1, 'int32') - window(2) + 1; fread(f, 1, 'int32');
    for c = 1:numel(names)
      row = fread(f, w, 'float32');
      if isKey(planes, names{c}), img(y, :, planes(names{c})) = row; end
    end
  end
  fclose(f);
end

function s = read_string(f)
  s = '';
  while true
    c = fread(f, 1, 'uint8');
    if c == 0, break; end
    s(end + 1) = char(c);
  end
end
EOF
cat > score.m <<'EOF'
% score(HDR.exr, pictures...): one line "picture Q S N" per picture.
function score(hdr_path, varargin)
  pkg load image statistics
  hdr = read_exr(hdr_path);
  hdr(hdr < 0) = 0;  % tonemap's default --bad-pixels clamp
  for k = 1:numel(varargin)
    ldr = imread(varargin{k});
    [Q, S, N] = TMQI(hdr, ldr(:, :, 1:3));
    printf('%s %.9f %.9f %.9f\n', varargin{k}, Q, S, N);
  end
end
EOF

declare -A lhdr_ops=([durand]="--tmo durand" [drago]="--tmo drago" [reinhard02]="--tmo reinhard02")
overall=0
summary=()
for src in "${inputs[@]}"; do
  name=$(basename "${src%.*}")
  resize=(); [[ -n "$size" ]] && resize=(--resize:filter=triangle "$size")
  # Negative samples set to 0 first (tonemap's default --bad-pixels would do so; luminance-hdr-cli
  # aborts on them).
  if ! oiiotool "$src" --ch R,G,B "${resize[@]}" --clamp:min=0 -d float -o "$name.exr" 2>/dev/null; then
    echo "== $name: skipped (OpenImageIO cannot read it as RGB)"; continue
  fi
  oiiotool "$name.exr" --scanline --compression none -o "$name.raw.exr"
  echo "== $name ($(oiiotool --info "$name.exr" | sed -E 's/.*: *([0-9]+ x *[0-9]+).*/\1/'))"
  "$tm" "$name.exr" --op all -o "$name.png" --tmqi > ours_written.txt
  for op in "${!lhdr_ops[@]}"; do
    luminance-hdr-cli -l "$name.exr" ${lhdr_ops[$op]} -o "$name.lhdr_$op.png" >/dev/null 2>&1 ||
      { echo "  luminance-hdr-cli $op failed"; rm -f "$name.lhdr_$op.png"; }
  done
  for op in durand02 drago03; do
    { pfsin "$name.exr" | pfstmo_$op | pfsgamma -g 2.2 |
      pfsoutimgmagick --bit-depth 8 "$name.pfstmo_$op.png"; } >/dev/null 2>&1 ||
      { echo "  pfstmo_$op failed"; rm -f "$name.pfstmo_$op.png"; }
  done
  pictures=($(ls "$name".*.png))
  "$tm" "$name.exr" --tmqi-of "${pictures[@]}" > ours_files.txt || { echo "  tonemap --tmqi-of failed"; overall=1; }
  # --tmqi while writing and --tmqi-of on the written files must print the same scores.
  if ! diff <(sort ours_written.txt) <(grep -F -f <(cut -d: -f1 ours_written.txt) ours_files.txt | sort) >/dev/null; then
    echo "  MISMATCH: --tmqi and --tmqi-of disagree on our own outputs"; overall=1
  fi
  octave --no-gui --quiet --eval "score('$name.raw.exr', $(printf "'%s'," "${pictures[@]}" | sed 's/,$//'))" > theirs.txt 2>octave.err || {
    echo "  octave failed: $(tail -n 3 octave.err)"; overall=1; continue; }
  printf "  %-34s %9s %9s %9s   %9s %9s %9s   %8s %8s %8s\n" picture "Q ours" "S ours" "N ours" "Q ref" "S ref" "N ref" "|dQ|" "|dS|" "|dN|"
  result=$(awk -v tol="$tolerance" '
    function abs(v) { return v < 0 ? -v : v }
    FNR == NR { sub(/:$/, "", $1); for (i = 2; i <= 4; ++i) { split($i, kv, "="); ours[$1, i] = kv[2] } next }
    {
      dq = abs(ours[$1, 2] - $2); ds = abs(ours[$1, 3] - $3); dn = abs(ours[$1, 4] - $4)
      printf "  %-34s %9.6f %9.6f %9.6f   %9.6f %9.6f %9.6f   %8.1e %8.1e %8.1e\n", $1, ours[$1, 2], ours[$1, 3], ours[$1, 4], $2, $3, $4, dq, ds, dn
      if (dq > mq) mq = dq; if (ds > ms) ms = ds; if (dn > mn) mn = dn
    }
    END { printf "MAX %.1e %.1e %.1e %d\n", mq, ms, mn, (mq > tol || ms > tol || mn > tol) }' \
    <(sed 's/TMQI //' ours_files.txt) theirs.txt)
  echo "$result" | grep -v '^MAX'
  read -r _ mq ms mn bad <<< "$(echo "$result" | grep '^MAX')"
  summary+=("$(printf "%-24s max |dQ| %s  |dS| %s  |dN| %s  %s" "$name" "$mq" "$ms" "$mn" "$([[ $bad == 1 ]] && echo MISS || echo ok)")")
  [[ $bad == 1 ]] && overall=1
done
echo
echo "== summary (tolerance $tolerance; load average now $(load))"
printf '%s\n' "${summary[@]}"
exit $overall
