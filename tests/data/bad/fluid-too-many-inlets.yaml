# more discharge boundaries than one instance keeps (FLUID_MAX_INLETS, 16):
# `breach check` stops with one line at the seventeenth
breach: 1
mesh:
  geometry:
    dim: 2
    size: 0.5
    polygons:
      - region: box
        points: [[0, 0], [1, 0], [1, 1], [0, 1]]
    boundaries:
      - {name: inlet, from: [0, 0], to: [0, 1]}
time: {end: 0.1, dt_max: 0.01}
modules:
  - plugin: fluid-levelset
    params:
      initial: {level: 0.5}
      boundaries:
        - {name: inlet, type: discharge, value: 0.001}
        - {name: inlet, type: discharge, value: 0.001}
        - {name: inlet, type: discharge, value: 0.001}
        - {name: inlet, type: discharge, value: 0.001}
        - {name: inlet, type: discharge, value: 0.001}
        - {name: inlet, type: discharge, value: 0.001}
        - {name: inlet, type: discharge, value: 0.001}
        - {name: inlet, type: discharge, value: 0.001}
        - {name: inlet, type: discharge, value: 0.001}
        - {name: inlet, type: discharge, value: 0.001}
        - {name: inlet, type: discharge, value: 0.001}
        - {name: inlet, type: discharge, value: 0.001}
        - {name: inlet, type: discharge, value: 0.001}
        - {name: inlet, type: discharge, value: 0.001}
        - {name: inlet, type: discharge, value: 0.001}
        - {name: inlet, type: discharge, value: 0.001}
        - {name: inlet, type: discharge, value: 0.001}
