#!/usr/bin/env bash
# Installs the built lspbd into a temporary prefix, then configures, builds and runs the consumer project.
set -euo pipefail
build_dir=$1 src=$2 cmake=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$cmake" --install "$build_dir" --prefix "$tmp/prefix" >/dev/null
"$cmake" -S "$src" -B "$tmp/build" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
"$cmake" --build "$tmp/build" >/dev/null
"$tmp/build/consumer"
