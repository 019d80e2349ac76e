breach: 1
mesh:
  geometry:
    dim: 2
    size: 0.5
    polygons:
      - region: box
        points: [[0, 0], [1, 0], [1, 1], [0, 1]]
time: {end: 0.1, dt_max: 0.01}
physics:
  water_density: 998 kg/m^3
modules:
  - plugin: fluid-levelset
    params:
      density: 1000
      boundaries: [{name: none, type: slip}]
