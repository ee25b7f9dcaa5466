#!/usr/bin/env bash
# hanim-view's bad usage: an unknown option, an option missing its value, a malformed number or
# value exit 2 with one line on stderr naming the option, before any world is read or any GL
# context made. Environment: VIEW (the binary), SAMPLES (samples/).
set -u
fails=0; passes=0
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fig=$SAMPLES/figure.wrl
bad_usage() {  # bad_usage NAME OPTION ARGS...
  local name=$1 option=$2; shift 2
  "$VIEW" "$@" >"$tmp/out" 2>"$tmp/err"; local got=$?
  local lines; lines=$(wc -l <"$tmp/err")
  if [[ $got -eq 2 && $lines -eq 1 && ! -s "$tmp/out" ]] && grep -qF -- "$option" "$tmp/err"; then
    passes=$((passes+1))
  else
    echo "FAIL $name: exit $got (wanted 2), $lines stderr line(s) (wanted 1 naming '$option')"
    sed 's/^/  | err: /' "$tmp/err" | head -5; sed 's/^/  | out: /' "$tmp/out" | head -5
    fails=$((fails+1))
  fi
}
"$VIEW" --help >"$tmp/help" 2>&1; status=$?
if [[ $status -eq 0 ]] && grep -q '^usage: hanim-view' "$tmp/help" && grep -q -- '--frames A:B' "$tmp/help" \
   && grep -q 'exit status: 0 done' "$tmp/help" && grep -q 'viewpoint (default)' "$tmp/help" \
   && grep -q 'the VRML default (at 0 0 10' "$tmp/help"; then passes=$((passes+1)); else
  echo "FAIL help (exit $status)"; head -20 "$tmp/help"; fails=$((fails+1)); fi

bad_usage unknown --bogus --headless "$fig" --out "$tmp/a.png" --bogus
bad_usage short-unknown -x "$fig" -x
bad_usage no-world WORLD
bad_usage three-files "$fig" "$fig" "$fig" "$fig"
bad_usage size-missing --size --headless "$fig" --out "$tmp/a.png" --size
bad_usage size-malformed --size --headless "$fig" --out "$tmp/a.png" --size 400
bad_usage size-range --size --headless "$fig" --out "$tmp/a.png" --size 0x300
bad_usage frames-missing --frames --headless "$fig" --out "$tmp/a_%d.png" --frames
bad_usage frames-malformed --frames --headless "$fig" --out "$tmp/a_%d.png" --frames 5:2
bad_usage fps-missing --fps --headless "$fig" --out "$tmp/a.png" --fps
bad_usage fps-malformed --fps --headless "$fig" --out "$tmp/a.png" --fps 30fps
bad_usage fps-zero --fps --headless "$fig" --out "$tmp/a.png" --fps 0
bad_usage samples-range --samples --headless "$fig" --out "$tmp/a.png" --samples 65
bad_usage samples-malformed --samples --headless "$fig" --out "$tmp/a.png" --samples four
bad_usage line-width-range --line-width --headless "$fig" --out "$tmp/a.png" --line-width 0.5
bad_usage line-width-malformed --line-width --headless "$fig" --out "$tmp/a.png" --line-width 2px
bad_usage text-value --text --headless "$fig" --out "$tmp/a.png" --text bitmap
bad_usage columns-malformed --columns --headless "$fig" --contact-sheet "$tmp/s.png" --columns x
bad_usage camera --camera --headless "$fig" --out "$tmp/a.png" --camera sideways
bad_usage out-missing --out --headless "$fig" --out
bad_usage clip-missing --clip "$fig" --clip
bad_usage allow-missing --allow "$fig" --allow
bad_usage representation-empty --representation "$fig" http://127.0.0.1:9/m/manifest.json --representation ""
bad_usage representation-no-url --representation --headless "$fig" --out "$tmp/a.png" --representation raw
bad_usage headless-needs-out --headless --headless "$fig"
bad_usage out-needs-headless --out "$fig" --out "$tmp/a.png"
bad_usage pattern --out --headless "$fig" --frames 0:3 --out "$tmp/a.png"
bad_usage screenshot --screenshot --headless "$fig" --out "$tmp/a.png" --screenshot "$tmp/b.png"

echo "hanim-view usage: $passes passed, $fails failed"
[[ $fails -eq 0 ]]
