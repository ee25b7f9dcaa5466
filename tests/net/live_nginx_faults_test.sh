#!/usr/bin/env bash
# Faults in the deployed nginx setup (deploy/nginx/hanim-cache.conf in front of `hanim serve
# --live`, on loopback, as live_nginx_test.sh runs it), while `hanim play` clients follow the
# live edge by block URLs through nginx:
#   - the origin restarts mid-stream (a new run: new epoch, blocks numbered from 0 again);
#   - nginx restarts (the viewers' connections cut; the cache folder kept);
#   - a slow client: one player throttled below the dearest representation's rate, and a
#     socket that asks for blocks and never reads;
#   - stale cache entries: the manifest nginx holds names the old run after the restart, and
#     the old run's blocks stay cached under their URLs.
# A fourth player reads the long response (/streams/walk/paper30, through nginx's pass-through
# location): cut at the restart, it resumes with ?t= and ?epoch= of the old run, and the new run
# (another Hanim-Epoch) starts it at the new live edge.
# Checks: every player ends without a failure, noticed the restart (restarts = 1 in its
# stats, missed blocks counted), played on from its last timestamp; the old run's cached block
# is still its own, the new run's definition is another entry, an old-run URL not cached is a
# 404 that is not cached. Bounded: about 30 s. Needs HANIM, SAMPLES and CONF.
set -euo pipefail
source "$(dirname "$0")/nginx_setup.sh"
NGINX=$(command -v nginx || echo /usr/sbin/nginx)
[[ -x "$NGINX" ]] || { echo "nginx missing: run scripts/deps.sh"; exit 1; }
oport=$(free_port)
port=$(free_port)
origin="127.0.0.1:$oport"
base="http://127.0.0.1:$port/streams/walk"

start_origin() {  # $1: the run's name, for its logs
  timeout 60 "$HANIM" serve --live --port "$oport" "$SAMPLES/walk.bvh" \
    > "$tmp/origin-$1.out" 2> "$tmp/origin-$1.err" &
  origin_pid=$!
  for _ in $(seq 100); do
    grep -q '^serving http://' "$tmp/origin-$1.out" 2>/dev/null && return 0
    sleep 0.05
  done
  echo "the origin ($1) did not start"; cat "$tmp/origin-$1.err"; exit 1
}
start_nginx() {
  timeout 60 "$NGINX" -p "$tmp" -c "$tmp/nginx.conf" 2>> "$tmp/nginx.err" &
  nginx_pid=$!
  for _ in $(seq 100); do
    curl -s "http://127.0.0.1:$port/" -o /dev/null && return 0
    sleep 0.05
  done
  echo "nginx did not start"; cat "$tmp/nginx.err" "$tmp/logs/error.log"; exit 1
}
edge_at_origin() {  # waits for a block past the first at the origin
  for _ in $(seq 200); do
    curl -sf "http://$origin/streams/walk/manifest.json" 2>/dev/null \
      | python3 -c 'import json,sys; m=json.load(sys.stdin); sys.exit(0 if all(r.get("live_edge", -1) >= 1 for r in m["representations"]) else 1)' \
      && return 0
    sleep 0.05
  done
  echo "no live edge at the origin"; exit 1
}
manifest_field() {  # $1: URL, $2: python expression of m (the manifest)
  curl -sf "$1" | python3 -c "import json,sys; m=json.load(sys.stdin); print($2)"
}

start_origin first
write_nginx_conf "$tmp" "$origin" "$port" "$CONF" || exit 1
start_nginx
edge_at_origin
old_epoch=$(manifest_field "http://$origin/streams/walk/manifest.json" \
  'm["representations"][0]["block_url"].split("epoch=")[1]')

# The players: two at full speed, one throttled between the cheapest and the dearest
# representation's rate (it adapts down and keeps playing).
slow_bps=$(manifest_field "http://$origin/streams/walk/manifest.json" \
  'int(8 * 2 * min(r["bytes_per_s"] for r in m["representations"]))')
for k in 1 2 3 4; do
  extra=()
  url="$base/manifest.json"
  [[ $k == 3 ]] && extra=(--max-recv-bps "$slow_bps")
  [[ $k == 4 ]] && url="$base/paper30"  # one representation: the long response
  timeout 40 "$HANIM" play "$url" --duration 14 --stats "$tmp/play$k.json" \
    "${extra[@]}" > /dev/null 2> "$tmp/play$k.err" &
  pids+=($!)
