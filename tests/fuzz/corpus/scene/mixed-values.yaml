law: {plugin: ergun}
points: [1 m, 2 km, -3 mm, 20]
gravity: [[0], {x: 1}]
extra: ~
friction_deg: 45 °
porosity: 101 %
