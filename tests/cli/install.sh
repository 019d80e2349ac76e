#!/usr/bin/env bash
# meson install puts the command, library, headers, breach.pc and plugins in
# place, and the out-of-tree example plugin builds against the installed
# breach.pc and loads, and the out-of-tree example module passes the
# installed `breach conformance`.  Usage: install.sh (in the test environment)
set -u
build=${BREACH_BUILD_ROOT:?}
src=${BREACH_SOURCE_ROOT:?}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
root=$tmp/root
failures=0
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

meson install -C "$build" --destdir "$root" --no-rebuild --quiet >"$tmp/install.log" 2>&1 ||
  { cat "$tmp/install.log"; echo "FAIL: meson install"; exit 1; }
pc=$(find "$root" -name breach.pc | head -n 1)
bin=$(find "$root" -path '*/bin/breach' | head -n 1)
lib=$(find "$root" -name 'libbreach.so*' | head -n 1)
[ -n "$pc" ] || fail "no breach.pc installed"
[ -n "$bin" ] || fail "no breach command installed"
[ -n "$lib" ] || fail "no libbreach installed"
[ -n "$(find "$root" -path '*/include/breach/plugin.h')" ] || fail "no plugin.h installed"
plugindir=$(PKG_CONFIG_PATH=$(dirname "$pc") PKG_CONFIG_SYSROOT_DIR= pkg-config --variable=plugindir breach)
[ -f "$root$plugindir/resistance-ergun.so" ] || fail "ergun not installed in plugindir $plugindir"
[ ! -e "$root$plugindir/module-test-decay.so" ] || fail "test plugins must not be installed"
[ "$failures" -eq 0 ] || exit 1

# the out-of-tree example, built against the installed breach.pc only
cp -r "$src/examples/plugins/kozeny-carman" "$tmp/kc"
if PKG_CONFIG_PATH=$(dirname "$pc") PKG_CONFIG_SYSROOT_DIR=$root \
   meson setup "$tmp/kc/build" "$tmp/kc" >"$tmp/kc.log" 2>&1 &&
   ninja -C "$tmp/kc/build" >>"$tmp/kc.log" 2>&1; then
  echo "ok: example plugin built against the installed breach.pc"
else
  cat "$tmp/kc.log"
  fail "the example plugin does not build against the installed breach"
fi
so=$(find "$tmp/kc/build" -name 'resistance-kozeny-carman.so' | head -n 1)
if [ -n "$so" ]; then
  BREACH_PLUGIN_PATH=$(dirname "$so"):$root$plugindir "$bin" plugins -d kozeny-carman >"$tmp/describe" 2>&1 ||
    fail "the installed breach does not load the example: $(cat "$tmp/describe")"
  grep -q "kozeny-carman" "$tmp/describe" && echo "ok: installed breach loads the example plugin"
fi

# the out-of-tree example module, through the installed breach conformance
cp -r "$src/examples/plugins/relax" "$tmp/relax"
if PKG_CONFIG_PATH=$(dirname "$pc") PKG_CONFIG_SYSROOT_DIR=$root \
   meson setup "$tmp/relax/build" "$tmp/relax" >"$tmp/relax.log" 2>&1 &&
   ninja -C "$tmp/relax/build" >>"$tmp/relax.log" 2>&1; then
  echo "ok: example module built against the installed breach.pc"
else
  cat "$tmp/relax.log"
  fail "the example module does not build against the installed breach"
fi
so=$(find "$tmp/relax/build" -name 'module-relax.so' | head -n 1)
if [ -n "$so" ]; then
  if BREACH_PLUGIN_PATH=$(dirname "$so"):$root$plugindir "$bin" conformance relax >"$tmp/conf" 2>&1; then
    echo "ok: the example module passes the installed breach conformance"
  else
    cat "$tmp/conf"
    fail "the example module fails the installed breach conformance"
  fi
fi
[ "$failures" -eq 0 ] || exit 1
echo "install: all checks passed"
