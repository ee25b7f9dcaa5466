#!/usr/bin/env bash
# Builds the libFuzzer targets with clang, ASan and UBSan in build-fuzz/ and runs them over their
# seeds (the project's own small test files) and dictionaries. Inputs that once failed are kept in
# tests/fuzz/regressions/<target>/ and replayed first.
#
# Usage:
#   scripts/fuzz.sh [--only T]            the CI run: every target with a fixed seed and a fixed
#                                          number of runs from an empty work corpus, so a commit
#                                          always passes or always fails (no time limit decides);
#                                          targets run one a core at a time
#   scripts/fuzz.sh --hours H [--only T]  a campaign: each target H hours (fractions allowed) with
#                                          a random seed, growing build-fuzz/corpus/T; its figures
#                                          (runs, coverage, features, corpus, result) are written
#                                          into docs/PERFORMANCE.md between the fuzz markers
#   --parallel                             with --hours: all targets at once (one core each while
#                                          cores last), not one after another
#   --runs-scale F                         the CI run with F times the fixed runs (default 1)
#   T is one of vrml bvh stream manifest http.
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
hours=""; only=""; scale=1; parallel=0
usage() { sed -n 2,18p "$0" | sed 's/^# \{0,1\}//'; }
while (($#)); do
  case "$1" in
    --hours) hours="${2:?--hours needs a number}"; shift 2 ;;
    --only) only="${2:?--only needs a target}"; shift 2 ;;
    --parallel) parallel=1; shift ;;
    --runs-scale) scale="${2:?--runs-scale needs a number}"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "fuzz.sh: unknown option $1" >&2; usage >&2; exit 2 ;;
  esac
done
targets=(vrml bvh stream manifest http)
if [[ -n "$only" ]]; then
  [[ " ${targets[*]} " == *" $only "* ]] || { echo "fuzz.sh: no target '$only'" >&2; exit 2; }
  targets=("$only")
fi
if [[ -n "$hours" ]] && ! awk -v h="$hours" 'BEGIN { exit !(h > 0) }'; then
  echo "fuzz.sh: --hours must be a positive number, not '$hours'" >&2; exit 2
fi

# Fixed runs for the CI run: about 30 s each on the 2-core machine when it is otherwise idle
# (docs/PERFORMANCE.md, "Fuzzing"). Counted in executions, so a slow machine takes longer but
# tests exactly the same inputs.
declare -A runs=([vrml]=12000 [bvh]=1000000 [stream]=200000 [manifest]=700000 [http]=500000)

build="$top/build-fuzz"
# Line tables only (-gline-tables-only): the reports' stacks keep file:line, and the build is
# 10-15 % shorter than with -g.
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fsanitize=fuzzer-no-link -gline-tables-only"
CC=clang CXX=clang++ cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DHANIM_BUILD_FUZZERS=ON -DHANIM_BUILD_TESTS=OFF -DHANIM_BUILD_BENCHMARKS=OFF \
  -DHANIM_BUILD_RENDERER=OFF "-DCMAKE_CXX_FLAGS=$flags" >/dev/null
cmake --build "$build" -j "$(nproc)" --target $(printf 'hanim_%s_fuzz ' "${targets[@]}")

seeds_vrml=("$top/tests/data/vrml/good" "$top/tests/data/vrml/bad" "$top/tests/data/bad" "$top/samples")
seeds_bvh=("$top/tests/data/bvh")
seeds_stream=("$top/tests/data/codec" "$top/tests/fuzz/seeds/stream")
seeds_manifest=("$top/tests/fuzz/seeds/manifest")
seeds_http=("$top/tests/fuzz/seeds/http")
results="$build/campaign.tsv"
[[ -n "$hours" ]] && : >"$results"
run_target() {
  local t="$1" bin art reg work seconds n log start verdict execs last cov ft units
  local -a mode
  bin="$build/tests/fuzz/hanim_${t}_fuzz"
  art="$build/artifacts/$t"; mkdir -p "$art"
  reg="$top/tests/fuzz/regressions/$t"
  if [[ -d "$reg" ]] && compgen -G "$reg/*" >/dev/null; then
    echo "fuzz $t: replaying $(ls "$reg" | wc -l) regression input(s)"
    "$bin" -runs=0 "$reg"/* >/dev/null 2>&1 || { echo "fuzz $t: a regression input fails"; return 1; }
  fi
  if [[ -n "$hours" ]]; then
    work="$build/corpus/$t"; mkdir -p "$work"
    seconds=$(awk -v h="$hours" 'BEGIN { printf "%d", h * 3600 }')
    mode=(-max_total_time="$seconds" -seed=0)
    echo "fuzz $t: campaign of ${seconds}s, random seed, corpus $work"
  else
    # A fresh work corpus each time: what an earlier run found must not change what this one tests.
    work="$build/ci-corpus/$t"; rm -rf "$work"; mkdir -p "$work"
    n=$(awk -v r="${runs[$t]}" -v s="$scale" 'BEGIN { printf "%d", r * s }')
    mode=(-runs="$n" -seed=1 -reload=0)
    echo "fuzz $t: $n runs, seed 1, no address randomisation"
  fi
  # The parser inflates gzip wherever it finds it: a compressed world among the seeds lets the
  # fuzzer reach the inflating path with valid streams, not only broken ones.
  [[ "$t" == vrml ]] && gzip -cn "$top/samples/figure.wrl" >"$work/figure.wrl.gz"
  local -n seeds="seeds_$t"
  log="$build/fuzz_$t.log"
  start=$(date +%s)
  # The per-input timeout is generous: it catches hangs, and must not fail a slow, loaded machine.
  if "${norandom[@]}" "$bin" "${mode[@]}" -timeout=60 -rss_limit_mb=2048 -max_len=65536 \
      -dict="$top/tests/fuzz/$t.dict" -artifact_prefix="$art/" -print_final_stats=1 \
      "$work" "${seeds[@]}" >"$log" 2>&1; then
    verdict=ok
    grep -E "stat::number_of_executed_units|cov:" "$log" | tail -2 | sed "s/^/fuzz $t: /"
  else
    verdict=FAILED
    echo "fuzz $t: FAILED (see $log; the input is in $art/; keep it under $reg/)"
    tail -30 "$log"
  fi
  if [[ -n "$hours" ]]; then
    execs=$(grep -oE "stat::number_of_executed_units: [0-9]+" "$log" | awk '{print $2}' | tail -1)
    last=$(grep -E "^#[0-9]+" "$log" | tail -1)
    cov=$(sed -nE 's/.* cov: ([0-9]+).*/\1/p' <<<"$last")
    ft=$(sed -nE 's/.* ft: ([0-9]+).*/\1/p' <<<"$last")
    units=$(ls "$work" | wc -l)
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$t" "$(($(date +%s) - start))" "${execs:-?}" \
      "${cov:-?}" "${ft:-?}" "$units" "$verdict" "$(date -u +%F)" >>"$results"
  fi
  [[ "$verdict" == ok ]]
}

