# Shared pieces of the benchmark scripts (tools/bench_*.sh, tools/chart_local.sh); source it.
# Needs $repo (the repository root) and $script (the script's name, for messages).

# bench_require_tools TOOL...: one line naming the first missing peer, and exit 1.
bench_require_tools() {
  local tool
  for tool in "$@"; do
    command -v "$tool" >/dev/null || { echo "$script: $tool is missing (run tools/setup.sh --bench)" >&2; exit 1; }
  done
}

# bench_build TARGET...: builds the targets in $BUILD_DIR when set, else with the release preset
# into build/; sets build_dir and bin.
bench_build() {
  if [[ -n "${BUILD_DIR:-}" ]]; then
    build_dir=$(cd "$BUILD_DIR" && pwd)
    local where="the folder named by BUILD_DIR"
    [[ $build_dir == "$repo"/* ]] && where="${build_dir#"$repo"/}/ (BUILD_DIR)"
    echo "build: $where, targets $*"
    cmake --build "$build_dir" --target "$@" >/dev/null
  else
    build_dir="$repo/build"
    echo "build: release preset into build/, targets $*"
    cmake --preset release >/dev/null
    cmake --build --preset release --target "$@" >/dev/null
  fi
  bin="$build_dir/bin"
}

# bench_workdir WHAT: a temporary folder, deleted at exit, made the current one.
bench_workdir() {
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  echo "work files ($1): a temporary folder, deleted at exit"
  cd "$work"
}

# The photographs of ../shared/hdr's MANIFEST.tsv that the tone-mapping charts use, as paths, one
# per line, those present only (exr_comp_rle and exr_comp_dwaa_v2 hold exr_comp_none's picture
# again; the synthetic images and the CG render are left out). Usage: bench_default_photos SHARED
bench_default_photos() {
  local f
  for f in ph_quarry_01_1k.hdr ph_venice_sunset_1k.hdr ph_moonless_golf_1k.hdr ph_forest.exr \
           oei_MtTamWest.exr oei_GoldenGate.exr oei_Desk.exr oei_Cannon.exr oei_CandleGlass.exr \
           oei_MtTamNorth.exr oei_Garden.exr exr_comp_none.exr; do
    if [[ -f "$1/hdr/$f" ]]; then echo "$1/hdr/$f"; fi
  done
}

load() { cut -d' ' -f1 /proc/loadavg; }
# Floating-point helpers (awk): ratio a b = a/b with 2 decimals, "n/a" when either is missing.
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (a == "" || b == "" || a == "n/a" || b == "n/a" || b == 0) print "n/a"; else printf "%.2f", a / b }'; }
verdict() {  # verdict RATIO le|ge TARGET
  awk -v r="$1" -v op="$2" -v t="$3" 'BEGIN { if (r == "n/a") print "n/a"; else if ((op == "le" && r <= t) || (op == "ge" && r >= t)) print "PASS"; else print "MISS" }'
}

# timed NAME RUNS COMMAND: median wall and mean user+system CPU time of COMMAND (hyperfine), into
# the caller's associative arrays wall and cpu; prints one line.
timed() {
  local name=$1 n=$2 cmd=$3 before
  before=$(load)
  if hyperfine --style none --runs "$n" --export-csv "$name.csv" "$cmd" >/dev/null 2>"$name.err"; then
    wall[$name]=$(awk -F, 'NR == 2 { printf "%.3f", $4 }' "$name.csv")
    cpu[$name]=$(awk -F, 'NR == 2 { printf "%.3f", $5 + $6 }' "$name.csv")
  else
    wall[$name]=n/a cpu[$name]=n/a
    echo "  $name: the command failed: $(tail -n 1 "$name.err")"
  fi
  printf "  %-22s %9s s wall  %9s s cpu  (%s runs; load %s -> %s)\n" "$name" "${wall[$name]}" "${cpu[$name]}" "$n" "$before" "$(load)"
}
