diameter: 35 mm
porosity: 45 %
inflow: 1.5 L/min
friction_deg: 0.6 rad
steps: 12
slip: off
label: "flume A2.1"
scheme: euler
gravity: [0, -981 cm/s^2]
points: [1, -2.5, 3e0, 0x1]
law: {law: ergun, diameter: 0.02}
extra:
  anything: [goes, {here: 1}]
