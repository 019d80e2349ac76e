# A packed column: water forced at a known Darcy speed through a block of
# rockfill of known porosity and grain diameter, to check a resistance law
# in a flow.  The channel is horizontal, 3 m long and 0.5 m high: 1 m of
# clear water, 1 m of rockfill (x = 1..2 m), 1 m of clear water.  The inlet
# imposes u = 0.05 m/s, the outlet p = 0, the walls slip, and there is no
# gravity, so the pressure along the channel is the law's drop alone: in
# the block dp/dx = -i(u) at the imposed speed, outside it dp/dx = 0.
#
#   build/breach run examples/packed-column/scene.yaml
#
# Under a second of wall time.  Read out/packed-column/probe-axis.csv at
# t = 2 s (steady) and fit a line to water_pressure over x = 1.2..1.8 m,
# away from the porosity jumps; its slope is -i.  With ergun, n = 0.4,
# D = 35 mm and water, i(0.05 m/s) = 150 mu (1-n)^2 u / (n^3 D^2) +
# 1.75 rho (1-n) u^2 / (n^3 D) = 1206.3 Pa/m; the run gives 1209.7 Pa/m
# (+0.28 %).  To check another law, change `resistance:` below and keep
# the rest (docs/plugins.md, "Checking a new law in a flow").
breach: 1
title: packed column

mesh:
  geometry:
    dim: 2
    size: 0.05           # [m] 10 elements over the height
    polygons:
      - {region: up, points: [[0, 0], [1, 0], [1, 0.5], [0, 0.5]]}
      - {region: rock, points: [[1, 0], [2, 0], [2, 0.5], [1, 0.5]]}
      - {region: down, points: [[2, 0], [3, 0], [3, 0.5], [2, 0.5]]}
    boundaries:
      - {name: inlet, from: [0, 0], to: [0, 0.5]}
      - {name: outlet, from: [3, 0], to: [3, 0.5]}
      - {name: walls, from: [0, 0], to: [3, 0]}
      - {name: walls, from: [0, 0.5], to: [3, 0.5]}

time:
  end: 2 s               # steady after about 1 s
  dt_max: 0.005 s

# What every module agrees on: the water, and no gravity, so the pressure
# along the column is the drag's alone.
physics:
  water_density: 1000 kg/m^3
  water_viscosity: 1e-3 Pa s
  gravity: [0, 0]

modules:
  - name: water
    plugin: fluid-levelset
    params:
      resistance: ergun  # or {law: NAME, its parameters...}
      materials:
        - {region: rock, porosity: 0.4, diameter: 35 mm}
      boundaries:
        - {name: inlet, type: velocity, value: [0.05, 0]}   # [m/s] Darcy
        - {name: outlet, type: pressure, value: 0 Pa}
        - {name: walls, type: slip}

output:
  dir: out/packed-column
  every: 0.5 s
  fields: [water_velocity, water_pressure, porosity]
  probes:
    # the axis of the channel, one point every 5 cm
    - name: axis
      line: {from: [0, 0.25], to: [3, 0.25], n: 61}
      fields: [water_pressure, water_velocity]
      every: 0.1 s
