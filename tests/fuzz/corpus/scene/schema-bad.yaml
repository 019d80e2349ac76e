diametr: 35 kg
porosity: 1.5
friction_deg: nan
steps: 1e3
scheme: rk5
gravity: [1, 2, 3]
law: {name: darcy, diameter: 2}
