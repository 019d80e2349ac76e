/* Ergun's resistance law (Ergun 1952; thesis eq. 2.7-2.9):
 *
 *     |i| = a |u| + b |u|^2,   a = c1 mu (1-n)^2 / (n^3 D^2),
 *                              b = c2 rho (1-n) / (n^3 D)
 *
 * with u the Darcy (superficial) velocity.  It vanishes at n = 1 by itself.
 *
 * This file is the template for a new resistance law: copy it, rename the
 * descriptor, change the schema and the three methods.  The kernel
 *   - validates the scene against `params` and fills defaults before init,
 *   - hands init zeroed memory of `state_size` bytes,
 *   - checks every output is finite and non-negative, and
 *   - computes the secant drop/|u| (and a finite-difference slope for laws
 *     without one) itself.
 * Methods are called once per batch of points, not once per point. */
#include <breach/plugin.h>

#include <math.h>

struct ergun {
  double c1; /* [1] viscous constant */
  double c2; /* [1] inertial constant */
};

static const struct breach_param ergun_params[] = {
  {.name = "viscous", .type = BREACH_PARAM_DOUBLE, .unit = "1", .def = "150",
   .min = 0, .max = INFINITY, .flags = BREACH_PARAM_MIN_EXCLUSIVE,
   .doc = "constant of the viscous term (Ergun 1952: 150)"},
  {.name = "inertial", .type = BREACH_PARAM_DOUBLE, .unit = "1",
   .def = "1.75", .min = 0, .max = INFINITY, .flags = BREACH_PARAM_MIN_EXCLUSIVE,
   .doc = "constant of the inertial term (Ergun 1952: 1.75)"},
  BREACH_PARAM_END,
};

static int ergun_init(void *state, const struct breach_env *env)
{
  const breach_params *params = env->params;
  struct ergun *s = state;
  s->c1 = breach_param_double(params, "viscous");
  s->c2 = breach_param_double(params, "inertial");
  return BREACH_OK;
}

/* a [Pa s/m^2] and b [kg/m^4] of point i */
static void ergun_ab(const struct ergun *s,
                     const struct breach_resistance_batch *in, size_t i,
                     double *a, double *b)
{
  double n = in->porosity[i], D = in->diameter[i];
  double m = 1.0 - n, n3 = n * n * n;
  *a = s->c1 * in->viscosity * m * m / (n3 * D * D);
  *b = s->c2 * in->density * m / (n3 * D);
}

static int ergun_drop(const void *state,
                      const struct breach_resistance_batch *in, double *drop,
                      breach_ctx *ctx)
{
  for (size_t i = 0; i < in->n; i++) {
    double a, b, u = in->speed[i];
    ergun_ab(state, in, i, &a, &b);
    drop[i] = (a + b * u) * u;
  }
  return BREACH_OK;
}

static int ergun_slope(const void *state,
                       const struct breach_resistance_batch *in,
                       double *slope, breach_ctx *ctx)
{
  for (size_t i = 0; i < in->n; i++) {
    double a, b;
    ergun_ab(state, in, i, &a, &b);
    slope[i] = a + 2.0 * b * in->speed[i];
  }
  return BREACH_OK;
}

static int ergun_quadratic(const void *state,
                           const struct breach_resistance_batch *in,
                           double *a, double *b, breach_ctx *ctx)
{
  for (size_t i = 0; i < in->n; i++) ergun_ab(state, in, i, &a[i], &b[i]);
  return BREACH_OK;
}

static const struct breach_resistance_methods ergun_methods = {
  .head = BREACH_RESISTANCE_HEAD(sizeof(struct ergun), ergun_init, NULL),
  .drop = ergun_drop,
  .slope = ergun_slope,
  .quadratic = ergun_quadratic,
};

static const struct breach_plugin ergun_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "ergun",
  .kind = BREACH_KIND_RESISTANCE,
  .summary = "Ergun's quadratic law, a|u| + b|u|^2 (thesis eq. 2.7-2.9)",
  .params = ergun_params,
  .methods = &ergun_methods,
};

BREACH_PLUGIN_DEFINE(ergun_plugin)
