#!/usr/bin/env bash
# Measures the renderer side by side with Coin3D and view3dscene in one run and writes the table
# into docs/PERFORMANCE.md (between the render markers). The figures there come from this script.
#
# Usage: scripts/bench_render.sh [--runs N] [--frames N] [--view3dscene-big] [--no-doc]
#                                [--strict] [--help]
# Idempotent: installs only missing packages, generates inputs and builds the peer only when
# missing or out of date, rebuilds incrementally.
set -euo pipefail

top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
shared="$top/../shared"

usage() {
  cat <<EOF
Usage: scripts/bench_render.sh [--runs N] [--frames N] [--view3dscene-big] [--no-doc] [--strict]

First frame (a fresh process until its picture is on disk) and steady headless throughput of
hanim-view, side by side with Coin3D (coinpeer) and view3dscene, on
  build/bench-data/big.wrl     gen_big_world.py 100 15 24 20 (31.7 MB), 640x480
  build/bench-data/small.wrl   gen_big_world.py 1 7 24 20 (one 7-joint H-Anim 1.0 humanoid), 400x300
  \$HANIM_CORPUS/wrl/nancy_h-anim.wrl, her Walk_Time animation encoded with hanim encode
Targets: the big world's first frame in at most a third of Coin's time; a small world's first
PNG in under 100 ms. Throughput (frames/s at 640x480) is beside Coin's time for its one frame.

Steps:
  1. scripts/deps.sh --bench (libcoin-dev view3dscene xvfb xauth time when missing)
  2. inputs: the two generated worlds, Nancy's walk as .hms (build/bench-data/)
  3. cmake Release build in \$HANIM_BENCH_BUILD (default build-bench-render/, apart from
     build-bench/ whose cache the parser benchmark keeps without the renderer): hanim-view, hanim
  4. g++ -O2 ../shared/tools/peers/coinpeer.cpp into build-bench/peers/coinpeer
  5. tests/bench/render_side_by_side.py under one xvfb-run: N interleaved rounds, medians
     (build-bench/bench-results/render.{txt,json})
  6. the table, command, machine and commit into docs/PERFORMANCE.md (unless --no-doc)

Options:
  --runs N           rounds (default 5)
  --frames N         frames per throughput run (default 300)
  --view3dscene-big  also time view3dscene on the big world (about 4 minutes and 4.7 GB a run)
  --no-doc           do not touch docs/PERFORMANCE.md
  --strict           exit 1 when a target is missed

Environment: HANIM_CORPUS (default ../shared/corpus), HANIM_BENCH_BUILD.
EOF
}

runs=5
frames=300
extra=()
doc=1
while (($#)); do
  case "$1" in
    --runs | --frames)
      [[ $# -ge 2 && "$2" =~ ^[1-9][0-9]*$ ]] || { echo "bench_render: $1 needs a positive number" >&2; exit 2; }
      if [[ "$1" == --runs ]]; then runs="$2"; else frames="$2"; fi
      shift 2
      ;;
    --view3dscene-big) extra+=(--view3dscene-big); shift ;;
    --no-doc) doc=0; shift ;;
    --strict) extra+=(--strict); shift ;;
    -h | --help) usage; exit 0 ;;
    *) echo "bench_render: unknown argument: $1 (see --help)" >&2; exit 2 ;;
  esac
done

corpus="${HANIM_CORPUS:-$shared/corpus}"
build="${HANIM_BENCH_BUILD:-$top/build-bench-render}"
data="$top/build/bench-data"
results="$top/build-bench/bench-results"
big="$data/big.wrl"
small="$data/small.wrl"
nancy="$corpus/wrl/nancy_h-anim.wrl"
walk="$data/nancy_walk.hms"
peer_src="$shared/tools/peers/coinpeer.cpp"
peer="$top/build-bench/peers/coinpeer"

step() { printf '\n== %s\n' "$*"; }

step "dependencies"
"$top/scripts/deps.sh" --bench

step "build (Release, $build)"
# Warnings are not errors here (CI's build with HANIM_WERROR=ON checks them); this one is timed.
cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=Release -DHANIM_WERROR=OFF -DHANIM_BUILD_RENDERER=ON \
  -DHANIM_BUILD_TESTS=OFF -DHANIM_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target hanim-view hanim
view="$build/viewer/view/hanim-view"
hanim="$build/viewer/hanim"

step "inputs"
[[ -r "$nancy" ]] || { echo "bench_render: $nancy not found (set HANIM_CORPUS)" >&2; exit 1; }
mkdir -p "$data"
gen() {  # gen FILE ARGS...: gen_big_world.py ARGS FILE, when FILE is missing
  local file=$1; shift
  if [[ ! -s "$file" ]]; then
    echo "generating $file"
    python3 "$shared/tools/gen_big_world.py" "$@" "$file.tmp"
    mv "$file.tmp" "$file"
  fi
}
gen "$big" 100 15 24 20
gen "$small" 1 7 24 20
if [[ ! -s "$walk" || "$nancy" -nt "$walk" ]]; then
  "$hanim" encode "$nancy" --clip Walk_Time -o "$walk"
fi
ls -l "$big" "$small" "$walk"

