# Helpers for the CLI tests: run a command, check its exit code and that stderr contains a text.
fails=0 passes=0
expect() {  # expect CODE "STDERR SUBSTRING" -- command...
  local want=$1 text=$2; shift 3
  local err rc=0
  err=$("$@" 2>&1 >/dev/null) || rc=$?
  if [[ $rc -ne $want ]]; then
    echo "FAIL: exit $rc (want $want): $*"; echo "  stderr: $err"; fails=$((fails + 1)); return
  fi
  if [[ -n $text && $err != *"$text"* ]]; then
    echo "FAIL: stderr lacks '$text': $*"; echo "  stderr: $err"; fails=$((fails + 1)); return
  fi
  passes=$((passes + 1))
}
check() {  # check "description" test-expression...
  local what=$1; shift
  if "$@"; then passes=$((passes + 1)); else echo "FAIL: $what"; fails=$((fails + 1)); fi
}
finish() {
  echo "$passes passed, $fails failed"
  [[ $fails -eq 0 ]]
}
