#!/usr/bin/env bash
# Installs the Debian 12 packages hanim-stream builds with, only those missing.
# Idempotent: a second run changes nothing and asks no registry.
# Usage: scripts/deps.sh [--bench]   (--bench adds what the peer benchmark needs)
set -euo pipefail

# python3-numpy: the reference motion evaluator (../shared/tools/motion_error.py) the tests run.
# The renderer: OSMesa (headless GL), GL headers, libpng, stb (texture decoding), glslang (shader
# validation at build time), GLFW (the window), xvfb + xauth + xdotool (the window tests). clang and its
# runtime: the libFuzzer targets (scripts/fuzz.sh).
packages=(cmake g++ make pkg-config libgtest-dev libgmock-dev libbenchmark-dev zlib1g-dev python3
  libcurl4-openssl-dev libcpp-httplib-dev nginx-light
  python3-numpy libosmesa6-dev libgl-dev libpng-dev libstb-dev glslang-tools libglfw3-dev xvfb
  xauth xdotool clang libclang-rt-14-dev)
# GLM (header-only): the vectors, matrices and quaternions of hanim's public headers.
packages+=(libglm-dev)
if [[ "${1:-}" == "--bench" ]]; then
  packages+=(libcoin-dev view3dscene xvfb xauth time)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]})); then
  echo "deps: installing ${missing[*]}"
  sudo=""
  if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq "${missing[@]}"
fi
