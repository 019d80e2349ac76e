diameter: 3 cm
label: |
  two
  lines
scheme: >-
  euler
