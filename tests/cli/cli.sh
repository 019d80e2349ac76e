#!/usr/bin/env bash
# The breach command end to end: the demo runs, listings work, and every
# bad input of tests/data/bad gets exactly one error line with its location
# and exit status 1.  Usage: cli.sh BREACH_BINARY
set -u
breach=$(readlink -f "$1")
data=${BREACH_TEST_DATA:?}/bad
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck source=lib.sh
. "$(dirname "$0")/lib.sh"

# the demo scene runs and writes its output
cd "$tmp" || exit 1
if "$breach" -l warn run -p none "${BREACH_SOURCE_ROOT:?}/examples/demo/scene.yaml" -o demo; then
  for f in demo/run.h5 demo/run.xmf; do
    [ -s "$f" ] || fail "demo: $f missing"
  done
  echo "ok: demo ran"
else
  fail "demo run failed"
fi
# a second run into the same directory is refused, -f allows it
expect_error "non-empty output" "demo.*not empty" run -p none \
  "$BREACH_SOURCE_ROOT/examples/demo/scene.yaml" -o demo
"$breach" -l warn run -p none -f "$BREACH_SOURCE_ROOT/examples/demo/scene.yaml" -o demo ||
  fail "--overwrite run failed"

# Ctrl-C ends the step, writes a checkpoint and exits 130; --restart goes on
sed -e 's/end: 2.0 s/end: 100000 s/' -e 's|dir: out/demo|dir: long|' \
  "$BREACH_SOURCE_ROOT/examples/demo/scene.yaml" >"$tmp/long.yaml"
timeout -s INT --preserve-status 2 "$breach" -l warn run -p none "$tmp/long.yaml" 2>"$tmp/err"
rc=$?
if [ "$rc" -ne 130 ]; then
  fail "interrupt: exit status $rc, expected 130 ($(cat "$tmp/err"))"
elif [ ! -s long/checkpoint.h5 ] || ! grep -q "continue with --restart" "$tmp/err"; then
  fail "interrupt: no checkpoint or no hint ($(cat "$tmp/err"))"
else
  echo "ok: interrupt: $(cat "$tmp/err")"
  sed -i 's/end: 100000 s/end: 100000.5 s/' "$tmp/long.yaml"
  timeout -s INT --preserve-status 2 "$breach" -l info run -p none "$tmp/long.yaml" \
    --restart long/checkpoint.h5 2>"$tmp/err"
  grep -q "restarted from long/checkpoint.h5" "$tmp/err" || fail "restart after interrupt: $(cat "$tmp/err")"
fi

"$breach" plugins >"$tmp/plugins" || fail "breach plugins failed"
for name in ergun darcy forchheimer exponential custom copy test-decay; do
  grep -q " $name " "$tmp/plugins" || fail "breach plugins does not list $name"
done
grep -q "ABI 3.0" "$tmp/plugins" || fail "breach plugins does not flag test-abi"
"$breach" plugins -d ergun | grep -q "diameter\|porosity\|constant" ||
  fail "breach plugins -d ergun shows no parameters"
"$breach" version | grep -q "plugin ABI 2.0" || fail "breach version"
"$breach" check "$BREACH_SOURCE_ROOT/examples/demo/scene.yaml" >/dev/null 2>&1 ||
  fail "breach check on the demo failed"
for ex in dam-a1 dam-b1 settlement packed-column; do
  "$breach" check "$BREACH_SOURCE_ROOT/examples/$ex/scene.yaml" >/dev/null 2>&1 ||
    fail "breach check on examples/$ex failed"
done

"$breach" frobnicate >/dev/null 2>"$tmp/err"
[ $? -eq 2 ] || fail "unknown command: exit status not 2"
"$breach" rn x.yaml >/dev/null 2>"$tmp/err"
grep -q "did you mean 'run'" "$tmp/err" || fail "unknown command: no suggestion"

