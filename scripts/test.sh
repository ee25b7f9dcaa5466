#!/usr/bin/env bash
# Builds hanim-stream with warnings as errors and runs the whole test suite; then the whole suite
# again under AddressSanitizer + UndefinedBehaviorSanitizer and the streaming tests under
# ThreadSanitizer (scripts/sanitize.sh); then a short run of every fuzzer (clang, ASan + UBSan;
# scripts/fuzz.sh).
# Usage: scripts/test.sh            (from anywhere; builds in build/ at the top of the checkout)
# Environment: HANIM_CORPUS (default ../shared/corpus), HANIM_REQUIRE_CORPUS=1 makes a missing corpus
# fail; HANIM_FUZZ_SECONDS per fuzzer (default 30; 0 skips the fuzzers); HANIM_SANITIZE=0 skips
# the sanitizer builds (CI runs them).
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$top/scripts/deps.sh"
export HANIM_CORPUS="${HANIM_CORPUS:-$top/../shared/corpus}"
build="$top/build"
cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHANIM_WERROR=ON >/dev/null
cmake --build "$build" -j "$(nproc)"
cd "$build"
ctest --output-on-failure -j "$(nproc)"
if [[ "${HANIM_SANITIZE:-1}" != 0 ]]; then
  "$top/scripts/sanitize.sh"
  "$top/scripts/sanitize.sh" --thread
fi
fuzz_seconds="${HANIM_FUZZ_SECONDS:-30}"
if [[ "$fuzz_seconds" != 0 ]]; then
  "$top/scripts/fuzz.sh" --seconds "$fuzz_seconds"
fi
