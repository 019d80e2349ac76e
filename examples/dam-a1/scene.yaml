# Dam A, case A1 of the thesis (section 4.3): seepage through a homogeneous
# rockfill dam without failure, Q = 25.46 l/s in a flume 1 m wide, rigid
# rockfill.  The steady bottom pressure head along the floor is the result
# (probe `floor`; head = water_pressure / (rho g)).
#
# The geometry is RECONSTRUCTED (the thesis shows it only in figures; see
# VALIDATION.md "Dam geometry"): dam height H = 1.0 m, both slopes 1.5H:1V,
# crest 0.3 m, so the base is 3.3 m long; a 1 m reservoir upstream and 1.5 m
# downstream, air up to 1.4 m.  Change H, the slopes and the crest by
# editing the points below (dam: [0, 0], [3.3, 0], [1.8, 1.0], [1.5, 1.0]).
# Material: thesis table 4.5, porosity 0.4052, D50 = 35.04 mm.
#
#   build/breach run examples/dam-a1/scene.yaml
#
# The flow needs a few hundred seconds of simulated time to reach the steady
# state (the reservoir fills through the inlet); `time.end` is set for it.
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
        points: [[-1, 0], [0, 0], [1.5, 1.0], [1.5, 1.4], [-1, 1.4], [-1, 0.5]]
      - region: above
        points: [[1.5, 1.0], [1.8, 1.0], [1.8, 1.4], [1.5, 1.4]]
      - region: downstream
        points: [[3.3, 0], [4.8, 0], [4.8, 1.4], [1.8, 1.4], [1.8, 1.0]]
    boundaries:
      - {name: inlet, from: [-1, 0], to: [-1, 0.5]}
      - {name: back, from: [-1, 0.5], to: [-1, 1.4]}
      - {name: floor, from: [-1, 0], to: [4.8, 0]}
      - {name: top, from: [-1, 1.4], to: [4.8, 1.4]}
      - {name: outlet, from: [4.8, 0], to: [4.8, 1.4]}

time:
  end: 300 s
  dt_max: 0.02 s

modules:
  - name: water
    plugin: fluid-levelset
    params:
      resistance: ergun
      initial: {level: 0.55 m}   # at least the inlet top, so that all of the discharge enters
      materials:
        - {region: dam, porosity: 0.4052, diameter: 35.04 mm}
      boundaries:
        - {name: floor, type: slip}
        - {name: back, type: slip}
        - {name: inlet, type: discharge, value: 25.46 l/s, width: 1 m}
        - {name: top, type: pressure, value: 0 Pa}
        - {name: outlet, type: pressure, value: 0 Pa}

output:
  dir: out/dam-a1
  every: 10 s
  fields: [water_velocity, water_pressure, water_level_set, porosity]
  probes:
    - name: floor
      line: {from: [-1, 0], to: [4.8, 0], n: 117}
      fields: [water_pressure]
      every: 1 s
    - name: surface
      line: {from: [1.65, 0], to: [1.65, 1.4], n: 141}
      fields: [water_level_set]
      every: 1 s
