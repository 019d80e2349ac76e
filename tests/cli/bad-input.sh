#!/usr/bin/env bash
# The bad inputs of tests/data/bad and of the command line in one table,
# each held to one rule: exactly one line on stderr, a nonzero exit status
# below 128 (above is a signal), and a location in the message:
# file:line:col, a file path, or an option name.  Every scene in
# tests/data/bad must have a row, so that a new error path cannot be added
# without its case here.  Prints how each case ends and the count.
# (breach plot's own bad inputs are in plot.sh.)  Usage: bad-input.sh BREACH
set -u
breach=$(readlink -f "$1")
data=${BREACH_TEST_DATA:?}/bad
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

failures=0
cases=0
covered=" "
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

# A location: file:line:col, a path (a slash or a file name with an
# extension), or an option name.
location='([^ :]+:[0-9]+:[0-9]+:|/|[A-Za-z0-9_-]+\.(yaml|msh|mdpa|csv|h5|so)\b|(^| )--?[a-z])'

# bad NAME REGEX ARGS...: the rule, and the message matching REGEX
bad() {
  local name=$1 regex=$2
  shift 2
  cases=$((cases + 1))
  for a in "$@"; do
    case $a in "$data"/*.yaml) covered="$covered$(basename "$a") " ;; esac
  done
  "$breach" -l warn "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$? lines
  lines=$(wc -l <"$tmp/err")
  if [ "$rc" -lt 1 ] || [ "$rc" -gt 127 ]; then
    fail "$name: exit status $rc, expected 1 to 127: $(head -c 300 "$tmp/err")"
  elif [ "$lines" -ne 1 ]; then
    fail "$name: $lines lines on stderr, expected 1:"
    head -c 600 "$tmp/err"
  elif ! grep -Eq "$location" "$tmp/err"; then
    fail "$name: no location in '$(cat "$tmp/err")'"
  elif ! grep -Eq -- "$regex" "$tmp/err"; then
    fail "$name: '$(cat "$tmp/err")' does not match /$regex/"
  else
    echo "ok: $name: exit $rc: $(cat "$tmp/err")"
  fi
}

# plugin files that are no shared objects, on a directory of their own
mkdir "$tmp/plugins"
printf 'this is not a plugin\n' >"$tmp/plugins/resistance-junk.so"
: >"$tmp/plugins/resistance-empty.so"
# a run for breach plot, and a probe file of garbage in it
"$breach" -l error run -p none "${BREACH_SOURCE_ROOT:?}/examples/demo/scene.yaml" \
  -o "$tmp/demo" >/dev/null 2>&1 || fail "demo run failed"
printf 't,u\n0,1\n\001\377\r\nGARBAGE\000\033[31m\n' >"$tmp/demo/probe-junk.csv"
# the run with its run.h5 cut short (a copy made before probe-junk.csv)
mkdir "$tmp/cut"
cp "$tmp/demo"/*.csv "$tmp/demo/run.xmf" "$tmp/cut/"
rm -f "$tmp/cut/probe-junk.csv"
head -c 2000 "$tmp/demo/run.h5" >"$tmp/cut/run.h5"
# a rockfill run that wrote no particle phase, for breach measure
cat >"$tmp/rock.yaml" <<'SCENE'
breach: 1
mesh:
  geometry:
    dim: 2
    size: 0.2
    polygons:
      - {region: box, points: [[0, 0], [1, 0], [1, 0.6], [0, 0.6]]}
    boundaries:
      - {name: top, from: [0, 0.6], to: [1, 0.6]}
time: {end: 0.01, dt_max: 0.01}
modules:
  - plugin: pfem2
    params:
      rockfill: {boxes: [{min: [0, 0], max: [0.4, 0.4]}]}
      boundaries: [{name: top, type: pressure}]
output: {fields: [rock_phase]}
SCENE
"$breach" -l error run -p none "$tmp/rock.yaml" -o "$tmp/rock" >/dev/null 2>&1 || fail "rockfill run failed"

# -- scenes of tests/data/bad ------------------------------------------------
bad "missing scene" "nope.yaml.*No such file" run "$data/nope.yaml"
bad "malformed yaml" "malformed.yaml:[0-9]+:[0-9]+: YAML syntax error" check "$data/malformed.yaml"
bad "unknown key" "unknown-key.yaml:[0-9]+:[0-9]+: .*did you mean 'dt_max'" check "$data/unknown-key.yaml"
bad "wrong type" "wrong-type.yaml:[0-9]+:[0-9]+: .*number" check "$data/wrong-type.yaml"
bad "out of range" "out-of-range.yaml:[0-9]+:[0-9]+: .*reduction" check "$data/out-of-range.yaml"
bad "wrong unit" "wrong-unit.yaml:[0-9]+:[0-9]+: .*kg" check "$data/wrong-unit.yaml"
bad "missing mesh" "no-such-mesh.msh" check "$data/missing-mesh.yaml"
bad "mesh is a directory" "mesh-directory.yaml:2:[0-9]+: cannot read mesh '.*directory.msh': is a directory" check "$data/mesh-directory.yaml"
bad "truncated msh" "truncated.msh" check "$data/truncated-mesh.yaml"
bad "corrupt mdpa" "corrupt.mdpa:[0-9]+" check "$data/corrupt-mdpa.yaml"
bad "inverted element" "inverted.msh.*element [0-9]+.*inverted" check "$data/inverted-mesh.yaml"
bad "missing plugin" "missing-plugin.yaml:[0-9]+:[0-9]+: no module plugin 'fluid-levelsett'" check "$data/missing-plugin.yaml"
bad "plugin of another ABI" "abi-plugin.yaml:[0-9]+:[0-9]+: .*ABI 3.0" check "$data/abi-plugin.yaml"
bad "plugin with an unresolved symbol" "unresolved-plugin.yaml:[0-9]+:[0-9]+: cannot load plugin '.*resistance-test-unresolved.so': undefined symbol: breach_test_undefined_function" check "$data/unresolved-plugin.yaml"
bad "plugin with an unresolved symbol, run" "unresolved-plugin.yaml:[0-9]+:[0-9]+: cannot load plugin .*undefined symbol" run -p none -o "$tmp/unresolved" "$data/unresolved-plugin.yaml"
bad "text file named like a plugin" "not-a-plugin.yaml:[0-9]+:[0-9]+: '.*/resistance-junk.so' is not a shared object \\(no ELF header\\)" -P "$tmp/plugins" check "$data/not-a-plugin.yaml"
bad "empty file named like a plugin" "empty-plugin.yaml:[0-9]+:[0-9]+: '.*/resistance-empty.so' is not a shared object \\(an empty file\\)" -P "$tmp/plugins" check "$data/empty-plugin.yaml"
bad "invalid default in a schema" "resistance plugin 'test-bad-default' \\(.*resistance-test-bad-default.so\\): parameter 'coefficient': invalid default 'fast'.*not the scene" check "$data/bad-schema-default.yaml"
bad "parameter twice in a schema" "resistance plugin 'test-bad-twice' \\(.*resistance-test-bad-twice.so\\): schema lists parameter 'coefficient' twice" check "$data/bad-schema-twice.yaml"
bad "unknown unit in a schema" "resistance plugin 'test-bad-unit' \\(.*resistance-test-bad-unit.so\\): parameter 'coefficient' has unit 'Pa s/furlong'.*unknown unit 'furlong'" check "$data/bad-schema-unit.yaml"
bad "huge plugin state" "resistance plugin 'test-huge-state' \\(.*resistance-test-huge-state.so\\) asks for [0-9]+ bytes of state, more than the 1073741824" check "$data/huge-state.yaml"
bad "bare name without required parameters" "bare-name.yaml:12:[0-9]+: forchheimer: missing required parameter 'alpha'" check "$data/bare-name.yaml"
bad "rockfill above the mesh's top" "pfem2-above-air.yaml:[0-9]+:[0-9]+: rockfill: rockfill.boxes\\[0\\] reaches y = 0.9 m, the mesh's top is 0.8 m" check "$data/pfem2-above-air.yaml"
bad "the nonlinear iteration gives up" "pfem2-no-convergence.yaml:[0-9]+:[0-9]+: rockfill failed in the step from t = 0 s: rockfill: nonlinear iteration did not converge .* the law \\(.*pfem2-no-convergence.yaml:[0-9]+:[0-9]+\\) switches too stiffly .* give a smaller .relaxation." run -f -o "$tmp/nc" "$data/pfem2-no-convergence.yaml"
bad "a default in the message" "pfem2-no-pressure.yaml:[0-9]+:[0-9]+: the default of rockfill.boundaries \\('\\[\\]'\\): rockfill: no pressure is fixed" check "$data/pfem2-no-pressure.yaml"
bad "output time before the start" "output-times.yaml:[0-9]+:[0-9]+: output.times\\[1\\] = -1 s is outside the run" check "$data/output-times.yaml"
bad "output time after the end" "output-times-late.yaml:[0-9]+:[0-9]+: output.times\\[1\\] = 7 s is outside the run" check "$data/output-times-late.yaml"
bad "plugin error" "plugin-error.yaml:[0-9]+:[0-9]+: .*injected error in drop" run -p none -o "$tmp/plugin-error" "$data/plugin-error.yaml"
bad "plugin NaN" "NaN at point" run -p none -o "$tmp/plugin-nan" "$data/plugin-nan.yaml"
bad "two writers of a field" "two-writers.yaml:12:5: field 'decay_u' has two writers: b and a at .*two-writers.yaml:11:5" check "$data/two-writers.yaml"
bad "a read nobody writes" "missing-writer.yaml:[0-9]+:[0-9]+: field 'decay_v', which into reads, has no writer" check "$data/missing-writer.yaml"
bad "reader and writer disagree on components" "mismatched-components.yaml:[0-9]+:[0-9]+: field 'decay_u': into declares 2 components, a at .*:11:5 declares 1" check "$data/mismatched-components.yaml"
bad "reader and writer disagree on location" "mismatched-location.yaml:[0-9]+:[0-9]+: field 'decay_u': into declares it on elements, a at .*:11:5 on nodes" check "$data/mismatched-location.yaml"
bad "binding of an undeclared name" "unknown-binding.yaml:11:[0-9]+: a: fields.decay_x binds a field the plugin does not declare \\(did you mean 'decay_u'" check "$data/unknown-binding.yaml"
bad "binding onto another writer's field" "bound-twice.yaml:[0-9]+:[0-9]+: field 'u_b' has two writers: sum and b" check "$data/bound-twice.yaml"
bad "module key contradicts physics" "physics-disagrees.yaml:15:16: fluid-levelset: density = 1000 kg/m\\^3 disagrees with .*physics-disagrees.yaml:11:18: physics.water_density = 998" check "$data/physics-disagrees.yaml"
bad "gauge outside the mesh" "gauge-outside.yaml:15:14: probe 'gauges': gauge 2 \\(x = 1.5\\) misses the mesh" check "$data/gauge-outside.yaml"
bad "gauge on a vector field" "gauge-field.yaml:16:14: probe 'gauges': field 'water_velocity' has 2 component\\(s\\) on nodes; a gauge reads a node scalar" check "$data/gauge-field.yaml"
bad "gauge on a missing field" "gauge-no-field.yaml:16:14: output.probes.field: no field 'water_levelset' \\(did you mean 'water_level_set'" check "$data/gauge-no-field.yaml"
bad "gauge without its default field" "gauge-default-field.yaml:16:14: probe 'gauges': no field 'water_level_set' in this run for the gauge" check "$data/gauge-default-field.yaml"
bad "gauge with a point's coordinates" "gauge-malformed.yaml:15:19: probe 'gauges': gauge 0 has 2 coordinates; a gauge in a 2D mesh is at \\[x\\]" check "$data/gauge-malformed.yaml"
bad "local volume step without the correction" "fluid-local-volume.yaml:[0-9]+:[0-9]+: fluid-levelset: local_volume needs conserve_volume: true" check "$data/fluid-local-volume.yaml"
bad "too many discharge boundaries" "fluid-too-many-inlets.yaml:[0-9]+:[0-9]+: fluid-levelset: more than 16 discharge boundaries" check "$data/fluid-too-many-inlets.yaml"
bad "unknown pressure solver" "fluid-pressure-solver.yaml:[0-9]+:[0-9]+: fluid-levelset: pressure_solver must be one of auto\|cholesky\|jacobi\|amg" check "$data/fluid-pressure-solver.yaml"
# Gmsh is opened when a geometry is first meshed: a library that cannot be
# opened, or one without Gmsh's functions, is one line at the geometry
BREACH_GMSH_LIBRARY=$tmp/no-such-libgmsh.so bad "gmsh not loadable" \
  "scene.yaml:[0-9]+:[0-9]+: meshing a geometry needs Gmsh, which could not be loaded: .*no-such-libgmsh.so" \
  check "${BREACH_SOURCE_ROOT:?}/examples/dam-a1/scene.yaml"
BREACH_GMSH_LIBRARY=libm.so.6 bad "gmsh library without gmsh" \
  "scene.yaml:[0-9]+:[0-9]+: libm.so.6 is not the Gmsh library breach needs: it has no function gmsh" \
  check "${BREACH_SOURCE_ROOT:?}/examples/dam-a1/scene.yaml"
bad "water outside the mesh" "fluid-water-outside.yaml:[0-9]+:[0-9]+: fluid-levelset: initial water box 0.*holds no node" run -p none -f -o "$tmp/water-outside" "$data/fluid-water-outside.yaml"

# -- the command line --------------------------------------------------------
bad "non-empty output" "demo.*not empty" run -p none "$BREACH_SOURCE_ROOT/examples/demo/scene.yaml" -o "$tmp/demo"
bad "threads out of range" "--threads takes a whole number from 1 to 4096, got '100000'" --threads 100000 plugins
bad "threads not a number" "--threads takes a whole number from 1 to 4096, got 'many'" -t many plugins
bad "progress unknown" "--progress is auto, line, log or none, got 'fast'" -p fast check "$BREACH_SOURCE_ROOT/examples/demo/scene.yaml"
bad "mesh command on a directory" "cannot read mesh '.*directory.msh': is a directory" mesh "$data/directory.msh"
bad "report of a cut run.h5" "cut/run.h5: truncated or not an HDF5 file" report "$tmp/cut" -o "$tmp/cut/report.html"
bad "garbage probe CSV" "probe-junk.csv:3: expected 2 numbers separated by commas \\(columns t, \\.\\.\\.\\), got '\\\\x01\\\\xff'" plot "$tmp/demo" --probe junk
bad "measure a run without rockfill" "demo/run.h5: no rockfill at t = 0 s.*particle_phase" measure "$tmp/demo"
bad "measure a rockfill run without the particle phase" "rock/run.h5: no rockfill at t = 0 s.*output.fields must include particle_phase and particle_displacement" measure "$tmp/rock"
bad "measure a missing run directory" "run directory '.*/nope': No such file" measure "$tmp/nope"
bad "measure a directory without run.h5" "plugins/run.h5: No such file" measure "$tmp/plugins"
bad "measure a cut run.h5" "cut/run.h5: truncated or not an HDF5 file" measure "$tmp/cut"
bad "measure without a directory" "measure takes a run directory" measure
bad "measure with two directories" "measure takes one run directory" measure "$tmp/demo" "$tmp/cut"
bad "measure --dx not a length" "measure: --dx takes a positive length in m, got '-1'" measure "$tmp/demo" --dx -1
bad "measure --threshold without a value" "measure: --threshold takes a positive length in m, got ''" measure "$tmp/demo" --threshold
bad "measure --thickness not a length" "measure: --thickness takes a positive length in m, got '0'" measure "$tmp/demo" --thickness 0
bad "measure unknown option" "measure: unknown option '--angle'" measure "$tmp/demo" --angle

# every scene of tests/data/bad has its row
for f in "$data"/*.yaml; do
  case $covered in *" $(basename "$f") "*) ;; *) fail "$(basename "$f") has no row in tests/cli/bad-input.sh" ;; esac
done

echo "bad input: $cases cases, $failures failure(s)"
[ "$failures" -eq 0 ]
