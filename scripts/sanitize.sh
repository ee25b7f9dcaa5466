#!/usr/bin/env bash
# Builds with sanitizers (g++) and runs tests there.
#   scripts/sanitize.sh [ctest arguments...]   AddressSanitizer + UndefinedBehaviorSanitizer in
#       build-asan/, the whole test suite. Leaks inside Mesa are suppressed (tests/fuzz/lsan.supp);
#       any other report fails the test that triggered it.
#   scripts/sanitize.sh --thread [gtest filter]   ThreadSanitizer in build-tsan/, the streaming
#       tests (the code with threads: server workers, live encoder, client receive thread) and a
#       short soak of an instrumented `hanim serve`.
# Left out of the ASan run: install.find_package (its consumer is not built with the
# sanitizers, so it cannot link the instrumented libraries) and app.hanim_view_window (leaks
# inside the X11/GLX libraries that LeakSanitizer cannot attribute to a module, so they cannot be
# suppressed by name).
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then
  sed -n 2,12p "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
"$top/scripts/deps.sh"
export HANIM_CORPUS="${HANIM_CORPUS:-$top/../shared/corpus}"

if [[ "${1:-}" == "--thread" ]]; then
  shift
  build="$top/build-tsan"
  flags="-fsanitize=thread -fno-omit-frame-pointer -O1 -g1"
  # No renderer: the streaming tests do not draw, and Mesa is not instrumented.
  cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=None -DHANIM_WERROR=OFF \
    -DHANIM_BUILD_BENCHMARKS=OFF -DHANIM_BUILD_RENDERER=OFF "-DCMAKE_CXX_FLAGS=$flags" \
    "-DCMAKE_EXE_LINKER_FLAGS=$flags" >/dev/null
  cmake --build "$build" -j "$(nproc)" --target hanim_net_tests hanim hanim_net_soak
  export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:history_size=4:suppressions=$top/tests/fuzz/tsan.supp"
  "$build/tests/hanim_net_tests" --gtest_filter="${1:-*}"
  # The soak with the server (`hanim serve`, a child process) instrumented too: a race reported
  # there makes it exit non-zero, which the soak reports. TSan's shadow memory grows with the
  # server's threads, so its memory is not required flat here (the plain and ASan runs check it).
  exec "$build/tests/hanim_net_soak" --hanim "$build/viewer/hanim" --walk "$top/samples/walk.bvh" \
    --seconds 10 --clients 16 --no-memory-check
fi

build="$top/build-asan"
# -O1 -g1 (line tables for the reports' stacks) is what the sanitizers need and compiles in about
# half the time of -O2 -g (tests/net/streaming_test.cpp: 43 s against 88 s), which CI's time
# budget needs.
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1 -g1"
# No -Werror here: g++ 12 warns falsely (maybe-uninitialized in <regex>) under ASan.
cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=None -DHANIM_WERROR=OFF \
  -DHANIM_BUILD_BENCHMARKS=OFF "-DCMAKE_CXX_FLAGS=$flags" "-DCMAKE_EXE_LINKER_FLAGS=$flags" >/dev/null
cmake --build "$build" -j "$(nproc)"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1"
export LSAN_OPTIONS="suppressions=$top/tests/fuzz/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The corpus sweeps (stream.keyed_modes, stream.paper_anchors) take each clip in one of their
# modes in turn here, and app.hanim_cli's progress checks encode a quarter of the motion: the
# instrumented encoder is 5-6x slower, and the plain run covers every pair.
export HANIM_SANITIZED=1
cd "$build"
# Label web runs once, in the plain build: its page and Chromium are not instrumented.
ctest --output-on-failure -j "$(nproc)" -LE "^web$" -E "^install\.find_package$|^app\.hanim_view_window$" "$@"