# The CI run without address randomisation: libFuzzer learns the operands of the program's
# comparisons, pointers among them, so with ASLR the same seed mutates differently in every
# process (coverage of the same run differed by 1%; with `setarch -R` it is identical).
norandom=()
if [[ -z "$hours" ]]; then
  if setarch "$(uname -m)" -R true 2>/dev/null; then
    norandom=(setarch "$(uname -m)" -R)
  else
    echo "fuzz.sh: setarch -R is refused here: the runs are not reproducible" >&2
    exit 1
  fi
fi

status=0
if [[ -n "$hours" && "$parallel" == 1 ]]; then
  pids=()
  for t in "${targets[@]}"; do run_target "$t" & pids+=($!); done
  for p in "${pids[@]}"; do wait "$p" || status=1; done
elif [[ -z "$hours" ]]; then
  # The CI run: one target a core at a time. Each run is its own process with its own seed, runs
  # and work corpus, so running beside another changes none of its inputs (only its speed); each
  # target's lines are printed together, in the targets' order.
  slots=$(nproc); ((slots >= 1)) || slots=1
  out="$build/ci-out"; rm -rf "$out"; mkdir -p "$out"
  for t in "${targets[@]}"; do
    while (($(jobs -rp | wc -l) >= slots)); do wait -n || true; done
    (if run_target "$t" >"$out/$t.txt" 2>&1; then echo 0; else echo 1; fi >"$out/$t.rc") &
  done
  wait
  for t in "${targets[@]}"; do
    cat "$out/$t.txt"
    [[ "$(cat "$out/$t.rc" 2>/dev/null)" == 0 ]] || status=1
  done
else
  for t in "${targets[@]}"; do run_target "$t" || status=1; done
fi

if [[ -n "$hours" ]]; then
  commit=$(git -C "$top" rev-parse --short HEAD 2>/dev/null || echo unknown)
  how="one target at a time"
  [[ "$parallel" == 1 ]] && how="${#targets[@]} targets at once"
  python3 - "$top/docs/PERFORMANCE.md" "$results" "$commit" "$(nproc)" "$hours" "$how" <<'PY'
import re, sys
doc, results, commit, cores, hours, how = sys.argv[1:]
text = open(doc).read()
m = re.search(r"(<!-- fuzz:begin[^\n]*-->\n)(.*?)(<!-- fuzz:end -->)", text, re.S)
if not m:
    sys.exit("fuzz.sh: no fuzz markers in " + doc)
# One row per target, the latest campaign's; rows of targets not run this time are kept.
rows = {}
for line in m.group(2).splitlines():
    cells = [c.strip() for c in line.strip().strip("|").split("|")]
    if line.startswith("| `") and len(cells) == 10:
        rows[cells[0].strip("`")] = line
for line in open(results):
    t, secs, execs, cov, ft, units, verdict, day = line.rstrip("\n").split("\t")
    rate = f"{int(execs) / max(1, int(secs)):.0f}" if execs.isdigit() else "?"
    rows[t] = (f"| `{t}` | {int(secs) / 60:.1f} | {execs} | {rate} | {cov} | {ft} | {units} | "
               f"{verdict} | {day} | {commit} |")
head = ("| target | minutes | runs | runs/s | coverage (edges) | features | corpus files | result "
        "| date | commit |\n|---|---|---|---|---|---|---|---|---|---|\n")
order = ["vrml", "bvh", "stream", "manifest", "http"]
body = head + "\n".join(rows[t] for t in order if t in rows) + "\n"
body += (f"\nWritten by `scripts/fuzz.sh --hours {hours}` on this {cores}-core machine "
         f"(clang 14, ASan + UBSan, libFuzzer; {how}).\n")
open(doc, "w").write(text[:m.end(1)] + body + text[m.start(3):])
print("fuzz.sh: wrote the campaign figures into " + doc)
PY
fi
exit $status
