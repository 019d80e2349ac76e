/* test-future: a plugin of this ABI whose method table claims a version
 * the kernel does not know yet (as a plugin built against a newer minor
 * would), so that the kernel's refusal at load is tested.  Never
 * installed. */
#include <breach/plugin.h>

/* The table version this plugin pretends to have: one ahead. */
#define TEST_TABLE_FUTURE (BREACH_RESISTANCE_VERSION + 1u)

static int future_drop(const void *state,
                       const struct breach_resistance_batch *in, double *drop,
                       breach_ctx *ctx)
{
  for (size_t i = 0; i < in->n; i++) drop[i] = 0.0;
  (void)state;
  (void)ctx;
  return BREACH_OK;
}

static const struct breach_resistance_methods future_methods = {
  .head = BREACH_METHODS_HEAD(struct breach_resistance_methods,
                              TEST_TABLE_FUTURE, 0, NULL, NULL),
  .drop = future_drop,
};

static const struct breach_plugin future_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "test-future",
  .kind = BREACH_KIND_RESISTANCE,
  .summary = "test law whose method table is of a future version (must be "
             "refused)",
  .params = NULL,
  .methods = &future_methods,
};

BREACH_PLUGIN_DEFINE(future_plugin)
