/* Forchheimer's quadratic law (1901; thesis eq. 2.5): |i| = alpha |u| +
 * beta |u|^2 with alpha and beta measured on a rockfill of porosity n_ref.
 *
 * The law must vanish in clear water.  With `scaling: ergun` (default) the
 * coefficients follow Ergun's porosity dependence,
 *     alpha(n) = alpha f1(n) / f1(n_ref),  f1 = (1-n)^2 / n^3,
 *     beta(n)  = beta  f2(n) / f2(n_ref),  f2 = (1-n) / n^3,
 * so they are the measured values at n_ref and go to zero continuously at
 * n = 1 (this matters where porosity is interpolated between rockfill and
 * water).  With `scaling: step` they are constant wherever n < 1 and zero
 * where n = 1. */
#include <breach/plugin.h>

#include <math.h>
#include <string.h>

struct forchheimer {
  double alpha;   /* [Pa s/m^2] */
  double beta;    /* [kg/m^4] */
  double n_ref;   /* [1] */
  bool ergun;     /* scale with porosity like Ergun */
};

static const struct breach_param forchheimer_params[] = {
  {.name = "alpha", .type = BREACH_PARAM_DOUBLE, .unit = "Pa s/m^2",
   .min = 0, .max = INFINITY, .doc = "linear coefficient at porosity n_ref"},
  {.name = "beta", .type = BREACH_PARAM_DOUBLE, .unit = "kg/m^4", .min = 0,
   .max = INFINITY,
   .doc = "quadratic coefficient at porosity n_ref"},
  {.name = "scaling", .type = BREACH_PARAM_CHOICE, .def = "ergun",
   .choices = "ergun|step",
   .doc = "porosity dependence: Ergun's (vanishes continuously at n = 1) or "
          "a step (constant for n < 1, zero at n = 1)"},
  {.name = "porosity_ref", .type = BREACH_PARAM_DOUBLE, .unit = "1",
   .def = "0.4", .min = 0, .max = 1,
   .flags = BREACH_PARAM_MIN_EXCLUSIVE | BREACH_PARAM_MAX_EXCLUSIVE,
   .doc = "porosity of the sample alpha and beta were measured on "
          "(scaling: ergun)"},
  BREACH_PARAM_END,
};

static int forchheimer_init(void *state, const struct breach_env *env)
{
  const breach_params *params = env->params;
  struct forchheimer *s = state;
  s->alpha = breach_param_double(params, "alpha");
  s->beta = breach_param_double(params, "beta");
  s->n_ref = breach_param_double(params, "porosity_ref");
  const char *scaling = breach_param_string(params, "scaling");
  s->ergun = scaling && strcmp(scaling, "ergun") == 0;
  return BREACH_OK;
}

static void forchheimer_ab(const struct forchheimer *s, double n, double *a,
                           double *b)
{
  if (n >= 1.0) {
    *a = *b = 0.0;
  } else if (s->ergun) {
    double r = s->n_ref, m = 1 - n, mr = 1 - r;
    double n3r = r * r * r / (n * n * n);
    *a = s->alpha * n3r * (m * m) / (mr * mr);
    *b = s->beta * n3r * m / mr;
  } else {
    *a = s->alpha;
    *b = s->beta;
  }
}

static int forchheimer_drop(const void *state,
                            const struct breach_resistance_batch *in,
                            double *drop, breach_ctx *ctx)
{
  for (size_t i = 0; i < in->n; i++) {
    double a, b, u = in->speed[i];
    forchheimer_ab(state, in->porosity[i], &a, &b);
    drop[i] = (a + b * u) * u;
  }
  return BREACH_OK;
}

static int forchheimer_slope(const void *state,
                             const struct breach_resistance_batch *in,
                             double *slope, breach_ctx *ctx)
{
  for (size_t i = 0; i < in->n; i++) {
    double a, b;
    forchheimer_ab(state, in->porosity[i], &a, &b);
    slope[i] = a + 2.0 * b * in->speed[i];
  }
  return BREACH_OK;
}

static int forchheimer_quadratic(const void *state,
                                 const struct breach_resistance_batch *in,
                                 double *a, double *b, breach_ctx *ctx)
{
  for (size_t i = 0; i < in->n; i++)
    forchheimer_ab(state, in->porosity[i], &a[i], &b[i]);
  return BREACH_OK;
}

static const struct breach_resistance_methods forchheimer_methods = {
  .head = BREACH_RESISTANCE_HEAD(sizeof(struct forchheimer), forchheimer_init, NULL),
  .drop = forchheimer_drop,
  .slope = forchheimer_slope,
  .quadratic = forchheimer_quadratic,
};

static const struct breach_plugin forchheimer_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "forchheimer",
  .kind = BREACH_KIND_RESISTANCE,
  .summary = "Forchheimer's law alpha|u| + beta|u|^2 with given "
             "coefficients (thesis eq. 2.5)",
  .params = forchheimer_params,
  .methods = &forchheimer_methods,
  .example = "{alpha: 2.0e3, beta: 3.0e4}",
};

BREACH_PLUGIN_DEFINE(forchheimer_plugin)
