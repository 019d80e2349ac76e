# A scene that runs in a second and needs no physics module: the test
# module `test-decay` advances du/dt = -rate u exactly on a meshed square,
# rejects steps longer than reject_above (so the scheduler's retry shows in
# the log), and a `copy` transfer mirrors the field.  Run from the build
# tree (test plugins are not installed):
#
#   build/breach run examples/demo/scene.yaml
breach: 1
title: scheduler demo

mesh:
  geometry:
    dim: 2
    size: 0.1            # [m] target element size
    polygons:
      - region: box
        points: [[0, 0], [1, 0], [1, 1], [0, 1]]
    boundaries:
      - {name: bottom, from: [0, 0], to: [1, 0]}

time:
  end: 2.0 s
  dt_max: 0.02 s

modules:
  - name: decay
    plugin: test-decay
    params:
      rate: 1.5          # [1/s]
      slope: 1.0         # [1/m] initial value 1 + x
      max_dt: 0.02 s
      reject_above: 0.015 s

transfers:
  - name: mirror
    plugin: copy
    after: decay
    params: {from: decay_u, to: decay_u_copy, scale: 2.0}

output:
  dir: out/demo
  every: 0.5 s
  fields: [decay_u, decay_u_copy]
  probes:
    - name: centre
      points: [[0.5, 0.5]]
      fields: [decay_u]
