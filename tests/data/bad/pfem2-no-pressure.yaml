# The settlement example without its boundaries: pfem2 falls back on the
# default boundaries, fixes no pressure, and its message must name the
# module's scene entry and the default it used (not a file "default").
breach: 1
title: settlement of a vertical rockfill face

mesh:
  geometry:
    dim: 2
    size: 0.05           # [m] the thesis' mesh 2
    polygons:
      - {region: box, points: [[0, 0], [2, 0], [2, 0.8], [0, 0.8]]}
    boundaries:
      - {name: floor, from: [0, 0], to: [2, 0]}
      - {name: sides, from: [0, 0], to: [0, 0.8]}
      - {name: sides, from: [2, 0], to: [2, 0.8]}
      - {name: top, from: [0, 0.8], to: [2, 0.8]}

time:
  end: 2 s
  dt_max: 0.01 s         # the reference's fixed step; the module's Courant
                         # limit takes it smaller while the face falls

modules:
  - name: rockfill
    plugin: pfem2
    params:
      rockfill: {boxes: [{min: [0, 0], max: [0.8, 0.6]}]}
      constitutive: {law: visco-rigid, viscosity: 0.01 Pa s, friction_deg: 30}
      toe: [0.8, 0]      # failure advance B measured from the block's foot
      tolerance: 1e-2    # as the verification runs (docs/theory-pfem2.md)

output:
  dir: out/settlement
  every: 0.1 s
  fields: [rock_velocity, rock_pressure, rock_phase]
  probes:
    - name: crest
      points: [[0.35, 0.55]]
      fields: [rock_velocity, rock_phase]
