#!/usr/bin/env bash
# The CLI contract of `lspbd lssvm fit|predict`: exit codes 0 ok, 2 usage, 3 bad input; nothing written
# on error; an existing output is left as it was.
set -uo pipefail
lspbd=$(realpath "$1")
here=$(cd "$(dirname "$0")" && pwd)
source "$here/lib.sh"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$tmp"

printf 'a,b\n0,0\n1,0\n0,1\n1,1\n0.5,0.5\n' > X.csv
printf 'u,v\n0,1\n1,2\n1,3\n2,4\n1,2.5\n' > Y.csv
printf 'b,a,extra\n0.5,0.5,9\n0,0,9\n' > Q.csv

expect 0 "" -- "$lspbd" lssvm fit --x X.csv --y Y.csv --sigma 1 --C 100 -o m.json
check "model written" test -s m.json
expect 0 "" -- "$lspbd" lssvm predict --model m.json --x Q.csv -o P.csv
check "prediction header is Y's names" test "$(head -1 P.csv)" = "u,v"
check "one row per query" test "$(wc -l < P.csv)" -eq 3

# a fixed-size LS-SVM: the model file records its landmarks
expect 0 "" -- "$lspbd" lssvm fit --x X.csv --y Y.csv --sigma 1 --C 100 --approx nystrom:3 -o mn.json
check "model file records the Nystrom landmarks" grep -q '"nystrom_landmarks":3' mn.json
expect 0 "" -- "$lspbd" lssvm predict --model mn.json --x Q.csv -o PN.csv
expect 3 "--approx: 'nystrom:x' is not 'exact' or 'nystrom:M'" -- "$lspbd" lssvm fit --x X.csv --y Y.csv --sigma 1 --C 1 --approx nystrom:x -o mn2.json

# usage errors: 2
expect 2 "--x is required" -- "$lspbd" lssvm fit --y Y.csv --sigma 1 --C 1 -o m2.json
expect 2 "" -- "$lspbd" lssvm fit --x X.csv --y Y.csv --sigma abc --C 1 -o m2.json
expect 2 "" -- "$lspbd" nosuchcommand
expect 2 "" -- "$lspbd"
expect 0 "" -- "$lspbd" lssvm fit --help
expect 0 "" -- "$lspbd" lssvm predict --help
expect 0 "" -- "$lspbd" --help

# bad input: 3, nothing written
expect 3 "sigma must be a finite number > 0, got -1" -- "$lspbd" lssvm fit --x X.csv --y Y.csv --sigma -1 --C 1 -o m2.json
expect 3 "C must be a finite number > 0, got 0" -- "$lspbd" lssvm fit --x X.csv --y Y.csv --sigma 1 --C 0 -o m2.json
printf 'u\n1\n2\n' > Yshort.csv
expect 3 "X.csv has 5 rows but Yshort.csv has 2" -- "$lspbd" lssvm fit --x X.csv --y Yshort.csv --sigma 1 --C 1 -o m2.json
printf 'a,b\n0,0\n1,oops\n' > Xbad.csv
expect 3 "Xbad.csv line 3: column 'b' is not a number ('oops')" -- "$lspbd" lssvm fit --x Xbad.csv --y Y.csv --sigma 1 --C 1 -o m2.json
expect 3 "missing.csv: no such file" -- "$lspbd" lssvm fit --x missing.csv --y Y.csv --sigma 1 --C 1 -o m2.json
check "nothing written on error" test ! -e m2.json
printf 'x,y\n1,2\n' > Qwrong.csv
cp P.csv P.before
expect 3 "Qwrong.csv: column 'a' (an input of the model) is missing" -- "$lspbd" lssvm predict --model m.json --x Qwrong.csv -o P.csv
check "existing output untouched on error" cmp -s P.csv P.before
head -c 100 m.json > trunc.json
expect 3 "trunc.json: not valid JSON (truncated or edited?)" -- "$lspbd" lssvm predict --model trunc.json --x Q.csv -o P2.csv
check "no temporary files left" test -z "$(ls -A | grep -- '.tmp-' || true)"
finish
