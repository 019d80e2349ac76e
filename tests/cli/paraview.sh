#!/usr/bin/env bash
# ParaView opens run.xmf: every output time, the mesh and the field values
# of the demo's last output (u = (1 + x) e^(-1.5 t) at t = 2 s).  Skipped
# (exit 77) where ParaView's pvpython or xvfb-run is not installed
# (Debian: paraview, xvfb).  Usage: paraview.sh BREACH_BINARY
set -u
breach=$(readlink -f "$1")
command -v pvpython >/dev/null && command -v xvfb-run >/dev/null || {
  echo "pvpython or xvfb-run not installed: skipped"
  exit 77
}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
"$breach" -l warn run -p none "${BREACH_SOURCE_ROOT:?}/examples/demo/scene.yaml" -o demo || exit 1
cat >check.py <<'PY'
import math, sys
from paraview.simple import XDMFReader, servermanager
r = XDMFReader(FileNames=['demo/run.xmf'])
r.UpdatePipelineInformation()
times = list(r.TimestepValues)
r.UpdatePipeline(times[-1])
grid = servermanager.Fetch(r)
u = grid.GetPointData().GetArray("decay_u")
lo, hi = u.GetRange()
exact_lo, exact_hi = math.exp(-3.0), 2 * math.exp(-3.0)
print("paraview: times", times, "points", grid.GetNumberOfPoints(),
      "cells", grid.GetNumberOfCells(), "decay_u range", (lo, hi))
ok = (times == [0.0, 0.5, 1.0, 1.5, 2.0] and grid.GetNumberOfCells() > 0
      and abs(lo - exact_lo) < 1e-12 and abs(hi - exact_hi) < 1e-12)
sys.exit(0 if ok else 1)
PY
timeout 300 xvfb-run -a pvpython check.py 2>&1 | grep -v "^$" | tail -3
exit "${PIPESTATUS[0]}"
