/* An out-of-tree resistance law: Darcy's law with the Kozeny-Carman
 * permeability of the thesis (eq. 2.1-2.2),
 *
 *     |i| = mu / k |u|,   k = n^3 D^2 / (5 (1-n)^2 theta),
 *
 * where theta is the shape coefficient of the grains (theta = 30 gives the
 * constant 150 of eq. 2.10).  It is linear in |u|, so it also reports the
 * quadratic coefficients a = mu / k and b = 0, and it vanishes at n = 1.
 *
 * Build it against an installed breach (see README.md); the kernel loads it
 * as `law: kozeny-carman` from its plugin directory or BREACH_PLUGIN_PATH. */
#include <breach/plugin.h>

#include <math.h>

/* What init reads from the scene, kept for the evaluation calls. */
struct kc {
  double theta; /* [1] grain shape coefficient */
};

/* The schema: the kernel validates the scene against it, fills the default,
 * and prints it in `breach plugins --describe`. */
static const struct breach_param kc_params[] = {
  {.name = "shape_factor", .type = BREACH_PARAM_DOUBLE, .unit = "1",
   .def = "30", .min = 0, .max = INFINITY,
   .flags = BREACH_PARAM_MIN_EXCLUSIVE,
   .doc = "grain shape coefficient theta in k = n^3 D^2 / (5 (1-n)^2 theta)"},
  BREACH_PARAM_END,
};

static int kc_init(void *state, const struct breach_env *env)
{
  const breach_params *params = env->params;
  struct kc *s = state;
  s->theta = breach_param_double(params, "shape_factor");
  return BREACH_OK;
}

/* mu / k [Pa s/m^2] at point i; (1 - n)^2 makes it vanish in clear water */
static double kc_a(const struct kc *s, const struct breach_resistance_batch *in,
                   size_t i)
{
  double n = in->porosity[i], D = in->diameter[i];
  return in->viscosity * 5.0 * s->theta * (1 - n) * (1 - n) /
         (n * n * n * D * D);
}

/* One call per batch: fill n values, never allocate. */
static int kc_drop(const void *state, const struct breach_resistance_batch *in,
                   double *drop, breach_ctx *ctx)
{
  for (size_t i = 0; i < in->n; i++)
    drop[i] = kc_a(state, in, i) * in->speed[i];
  return BREACH_OK;
}

static int kc_slope(const void *state,
                    const struct breach_resistance_batch *in, double *slope,
                    breach_ctx *ctx)
{
  for (size_t i = 0; i < in->n; i++) slope[i] = kc_a(state, in, i);
  return BREACH_OK;
}

static int kc_quadratic(const void *state,
                        const struct breach_resistance_batch *in, double *a,
                        double *b, breach_ctx *ctx)
{
  for (size_t i = 0; i < in->n; i++) {
    a[i] = kc_a(state, in, i);
    b[i] = 0.0;
  }
  return BREACH_OK;
}

static const struct breach_resistance_methods kc_methods = {
  .head = BREACH_RESISTANCE_HEAD(sizeof(struct kc), kc_init, NULL),
  .drop = kc_drop,
  .slope = kc_slope,
  .quadratic = kc_quadratic,
};

static const struct breach_plugin kc_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16, /* 1.0 */
  .name = "kozeny-carman",
  .kind = BREACH_KIND_RESISTANCE,
  .summary = "Darcy's law with the Kozeny-Carman permeability and a grain "
             "shape factor",
  .params = kc_params,
  .methods = &kc_methods,
};

BREACH_PLUGIN_DEFINE(kc_plugin)