# bad input: one line naming the place, exit status 1
expect_error "missing scene" "nope.yaml.*No such file" run "$data/nope.yaml"
expect_error "malformed yaml" "malformed.yaml:[0-9]+:[0-9]+: YAML syntax error" check "$data/malformed.yaml"
expect_error "unknown key" "unknown-key.yaml:[0-9]+:[0-9]+: .*did you mean 'dt_max'" check "$data/unknown-key.yaml"
expect_error "wrong type" "wrong-type.yaml:[0-9]+:[0-9]+: .*number" check "$data/wrong-type.yaml"
expect_error "out of range" "out-of-range.yaml:[0-9]+:[0-9]+: .*reduction" check "$data/out-of-range.yaml"
expect_error "wrong unit" "wrong-unit.yaml:[0-9]+:[0-9]+: .*kg" check "$data/wrong-unit.yaml"
expect_error "missing mesh" "no-such-mesh.msh" check "$data/missing-mesh.yaml"
expect_error "truncated msh" "truncated.msh" check "$data/truncated-mesh.yaml"
expect_error "corrupt mdpa" "corrupt.mdpa:[0-9]+" check "$data/corrupt-mdpa.yaml"
expect_error "inverted element" "inverted.msh.*element [0-9]+.*inverted" check "$data/inverted-mesh.yaml"
expect_error "missing plugin" "missing-plugin.yaml:[0-9]+:[0-9]+: no module plugin 'fluid-levelsett'" check "$data/missing-plugin.yaml"
expect_error "plugin of another ABI" "abi-plugin.yaml:[0-9]+:[0-9]+: .*ABI 3.0" check "$data/abi-plugin.yaml"
expect_error "plugin error" "injected error in drop" run -p none -o "$tmp/plugin-error" "$data/plugin-error.yaml"
expect_error "plugin NaN" "NaN at point" run -p none -o "$tmp/plugin-nan" "$data/plugin-nan.yaml"
expect_error "two writers of a field" "two-writers.yaml:12:5: field 'decay_u' has two writers: b and a at .*two-writers.yaml:11:5" check "$data/two-writers.yaml"
expect_error "a read nobody writes" "missing-writer.yaml:[0-9]+:[0-9]+: field 'decay_v', which into reads, has no writer" check "$data/missing-writer.yaml"
expect_error "reader and writer disagree on components" "mismatched-components.yaml:[0-9]+:[0-9]+: field 'decay_u': into declares 2 components, a at .*:11:5 declares 1" check "$data/mismatched-components.yaml"
expect_error "reader and writer disagree on location" "mismatched-location.yaml:[0-9]+:[0-9]+: field 'decay_u': into declares it on elements, a at .*:11:5 on nodes" check "$data/mismatched-location.yaml"
expect_error "binding of an undeclared name" "unknown-binding.yaml:11:[0-9]+: a: fields.decay_x binds a field the plugin does not declare \\(did you mean 'decay_u'" check "$data/unknown-binding.yaml"
expect_error "binding onto another writer's field" "bound-twice.yaml:[0-9]+:[0-9]+: field 'u_b' has two writers: sum and b" check "$data/bound-twice.yaml"
expect_error "module key contradicts physics" "physics-disagrees.yaml:15:16: fluid-levelset: density = 1000 kg/m\\^3 disagrees with .*physics-disagrees.yaml:11:18: physics.water_density = 998" check "$data/physics-disagrees.yaml"
expect_error "water outside the mesh" "fluid-water-outside.yaml:[0-9]+:[0-9]+: fluid-levelset: initial water box 0.*holds no node" run -p none -f -o "$tmp/water-outside" "$data/fluid-water-outside.yaml"

# two instances of one plugin side by side, their fields bound apart
"$breach" -l warn run -p none -o "$tmp/two" "$BREACH_TEST_DATA/two-instances.yaml" 2>"$tmp/err" ||
  fail "two instances: $(cat "$tmp/err")"
h5dump -H "$tmp/two/run.h5" 2>/dev/null | grep -q 'u_b' || [ ! -x "$(command -v h5dump)" ] ||
  fail "two instances: run.h5 has no u_b"

if [ "$failures" -ne 0 ]; then
  echo "cli: $failures failure(s)"
  exit 1
fi
echo "cli: all checks passed"
