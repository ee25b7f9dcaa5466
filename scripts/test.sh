#!/usr/bin/env bash
# Builds hanim-stream with warnings as errors and runs the whole test suite; then the whole suite
# again under AddressSanitizer + UndefinedBehaviorSanitizer and the streaming tests under
# ThreadSanitizer (scripts/sanitize.sh); then every fuzzer for a fixed seed and number of runs
# (clang, ASan + UBSan; scripts/fuzz.sh), so the same commit always gives the same answer.
# Usage: scripts/test.sh            (from anywhere; builds in build/ at the top of the checkout)
# Environment: HANIM_CORPUS (default ../shared/corpus); HANIM_REQUIRE_CORPUS=1 makes a test that
# lacks its data fail, and fails the run if ctest skipped any test; HANIM_FUZZ=0 skips the
# fuzzers; HANIM_SANITIZE=0 skips the sanitizer builds (CI runs both).
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# Each stage's wall time goes to the log (CI's budget is 45 minutes on 2 cores).
stage() { echo "test.sh: $1 done at $((SECONDS / 60)) min $((SECONDS % 60)) s"; }
"$top/scripts/deps.sh"
stage deps
export HANIM_CORPUS="${HANIM_CORPUS:-$top/../shared/corpus}"
build="$top/build"
# -g1 (line tables, for the stacks of a failing test) in place of RelWithDebInfo's -g: the same
# -O2 code, compiled in about 30 % less time (net/src/server.cpp: 13.1 s against 17.7 s), which
# CI's time budget needs. A build configured by hand keeps -g.
cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHANIM_WERROR=ON \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG" >/dev/null
cmake --build "$build" -j "$(nproc)"
stage build
cd "$build"
# A test whose data or tool is missing reports itself skipped (exit 77 or GTEST_SKIP); ctest lists
# it under "The following tests did not run". With HANIM_REQUIRE_CORPUS=1 (CI) any such test
# fails the run, so a missing corpus or view3dscene cannot pass as green.
ctest_rc=0
ctest --output-on-failure -j "$(nproc)" 2>&1 | tee "$build/ctest.log" || ctest_rc=$?
not_run=$(awk '/^The following tests did not run:/ { f = 1; next }
  f && /^[ \t]/ { print; next } { f = 0 }' "$build/ctest.log")
if [[ -n "$not_run" ]]; then
  count=$(grep -c . <<<"$not_run")
  if [[ "${HANIM_REQUIRE_CORPUS:-}" == 1 ]]; then
    echo "test.sh: FAIL: $count test(s) did not run, and HANIM_REQUIRE_CORPUS=1 requires all:" >&2
    echo "$not_run" >&2
    exit 1
  fi
  echo "test.sh: $count test(s) skipped (data or tool missing; HANIM_REQUIRE_CORPUS=1 fails them):"
  echo "$not_run"
fi
if ((ctest_rc != 0)); then exit "$ctest_rc"; fi
stage tests
if [[ "${HANIM_SANITIZE:-1}" != 0 ]]; then
  "$top/scripts/sanitize.sh"
  stage "address sanitizer"
  "$top/scripts/sanitize.sh" --thread
  stage "thread sanitizer"
fi
if [[ "${HANIM_FUZZ:-1}" != 0 ]]; then
  "$top/scripts/fuzz.sh"
  stage fuzzers
fi
