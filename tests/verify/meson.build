# Verification against analytic solutions and measurements, small sizes:
# name 'verify/<family>-<case>'.  Each area keeps its own list.

verify_tests = {}

# water: fluid-levelset
verify_tests += {
  'fluid-cavity' : files('fluid-cavity.c'),
  'fluid-cavity-re1000' : files('fluid-cavity-re1000.c'),
  'fluid-channel' : files('fluid-channel.c'),
  'fluid-tank' : files('fluid-tank.c'),
  'fluid-dambreak' : files('fluid-dambreak.c'),
  'fluid-threads' : files('fluid-threads.c'),
  'fluid-dambreak3d' : files('fluid-dambreak3d.c'),
  'fluid-wetbed' : files('fluid-wetbed.c'),
  'fluid-pressure-solvers' : files('fluid-pressure-solvers.c'),
  'fluid-sheet' : files('fluid-sheet.c'),
  'fluid-inlet' : files('fluid-inlet.c'),
}

# water: fluid-levelset, porous dam
verify_tests += {
  'fluid-dupuit' : files('fluid-dupuit.c'),
  'fluid-ledger' : files('fluid-ledger.c'),
  'fluid-dupuit-start' : files('fluid-dupuit-start.c'),
  'fluid-dam-a1' : files('fluid-dam-a1.c'),
  'fluid-dam-a1-start' : files('fluid-dam-a1-start.c'),
  'fluid-dam-b1' : files('fluid-dam-b1.c'),
}

# the template module
verify_tests += {
  'template-diffusion' : files('template-diffusion.c'),
}

# structure: constitutive laws
verify_tests += {
  'bingham-poiseuille' : files('bingham-poiseuille.c'),
}

# structure: pfem2
verify_tests += {
  'pfem2-tank' : files('pfem2-tank.c'),
  'pfem2-settlement' : files('pfem2-settlement.c'),
  'pfem2-failure' : files('pfem2-failure.c'),
  'pfem2-bingham' : files('pfem2-bingham.c'),
  'pfem2-repose' : files('pfem2-repose.c'),
  'pfem2-incline' : files('pfem2-incline.c'),
  'pfem2-thin-layer' : files('pfem2-thin-layer.c'),
  'pfem2-retry' : files('pfem2-retry.c'),
  'pfem2-volume' : files('pfem2-volume.c'),
  'pfem2-linear' : files('pfem2-linear.c'),
  'pfem2-newton' : files('pfem2-newton.c'),
  'pfem2-friction3d' : files('pfem2-friction3d.c'),
}

# structure: pfem2, `breach measure` on a run (the tools' library)
test('verify/pfem2-measure',
  executable('verify-pfem2-measure', 'pfem2-measure.c',
    dependencies : [test_common_dep, breach_tools_dep],
    export_dynamic : true),
  suite : 'verify',
  env : test_env,
  depends : breach_plugin_targets,
  timeout : 300)

# structure: pfem2, the granular column collapse against the scaling laws
# (the coarse mesh; its deposit measured by `breach measure` as well)
test('verify/pfem2-collapse',
  executable('verify-pfem2-collapse', 'pfem2-collapse.c',
    dependencies : [test_common_dep, breach_tools_dep],
    export_dynamic : true),
  suite : 'verify',
  env : test_env,
  depends : breach_plugin_targets,
  timeout : 300)

# structure: pfem2, results independent of the thread count
test('verify/pfem2-threads',
  executable('verify-pfem2-threads', 'pfem2-threads.c',
    dependencies : [test_common_dep, omp_dep],
    export_dynamic : true),
  suite : 'verify',
  env : test_env,
  depends : breach_plugin_targets,
  timeout : 300)

# structure: pfem2, restarts (the test edits a checkpoint with HDF5)
test('verify/pfem2-restart',
  executable('verify-pfem2-restart', 'pfem2-restart.c',
    dependencies : [test_common_dep, hdf5_dep],
    export_dynamic : true),
  suite : 'verify',
  env : test_env,
  depends : breach_plugin_targets,
  timeout : 300)

foreach name, src : verify_tests
  test('verify/' + name,
    executable('verify-' + name, src,
      dependencies : [test_common_dep, breach_deposit_dep],
      export_dynamic : true),
    suite : 'verify',
    env : test_env,
    depends : breach_plugin_targets,
    timeout : 300)
endforeach
