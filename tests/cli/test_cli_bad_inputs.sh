#!/usr/bin/env bash
# The bad-input corpus (tests/data/bad/MANIFEST): every file through the CLI reader it is meant for. Each must
# exit 3 with its message, write nothing, and leave an existing output as it was. Then directories and a
# file over the size limit.
set -uo pipefail
lspbd=$(realpath "$1") bad=$(realpath "$2") examples=$(realpath "$3")
here=$(cd "$(dirname "$0")" && pwd)
source "$here/lib.sh"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
printf 'u\n1\n2\n' > Y.csv
"$lspbd" train --demos "$examples/demos_2d.csv" --model-type ds1 --sigma 60 --C 100 -o good.json 2>/dev/null
echo "precious" > existing.csv
printf 'start,t,x,y,z\n0,0,0,-600,-520\n' > traj.csv
has_arm=0
"$lspbd" arm --help > /dev/null 2>&1 && has_arm=1   # the arm layer is optional (LSPBD_BUILD_ROBOT)

run_reader() {  # reader file output
  case $1 in
    demos) "$lspbd" train --demos "$2" --model-type ds1 --sigma 1 --C 1 -o "$3" ;;
    matrix) "$lspbd" lssvm fit --x "$2" --y Y.csv --sigma 1 --C 1 -o "$3" ;;
    model) "$lspbd" reproduce --model "$2" --start 0,0 -o "$3" ;;
    task) "$lspbd" experiment --task "$2" --out "$3" ;;
    urdf) "$lspbd" arm ik --traj traj.csv --task "$examples/paper_task.yaml" --urdf "$2" -o "$3" ;;
  esac
}

while IFS='|' read -r file reader message; do
  file=$(echo "$file" | xargs); reader=$(echo "$reader" | xargs); message=$(echo "$message" | sed 's/^ *//; s/ *$//')
  [[ -z $file || $file == \#* ]] && continue
  [[ $reader == urdf && $has_arm == 0 ]] && continue
  expect 3 "$message" -- run_reader "$reader" "$bad/$file" "out_$file"
  check "$file: nothing written" test ! -e "out_$file"
  cp existing.csv kept.csv
  run_reader "$reader" "$bad/$file" kept.csv 2>/dev/null
  check "$file: an existing output is left as it was" cmp -s existing.csv kept.csv
done < "$bad/MANIFEST"

mkdir adir
expect 3 "adir: is a directory, not a file" -- "$lspbd" train --demos adir --model-type ds1 --sigma 1 --C 1 -o o1.json
expect 3 "adir: is a directory, not a file" -- "$lspbd" reproduce --model adir --start 0,0 -o o2.csv
expect 3 "adir: is a directory, not a file" -- "$lspbd" experiment --task adir --out o3
truncate -s 1100M huge.csv   # sparse: no disk used
expect 3 "more than the limit of 1073741824" -- "$lspbd" lssvm fit --x huge.csv --y Y.csv --sigma 1 --C 1 -o o4.json
check "nothing written for directories and huge files" test -z "$(ls -d o1.json o2.csv o3 o4.json 2>/dev/null)"
check "no temporary files left" test -z "$(ls -A | grep -- '.tmp-' || true)"
finish
