breach: 1
mesh: {file: no-such-mesh.msh}
time: {end: 0.1, dt_max: 0.01}
modules: [{plugin: test-decay}]
