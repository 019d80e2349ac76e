#!/usr/bin/env bash
# The dam break of VALIDATION.md case 9 (Martin & Moyce, n^2 = 2) raced
# side by side against OpenFOAM's interFoam, one thread each, on this
# machine: breach at a/RES for each RES in BREACH_RES, interFoam at N cells
# per a for each N in FOAM_N; for each run the wall time and the front
# Z(T = 3) against the converged front Z_CONV, both measured by the same
# script (PEERS/front_compare.py).
#
# Both codes solve the same problem by default: a slip floor and walls and
# no surface tension (breach has none; interFoam's tutorial case has
# sigma = 0.07 N/m, which PEER_SIGMA sets).  breach then converges to
# Z(T = 3) = 4.112 (a/64 and a/128: 4.1098, 4.1121); interFoam gives
# 4.1096 and 4.0884 at 32 and 64 cells per a, still moving, 0.6 % below
# it at its finest (docs/theory-fluid.md, "The race on one problem").  FLOOR sets
# breach's floor (slip|wall_law|noslip), PEER_WALLS interFoam's walls
# (slip|noSlip, the tutorial's); with FLOOR=wall_law PEER_WALLS=noSlip
# PEER_SIGMA=0.07 Z_CONV=3.925 this is the earlier race, whose two
# problems differ (docs/theory-fluid.md, "The race").
# Run by hand; needs the Debian packages openfoam, openfoam-examples, bc.
#   tests/bench/race-interfoam.sh PEERS_DIR [BUILD_DIR]
# PEERS_DIR holds interfoam-dambreak.sh and front_compare.py.
set -euo pipefail
peers=$(readlink -f "${1:?usage: race-interfoam.sh PEERS_DIR [BUILD_DIR]}")
build=$(readlink -f "${2:-build}")
: "${BREACH_RES:=12 18 24 32}"
: "${FOAM_N:=8 12 16}"
: "${Z_CONV:=4.112}"   # [1] converged Z(T = 3) of the problem raced (above)
: "${FLOOR:=slip}"      # breach's floor condition
: "${PEER_WALLS:=slip}" # interFoam's wall condition (its tutorial: noSlip)
: "${PEER_SIGMA:=0}"    # [N/m] interFoam's surface tension (its tutorial: 0.07)
: "${SOLVER:=}"        # a pressure_solver to force (default: the module's)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
a=0.05715              # [m] column width

scene() {  # scene RES: the dam break at a/RES, as tests/verify/fluid-dambreak.h
  awk -v a="$a" -v r="$1" -v solver="$SOLVER" -v floor="$FLOOR" 'BEGIN {
    h = a / r; L = 6 * a; H = 2.5 * a
    printf "breach: 1\nmesh:\n  geometry:\n    dim: 2\n    size: %.17g\n", h
    printf "    polygons:\n      - {region: tank, points: [[0, 0], [%.17g, 0], [%.17g, %.17g], [0, %.17g]]}\n", L, L, H, H
    printf "    boundaries:\n      - {name: floor, from: [0, 0], to: [%.17g, 0]}\n", L
    printf "      - {name: walls, from: [0, 0], to: [0, %.17g]}\n", H
    printf "      - {name: walls, from: [%.17g, 0], to: [%.17g, %.17g]}\n", L, L, H
    printf "time: {end: 0.19, dt_max: 0.002}\nmodules:\n  - plugin: fluid-levelset\n    params:\n"
    printf "      initial: {boxes: [{min: [-1, -1], max: [%.17g, %.17g]}]}\n", a, 2 * a
    printf "      boundaries:\n        - {name: walls, type: slip}\n        - {name: floor, type: %s}\n", floor
    if (solver != "") printf "      pressure_solver: %s\n", solver
    printf "output:\n  probes:\n    - name: floor\n      line: {from: [0, 0], to: [%.17g, 0], n: 601}\n", L
    printf "      fields: [water_level_set]\n      every: 0.002\n" }'
}

printf '%-10s %-8s %8s %9s %9s %8s %10s\n' code mesh cells 'wall [s]' 'Z(T=3)' 'vs conv' 'no mesh [s]'
for r in $BREACH_RES; do
  scene "$r" > "$work/db$r.yaml"
  t0=$(date +%s.%N)
  "$build/breach" run -f -o "$work/breach-$r" "$work/db$r.yaml" > "$work/log$r" 2>&1
  t1=$(date +%s.%N)
  z=$(python3 "$peers/front_compare.py" breach "$work/breach-$r" | sed -n 's/.*Z(T=3) \([0-9.]*\).*/\1/p' | tail -1)
  cells=$(sed -n "s/.* \([0-9]*\) nodes.*/\1/p" "$work/log$r" | head -1)
  mesh=$(sed -n 's/.*timers: setup\/mesh  *\([0-9.]*\) s.*/\1/p' "$work/log$r")
  printf '%-10s a/%-6s %8s %9.2f %9.4f %+7.2f%% %10.2f\n' breach "$r" "${cells:-?}n" \
    "$(echo "$t1 - $t0" | bc)" "$z" "$(echo "100 * ($z - $Z_CONV) / $Z_CONV" | bc -l)" \
    "$(echo "$t1 - $t0 - ${mesh:-0}" | bc)"
done
# the peer's script with the walls and the surface tension set: its case
# is copied from the tutorial on the line patched here
peer="$work/interfoam-dambreak.sh"
sed "s|cp -r \$src/\* \"\$W\"/; cd \"\$W\"|&; chmod -R u+w .; sed -i 's/noSlip/$PEER_WALLS/' 0/U; sed -i 's/^sigma .*/sigma $PEER_SIGMA;/' constant/transportProperties|; s|^here=.*|here=$peers|" \
  "$peers/interfoam-dambreak.sh" > "$peer"
grep -q "sigma $PEER_SIGMA" "$peer" || { echo "race: could not set interFoam's walls and surface tension in $peers/interfoam-dambreak.sh" >&2; exit 1; }
for n in $FOAM_N; do
  out=$(bash "$peer" "$n" "$work/of-$n" | tail -1)
  wall=$(echo "$out" | sed -n 's/.*wall_s=\([0-9.]*\).*/\1/p')
  cells=$(echo "$out" | sed -n 's/.*cells=\([0-9]*\).*/\1/p')
  z=$(python3 "$peers/front_compare.py" openfoam "$work/of-$n" $((6 * n)) | sed -n 's/.*Z(T=3) \([0-9.]*\).*/\1/p' | tail -1)
  printf '%-10s %-8s %8s %9.2f %9.4f %+7.2f%%\n' interFoam "a/$n" "$cells" "$wall" "$z" \
    "$(echo "100 * ($z - $Z_CONV) / $Z_CONV" | bc -l)"
done
echo "(breach: nodes and the wall time of the whole command, and without its meshing (Gmsh), as interFoam's"
echo " excludes blockMesh; interFoam: cells and interFoam alone)"
