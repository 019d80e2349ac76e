/* test-unresolved: a resistance law that calls a function nobody defines,
 * so that the kernel's refusal at load (immediate binding) is tested: the
 * file must be refused by `breach check` and listed as unusable by `breach
 * plugins`, never reached mid-run.  Never installed. */
#include <breach/plugin.h>

/* Declared, defined nowhere: the unresolved symbol under test. */
double breach_test_undefined_function(double x);

static int unresolved_drop(const void *state,
                           const struct breach_resistance_batch *in,
                           double *drop, breach_ctx *ctx)
{
  for (size_t i = 0; i < in->n; i++)
    drop[i] = breach_test_undefined_function(in->speed[i]);
  (void)state;
  (void)ctx;
  return BREACH_OK;
}

static const struct breach_resistance_methods unresolved_methods = {
  .head = BREACH_RESISTANCE_HEAD(0, NULL, NULL),
  .drop = unresolved_drop,
};

static const struct breach_plugin unresolved_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "test-unresolved",
  .kind = BREACH_KIND_RESISTANCE,
  .summary = "test law with an unresolved symbol (must be refused at load)",
  .params = NULL,
  .methods = &unresolved_methods,
};

BREACH_PLUGIN_DEFINE(unresolved_plugin)
