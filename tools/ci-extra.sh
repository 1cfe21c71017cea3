#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# CI's checks beyond the Release suite (tools/test.sh runs them all when CI=true):
#   format  clang-format: every C++ file changed since .clang-format last changed is formatted
#           and every source file carries its SPDX licence line (tools/spdx.py)
#   asan    the suite's areas in VKT_ASAN_AREAS again, built with AddressSanitizer +
#           UndefinedBehaviorSanitizer (build-asan: -O1, no benchmarks, no Python module; a report
#           or a UB trap fails its case); without the validation layer, which the Release run had
#           on (the host code is checked here). CI's areas: io common runtime selfcheck classify
#           spectral texture (181 cases, 198 s of ctest; the parsers, the runtime, the CPU
#           references of pipelines B and C). VKT_ASAN_AREAS=all runs the whole suite, by hand:
#           grid, mrf, fusion, striper, sim and cli add their test binaries and the longest
#           cases (lavapipe's soft-double pipelines, whole scans at -O1); not timed to the end on
#           2 cores yet, so it stays out of CI, which must stay well under 60 minutes.
#   asan-all  the same build over the whole suite (every test binary, every ctest case): by hand
#           or weekly, not in CI (each full run goes in perf/results/asan-all.md: the build takes
#           1-2 h and ctest ~35 min on the shared 2-core VM under load); VKT_ASAN_JOBS sets
#           ctest's parallelism (default nproc), VKT_ASAN_CTEST_ARGS adds ctest arguments (-R ...)
#   fuzz    every libFuzzer target (tests/fuzz/fuzz_*.cpp, built with clang in build-fuzz) for
#           VKT_FUZZ_SECONDS (default 60) each; a crash prints its input's path and fails
#
#   bash tools/ci-extra.sh                # CI's list: format, asan, fuzz
#   bash tools/ci-extra.sh asan-all       # the whole suite under the sanitizers
#   bash tools/ci-extra.sh fuzz           # one of them
#   VKT_FUZZ_SECONDS=600 bash tools/ci-extra.sh fuzz
# Packages (clang, libclang-rt-14-dev for libFuzzer) come from tools/setup.sh, which runs first.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
jobs=$(nproc)
# The areas whose GoogleTest cases the asan step builds and runs in CI (VKT_ASAN_AREAS=all: the
# whole suite). Measured 2026-12-17 (issue 17) on the shared 2-core VM at load 5-10, cold ccache:
# 45 min wall in all (a first try, stopped, had built 97 objects in 19 min; the run that reused
# them took 25.3 min, 18.5 min of CPU, ctest 198 s). On CI's own 2 cores that is about 15 min
# (its CPU time), so CI (build ~7 + ctest ~5 + fuzz ~5 + asan ~15 min) stays near 32 minutes.
asan_areas="io common runtime selfcheck classify spectral texture"

step_format() {
  # The commit that last changed the style reformatted every file, so "changed since then" is
  # every file whose formatting a later commit could have broken.
  local base
  base=$(git log -1 --format=%H -- .clang-format 2>/dev/null || true)
  bash tools/format.sh --check "${base:-HEAD~1}"
}

step_asan() {
  local dir=${VKT_ASAN_BUILD_DIR:-build-asan} areas targets=() a
  read -r -a areas <<<"${VKT_ASAN_AREAS:-$asan_areas}"
  # -O1: ASan's advice, and the suite's CPU references stay quick enough for CI's time.
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" \
    -DCMAKE_C_FLAGS_DEBUG="-O1 -g1" -DVKT_SANITIZE=ON -DVKT_BUILD_PERF=OFF \
    -DVKT_TEST_VALIDATION=OFF >/dev/null
  if [ "${areas[*]}" = all ]; then
    cmake --build "$dir" -j "$jobs"
    # shellcheck disable=SC2086 # VKT_ASAN_CTEST_ARGS is a list of words on purpose
    (cd "$dir" && ctest --output-on-failure -j "${VKT_ASAN_JOBS:-$jobs}" ${VKT_ASAN_CTEST_ARGS:-})
  else
    for a in "${areas[@]}"; do targets+=("test_$a"); done
    cmake --build "$dir" -j "$jobs" --target "${targets[@]}"
    (cd "$dir" && ctest --output-on-failure -j "$jobs" -L "^($(IFS='|'; echo "${areas[*]}"))\$")
  fi
  bash tools/check-packages.sh "$dir" tools/setup.sh
}

step_asan-all() {
  VKT_ASAN_AREAS=all step_asan
}

step_fuzz() {
  local dir=${VKT_FUZZ_BUILD_DIR:-build-fuzz} seconds=${VKT_FUZZ_SECONDS:-60} targets=() t
  for t in tests/fuzz/fuzz_*.cpp; do targets+=("$(basename "$t" .cpp)"); done
  CC=clang CXX=clang++ cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release -DVKT_FUZZ=ON \
    -DVKT_BUILD_PERF=OFF >/dev/null
  cmake --build "$dir" -j "$jobs" --target "${targets[@]}"
  for t in "${targets[@]}"; do
    # The corpus grows across runs in the same build folder; crashes land in $dir/crashes.
    mkdir -p "$dir/corpus/$t" "$dir/crashes"
    # tests/fuzz/seeds/<target>/: valid inputs to start from (read only; new finds go to corpus)
    local seeds=()
    [ -d "tests/fuzz/seeds/$t" ] && seeds=("tests/fuzz/seeds/$t")
    if ! "$dir/bin/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="$dir/crashes/$t-" "$dir/corpus/$t" "${seeds[@]}" >"$dir/$t.log" 2>&1; then
      tail -n 40 "$dir/$t.log" >&2
      echo "ci-extra: $t failed; its input: $(ls -t "$dir/crashes/$t-"* 2>/dev/null | head -n 1)" >&2
      return 1
    fi
    echo "ci-extra: $t: $(grep -E '^#[0-9]+.*DONE' "$dir/$t.log" | tail -n 1)"
  done
}

steps=("$@")
[ "${#steps[@]}" -gt 0 ] || steps=(format asan fuzz)
for s in "${steps[@]}"; do
  case "$s" in
    format | asan | asan-all | fuzz)
      echo "ci-extra: $s" >&2
      start=$SECONDS
      "step_$s"
      echo "ci-extra: $s passed in $((SECONDS - start)) s" >&2 ;;
    *) echo "ci-extra: unknown step '$s' (format, asan, asan-all, fuzz)" >&2; exit 2 ;;
  esac
done
