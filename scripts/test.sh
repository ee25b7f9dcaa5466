#!/usr/bin/env bash
# Builds hanim-stream with warnings as errors and runs the whole test suite; then the whole suite
# again under AddressSanitizer + UndefinedBehaviorSanitizer and the streaming tests under
# ThreadSanitizer (scripts/sanitize.sh); then every fuzzer for a fixed seed and number of runs
# (clang, ASan + UBSan; scripts/fuzz.sh), so the same commit always gives the same answer.
# Usage: scripts/test.sh            (from anywhere; builds in build/ at the top of the checkout)
# Environment: HANIM_CORPUS (default ../shared/corpus), HANIM_REQUIRE_CORPUS=1 makes a missing corpus
# fail; HANIM_FUZZ=0 skips the fuzzers; HANIM_SANITIZE=0 skips the sanitizer builds (CI runs
# both).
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
if [[ "${HANIM_FUZZ:-1}" != 0 ]]; then
  "$top/scripts/fuzz.sh"
fi
