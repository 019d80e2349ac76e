breach: 1
time: {end: 0.1, dt_max: 0.01
modules: [{plugin: test-decay}]
