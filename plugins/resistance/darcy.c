/* Darcy's linear law (thesis eq. 2.1): |i| = mu / k |u|, with the
 * permeability k either given or from the Kozeny-Carman form of eq. 2.2 and
 * 2.10, k = n^3 D^2 / (C (1-n)^2), C = 5 theta (150 for theta = 30).
 * Valid at low grain Reynolds numbers only; quadratic with b = 0.
 * See ergun.c for how a law is put together. */
#include <breach/plugin.h>

#include <math.h>

struct darcy {
  double kozeny;       /* [1] C */
  double permeability; /* [m^2] given k, or 0: from n and D */
};

static const struct breach_param darcy_params[] = {
  {.name = "kozeny", .type = BREACH_PARAM_DOUBLE, .unit = "1", .def = "150",
   .min = 0, .max = INFINITY, .flags = BREACH_PARAM_MIN_EXCLUSIVE,
   .doc = "Kozeny-Carman constant C = 5 theta in k = n^3 D^2 / (C (1-n)^2)"},
  {.name = "permeability", .type = BREACH_PARAM_DOUBLE, .unit = "m^2",
   .def = "0", .min = 0, .max = INFINITY,
   .doc = "intrinsic permeability k where n < 1; 0: from n and D by "
          "Kozeny-Carman"},
  BREACH_PARAM_END,
};

static int darcy_init(void *state, const struct breach_env *env)
{
  const breach_params *params = env->params;
  breach_ctx *ctx = env->ctx;
  struct darcy *s = state;
  s->kozeny = breach_param_double(params, "kozeny");
  s->permeability = breach_param_double(params, "permeability");
  BREACH_CHECK(isfinite(s->permeability) && s->permeability >= 0, ctx,
               BREACH_ERR_INPUT, "%s: darcy: permeability must be >= 0, "
               "got %g m^2",
               breach_snode_where(breach_param_node(params, "permeability")),
               s->permeability);
  return BREACH_OK;
}

/* a = mu / k [Pa s/m^2]; zero in clear water */
static double darcy_a(const struct darcy *s,
                      const struct breach_resistance_batch *in, size_t i)
{
  double n = in->porosity[i], D = in->diameter[i];
  if (n >= 1.0) return 0.0;
  if (s->permeability > 0) return in->viscosity / s->permeability;
  return in->viscosity * s->kozeny * (1 - n) * (1 - n) / (n * n * n * D * D);
}

static int darcy_drop(const void *state,
                      const struct breach_resistance_batch *in, double *drop,
                      breach_ctx *ctx)
{
  for (size_t i = 0; i < in->n; i++)
    drop[i] = darcy_a(state, in, i) * in->speed[i];
  return BREACH_OK;
}

static int darcy_slope(const void *state,
                       const struct breach_resistance_batch *in,
                       double *slope, breach_ctx *ctx)
{
  for (size_t i = 0; i < in->n; i++) slope[i] = darcy_a(state, in, i);
  return BREACH_OK;
}

static int darcy_quadratic(const void *state,
                           const struct breach_resistance_batch *in,
                           double *a, double *b, breach_ctx *ctx)
{
  for (size_t i = 0; i < in->n; i++) {
    a[i] = darcy_a(state, in, i);
    b[i] = 0.0;
  }
  return BREACH_OK;
}

static const struct breach_resistance_methods darcy_methods = {
  .head = BREACH_RESISTANCE_HEAD(sizeof(struct darcy), darcy_init, NULL),
  .drop = darcy_drop,
  .slope = darcy_slope,
  .quadratic = darcy_quadratic,
};

static const struct breach_plugin darcy_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "darcy",
  .kind = BREACH_KIND_RESISTANCE,
  .summary = "Darcy's linear law mu/k |u|, Kozeny-Carman k (thesis eq. 2.1, "
             "2.10)",
  .params = darcy_params,
  .methods = &darcy_methods,
};

BREACH_PLUGIN_DEFINE(darcy_plugin)
