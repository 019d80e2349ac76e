breach: 1
mesh:
  geometry:
    dim: 2
    size: 0.5
    polygons:
      - region: box
        points: [[0, 0], [1, 0], [1, 1], [0, 1]]
time: {end: 0.1, dt_max: 0.01}
modules:
  - {name: a, plugin: test-decay, fields: {decay_u: u_a}}
  - {name: b, plugin: test-decay, params: {rate: 2}, fields: {decay_u: u_b}}
transfers:
  - name: view
    plugin: copy
    after: b
    params: {from: u_a, to: u_a_copy}
