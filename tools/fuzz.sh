#!/usr/bin/env bash
# Builds the libFuzzer targets (preset fuzz: clang, ASan + UBSan, into build-fuzz/) and runs each
# for a stated time, from the seeds of tools/fuzz_seeds.sh plus the corpus earlier runs kept.
# Usage: tools/fuzz.sh [SECONDS per target, default 180] [TARGET...]   (default: every target)
#        FUZZ_JOBS=2 tools/fuzz.sh ...   runs two targets at a time (default 1: the machine is shared)
#        FUZZ_CPU_SECONDS=1800 tools/fuzz.sh ...  stops each target after that much CPU time instead
#          of SECONDS of wall time (a nice'd target on a busy machine gets a fraction of a core)
#        FUZZ_NICE=19 (default 10): the priority the targets run at. A nice value ranks processes
#          only within one scheduling group, and with the kernel's autogroup (Debian's default)
#          every session is a group with an equal share: nice'd targets started from a shell took
#          half the machine from any other session. Started as its own session (`setsid
#          tools/fuzz.sh ...`), the script gives its group the same niceness, so the targets
#          really take only idle CPU.
# Prints per target: wall and CPU seconds, executions, executions/s, corpus size, peak RSS, and the
# findings. Exits non-zero on any crash, leak, timeout or out-of-memory; the reproducer is kept in
# build-fuzz/artifacts/<target>/ (replay: build-fuzz/fuzz/<target> FILE).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
seconds=${1:-180}
shift || true
build=$root/build-fuzz
all_targets=(fuzz_scene fuzz_ply fuzz_obj fuzz_serialized fuzz_exr_part fuzz_image_read fuzz_tonemap_options)
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=("${all_targets[@]}")

tools/setup.sh --fuzz
cmake --preset fuzz > /dev/null
# The programs make seeds (partial renders, images in every format).
cmake --build --preset fuzz -j 2 --target darkroom_fuzzers render exrmerge tonemap hdrgen
tools/fuzz_seeds.sh "$build"

# Largest input per target: a scene with its meshes, a small image (larger ones only decode more
# pixels, and slow the search down), a few lines of options.
max_len() {
  case $1 in
    fuzz_image_read | fuzz_exr_part) echo 65536 ;;
    fuzz_tonemap_options) echo 4096 ;;
    *) echo 65536 ;;
  esac
}

# Sends SIGINT (libFuzzer prints its final statistics and exits) once PID has used SECONDS of CPU.
stop_after_cpu() {
  local pid=$1 budget=$2 ticks
  ticks=$(getconf CLK_TCK)
  while [[ -r /proc/$pid/stat ]]; do
    # Fields 14 and 15 of /proc/PID/stat: user and system time in clock ticks (the name, field 2,
    # has no spaces here).
    local used
    used=$(awk -v t="$ticks" '{print int(($14 + $15) / t)}' "/proc/$pid/stat" 2> /dev/null) || break
    [[ $used -ge $budget ]] && { kill -INT "$pid" 2> /dev/null; break; }
    sleep 5
  done
}

