#!/usr/bin/env bash
# Builds the web player (issue 16) into build-web/: hanim-player.js (the emscripten module and the
# <hanim-player> element in one script), hanim-player.wasm, index.html and the sample world and
# motion the page shows (worlds/). Installs emscripten (Debian's) when it is missing, as
# scripts/deps.sh installs the rest. Incremental: a second run rebuilds only what changed.
# Usage: scripts/web.sh [BUILD_DIR]     (default: build-web of the checkout)
#   HANIM_WEB_BUILD_TYPE=Release|MinSizeRel (default Release: -O2, measured against -Oz in
#   docs/PERFORMANCE.md)
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${1:-$root/build-web}
build_type=${HANIM_WEB_BUILD_TYPE:-Release}

# emscripten (Debian's 3.1.6; its ports download from the internet and are not used) and the rest
# of the project's packages: glm, stb and Duktape are the host's, used as they are.
"$root/scripts/deps.sh" --web

# This machine's node is not Debian's: emscripten's own tools need Debian's node modules.
export NODE_PATH=/usr/share/nodejs
# emscripten's cache (its libc and libc++ built on first use) in the build directory when the
# system one cannot be written, so the build needs no root.
if [[ ! -w /usr/share/emscripten/cache ]]; then
  export EM_CACHE=${EM_CACHE:-$out/em-cache}
fi

# FreeType (Text) from Debian's source package, as emscripten's port cannot download: apt needs a
# deb-src entry for bookworm, added once. Unpacked into BUILD_DIR/src/freetype
# (viewer/web/cmake/freetype.cmake builds it).
ft_src=$out/src/freetype
fetched_freetype=0
if [[ ! -f "$ft_src/CMakeLists.txt" ]]; then
  if ! grep -rqsE '^(Types: deb-src|deb-src )' /etc/apt/sources.list /etc/apt/sources.list.d/; then
    sudo=$([[ $(id -u) -eq 0 ]] || echo sudo)
    printf 'Types: deb-src\nURIs: http://deb.debian.org/debian\nSuites: bookworm\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' |
      $sudo tee /etc/apt/sources.list.d/hanim-bookworm-src.sources >/dev/null
    $sudo apt-get update -qq
  fi
  rm -rf "$out/src/freetype-fetch"
  mkdir -p "$out/src/freetype-fetch"
  # Without it (no network to the Debian mirror) the player is built without Text, and says so.
  if (cd "$out/src/freetype-fetch" && apt-get source -qq freetype >/dev/null) &&
    mv "$out/src/freetype-fetch"/freetype-*/ "$ft_src"; then
    fetched_freetype=1
  else
    echo "web: apt-get source freetype failed: the player is built without Text" >&2
  fi
  rm -rf "$out/src/freetype-fetch"
fi

if [[ -f "$out/build.ninja" && $fetched_freetype -eq 1 ]]; then
  cmake "$out"  # configured before the source was there: Text now
elif [[ ! -f "$out/build.ninja" ]]; then
  emcmake cmake -S "$root/viewer/web" -B "$out" -G Ninja -DCMAKE_BUILD_TYPE="$build_type"
fi
jobs=${HANIM_WEB_JOBS:-2}
cmake --build "$out" -j "$jobs"
echo "web: built $out (serve it: hanim serve --web-root $out, then open http://127.0.0.1:PORT/)"
