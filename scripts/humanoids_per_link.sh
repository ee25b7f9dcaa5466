#!/usr/bin/env bash
# Humanoids per link (issue 17 item 5): how many different captured corpus clips, played at once
# at <= 10 mm max error each with 1 s blocks, fit a link (default 28.8 kbps).
#
#   scripts/humanoids_per_link.sh [N...]      (default: 6 7 8 9 10)
#
# 1. Each captured clip of $HANIM_CORPUS/bvh alone, `hanim pack --representation keyed-10mm`
#    (1 s blocks at 30 fps; max error as `hanim eval` measures it): its whole-stream bytes per
#    second, definition included. The clips are taken cheapest first.
# 2. For each N: the N cheapest clips packed into one scene (format version 5), each clip looped
#    to LOOP seconds (default 30) so that every character moves for the whole stream, served by
#    `hanim serve` on loopback and played by `hanim play --representation keyed-10mm
#    --max-recv-bps BPS`: the scene's bytes per second, and the stalls after startup.
# Prints the load average before each step. Environment: HANIM (default build/viewer/hanim),
# HANIM_CORPUS (default ../shared/corpus), BPS (28800), LOOP (30), OUT (a temporary folder).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
hanim=${HANIM:-$root/build/viewer/hanim}
corpus=${HANIM_CORPUS:-$root/../shared/corpus}/bvh
bps=${BPS:-28800}
loop=${LOOP:-30}
out=${OUT:-$(mktemp -d)}
counts=("$@")
[[ ${#counts[@]} -gt 0 ]] || counts=(6 7 8 9 10)
# The synthetic clips (docs/PERFORMANCE.md's rate-distortion table marks them) are not captures.
synthetic="dme_rest fairmotion_pfnn_hierarchy fairmotion_sinusoidal"

echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
: >"$out/alone.txt"
for f in "$corpus"/*.bvh; do
  n=$(basename "$f" .bvh)
  [[ " $synthetic " == *" $n "* ]] && continue
  nice "$hanim" pack "$f" --representation keyed-10mm -o "$out/alone/$n" --quiet |
    awk -v n="$n" '/keyed-10mm/ { print n, $2, $6 }' >>"$out/alone.txt"
done
echo "each clip alone (name, B/s, max error mm), cheapest first:"
sort -k2 -n "$out/alone.txt" | tee "$out/order.txt"

port=$((20000 + RANDOM % 20000))
for n in "${counts[@]}"; do
  mapfile -t names < <(head -n "$n" "$out/order.txt" | cut -d' ' -f1)
  files=()
  for c in "${names[@]}"; do files+=("$corpus/$c.bvh"); done
  dir="$out/scene$n"
  echo "== $n characters: ${names[*]}"
  echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
  nice "$hanim" pack "${files[@]}" --representation keyed-10mm --loop "$loop" -o "$dir" --quiet
  "$hanim" serve --port "$port" "$dir" >"$dir.serve.log" 2>&1 &
  server=$!
  for _ in $(seq 100); do grep -q "serving http" "$dir.serve.log" && break; sleep 0.1; done
  echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
  "$hanim" play "http://127.0.0.1:$port/streams/scene$n/manifest.json" --representation keyed-10mm \
    --max-recv-bps "$bps" --stats "$dir.play.json" || true
  kill "$server"
  wait "$server" 2>/dev/null || true
  port=$((port + 1))
done
