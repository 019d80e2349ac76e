# Unit tests: name 'unit/<family>-<what>', one executable per file.
# Each area keeps its own list; add a line to yours.

unit_tests = {}

# context, registry, scheduler, run
unit_tests += {
  'ctx' : files('ctx.c'),
}

# scene, parameters, units
unit_tests += {
  'scene-yaml' : files('scene-yaml.c'),
  'scene-params' : files('scene-params.c'),
  'units' : files('units.c'),
}

# mesh

# fields, output, checkpoints
unit_tests += {
  'fields' : files('fields.c'),
  'output' : files('output.c'),
  'checkpoint' : files('checkpoint.c'),
}

# linear algebra, resistance laws
unit_tests += {
  'csr' : files('csr.c'),
  'solver' : files('solver.c'),
  'resistance-eval' : files('resistance-eval.c'),
}

foreach name, src : unit_tests
  test('unit/' + name,
    executable('unit-' + name, src,
      dependencies : [test_common_dep],
      export_dynamic : true),
    suite : 'unit',
    env : test_env,
    depends : breach_plugin_targets,
    timeout : 120)
endforeach
