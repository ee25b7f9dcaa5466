#!/usr/bin/env bash
# Installs the build into a scratch prefix, then builds and runs a consumer project that finds
# it with find_package(hanim) and links every target the package exports; the list it linked
# must be the list the installed package declares. Usage: run.sh BUILD_DIR CONSUMER_SOURCE_DIR
set -euo pipefail
build="$1"; consumer="$2"
prefix="$build/install-test/prefix"
rm -rf "$build/install-test"
cmake --install "$build" --prefix "$prefix" >/dev/null
cmake -S "$consumer" -B "$build/install-test/consumer" -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$build/install-test/consumer" >/dev/null
exported=$(grep -ho 'add_library(hanim::[A-Za-z0-9_]*' "$prefix"/lib*/cmake/hanim/hanimTargets.cmake |
  sed "s/add_library(//" | LC_ALL=C sort | tr '\n' ' ' | sed 's/ $//')
linked=$(cat "$build/install-test/consumer/linked_targets.txt")
if [[ "$exported" != "$linked" ]]; then
  echo "the consumer linked '$linked' but the package exports '$exported'" >&2
  exit 1
fi
for t in hanim::core hanim::vrml hanim::hanim hanim::codec; do
  [[ " $linked " == *" $t "* ]] || { echo "the package does not export $t" >&2; exit 1; }
done
echo "linked every exported target: $linked"
"$build/install-test/consumer/hanim_consumer"
