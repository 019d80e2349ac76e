# Dam A, case A1 of the thesis (section 4.3.3.2): steady seepage through a
# homogeneous rockfill dam without failure, Q = 25.46 l/s in a flume 1 m
# wide, rigid rockfill, Ergun's law.  Results: the bottom pressure head
# along the flume floor (probe `floor`; head = water_pressure / (rho g))
# and the phreatic line (a gauge on verticals: probe `phreatic`, its
# surface at x = -0.5 (the reservoir), 0.5, 1.0, 1.65, 2.3 and 2.8 m; and
# the contour in the images).
#
#   build/breach run -f examples/dam-a1/scene.yaml          (2 min on 2 cores)
#   build/breach plot out/dam-a1 --field water_pressure --contour water_level_set
#   build/breach plot out/dam-a1 --probe floor --y water_pressure
#
# The geometry is RECONSTRUCTED (the thesis shows it only in figures):
# dam height H = 1.0 m, both slopes 1.5H:1V,
# crest 0.3 m, so the base is 3.3 m long; a 1 m reservoir upstream with the
# inlet (a fixed inflow, as in the thesis' fig. 4.11) on its left, air up to
# 1.4 m.  Change H, the slopes and the crest by editing the points below
# (dam: [0, 0], [3.3, 0], [1.8, 1.0], [1.5, 1.0]) and the boundary
# segments that follow them.  Material: thesis table 4.5, porosity 0.4052,
# D50 = 35.04 mm.
#
# Downstream, the air over the dam's slope and 1 m of flume past the toe
# are meshed: the water leaving the slope runs down it and along the
# flume (a wall-law floor) as a film a few centimetres thick, thinner
# than an element, to a free outfall at its end (pressure faces at p = 0
# above it).  The volume correction's element-by-element step
# (`local_volume`, the default) takes the film's volume error out where it
# arises; without it the reservoir drained to make up for the film's gain
# (docs/theory-fluid.md, "A1 with the flume meshed").  The earlier set-up,
# the slope a seepage face at p = 0 and no flume, gives the same
# reservoir within 1.5 % (verify/fluid-dam-a1 runs both).
#
# Start: still water at 0.6 m over the reservoir and the dam below the
# slope's height at that level (x < 2.4 m); the dam drains down its slope
# while the inlet keeps the reservoir up.  Steady (out = in within 1 %,
# the stored volume drifting by less than 1 % of Q over 80 s: the film on
# the flume surges by some 5 % of Q for 20 s at a time) after about 150 s;
# at size 0.05 m the reservoir stands at 0.590 m (0.598 m with the seepage
# face), 2 min of wall time on 2 shared cores; 0.1 m is steady after 120 s
# (tests/verify/fluid-dam-a1.c).
breach: 1
title: dam A, case A1 (seepage, rigid rockfill)

mesh:
  geometry:
    dim: 2
    size: 0.05
    polygons:
      - region: dam
        points: [[0, 0], [3.3, 0], [1.8, 1.0], [1.5, 1.0]]
      - region: upstream
        points: [[-1, 0], [0, 0], [1.5, 1.0], [1.5, 1.4], [-1, 1.4], [-1, 0.4]]
      - region: downstream
        points: [[1.5, 1.0], [1.8, 1.0], [3.3, 0], [4.3, 0], [4.3, 0.2], [3.5, 0.2], [1.8, 1.4], [1.5, 1.4]]
    boundaries:
      - {name: inlet, from: [-1, 0], to: [-1, 0.4]}
      - {name: back, from: [-1, 0.4], to: [-1, 1.4]}
      - {name: floor, from: [-1, 0], to: [3.3, 0]}
      - {name: top, from: [-1, 1.4], to: [1.5, 1.4]}
      - {name: flume, from: [3.3, 0], to: [4.3, 0]}
      - {name: outfall, from: [4.3, 0], to: [4.3, 0.2]}
      - {name: top, from: [1.5, 1.4], to: [1.8, 1.4]}
      - {name: top, from: [1.8, 1.4], to: [3.5, 0.2]}
      - {name: top, from: [3.5, 0.2], to: [4.3, 0.2]}

time:
  end: 200 s
  dt_max: 0.02 s

modules:
  - name: water
    plugin: fluid-levelset
    params:
      resistance: ergun
      # the inlet (up to 0.4 m) stays below the reservoir's surface, about
      # 0.6 m, by more than an element, so that all of its nodes are wet;
      # the box holds the reservoir and the dam below the slope at 0.6 m
      initial: {boxes: [{min: [-2, -1], max: [2.4, 0.6]}]}
      materials:
        - {region: dam, porosity: 0.4052, diameter: 35.04 mm}
      boundaries:
        - {name: floor, type: slip}
        - {name: back, type: slip}
        - {name: inlet, type: discharge, value: 25.46 l/s, width: 1 m}
        - {name: top, type: pressure, value: 0 Pa}
        - {name: flume, type: wall_law}
        # a free outfall at the flume's end: p = 0 with no tailwater
        - {name: outfall, type: pressure, level: 0 m}

output:
  dir: out/dam-a1
  every: 10 s
  fields: [water_velocity, water_pressure, water_level_set, porosity]
  probes:
    - name: floor
      line: {from: [-1, 0], to: [4.3, 0], n: 107}
      fields: [water_pressure]
      every: 1 s
    # the phreatic line: the water's surface height (and depth) on
    # verticals, columns surface and depth of probe-phreatic.csv
    - name: phreatic
      gauge: {at: [[-0.5], [0.5], [1.0], [1.65], [2.3], [2.8]]}
      every: 1 s
