# Verification against analytic solutions and measurements, small sizes:
# name 'verify/<family>-<case>'.  Each area keeps its own list.

verify_tests = {}

# water: fluid-levelset
verify_tests += {
  'fluid-cavity' : files('fluid-cavity.c'),
  'fluid-channel' : files('fluid-channel.c'),
  'fluid-tank' : files('fluid-tank.c'),
  'fluid-dambreak' : files('fluid-dambreak.c'),
  'fluid-threads' : files('fluid-threads.c'),
}

# water: fluid-levelset, porous dam
verify_tests += {
  'fluid-dupuit' : files('fluid-dupuit.c'),
  'fluid-ledger' : files('fluid-ledger.c'),
  'fluid-dam-a1' : files('fluid-dam-a1.c'),
  'fluid-dam-b1' : files('fluid-dam-b1.c'),
}

# structure: constitutive laws
verify_tests += {
  'bingham-poiseuille' : files('bingham-poiseuille.c'),
}

# structure: pfem2
verify_tests += {
  'pfem2-tank' : files('pfem2-tank.c'),
  'pfem2-settlement' : files('pfem2-settlement.c'),
}

foreach name, src : verify_tests
  test('verify/' + name,
    executable('verify-' + name, src,
      dependencies : [test_common_dep],
      export_dynamic : true),
    suite : 'verify',
    env : test_env,
    depends : breach_plugin_targets,
    timeout : 300)
endforeach
