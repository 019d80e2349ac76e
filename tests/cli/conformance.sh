#!/usr/bin/env bash
# breach conformance over every module and transfer of the build tree (the
# deliberately broken test-broken-* plugins are skipped unless named), and
# the broken test module reported FAIL with its reason.
# Usage: conformance.sh BREACH (in the test environment)
set -u
breach=${1:?usage: conformance.sh BREACH}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

# Known failures, found by the driver and not fixed yet: "plugin check"
# pairs.  A listed check that passes is reported too, so that the list
# shrinks as they are fixed.
known=(
)
is_known() {
  local k
  for k in "${known[@]}"; do [ "$k" = "$1 $2" ] && return 0; done
  return 1
}

"$breach" conformance >"$tmp/all" 2>&1
cat "$tmp/all"
grep -q '^conformance: ' "$tmp/all" || fail "no summary line"
for p in fluid-levelset pfem2 copy test-decay; do
  [ "$(grep -c "^[a-z]* *$p " "$tmp/all")" -eq 4 ] || fail "$p: not four checks"
done
grep -q "test-broken-counter" "$tmp/all" && fail "test-broken-* must be skipped unless named"
while read -r kind name check verdict rest; do
  case "$kind" in module|transfer) ;; *) continue ;; esac
  if [ "$verdict" = "FAIL:" ]; then
    is_known "$name" "$check" || fail "$name $check: $rest"
  elif [ "$verdict" = "ok" ] && is_known "$name" "$check"; then
    fail "$name $check now passes: remove it from the known failures"
  fi
done <"$tmp/all"

# the broken module: named, it runs and fails rollback with the reason
if "$breach" conformance test-broken-counter >"$tmp/broken" 2>&1; then
  fail "test-broken-counter passed"
fi
cat "$tmp/broken"
grep -q "^module *test-broken-counter *rollback *FAIL: after a rejected step, saved state 'module/test-broken-counter/calls' differs" "$tmp/broken" ||
  fail "test-broken-counter: rollback not reported with its reason"
grep -q "^conformance: 1 plugins, .* [1-9][0-9]* failed" "$tmp/broken" ||
  fail "test-broken-counter: summary does not count the failure"
# a name not on the path
"$breach" conformance no-such-plugin >"$tmp/none" 2>&1 && fail "an unknown name passed"
grep -q "no-such-plugin .*FAIL: no plugin of that name" "$tmp/none" || fail "unknown name not reported"

[ "$failures" -eq 0 ] || exit 1
echo "conformance: all checks passed"
