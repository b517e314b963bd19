#!/usr/bin/env bash
# Fresh machine -> every test: installs dependencies, builds Release into build/, runs ctest; then
# the part of the suite that hostile files reach most directly — image readers and writers, the
# EXR header checks, exrmerge end to end (the four test binaries below) — again under
# AddressSanitizer, UndefinedBehaviorSanitizer and LeakSanitizer (the asan preset, build-asan/).
# The Release suite includes the label `cluster` (darkroom-submit on a one-node Slurm cluster the
# tests bring up themselves, tools/slurm_local.sh, and through GNU parallel; ~2 min).
# Extra arguments go to the Release ctest (e.g. tools/test.sh -L slow for the long checks).
#   tools/test.sh --asan-all   the whole default suite under the sanitizers instead of the part
#                              (measured clean here: 272 tests in 4.7 min, after a ~7-min build)
set -euo pipefail
cd "$(dirname "$0")/.."
asan_all=0
if [[ "${1:-}" == "--asan-all" ]]; then asan_all=1; shift; fi
tools/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j 2
ctest --preset release "$@"

cmake --preset asan >/dev/null
if [[ $asan_all == 1 ]]; then
  cmake --build --preset asan -j 2
  ctest --preset asan
else
  part=(common_unit_test common_codecs_test merge_test exrmerge_cli_test denoise_test)
  cmake --build --preset asan -j 2 --target "${part[@]}"
  # As the asan test preset sets them (CMakePresets.json): OpenImageIO's one known leak suppressed.
  export LSAN_OPTIONS="suppressions=$PWD/tools/lsan.supp" UBSAN_OPTIONS=print_stacktrace=1
  for test in "${part[@]}"; do
    echo "== $test under ASan + UBSan + LSan"
    "build-asan/tests/$test" --gtest_brief=1
  done
fi
