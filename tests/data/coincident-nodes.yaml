# Two triangles whose shared edge is written twice (nodes 2 and 5, 3 and
# 6 coincide): accepted with one warning naming the first pair.
breach: 1
mesh: {file: coincident.msh}
time: {end: 0.1, dt_max: 0.01}
modules: [{plugin: test-decay}]
