/* `breach conformance`: every module and transfer on the plugin path (or
 * the named ones) through the same checks, on the scene its descriptor's
 * `example` holds.  See tools/conformance.c and docs/plugins.md,
 * "Conformance". */
#ifndef BREACH_TOOLS_CONFORMANCE_H
#define BREACH_TOOLS_CONFORMANCE_H

#include <breach/plugin.h>

/* Run the checks and print one line per plugin and check, then a summary.
 * names: n plugin names (name or kind-name); n == 0: every module and
 * transfer except the deliberately broken test plugins (test-broken-*).
 * threads: the thread count to restore on the context afterwards.
 * Returns 0 when every check passed, 1 otherwise. */
int breach_conformance_main(breach_ctx *ctx, int n, const char *const *names,
                            int threads);

#endif
