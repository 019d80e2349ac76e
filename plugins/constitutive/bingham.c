/* A Bingham material with a constant yield stress, regularised after
 * Papanastasiou (1987):
 *
 *     mu~(rate) = mu + tau_y (1 - exp(-m rate)) / rate,
 *
 * limit mu + m tau_y at rate 0.  Independent of the pressure; the
 * verification case of the regularisation (plane Poiseuille flow,
 * tests/verify/bingham-poiseuille.c). */
#include <breach/plugin.h>

#include "regularised.h"

#include <math.h>

struct bingham {
  double mu;    /* [Pa s] plastic viscosity */
  double tau_y; /* [Pa] yield stress */
  double m;     /* [s] regularisation */
};

static const struct breach_param bingham_params[] = {
  {.name = "viscosity", .type = BREACH_PARAM_DOUBLE, .unit = "Pa s",
   .def = NULL, .min = 0, .max = INFINITY,
   .flags = BREACH_PARAM_MIN_EXCLUSIVE,
   .doc = "plastic viscosity mu (slope of stress against rate once "
          "yielded)"},
  {.name = "yield_stress", .type = BREACH_PARAM_DOUBLE, .unit = "Pa",
   .def = NULL, .min = 0, .max = INFINITY, .doc = "yield stress tau_y"},
  {.name = "regularisation", .type = BREACH_PARAM_DOUBLE, .unit = "s",
   .def = "1e5", .min = 0, .max = INFINITY,
   .flags = BREACH_PARAM_MIN_EXCLUSIVE,
   .doc = "m in 1 - exp(-m rate); the error against the unregularised "
          "law falls like 1/m"},
  BREACH_PARAM_END,
};

static int bingham_init(void *state, const struct breach_env *env)
{
  const breach_params *params = env->params;
  struct bingham *s = state;
  s->mu = breach_param_double(params, "viscosity");
  s->tau_y = breach_param_double(params, "yield_stress");
  s->m = breach_param_double(params, "regularisation");
  return BREACH_OK;
}

static int bingham_viscosity(const void *state,
                             const struct breach_constitutive_batch *in,
                             double *mu, breach_ctx *ctx)
{
  const struct bingham *s = state;
  for (size_t i = 0; i < in->n; i++)
    mu[i] = s->mu + s->tau_y * regularised_g(s->m, in->strain_rate[i]);
  return BREACH_OK;
}

static int bingham_derivatives(const void *state,
                               const struct breach_constitutive_batch *in,
                               double *dmu_drate, double *dmu_dpressure,
                               breach_ctx *ctx)
{
  const struct bingham *s = state;
  for (size_t i = 0; i < in->n; i++) {
    if (dmu_drate)
      dmu_drate[i] = s->tau_y * regularised_dg(s->m, in->strain_rate[i]);
    if (dmu_dpressure) dmu_dpressure[i] = 0;
  }
  return BREACH_OK;
}

static const struct breach_constitutive_methods bingham_methods = {
  .head = BREACH_CONSTITUTIVE_HEAD(sizeof(struct bingham), bingham_init, NULL),
  .viscosity = bingham_viscosity,
  .derivatives = bingham_derivatives,
};

static const struct breach_plugin bingham_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "bingham",
  .kind = BREACH_KIND_CONSTITUTIVE,
  .summary = "Bingham material with a constant yield stress, regularised "
             "with exp(-m rate) (Papanastasiou)",
  .params = bingham_params,
  .methods = &bingham_methods,
  .example = "{viscosity: 1, yield_stress: 0.2, regularisation: 1000}",
};

BREACH_PLUGIN_DEFINE(bingham_plugin)
