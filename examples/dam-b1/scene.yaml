# Dam B, case B1 of the thesis (section 4.3.4.2): a rockfill dam with a
# rigid impervious screen on its upstream face; the water enters at crest
# level at the upper left and reaches the rockfill through the crest.
# Rigid rockfill; the steady bottom pressure head along the floor is the
# result (probe `floor`; head = water_pressure / (rho g)).
#
# The geometry is RECONSTRUCTED (see VALIDATION.md "Dam geometry"): H =
# 1.0 m, downstream slope 1.5H:1V, crest 0.3 m; the upstream face carries
# the screen, modelled as a 3 cm band of nearly impervious material
# (porosity 0.3, D = 0.02 mm: its Ergun resistance is about 1e6 times the
# rockfill's) because the kernel has no internal walls; the inlet is the
# left boundary between y = 1.0 and 1.1 m.  Thesis table 4.5 material for
# the rockfill.  Element size 0.03 m (the thesis used 0.015 m where the jet
# falls and 0.03 m elsewhere).
#
#   build/breach run examples/dam-b1/scene.yaml
breach: 1
title: dam B, case B1 (impervious upstream face, inflow at crest level)

mesh:
  geometry:
    dim: 2
    size: 0.03
    polygons:
      - region: screen
        points: [[0, 0], [0.06, 0], [1.5, 0.96], [1.5, 1.0]]
      - region: dam
        points: [[0.06, 0], [3.3, 0], [1.8, 1.0], [1.5, 1.0], [1.5, 0.96]]
      - region: upstream
        points: [[0, 0], [1.5, 1.0], [1.5, 1.3], [0, 1.3], [0, 1.1], [0, 1.0]]
      - region: above
        points: [[1.5, 1.0], [1.8, 1.0], [1.8, 1.3], [1.5, 1.3]]
      - region: downstream
        points: [[3.3, 0], [4.8, 0], [4.8, 1.3], [1.8, 1.3], [1.8, 1.0]]
    boundaries:
      - {name: inlet, from: [0, 1.0], to: [0, 1.1]}
      - {name: back, from: [0, 0], to: [0, 1.0]}
      - {name: back, from: [0, 1.1], to: [0, 1.3]}
      - {name: floor, from: [0, 0], to: [4.8, 0]}
      - {name: top, from: [0, 1.3], to: [4.8, 1.3]}
      - {name: outlet, from: [4.8, 0], to: [4.8, 1.3]}

time:
  end: 300 s
  dt_max: 0.02 s

modules:
  - name: water
    plugin: fluid-levelset
    params:
      resistance: ergun
      # a pool over the inlet, so that the discharge enters wet faces
      initial: {boxes: [{min: [-1, 0.95], max: [0.3, 1.15]}]}
      materials:
        - {region: dam, porosity: 0.4052, diameter: 35.04 mm}
        - {region: screen, porosity: 0.3, diameter: 0.02 mm}
      boundaries:
        - {name: floor, type: slip}
        - {name: back, type: slip}
        - {name: inlet, type: discharge, value: 25.46 l/s, width: 1 m}
        - {name: top, type: pressure, value: 0 Pa}
        - {name: outlet, type: pressure, value: 0 Pa}

output:
  dir: out/dam-b1
  every: 10 s
  fields: [water_velocity, water_pressure, water_level_set, porosity]
  probes:
    - name: floor
      line: {from: [0, 0], to: [4.8, 0], n: 97}
      fields: [water_pressure]
      every: 1 s
