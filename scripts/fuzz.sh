#!/usr/bin/env bash
# Builds the libFuzzer targets with clang, ASan and UBSan in build-fuzz/ and runs each for a
# fixed time over its seeds (the project's own small test files) and its dictionary. Inputs that
# once crashed are kept in tests/fuzz/regressions/<target>/ and replayed first.
# Usage: scripts/fuzz.sh [--seconds N] [--only vrml|bvh|stream|manifest|http]   (default 60 s each)
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds=60; only=""
while (($#)); do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --only) only="$2"; shift 2 ;;
    -h|--help) sed -n 2,6p "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
build="$top/build-fuzz"
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fsanitize=fuzzer-no-link -g"
CC=clang CXX=clang++ cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DHANIM_BUILD_FUZZERS=ON -DHANIM_BUILD_TESTS=OFF -DHANIM_BUILD_BENCHMARKS=OFF \
  -DHANIM_BUILD_RENDERER=OFF "-DCMAKE_CXX_FLAGS=$flags" >/dev/null
targets=(vrml bvh stream manifest http)
[[ -n "$only" ]] && targets=("$only")
cmake --build "$build" -j "$(nproc)" --target $(printf 'hanim_%s_fuzz ' "${targets[@]}")

seeds_vrml=("$top/tests/data/vrml/good" "$top/tests/data/vrml/bad" "$top/tests/data/bad" "$top/samples")
seeds_bvh=("$top/tests/data/bvh")
seeds_stream=("$top/tests/data/codec")
seeds_manifest=("$top/tests/fuzz/seeds/manifest")
seeds_http=("$top/tests/fuzz/seeds/http")
status=0
for t in "${targets[@]}"; do
  bin="$build/tests/fuzz/hanim_${t}_fuzz"
  work="$build/corpus/$t"; art="$build/artifacts/$t"; mkdir -p "$work" "$art"
  reg="$top/tests/fuzz/regressions/$t"
  if [[ -d "$reg" ]] && compgen -G "$reg/*" >/dev/null; then
    echo "fuzz $t: replaying $(ls "$reg" | wc -l) regression input(s)"
    "$bin" -runs=0 "$reg"/* >/dev/null 2>&1 || { echo "fuzz $t: a regression input fails"; status=1; }
  fi
  # The parser inflates gzip wherever it finds it: a compressed world among the seeds lets the
  # fuzzer reach the inflating path with valid streams, not only broken ones.
  [[ "$t" == vrml ]] && gzip -c "$top/samples/figure.wrl" >"$work/figure.wrl.gz"
  declare -n seeds="seeds_$t"
  echo "fuzz $t: ${seconds}s"
  if ! "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
      -dict="$top/tests/fuzz/$t.dict" -artifact_prefix="$art/" -print_final_stats=1 \
      "$work" "${seeds[@]}" >"$build/fuzz_$t.log" 2>&1; then
    echo "fuzz $t: FAILED (see $build/fuzz_$t.log; the input is in $art/; keep it under $reg/)"
    tail -30 "$build/fuzz_$t.log"
    status=1
  else
    grep -E "stat::number_of_executed_units|cov:" "$build/fuzz_$t.log" | tail -2 | sed "s/^/fuzz $t: /"
  fi
done
exit $status
