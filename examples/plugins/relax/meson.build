# An out-of-tree breach module.  breach.pc gives the headers and, in its
# `plugindir` variable, where the kernel looks for installed plugins.
project('breach-relax', 'c',
  version : '1.0.0',
  default_options : ['c_std=gnu11', 'warning_level=3'])

breach_dep = dependency('breach')
omp_dep = dependency('openmp')
m_dep = meson.get_compiler('c').find_library('m', required : false)
# Method signatures are fixed by the plugin ABI; not every method needs
# every argument.
add_project_arguments('-Wno-unused-parameter', language : 'c')

# The file name is what the kernel searches for: <kind>-<name>.so.
shared_module('module-relax', 'relax.c',
  name_prefix : '',
  dependencies : [breach_dep.partial_dependency(compile_args : true,
                                                includes : true),
                  omp_dep, m_dep],
  gnu_symbol_visibility : 'hidden',
  install : true,
  install_dir : breach_dep.get_variable(pkgconfig : 'plugindir'))
