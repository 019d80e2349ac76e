# a scene in the shape the kernel reads
time:
  end: 40 s
  dt_max: 0.01
  output_every: 0.5
mesh:
  file: flume.msh
materials:
  - region: dam
    porosity: 0.4
    diameter: 35.04 mm
    friction_deg: 37
  - {region: foundation, porosity: 1}
modules:
  fluid:
    plugin: fluid-levelset
    inflow: 25.46 l/s
    gravity: [0, -9.81 m/s^2]
    resistance: {law: ergun, diameter: 0.035}
  structure:
    plugin: pfem2
    constitutive: visco-rigid
    slip: yes
