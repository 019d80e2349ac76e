breach: 1
mesh: {file: truncated.msh}
time: {end: 0.1, dt_max: 0.01}
modules: [{plugin: test-decay}]