step "Coin peer ($peer)"
if [[ ! -x "$peer" || "$peer_src" -nt "$peer" ]]; then
  mkdir -p "$(dirname "$peer")"
  (cd "$(dirname "$peer")" && g++ -O2 -o coinpeer "$peer_src" -lCoin -lGL -lX11)
fi
echo "ok"
# The floor under any first frame: an empty program, and the same linked to libOSMesa (what
# loading Mesa and its LLVM costs before main).
empty="$(dirname "$peer")/empty"
if [[ ! -x "$empty" || ! -x "$empty-osmesa" ]]; then
  echo 'int main(void) { return 0; }' >"$empty.c"
  gcc -O2 -o "$empty" "$empty.c"
  gcc -O2 -o "$empty-osmesa" "$empty.c" -Wl,--no-as-needed -lOSMesa
fi

step "machine"
cpu_field() { grep -m1 "^$1" /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'; }
commit="$(git -C "$top" rev-parse --short HEAD 2>/dev/null || echo unknown)"
dirty="$(git -C "$top" diff --quiet HEAD -- render viewer/view shaders 2>/dev/null || echo ' (render/, viewer/view/ or shaders/ changed since)')"
machine="nproc $(nproc); CPU: $(cpu_field 'model name'); $(awk '/MemTotal/ {printf "%.1f GiB", $2 / 1048576}' /proc/meminfo)"
versions="$(g++ --version | head -n 1); Coin $(dpkg-query -W -f='${Version}' libcoin-dev 2>/dev/null); view3dscene $(dpkg-query -W -f='${Version}' view3dscene 2>/dev/null); Mesa $(dpkg-query -W -f='${Version}' libosmesa6 2>/dev/null)"
echo "$machine"
echo "$versions"
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "commit: $commit$dirty"

step "side by side, $runs interleaved rounds"
mkdir -p "$results"
v3d=""
command -v view3dscene >/dev/null && v3d="$(command -v view3dscene)"
set +e
xvfb-run -a -s '-screen 0 1024x768x24' python3 "$top/tests/bench/render_side_by_side.py" \
  --view "$view" --coin "$peer" --view3dscene "$v3d" --big "$big" --small "$small" \
  --nancy "$nancy" --nancy-stream "$walk" --runs "$runs" --frames "$frames" \
  --empty "$empty" --empty-osmesa "$empty-osmesa" \
  --json "$results/render.json" "${extra[@]}" | tee "$results/render.txt"
verdict=${PIPESTATUS[0]}
set -e

if ((doc)) && [[ -s "$results/render.txt" ]]; then
  step "docs/PERFORMANCE.md"
  section="$(mktemp)"
  {
    echo "## Renderer (hanim-view) beside Coin3D and view3dscene"
    echo
    echo "\`scripts/bench_render.sh --runs $runs --frames $frames${extra[*]:+ ${extra[*]}}\`, $(date -u '+%Y-%m-%d'), commit \`$commit\`$dirty."
    echo "Machine: $machine; load average at the start $(cut -d' ' -f1-3 /proc/loadavg) (a shared machine:"
    echo "other jobs ran meanwhile). $versions. Medians of $runs interleaved fresh-process rounds"
    echo "under one Xvfb server; hanim-view renders through OSMesa (llvmpipe), the peers through GLX"
    echo "on Xvfb (llvmpipe too)."
    echo
    grep -v '^round ' "$results/render.txt"
    echo
    echo "First frame is the whole process: parse, flatten, GL context and shaders (on a thread"
    echo "meanwhile), upload, draw, read back, PNG. Throughput is hanim-view's own clock over its"
    echo "frame loop, nothing written: for Nancy the .hms stream is decoded when it is opened and"
    echo "each frame is FK of its 17 joints, joint overrides, draw and read back; the big world"
    echo "plays its own interpolator on its first humanoid (hanim-view animates the first humanoid)"
    echo "and draws all 100 (720k vertices) each frame. coinpeer draws one frame per process, so"
    echo "its column is the time of that frame (GL context, first traversal, draw, read back)."
    echo
    echo "hanim-view advises its heap for transparent huge pages (viewer/view/heap.cpp): on this"
    echo "virtual machine the page faults of memory touched for the first time were most of the"
    echo "big world's first frame; the 4 KiB-page rows are the same binary with"
    echo "HANIM_VIEW_HUGE_HEAP=0, in the same rounds. The empty programs are the floor: loading"
    echo "libOSMesa (Mesa's llvmpipe and LLVM) alone costs their difference before main, which is"
    echo "most of what keeps a small world's first PNG near 100 ms."
  } >"$section"
  python3 - "$top/docs/PERFORMANCE.md" "$section" <<'EOF'
import re, sys
doc, section = sys.argv[1], open(sys.argv[2]).read().rstrip("\n")
text = open(doc).read()
m = re.search(r"(<!-- render:begin[^\n]*-->\n)(.*?)(<!-- render:end -->)", text, re.S)
if not m:
    sys.exit("bench_render: no render markers in " + doc)
open(doc, "w").write(text[:m.end(1)] + section + "\n" + text[m.start(3):])
print("wrote the render section of " + doc)
EOF
  rm -f "$section"
fi
exit "$verdict"
