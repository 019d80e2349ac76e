verylongkeyverylongkeyverylongkeyverylongkeyverylongkeyverylongkeyverylongkeyverylongkeyverylongkeyverylongkey: 1
diametre: 1
Porosity: 0.3
porosity_: 0.3
law:
  name: darcy
  diameter: 2 m
  extra: [1]
