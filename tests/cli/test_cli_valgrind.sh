#!/usr/bin/env bash
# The CLI's main paths under valgrind memcheck: no invalid access, no use of uninitialised values, no
# definite leak. Small inputs: memcheck runs about 30 times slower.
set -uo pipefail
lspbd=$(realpath "$1") examples=$(realpath "$2")
here=$(cd "$(dirname "$0")" && pwd)
source "$here/lib.sh"
if ! command -v valgrind >/dev/null; then echo "valgrind not installed: skipped"; exit 0; fi
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
vg=(valgrind --quiet --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite --track-origins=yes)
printf 'a,b\n0,0\n1,0\n0,1\n1,1\n' > X.csv
printf 'u\n0\n1\n1\n2\n' > Y.csv
expect 0 "" -- "${vg[@]}" "$lspbd" lssvm fit --x X.csv --y Y.csv --sigma 1 --C 10 -o l.json
expect 0 "" -- "${vg[@]}" "$lspbd" lssvm predict --model l.json --x X.csv -o P.csv
expect 0 "" -- "${vg[@]}" "$lspbd" train --demos "$examples/demos_2d.csv" --model-type ds2 --sigma 60 --C 1000 --stride 4 --cv -o m.json
expect 0 "" -- "${vg[@]}" "$lspbd" reproduce --model m.json --start -100,40 --velocity-field 10 --max-acceleration 500 \
  --workspace-min -200,-50 --workspace-max 50,150 -o traj.csv --summary s.json
expect 0 "" -- "${vg[@]}" "$lspbd" predict --model m.json --x <(printf 'x,y,d_x,d_y\n-50,60,10,-5\n') -o p.csv
expect 0 "" -- "${vg[@]}" "$lspbd" experiment --task "$examples/paper_task.yaml" --out exp --draws 1 --configs ds2 --threads 1
expect 3 "is not a number" -- "${vg[@]}" "$lspbd" lssvm fit --x <(printf 'a\n1\nx\n') --y Y.csv --sigma 1 --C 1 -o bad.json
finish
