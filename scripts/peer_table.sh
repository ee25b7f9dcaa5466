#!/usr/bin/env bash
# The "view3dscene agreement on corpus/others" table of docs/PERFORMANCE.md: every .wrl, .wrz and
# .wrl.gz under $HANIM_CORPUS/others drawn by view3dscene (under xvfb-run) and by us at time 0,
# 400x300, with `Viewpoint {}` inserted after the header where the file has no Viewpoint at all
# (view3dscene frames such a world, the spec and we use the default Viewpoint); the silhouettes'
# IoU per world (build/tests/render/hanim_render_peer_table). The corpus is never written: the
# worlds view3dscene reads are in OUT/mirror, a tree of symbolic links with the changed files
# (decompressed, Viewpoint inserted) in place. view3dscene's pictures are kept in OUT/v3d and
# reused when there (delete them to redraw).
# Usage: scripts/peer_table.sh [OUT [PATTERN]]   (default /tmp/hanim_peer; takes ~25 s a world)
# PATTERN (grep -E on the path under others/, e.g. 'vrml_2/(kings_head|indexed_line_set)')
# keeps only the worlds it matches: one world's row without redrawing the rest.
set -uo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
corpus="${HANIM_CORPUS:-$top/../shared/corpus}"
others="$(cd "$corpus/others" && pwd)"
out="${1:-/tmp/hanim_peer}"
only="${2:-}"
tool="$top/build/tests/render/hanim_render_peer_table"
mkdir -p "$out/v3d"
rm -rf "$out/mirror" && mkdir -p "$out/mirror" && cp -rs "$others" "$out/mirror/others"
: >"$out/index.txt"
cd "$others"
find . -type f \( -name '*.wrl' -o -name '*.wrz' -o -name '*.wrl.gz' \) | sort | while read -r f; do
  rel=${f#./}
  if [[ -n $only ]] && ! grep -Eq -- "$only" <<<"$rel"; then continue; fi
  m="$out/mirror/others/$rel"
  case $rel in
    *.wrl) cat=cat; dst=$m ;;
    *.wrz) cat=zcat; dst=${m%.wrz}.wrl ;;
    *.wrl.gz) cat=zcat; dst=${m%.gz} ;;
  esac
  name=$(echo "$rel" | tr '/' '_')
  if $cat "$f" | grep -q Viewpoint; then note=own; else note=inserted; fi
  if [[ $note == inserted || $cat == zcat ]]; then
    rm -f "$m" "$dst"
    if [[ $note == inserted ]]; then
      $cat "$f" | { IFS= read -r first; printf '%s\nViewpoint {}\n' "$first"; cat; } >"$dst"
    else
      $cat "$f" >"$dst"
    fi
  fi
  png="$out/v3d/$name.png"
  if [[ ! -f $png ]]; then
    timeout -k 5 180 xvfb-run -a -n $((100 + RANDOM % 4000)) -s '-screen 0 1024x768x24' \
      view3dscene "$dst" --geometry 400x300 --no-sound --screenshot 0 "$png" \
      >"$out/v3d/$name.log" 2>&1 || echo "view3dscene: $rel: exit $?" >&2
  fi
  # Tab-separated: a path may hold spaces.
  printf '%s\t%s\t%s\t%s\n' "$others/$rel" "$dst" "$png" "$note" >>"$out/index.txt"
done
HANIM_PEER_INDEX="$out/index.txt" HANIM_PEER_ROOT="$others" HANIM_PEER_OUT="$out/ours" \
  "$tool" --gtest_brief=1 | grep '^|'
