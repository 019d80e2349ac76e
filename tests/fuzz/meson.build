# Fuzz harnesses of the readers.  Each target's seed corpus in corpus/<name>
# replays as a unit test with any compiler (through fuzz-main.c); with
# -Dfuzz=true and clang a libFuzzer binary fuzz-<name> is built as well,
# with the reader's own sources compiled in so that coverage guides it.
fuzz_main = files('fuzz-main.c')
fuzz_flags = ['-fsanitize=fuzzer,address,undefined']
build_fuzzers = get_option('fuzz') and cc.get_id() == 'clang'
if get_option('fuzz') and not build_fuzzers
  warning('-Dfuzz=true needs clang: only the corpus replays are built')
endif

# The kernel without link_whole: objects compiled into a fuzzer replace the
# archive's copies, the rest is pulled in as needed.
fuzz_core_dep = declare_dependency(link_with : breach_core,
  include_directories : [inc, include_directories('../../core')],
  dependencies : core_deps)

fuzz_targets = {}

# scene, parameters, units
fuzz_targets += {
  'scene' : {
    'harness' : files('fuzz-scene.c'),
    'instrumented' : files('../../core/scene.c', '../../core/params.c',
                           '../../core/units.c'),
  },
}

# mesh
mesh_fuzz_sources = files('../../core/mesh.c', '../../core/mesh-topology.c',
                          '../../core/mesh-locate.c', '../../core/mesh-quality.c')
fuzz_targets += {
  'msh' : {
    'harness' : files('fuzz-mesh.c'),
    'c_args' : [],
    'instrumented' : mesh_fuzz_sources + files('../../core/mesh-msh.c'),
  },
  'mdpa' : {
    'harness' : files('fuzz-mesh.c'),
    'c_args' : ['-DFUZZ_MESH_MDPA'],
    'instrumented' : mesh_fuzz_sources + files('../../core/mesh-mdpa.c'),
  },
}

foreach name, t : fuzz_targets
  test('fuzz/' + name + '-corpus',
    executable('fuzz-' + name + '-replay', t['harness'], fuzz_main,
      c_args : t.get('c_args', []),
      dependencies : [breach_core_dep]),
    args : [meson.current_source_dir() / 'corpus' / name],
    suite : 'unit',
    env : test_env,
    timeout : 120)
  if build_fuzzers
    executable('fuzz-' + name, t['harness'], t['instrumented'],
      c_args : fuzz_flags + t.get('c_args', []),
      link_args : fuzz_flags,
      dependencies : [fuzz_core_dep])
  endif
endforeach
