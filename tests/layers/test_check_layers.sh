#!/usr/bin/env bash
# The layer check passes on the tree as it is, and fails on each kind of planted back-edge.
# Usage: test_check_layers.sh SOURCE_DIR
set -euo pipefail
src=$1
"$src/scripts/check-layers" "$src"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
plant() {  # plant WHAT FILE LINE EXPECTED-MESSAGE
  local what=$1 file=$2 line=$3 expect=$4
  rm -rf "$tmp/t" && mkdir -p "$tmp/t" && cp -r "$src/scripts" "$src/src" "$src/include" "$tmp/t/"
  printf '%s\n' "$line" >> "$tmp/t/$file"
  if out=$("$tmp/t/scripts/check-layers" "$tmp/t" 2>&1); then
    echo "FAIL: the check passed with $what planted in $file"; fails=$((fails + 1))
  elif ! grep -qF -- "$expect" <<< "$out"; then
    echo "FAIL: $what: the message does not say '$expect':"; echo "$out"; fails=$((fails + 1))
  else
    echo "ok: $what rejected ($(grep -F -- "$expect" <<< "$out" | head -n 1))"
  fi
}
plant "core including task" src/core/kernel.cpp '#include "lspbd/task/task.hpp"' "layer 'core' includes 'lspbd/task/task.hpp'"
plant "learn including motion (public header)" include/lspbd/learn/lssvm.hpp '#include "lspbd/motion/motion_model.hpp"' \
  "layer 'learn' includes 'lspbd/motion/motion_model.hpp'"
plant "robot including sim" src/robot/arm.cpp '#include "lspbd/sim/simulation.hpp"' "layer 'robot' includes"
plant "evaluate including robot (beside, not below)" src/evaluate/metrics.cpp '#include "lspbd/robot/arm.hpp"' \
  "layer 'evaluate' includes 'lspbd/robot/arm.hpp'"
plant "io including a private learn helper" src/io/io.cpp '#include "learn/detail/kmeanspp.hpp"' "layer 'io' includes 'learn/detail/kmeanspp.hpp'"
plant "a public header including a private one" include/lspbd/core/kernel.hpp '#include "core/detail/vexp.hpp"' \
  "a public header includes the private header"
plant "the model interface including a concrete model" src/motion/motion_model.cpp '#include "lspbd/motion/gmr.hpp"' \
  "includes the concrete model lspbd/motion/gmr.hpp"
plant "a relative include" src/sim/simulation.cpp '#include "../core/detail/format.hpp"' "by a relative path"
mkdir -p "$tmp/x"
rm -rf "$tmp/t" && mkdir -p "$tmp/t" && cp -r "$src/scripts" "$src/src" "$src/include" "$tmp/t/"
echo 'int x;' > "$tmp/t/src/stray.cpp"
if "$tmp/t/scripts/check-layers" "$tmp/t" > /dev/null 2>&1; then echo "FAIL: a file outside the layers passed"; fails=$((fails + 1)); else echo "ok: a file outside the layers rejected"; fi
exit $((fails > 0))
