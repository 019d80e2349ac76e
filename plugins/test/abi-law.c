/* test-abi: a plugin that claims the next ABI major, so that the kernel's
 * refusal of incompatible plugins is tested.  Never installed. */
#include <breach/plugin.h>

/* The ABI this plugin pretends to be built for: one major ahead. */
#define TEST_ABI_FUTURE (((BREACH_ABI_MAJOR + 1u) << 16) | 0u)

static int abi_drop(const void *state, const struct breach_resistance_batch *in,
                    double *drop, breach_ctx *ctx)
{
  for (size_t i = 0; i < in->n; i++) drop[i] = 0.0;
  (void)state;
  (void)ctx;
  return BREACH_OK;
}

static const struct breach_resistance_methods abi_methods = {
  .head = BREACH_RESISTANCE_HEAD(0, NULL, NULL),
  .drop = abi_drop,
};

static const struct breach_plugin abi_plugin = {
  .abi = TEST_ABI_FUTURE,
  .version = 1u << 16,
  .name = "test-abi",
  .kind = BREACH_KIND_RESISTANCE,
  .summary = "test law built for another ABI major (must be refused)",
  .params = NULL,
  .methods = &abi_methods,
};

BREACH_PLUGIN_DEFINE(abi_plugin)
