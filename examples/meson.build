# Example scenes are data; the out-of-tree plugin in examples/plugins/ is a
# meson project of its own, built against an installed breach (see its
# README) and by tests/unit/meson.build against this build.
