#!/usr/bin/env bash
# breach plot and breach report end to end on the demo run: images,
# numbered sequences, probe charts with reference data, the HTML report;
# every bad input gets one error line and exit status 1.
# Usage: plot.sh BREACH_BINARY
set -u
breach=$(readlink -f "$1")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck source=lib.sh
. "$(dirname "$0")/lib.sh"

# is_png FILE: the PNG signature
is_png() {
  [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ]
}

cd "$tmp" || exit 1
"$breach" -l warn run -p none "${BREACH_SOURCE_ROOT:?}/examples/demo/scene.yaml" -o demo ||
  fail "demo run failed"
[ -s demo/scene.yaml ] || fail "the run did not copy its scene to scene.yaml"
grep -q "^name,seconds,calls" demo/timers.csv || fail "the run wrote no timers.csv"

"$breach" plot demo --field decay_u --out u.png >/dev/null || fail "plot --field failed"
is_png u.png || fail "u.png is not a PNG"
"$breach" -l warn plot demo -F decay_u_copy --time 0.5 --edges --cmap viridis >/dev/null ||
  fail "plot --time failed"
is_png demo/plot-decay_u_copy.png || fail "default output name"
"$breach" plot demo -F decay_u --every --out seq/u.png >/dev/null 2>&1 &&
  fail "plot --every into a missing directory succeeded"
mkdir seq
"$breach" plot demo -F decay_u --every --out seq/u.png >/dev/null || fail "plot --every failed"
n=$(ls seq | grep -c '^u-[0-9][0-9][0-9][0-9]\.png$')
[ "$n" -eq 5 ] || fail "plot --every wrote $n images, expected 5 (one per output time)"
printf '# measured\nt,u\n0,1.5\n1,0.33\n2,0.07\n' >ref.csv
"$breach" plot demo --probe centre --reference ref.csv --out probe.png >/dev/null ||
  fail "plot --probe failed"
is_png probe.png || fail "probe.png is not a PNG"
"$breach" plot demo --probe centre --y decay_u --x t --point 0 --out p0.png >/dev/null ||
  fail "plot --probe --point failed"
"$breach" report demo >/dev/null || fail "report failed"
grep -q 'src="data:image/png;base64,' demo/report.html || fail "report has no embedded image"
grep -q 'probe-centre.csv' demo/report.html || fail "report has no probe figure"
grep -q 'decay_u' demo/report.html || fail "report has no field figure"
grep -q '<h2>Timers</h2>' demo/report.html && grep -q '<td>time loop</td>' demo/report.html ||
  fail "report has no timer table"
grep -q 'src="[^d]' demo/report.html && fail "report refers to an external file"
"$breach" plot --help | grep -q -- "--contour" || fail "plot --help"

mkdir empty
printf 't,a\n0,1\n1,x\n' >demo/series-bad.csv
expect_error "missing run directory" "run directory 'nope'.*No such file" plot nope -F decay_u
expect_error "missing run.h5" "empty/run.h5.*No such file" plot empty -F decay_u
expect_error "unknown field" "no field 'decay_v'.*did you mean 'decay_u'" plot demo -F decay_v
expect_error "no field chosen" "choose what to draw.*decay_u" plot demo
expect_error "time outside the run" "time 9 s is outside.*0 s to 2 s" plot demo -F decay_u --time 9
expect_error "component of a scalar" "field 'decay_u' is a scalar" plot demo -F decay_u -c x
expect_error "unknown colour map" "did you mean 'viridis'" plot demo -F decay_u --cmap viridus
expect_error "unreadable CSV" "series-nope.csv: No such file" plot demo --series nope
expect_error "malformed CSV" "series-bad.csv:3: expected 2 numbers" plot demo --series bad
expect_error "unknown column" "no column 'decay_uu'.*did you mean 'decay_u'" plot demo --probe centre --y decay_uu
expect_error "bad reference" "nope.csv: No such file" plot demo --probe centre --reference nope.csv
expect_error "report of a missing directory" "run directory 'nope'" report nope

# a scene naming a reference file for its line probe: copied into the run
# directory, overlaid by the report and by plot --probe; bad references
# stop the run at setup with the scene location
mkdir flume
printf '# measured\nx,head\n0.2,1.1\n0.8,0.9\n' >flume/measured.csv
printf 'x,head\n0,1\n1,z\n' >flume/bad.csv
flume_scene() { # REFERENCE
  sed -e 's/^    - name: centre$/    - name: floor/' \
      -e "s|^      points: \[\[0.5, 0.5\]\]$|      line: {from: [0.05, 0.05], to: [0.95, 0.05], n: 11}\\
      reference: $1\\
      reference_label: measured head|" \
      "${BREACH_SOURCE_ROOT:?}/examples/demo/scene.yaml"
}
flume_scene measured.csv:x,head >flume/scene.yaml
"$breach" -l warn run -p none flume/scene.yaml -o flume-run >/dev/null ||
  fail "run with a probe reference failed"
cmp -s flume/measured.csv flume-run/reference-floor.csv ||
  fail "the run did not copy the reference to reference-floor.csv"
"$breach" report flume-run >/dev/null || fail "report with a probe reference failed"
grep -q 'alt="probe-floor.csv"' flume-run/report.html || fail "report has no floor probe"
"$breach" plot flume-run --probe floor --out floor.png >/dev/null &&
  "$breach" plot flume-run --probe floor --reference ref.csv --out floor2.png >/dev/null ||
  fail "plot --probe with the scene's reference failed"
cmp -s floor.png floor2.png && fail "--reference added nothing to the scene's reference"
flume_scene nope.csv >flume/nope.yaml
flume_scene bad.csv >flume/bad.yaml
flume_scene measured.csv:x,hed >flume/col.yaml
expect_error "missing reference" "nope.yaml:[0-9]+:[0-9]+: probe 'floor': cannot read reference 'nope.csv': No such file" \
  run -p none flume/nope.yaml -o flume-nope
expect_error "malformed reference" "bad.yaml:[0-9]+:[0-9]+: probe 'floor': reference 'bad.csv': .*bad.csv:3: expected 2 numbers" \
  run -p none flume/bad.yaml -o flume-bad
expect_error "unknown reference column" "col.yaml:[0-9]+:[0-9]+: probe 'floor': reference 'measured.csv': .*no column 'hed'.*did you mean 'head'" \
  run -p none flume/col.yaml -o flume-col

# a 3D run: refused without --slice, drawn with one
cat >cube.yaml <<'YAML'
breach: 1
mesh:
  geometry:
    dim: 3
    size: 0.25
    boxes:
      - {region: box, min: [0, 0, 0], max: [2, 1, 1]}
time: {end: 0.1 s, dt_max: 0.05 s}
modules:
  - {name: decay, plugin: test-decay, params: {max_dt: 0.05 s, reject_above: 1 s}}
output: {every: 0.1 s, fields: [decay_u]}
YAML
"$breach" -l warn run -p none cube.yaml -o cube || fail "3D run failed"
expect_error "3D without a slice" "3D mesh.*--slice" plot cube -F decay_u
expect_error "slice outside the mesh" "spans z from 0 m to 1 m" plot cube -F decay_u --slice z=4
"$breach" plot cube -F decay_u --slice y=0.5 --out slice.png >/dev/null || fail "plot --slice failed"
is_png slice.png || fail "slice.png is not a PNG"

if [ "$failures" -ne 0 ]; then
  echo "plot: $failures failure(s)"
  exit 1
fi
echo "plot: all checks passed"
