#!/usr/bin/env bash
# `hanim pack` output served by nginx (Debian's nginx-light, started here on a free loopback
# port with its own config in a temp dir) and played by `hanim play`: scaling out needs nothing
# of ours on the server side. With --web, the web player beside the stream (a stand-in player
# folder made here, as scripts/web.sh's build-web/ would hold it) is served by nginx with
# Debian's mime.types (application/wasm) and gzip_static. Needs HANIM (the binary) and SAMPLES.
set -euo pipefail
NGINX=$(command -v nginx || echo /usr/sbin/nginx)
[[ -x "$NGINX" ]] || { echo "nginx missing: run scripts/deps.sh"; exit 1; }
tmp=$(mktemp -d)
chmod 755 "$tmp"  # nginx workers may run as another user
pid=""
cleanup() { [[ -n "$pid" ]] && kill "$pid" 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT

mkdir -p "$tmp/player"
printf '<!doctype html><title>stand-in</title>\n' > "$tmp/player/index.html"
for _ in $(seq 40); do echo "customElements.define('hanim-player', class {});"; done \
  > "$tmp/player/hanim-player.js"
printf '\0asm\1\0\0\0stand-in wasm bytes' > "$tmp/player/hanim-player.wasm"
"$HANIM" pack "$SAMPLES/walk.bvh" -o "$tmp/www/walk" --duration 3 --web="$tmp/player"
for f in manifest.json skeleton.bvh raw.hms paper30.hms paper15.hms keyed-10mm.hms keyed-600.hms \
         index.html hanim-player.js hanim-player.js.gz hanim-player.wasm hanim-player.wasm.gz \
         figure.wrl; do
  [[ -s "$tmp/www/walk/$f" ]] || { echo "missing $f"; exit 1; }
done

port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
mkdir -p "$tmp/logs"
cat > "$tmp/nginx.conf" <<CONF
daemon off;
pid $tmp/nginx.pid;
error_log $tmp/logs/error.log;
events { worker_connections 64; }
http {
  access_log $tmp/logs/access.log;
  client_body_temp_path $tmp/body;
  proxy_temp_path $tmp/proxy;
  fastcgi_temp_path $tmp/fastcgi;
  uwsgi_temp_path $tmp/uwsgi;
  scgi_temp_path $tmp/scgi;
  include /etc/nginx/mime.types;
  types { model/vrml wrl; }
  default_type application/octet-stream;
  gzip_static on;
  server { listen 127.0.0.1:$port; root $tmp/www; }
}
CONF
chmod -R a+rX "$tmp/www"
"$NGINX" -p "$tmp" -c "$tmp/nginx.conf" &
pid=$!
for _ in $(seq 50); do
  curl -sf "http://127.0.0.1:$port/walk/manifest.json" >/dev/null && break
  sleep 0.1
done

url="http://127.0.0.1:$port/walk/manifest.json"
"$HANIM" play "$url" --out "$tmp/got.bvh" --stats "$tmp/stats.json"
"$HANIM" play "$url" --max-recv-bps 28800 --stats "$tmp/modem.json" >/dev/null
python3 - "$tmp/stats.json" "$tmp/modem.json" "$tmp/www/walk/manifest.json" <<'PY'
import json, sys
lan, modem = (json.load(open(p)) for p in sys.argv[1:3])
for s in (lan, modem):
    assert s["frames"] == 90, s
    assert s["stalls"] == 0, s
    assert not s["failed"], s
# A static file arrives whole, unpaced: the client starts on the cheapest representation (which
# fits the modem) and, for a clip shorter than its lead, keeps it.
manifest = json.load(open(sys.argv[3]))
rate = {r["id"]: r["bytes_per_s"] for r in manifest["representations"]}
assert rate[modem["representations"][-1]] <= 28800 / 8, modem
print("nginx: LAN", lan["representations"][-1], "modem", modem["representations"][-1],
      "startup", round(lan["startup_ms"]), round(modem["startup_ms"]), "ms")
PY
grep -q "^Frames: 90" "$tmp/got.bvh"  # written on the server's skeleton.bvh

# The player: each file with its type; the .js and .wasm precompressed when gzip is accepted.
base="http://127.0.0.1:$port/walk"
type_of() { curl -sf -o /dev/null -w '%{content_type}' "$@"; }
[[ $(type_of "$base/") == text/html ]] || { echo "index: $(type_of "$base/")"; exit 1; }
curl -sf "$base/" | grep -q '<hanim-player world="figure.wrl" stream="manifest.json">' \
  || { echo "index.html does not embed the stream"; exit 1; }
[[ $(type_of "$base/hanim-player.js") == application/javascript ]] || { echo "js type"; exit 1; }
[[ $(type_of "$base/hanim-player.wasm") == application/wasm ]] || { echo "wasm type"; exit 1; }
[[ $(type_of "$base/manifest.json") == application/json ]] || { echo "manifest type"; exit 1; }
[[ $(type_of "$base/figure.wrl") == model/vrml ]] || { echo "world type"; exit 1; }
for f in hanim-player.js hanim-player.wasm; do
  curl -sf -D "$tmp/head" -H 'Accept-Encoding: gzip' "$base/$f" -o "$tmp/$f.got.gz"
  grep -qi '^Content-Encoding: gzip' "$tmp/head" || { echo "$f: not sent gzipped"; exit 1; }
  gunzip -c "$tmp/$f.got.gz" | cmp - "$tmp/player/$f" || { echo "$f: gzip differs"; exit 1; }
  curl -sf "$base/$f" | cmp - "$tmp/player/$f" || { echo "$f: differs"; exit 1; }
done
echo "pack_nginx: ok"