run_one() {
  local t=$1 log=$build/logs/$1.log
  mkdir -p "$build/corpus/$t" "$build/artifacts/$t" "$build/logs"
  local dict=()
  [[ -f tests/fuzz/$t.dict ]] && dict=(-dict="tests/fuzz/$t.dict")
  # -rss_limit_mb: an input may not need more than 2 GB (ASan's shadow included); -timeout: no
  # single input may take 60 s. The slowest inputs seen take ~3 s of CPU (OpenEXR allocating an
  # attribute of the size a header claims), but libFuzzer's clock is wall time, and a nice'd
  # target on a busy 2-core machine gets a fraction of a core: 10 s gave false timeouts.
  # -malloc_limit_mb (1 TB) and allocator_may_return_null (below): a header may claim a huge
  # image, which our readers allocate lazily (untouched pages cost nothing) and refuse when the
  # data runs out, or whose allocation fails and becomes a UserError (common/exr_parts.cpp,
  # unfilled_image): the RSS limit bounds what is really used, not the size of one malloc, and
  # a failed malloc must throw bad_alloc as it does outside ASan. -max_len bounds inputs.
  local start status=0
  start=$(date +%s.%N)
  local TIMEFORMAT='%U %S'
  local niceness=${FUZZ_NICE:-10} wall_limit=$seconds timeout=60
  # At nice 19 a target gets almost nothing while the machine is busy: wall-clock limits stretch.
  [[ $niceness -ge 15 ]] && timeout=600
  [[ -n ${FUZZ_CPU_SECONDS:-} ]] && wall_limit=$((100 * FUZZ_CPU_SECONDS))
  { time (
      nice -n "$niceness" "$build/fuzz/$t" "$build/corpus/$t" "$build/seeds/$t" "${dict[@]}" \
        -max_total_time="$wall_limit" -rss_limit_mb=2048 -malloc_limit_mb=1048576 -timeout="$timeout" -max_len="$(max_len "$t")" -close_fd_mask=1 \
        -artifact_prefix="$build/artifacts/$t/" -print_final_stats=1 > "$log" 2>&1 &
      pid=$! code=0
      [[ -n ${FUZZ_CPU_SECONDS:-} ]] && stop_after_cpu "$pid" "$FUZZ_CPU_SECONDS" &
      wait "$pid" || code=$?
      # 72: libFuzzer's exit on SIGINT, which stop_after_cpu sends when the budget is spent.
      [[ $code -eq 72 && -n ${FUZZ_CPU_SECONDS:-} ]] && code=0
      exit $code
    ); } 2> "$log.cpu" || status=$?
  local wall cpu execs rate rss found
  wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN {print b - a}')
  cpu=$(awk '{print $1 + $2}' "$log.cpu")
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log" | tail -1)
  # libFuzzer stops at its first finding and names the file it wrote it to (slow-unit-* files
  # are only the slowest inputs so far, not findings).
  found=$(grep -c -E 'Test unit written to .*/(crash|leak|timeout|oom)-' "$log" || true)
  printf '%-22s wall %6.0f s  cpu %6.0f s  execs %10s  %6s exec/s  corpus %5s  rss %5s MB  findings %s%s\n' \
    "$t" "$wall" "$cpu" "${execs:-?}" "${rate:-?}" "$(ls "$build/corpus/$t" | wc -l)" "${rss:-?}" \
    "$found" "$([[ $status -ne 0 ]] && echo " (exit $status; see ${log#"$root"/})")"
  [[ $status -eq 0 && $found -eq 0 ]]
}

# The targets write each input to a file (tests/fuzz/fuzz_support.h): in memory, in a folder of
# this run's own, removed at the end with whatever a crashed target left.
TMPDIR=$(mktemp -d "$([[ -d /dev/shm ]] && echo /dev/shm || echo "${TMPDIR:-/tmp}")/darkroom-fuzz.XXXXXX")
export TMPDIR
trap 'rm -rf "$TMPDIR"' EXIT

# Leaks inside Debian's libraries that are not ours to fix (each explained in the file).
export LSAN_OPTIONS=suppressions=$root/tools/lsan.supp:print_suppressions=0
export ASAN_OPTIONS=allocator_may_return_null=1

if [[ -w /proc/self/autogroup && $(ps -o sid= -p $$ | tr -d ' ') == "$$" ]]; then
  echo "${FUZZ_NICE:-10}" > /proc/self/autogroup  # this session only: the script and its targets
elif [[ -r /proc/self/autogroup ]]; then
  echo "fuzz: not a session of its own: the targets compete with this shell's session as equals" \
    "(start with setsid for FUZZ_NICE to hold across sessions)" >&2
fi

jobs=${FUZZ_JOBS:-1}
failed=0
running=0
for t in "${targets[@]}"; do
  if [[ $running -ge $jobs ]]; then  # a slot frees when any target ends (one may stop early)
    wait -n || failed=1
    running=$((running - 1))
  fi
  run_one "$t" &
  running=$((running + 1))
done
for _ in $(seq "$running"); do wait -n || failed=1; done
if [[ $failed -ne 0 ]]; then
  echo "fuzz: findings above; reproducers in ${build#"$root"/}/artifacts/" >&2
  exit 1
fi
