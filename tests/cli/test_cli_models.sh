#!/usr/bin/env bash
# End to end through the CLI on the bundled synthetic demos: train every model type in 2-D and 3-D,
# reproduce from the demos' starts with the velocity field, and every reproduction converges.
# Then the error contract of train / predict / reproduce: exit 3, message, nothing written.
set -uo pipefail
lspbd=$(realpath "$1") examples=$(realpath "$2")
here=$(cd "$(dirname "$0")" && pwd)
source "$here/lib.sh"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$tmp"

starts_of() {  # the first row of every demo, as a CSV of positions
  awk -F, 'NR == 1 { out = $3; for (i = 4; i <= NF; i++) out = out "," $i; print out; next }
           $1 != last { out = $3; for (i = 4; i <= NF; i++) out = out "," $i; print out; last = $1 }' "$1"
}
all_converged() {  # summary.json: every record converged
  /usr/bin/python3 -c "import json,sys; r=json.load(open('$1')); sys.exit(0 if r and all(x['status']=='converged' for x in r) else 1)"
}

for d in 2d 3d; do
  starts_of "$examples/demos_$d.csv" > starts_$d.csv
  for type in position ds1 ds2; do
    expect 0 "" -- "$lspbd" train --demos "$examples/demos_$d.csv" --model-type $type --sigma 60 --C 1000 -o m_${d}_$type.json
    expect 0 "3 of 3 converged" -- "$lspbd" reproduce --model m_${d}_$type.json --starts starts_$d.csv --velocity-field 10 \
      -o traj_${d}_$type.csv --summary sum_${d}_$type.json
    check "$d $type: every reproduction converged" all_converged sum_${d}_$type.json
  done
done
check "trajectory header" test "$(head -1 traj_2d_ds2.csv)" = "start,t,x,y,d_x,d_y,dd_x,dd_y"

# predict: header = the model's outputs; ds2 inputs are positions then d_<name>
printf 'x,y,d_x,d_y\n-50,60,10,-5\n' > q.csv
expect 0 "" -- "$lspbd" predict --model m_2d_ds2.json --x q.csv -o p.csv
check "ds2 outputs" test "$(head -1 p.csv)" = "d_x,d_y,dd_x,dd_y"
expect 0 "" -- "$lspbd" predict --model m_2d_position.json --x q.csv -o p0.csv
check "position outputs" test "$(head -1 p0.csv)" = "next_x,next_y"
expect 3 "q.csv: column 'z' (an input of the model) is missing" -- "$lspbd" predict --model m_3d_ds1.json --x q.csv -o p1.csv

# LASA-style .mat input with recorded velocities, when the dataset is here (read in place, never copied)
lasa=${LSPBD_LASA_DIR:-$examples/../../shared/data/lasa}
if [[ -f $lasa/Angle.mat ]]; then
  expect 0 "" -- "$lspbd" train --demos "$lasa/Angle.mat" --model-type ds1 --sigma 5 --C 100 --stride 2 -o lasa.json
else
  echo "skip: LASA data not found at $lasa (set LSPBD_LASA_DIR)"
fi

# the registry's kinds: lspbd models lists them, train takes each; stable-ds1 and gmr choose their settings
check "models lists stable-ds1 as stable" bash -c "'$lspbd' models | grep -q '^stable-ds1 *first order *stable'"
check "models --json is JSON with every kind" /usr/bin/python3 -c "
import json, subprocess, sys
kinds = json.loads(subprocess.run(['$lspbd', 'models', '--json'], capture_output=True, text=True).stdout)
sys.exit(0 if [k['name'] for k in kinds] == ['position', 'ds1', 'ds2', 'prior-ds1', 'stable-ds1', 'gmr', 'stable-ds2'] else 1)"
expect 0 "chose sigma = " -- "$lspbd" train --demos "$examples/demos_2d.csv" --model-type stable-ds1 -o m_stable.json
expect 0 "3 of 3 converged" -- "$lspbd" reproduce --model m_stable.json --starts starts_2d.csv -o traj_stable.csv --summary sum_stable.json
expect 0 "chose components = " -- "$lspbd" train --demos "$examples/demos_2d.csv" --model-type gmr -o m_gmr.json
expect 0 "" -- "$lspbd" predict --model m_gmr.json --x q.csv -o p_gmr.csv
check "gmr outputs" test "$(head -1 p_gmr.csv)" = "d_x,d_y"

# errors: exit 3, nothing written
# without --sigma and --C every kind chooses them (leave-one-demonstration-out over the default grid)
expect 0 "chose sigma = " -- "$lspbd" train --demos "$examples/demos_2d.csv" --model-type ds2 -o m_ds2_auto.json
expect 0 "stable-ds2 (second order, stable)" -- "$lspbd" train --demos "$examples/demos_2d.csv" --model-type stable-ds2 -o m_sds2.json
expect 0 "3 of 3 converged" -- "$lspbd" reproduce --model m_sds2.json --starts starts_2d.csv -o traj_sds2.csv
check "models lists stable-ds2 as second order and stable" bash -c "'$lspbd' models | grep -q '^stable-ds2 *second order *stable'"
expect 3 "gmr takes no --sigma or --C" -- "$lspbd" train --demos "$examples/demos_2d.csv" --model-type gmr --sigma 5 --C 1 -o bad11.json
expect 3 "give both --sigma and --C, or neither" -- "$lspbd" train --demos "$examples/demos_2d.csv" --model-type prior-ds1 --sigma 5 -o bad12.json
expect 3 "--cv is for the LS-SVM formalisms" -- "$lspbd" train --demos "$examples/demos_2d.csv" --model-type gmr --cv -o bad13.json
expect 3 "is a 'lspbd-lssvm' file, expected 'lspbd-motion-model'" -- bash -c \
  "printf 'a\n1\n2\n' > X.csv; printf 'b\n1\n2\n' > Y.csv; '$lspbd' lssvm fit --x X.csv --y Y.csv --sigma 1 --C 1 -o l.json 2>/dev/null; '$lspbd' reproduce --model l.json --start 1 -o bad1.csv"
expect 3 "--start has 3 entries, the model has 2 dimensions" -- "$lspbd" reproduce --model m_2d_ds1.json --start 1,2,3 -o bad2.csv
expect 3 "dt must be a finite number > 0, got -0.1" -- "$lspbd" reproduce --model m_2d_ds1.json --start -100,40 --dt -0.1 -o bad3.csv
expect 3 "the position recursion steps by its training sampling period" -- "$lspbd" reproduce --model m_2d_position.json --start -100,40 --dt 0.01 -o bad4.csv
expect 3 "--start: 'abc' is not a finite number" -- "$lspbd" reproduce --model m_2d_ds1.json --start abc,1 -o bad5.csv
expect 3 "goal has 3 entries, the demonstrations have 2 dimensions" -- "$lspbd" train --demos "$examples/demos_2d.csv" --model-type ds1 --sigma 60 --C 10 --goal 0,0,0 -o bad6.json
expect 3 "column 'w' is missing" -- "$lspbd" train --demos "$examples/demos_2d.csv" --columns x,w --model-type ds1 --sigma 60 --C 10 -o bad7.json
expect 2 "" -- "$lspbd" train --demos "$examples/demos_2d.csv" --model-type ds3 --sigma 60 --C 10 -o bad8.json
expect 2 "--start or --starts" -- "$lspbd" reproduce --model m_2d_ds1.json -o bad9.csv
check "nothing written on error" test -z "$(ls bad* 2>/dev/null)"
finish
