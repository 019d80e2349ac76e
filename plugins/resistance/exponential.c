/* The exponential law of Prony and Jaeger (thesis eq. 2.6):
 * |i| = gamma |u|^eta where n < 1, zero in clear water (n = 1).
 * gamma and eta depend on the flow regime and the material, not on n, so
 * the law is a step in porosity.  Not quadratic (no `quadratic` method). */
#include <breach/plugin.h>

#include <math.h>

struct exponential {
  double gamma; /* [Pa/m per (m/s)^eta] */
  double eta;   /* [1] in [1, 2] */
};

static const struct breach_param exponential_params[] = {
  {.name = "gamma", .type = BREACH_PARAM_DOUBLE, .unit = "1", .min = 0,
   .max = INFINITY,
   .doc = "coefficient [Pa/m per (m/s)^eta] (SI values; the unit depends on "
          "eta)"},
  {.name = "eta", .type = BREACH_PARAM_DOUBLE, .unit = "1", .def = "1.85",
   .min = 1, .max = 2,
   .doc = "exponent: 1 laminar (Darcy) to 2 fully turbulent"},
  BREACH_PARAM_END,
};

static int exponential_init(void *state, const struct breach_env *env)
{
  const breach_params *params = env->params;
  breach_ctx *ctx = env->ctx;
  struct exponential *s = state;
  s->gamma = breach_param_double(params, "gamma");
  s->eta = breach_param_double(params, "eta");
  BREACH_CHECK(s->eta >= 1 && s->eta <= 2 && s->gamma >= 0, ctx,
               BREACH_ERR_INPUT, "%s: exponential: need gamma >= 0 and eta "
               "in [1, 2], got gamma = %g, eta = %g",
               breach_snode_where(breach_param_node(params, "eta")), s->gamma,
               s->eta);
  return BREACH_OK;
}

static int exponential_drop(const void *state,
                            const struct breach_resistance_batch *in,
                            double *drop, breach_ctx *ctx)
{
  const struct exponential *s = state;
  for (size_t i = 0; i < in->n; i++)
    drop[i] = in->porosity[i] < 1 ? s->gamma * pow(in->speed[i], s->eta) : 0;
  return BREACH_OK;
}

static int exponential_slope(const void *state,
                             const struct breach_resistance_batch *in,
                             double *slope, breach_ctx *ctx)
{
  const struct exponential *s = state;
  /* pow(0, 0) = 1 gives the eta = 1 limit gamma at |u| = 0; eta > 1 gives 0 */
  for (size_t i = 0; i < in->n; i++)
    slope[i] = in->porosity[i] < 1
                   ? s->gamma * s->eta * pow(in->speed[i], s->eta - 1)
                   : 0;
  return BREACH_OK;
}

static const struct breach_resistance_methods exponential_methods = {
  .head = BREACH_RESISTANCE_HEAD(sizeof(struct exponential), exponential_init, NULL),
  .drop = exponential_drop,
  .slope = exponential_slope,
};

static const struct breach_plugin exponential_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "exponential",
  .kind = BREACH_KIND_RESISTANCE,
  .summary = "Exponential law gamma |u|^eta (thesis eq. 2.6)",
  .params = exponential_params,
  .methods = &exponential_methods,
  .example = "{gamma: 4.0e4, eta: 1.85}",
};

BREACH_PLUGIN_DEFINE(exponential_plugin)
