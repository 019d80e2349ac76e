breach: 1
mesh: {file: directory.msh}
time: {end: 0.1, dt_max: 0.01}
modules: [{plugin: test-decay}]
