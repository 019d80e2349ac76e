/* A Newtonian material: constant viscosity, independent of the strain rate
 * and of the pressure.  The simplest constitutive law, and a template for
 * a new one: the kernel
 *   - validates the scene against `params` (ranges included) before init,
 *   - checks every viscosity is finite and positive, every derivative
 *     finite, and
 *   - differentiates `viscosity` numerically for a law without
 *     `derivatives`.
 * Methods are called once per batch of points, not once per point. */
#include <breach/plugin.h>

#include <math.h>

struct newtonian {
  double mu; /* [Pa s] */
};

static const struct breach_param newtonian_params[] = {
  {.name = "viscosity", .type = BREACH_PARAM_DOUBLE, .unit = "Pa s",
   .def = NULL, .min = 0, .max = INFINITY,
   .flags = BREACH_PARAM_MIN_EXCLUSIVE, .doc = "dynamic viscosity"},
  BREACH_PARAM_END,
};

static int newtonian_init(void *state, const struct breach_env *env)
{
  const breach_params *params = env->params;
  struct newtonian *s = state;
  s->mu = breach_param_double(params, "viscosity");
  return BREACH_OK;
}

static int newtonian_viscosity(const void *state,
                               const struct breach_constitutive_batch *in,
                               double *mu, breach_ctx *ctx)
{
  const struct newtonian *s = state;
  for (size_t i = 0; i < in->n; i++) mu[i] = s->mu;
  return BREACH_OK;
}

static int newtonian_derivatives(const void *state,
                                 const struct breach_constitutive_batch *in,
                                 double *dmu_drate, double *dmu_dpressure,
                                 breach_ctx *ctx)
{
  for (size_t i = 0; i < in->n; i++) {
    if (dmu_drate) dmu_drate[i] = 0;
    if (dmu_dpressure) dmu_dpressure[i] = 0;
  }
  return BREACH_OK;
}

static const struct breach_constitutive_methods newtonian_methods = {
  .head = BREACH_CONSTITUTIVE_HEAD(sizeof(struct newtonian), newtonian_init, NULL),
  .viscosity = newtonian_viscosity,
  .derivatives = newtonian_derivatives,
};

static const struct breach_plugin newtonian_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "newtonian",
  .kind = BREACH_KIND_CONSTITUTIVE,
  .summary = "Newtonian material, constant viscosity",
  .params = newtonian_params,
  .methods = &newtonian_methods,
  .example = "{viscosity: 2.5}",
};

BREACH_PLUGIN_DEFINE(newtonian_plugin)
