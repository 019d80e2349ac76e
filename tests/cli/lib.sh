# Shared by the command-line tests: sourced after setting `breach` (the
# command) and `tmp` (a scratch directory).
failures=0

fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

# expect_error NAME REGEX ARGS...: exit 1, stderr one line matching REGEX
expect_error() {
  local name=$1 regex=$2
  shift 2
  "$breach" -l warn "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  local lines
  lines=$(wc -l <"$tmp/err")
  if [ "$rc" -ne 1 ]; then
    fail "$name: exit status $rc, expected 1"
  elif [ "$lines" -ne 1 ]; then
    fail "$name: $lines lines on stderr, expected 1:"
    cat "$tmp/err"
  elif ! grep -Eq "$regex" "$tmp/err"; then
    fail "$name: '$(cat "$tmp/err")' does not match /$regex/"
  else
    echo "ok: $name: $(cat "$tmp/err")"
  fi
}
