install_headers('breach/breach.h', 'breach/plugin.h', subdir : 'breach')
