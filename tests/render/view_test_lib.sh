# Shared by the hanim-view shell tests (sourced): pass/fail counting and a PNG's size.
fails=0; passes=0
check() {  # check NAME EXPECTED_STATUS COMMAND...: the command's exit status (output in $tmp/out)
  local name=$1 want=$2; shift 2
  "$@" >"$tmp/out" 2>&1; local got=$?
  if [[ $got -eq $want ]]; then passes=$((passes+1)); else
    echo "FAIL $name: exit $got, wanted $want"; sed 's/^/  | /' "$tmp/out" | head -20; fails=$((fails+1)); fi
}
expect() {  # expect NAME CONDITION...
  local name=$1; shift
  if "$@"; then passes=$((passes+1)); else echo "FAIL $name"; fails=$((fails+1)); fi
}
# Width and height of a PNG, from its IHDR chunk.
png_size() { python3 -c 'import struct,sys; d=open(sys.argv[1],"rb").read(24); assert d[:8]==b"\x89PNG\r\n\x1a\n"; print("%dx%d" % struct.unpack(">II", d[16:24]))' "$1"; }