done
# A client that asks for 20 blocks on one connection and never reads an answer.
python3 - "$port" "$old_epoch" <<'PY' &
import socket, sys, time
s = socket.create_connection(("127.0.0.1", int(sys.argv[1])))
s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
for seq in range(20):
    s.sendall(f"GET /streams/walk/raw/blocks/{seq}?epoch={sys.argv[2]} HTTP/1.1\r\nHost: x\r\n\r\n".encode())
time.sleep(25)
PY
pids+=($!)

sleep 3
# A block of the old run that nginx holds now (the edge the players passed).
cached_seq=$(manifest_field "http://$origin/streams/walk/manifest.json" \
  '[r for r in m["representations"] if r["id"] == "paper30"][0]["live_edge"] - 1')
cached_url="$base/paper30/blocks/$cached_seq?epoch=$old_epoch"
curl -sf "$cached_url" -o "$tmp/cached-before" || { echo "block $cached_seq not served"; exit 1; }

echo "restarting the origin"
kill "$origin_pid"
wait "$origin_pid" 2>/dev/null || true
sleep 0.5
start_origin second
edge_at_origin
new_epoch=$(manifest_field "http://$origin/streams/walk/manifest.json" \
  'm["representations"][0]["block_url"].split("epoch=")[1]')
[[ "$new_epoch" != "$old_epoch" ]] || { echo "the restarted origin kept epoch $old_epoch"; exit 1; }

# Stale entries: the old run's block is still the old run's (immutable under its URL, from
# the cache); an old-run URL nginx does not hold is the new origin's 404, never cached.
curl -sf "$cached_url" -o "$tmp/cached-after" || { echo "the cached old block is gone"; exit 1; }
cmp -s "$tmp/cached-before" "$tmp/cached-after" || { echo "the old run's block changed"; exit 1; }
far=$((cached_seq + 2000))
for k in 1 2; do
  code=$(curl -s -o /dev/null -w '%{http_code}' -D "$tmp/far$k.head" "$base/paper30/blocks/$far?epoch=$old_epoch")
  [[ "$code" == 404 ]] || { echo "an old-run block not held: HTTP $code"; exit 1; }
done
grep -qi '^hanim-epoch: '"$new_epoch" "$tmp/far1.head" || { echo "no Hanim-Epoch"; cat "$tmp/far1.head"; exit 1; }
grep -qi '^x-cache-status: HIT' "$tmp/far2.head" && { echo "a 404 of another run was cached"; exit 1; }
# The new run's definition is its own entry (the old one is kept a year under its URL).
new_def=$(manifest_field "http://$origin/streams/walk/manifest.json" \
  '[r for r in m["representations"] if r["id"] == "paper30"][0]["definition_url"]')
[[ "$new_def" == *"epoch=$new_epoch" ]] || { echo "the definition URL names no epoch: $new_def"; exit 1; }

sleep 2
echo "restarting nginx"
kill "$nginx_pid"
wait "$nginx_pid" 2>/dev/null || true
start_nginx

for k in 1 2 3 4; do
  wait "${pids[$((k - 1))]}" || { echo "hanim play $k failed"; cat "$tmp/play$k.err"; exit 1; }
done
for k in 1 2 3 4; do
  python3 - "$tmp/play$k.json" "$k" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
k = sys.argv[2]
print(f"player {k}: {s['frames']} frames, {s['blocks']} blocks, restarts {s['restarts']}, "
      f"missed {s['missed_blocks']}, reconnects {s['reconnects']}, stalls {s['stalls']}, "
      f"damaged {s['damaged']}, representations {sorted(set(s['representations']))}")
# The same for the long response's player (4): the restart seen, its missed blocks counted.
assert not s["failed"], s["error"]
assert s["damaged"] == 0, s
assert s["restarts"] == 1, s
assert 0 <= s["missed_blocks"] <= 3, s
# 14 s of motion played on one timeline: the frames before the restart and after it.
assert s["frames"] >= 14 * 30 - 30, s
PY
done
echo "live_nginx_faults: ok"
