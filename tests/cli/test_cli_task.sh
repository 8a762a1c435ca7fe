#!/usr/bin/env bash
# `lspbd experiment` / `tune` / `generate-demos` on the bundled replica task, and bad task files: exit 3,
# a message naming the line and key, nothing written.
set -uo pipefail
lspbd=$(realpath "$1") examples=$(realpath "$2")
here=$(cd "$(dirname "$0")" && pwd)
source "$here/lib.sh"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$tmp"

expect 0 "" -- "$lspbd" experiment --task "$examples/paper_task.yaml" --out exp --draws 2 --configs ds2,position,ds2-no-vf
for f in results.json summary.md training_demos.csv trajectories/ds2.csv trajectories/position.csv; do
  check "experiment wrote $f" test -s exp/$f
done
check "summary has the paper's figures beside ours" grep -q "| ds2 | .* | 94% |" exp/summary.md
expect 0 "" -- "$lspbd" tune --task "$examples/paper_task.yaml" --out tune --sigmas 210,300 --Cs 16,50
check "tune wrote tune.json" test -s tune/tune.json
check "tune names a best point" grep -q "Best (success" tune/tune.md
expect 0 "" -- "$lspbd" generate-demos --task "$examples/paper_task.yaml" --seed 3 -o demos3.csv
check "generated demos have the header" test "$(head -1 demos3.csv)" = "demo,t,x,y,z"

cp "$examples/paper_demos.csv" .
base='tool: {diameter: 120}
starts: {list: [[0, -600, -100]]}
demonstrations: {file: paper_demos.csv}
model: {type: ds2, sigma: 300, C: 16}'
printf '%s\ncolour: red\n' "$base" > unknown.yaml
expect 3 "unknown.yaml line 5, key 'colour': unknown key" -- "$lspbd" experiment --task unknown.yaml --out bad1
printf '%s\nobstacles:\n  - {type: cylinder, center: [0, 0, 0], radius: -20, height: 10}\n' "$base" > radius.yaml
expect 3 "radius.yaml line 6, key 'obstacles[0].radius': must be > 0, got -20" -- "$lspbd" experiment --task radius.yaml --out bad2
printf '%s\nboundary: {min: [-10, -10, -10], max: [10, 10, 10]}\n' "$base" > outside.yaml
expect 3 "outside.yaml line 2, key 'starts': start 1" -- "$lspbd" experiment --task outside.yaml --out bad3
printf '%s\n' "${base/paper_demos.csv/missing.csv}" > missing.yaml
expect 3 "missing.yaml line 3, key 'demonstrations.file'" -- "$lspbd" experiment --task missing.yaml --out bad4
expect 3 "no such file" -- "$lspbd" experiment --task nope.yaml --out bad5
check "nothing written on error" test -z "$(ls -d bad* 2>/dev/null)"
finish
