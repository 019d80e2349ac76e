breach: 1
mesh: {file: corrupt.mdpa}
time: {end: 0.1, dt_max: 0.01}
modules: [{plugin: test-decay}]
