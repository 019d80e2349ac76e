/* test-bad-default, test-bad-twice, test-bad-unit, test-huge-state: one
 * resistance law built four times, each with one mistake in its descriptor
 * (BROKEN_LAW selects it), so that the registry's checks at load are
 * tested: an invalid default, a parameter listed twice, an unknown unit in
 * the schema, a state too large to allocate.  Never installed. */
#include <breach/plugin.h>

#include <math.h>
#include <stdint.h>

#define BROKEN_DEFAULT 1
#define BROKEN_TWICE 2
#define BROKEN_UNIT 3
#define BROKEN_STATE 4

#if BROKEN_LAW == BROKEN_DEFAULT
#define BROKEN_NAME "test-bad-default"
#elif BROKEN_LAW == BROKEN_TWICE
#define BROKEN_NAME "test-bad-twice"
#elif BROKEN_LAW == BROKEN_UNIT
#define BROKEN_NAME "test-bad-unit"
#elif BROKEN_LAW == BROKEN_STATE
#define BROKEN_NAME "test-huge-state"
#else
#error "BROKEN_LAW selects the mistake"
#endif

static const struct breach_param broken_params[] = {
#if BROKEN_LAW == BROKEN_DEFAULT
  {"coefficient", BREACH_PARAM_DOUBLE, "Pa s/m", "fast", 0, INFINITY, 0, NULL,
   0, "drop per speed"},
#elif BROKEN_LAW == BROKEN_UNIT
  {"coefficient", BREACH_PARAM_DOUBLE, "Pa s/furlong", "1", 0, INFINITY, 0,
   NULL, 0, "drop per speed"},
#else
  {"coefficient", BREACH_PARAM_DOUBLE, "Pa s/m", "1", 0, INFINITY, 0, NULL, 0,
   "drop per speed"},
#endif
#if BROKEN_LAW == BROKEN_TWICE
  {"coefficient", BREACH_PARAM_DOUBLE, "Pa s/m", "2", 0, INFINITY, 0, NULL, 0,
   "drop per speed, again"},
#endif
  BREACH_PARAM_END,
};

static int broken_drop(const void *state,
                       const struct breach_resistance_batch *in, double *drop,
                       breach_ctx *ctx)
{
  for (size_t i = 0; i < in->n; i++) drop[i] = in->speed[i];
  (void)state;
  (void)ctx;
  return BREACH_OK;
}

/* The state size of test-huge-state: half the address space, as an
 * uninitialised or negative size would give. */
#if BROKEN_LAW == BROKEN_STATE
#define BROKEN_STATE_BYTES (SIZE_MAX / 2)
#else
#define BROKEN_STATE_BYTES 0
#endif

static const struct breach_resistance_methods broken_methods = {
  .head = BREACH_RESISTANCE_HEAD(BROKEN_STATE_BYTES, NULL, NULL),
  .drop = broken_drop,
};

static const struct breach_plugin broken_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = BROKEN_NAME,
  .kind = BREACH_KIND_RESISTANCE,
  .summary = "test law with a broken descriptor (must be refused at load)",
  .params = broken_params,
  .methods = &broken_methods,
};

BREACH_PLUGIN_DEFINE(broken_plugin)
