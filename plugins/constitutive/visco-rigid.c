/* The visco-rigid law of the rockfill (thesis eq. 2.23-2.27, after Larese):
 * a Bingham material whose yield stress follows Mohr-Coulomb,
 *
 *     tau_y = c + max(p', 0) tan(phi),                          (2.23)
 *     mu~(rate, p') = mu_s + tau_y (1 - exp(-m rate)) / rate,   (2.25)
 *
 * with p' = p_s - p_w the effective pressure (2.27), clipped at 0 (a
 * granular material in tension has no friction), and the limit
 * mu_s + m tau_y at rate 0.  The regularisation parameter m [s] sets how
 * closely the smooth law approaches the bilinear (rigid, then plastic) one;
 * the shear stress mu~ rate tends to tau_y + mu_s rate as m grows.
 *
 * Unlike some earlier codes, the cohesion c is part of tau_y and so is
 * divided by the rate as well, and the friction angle is given in degrees
 * and used through its tangent, once. */
#include <breach/plugin.h>

#include "regularised.h"

#include <math.h>

struct visco_rigid {
  double mu;       /* [Pa s] mu_s, viscosity of the yielded material */
  double tan_phi;  /* [1] tangent of the internal friction angle */
  double m;        /* [s] regularisation */
  double cohesion; /* [Pa] c */
};

static const struct breach_param visco_rigid_params[] = {
  {.name = "viscosity", .type = BREACH_PARAM_DOUBLE, .unit = "Pa s",
   .def = NULL, .min = 0, .max = INFINITY,
   .flags = BREACH_PARAM_MIN_EXCLUSIVE,
   .doc = "viscosity mu_s of the yielded material (the Newtonian part)"},
  {.name = "friction_deg", .type = BREACH_PARAM_ANGLE, .unit = "deg",
   .def = NULL, .min = 0, .max = 90, .flags = BREACH_PARAM_MAX_EXCLUSIVE,
   .doc = "internal friction angle phi: tau_y = c + p' tan(phi); also the "
          "angle of repose for large m"},
  {.name = "regularisation", .type = BREACH_PARAM_DOUBLE, .unit = "s",
   .def = "1e5", .min = 0, .max = INFINITY,
   .flags = BREACH_PARAM_MIN_EXCLUSIVE,
   .doc = "m in 1 - exp(-m rate); the error against the unregularised "
          "law falls like 1/m (1e5: the reference code's value)"},
  {.name = "cohesion", .type = BREACH_PARAM_DOUBLE, .unit = "Pa",
   .def = "0", .min = 0, .max = INFINITY,
   .doc = "cohesion c, the yield stress at zero effective pressure "
          "(0 for clean rockfill)"},
  BREACH_PARAM_END,
};

static int visco_rigid_init(void *state, const struct breach_env *env)
{
  const breach_params *params = env->params;
  struct visco_rigid *s = state;
  s->mu = breach_param_double(params, "viscosity");
  s->tan_phi = tan(breach_param_angle(params, "friction_deg"));
  s->m = breach_param_double(params, "regularisation");
  s->cohesion = breach_param_double(params, "cohesion");
  return BREACH_OK;
}

/* [Pa] yield stress at effective pressure p */
static double yield_stress(const struct visco_rigid *s, double p)
{
  return s->cohesion + fmax(p, 0.0) * s->tan_phi;
}

static int visco_rigid_viscosity(const void *state,
                                 const struct breach_constitutive_batch *in,
                                 double *mu, breach_ctx *ctx)
{
  const struct visco_rigid *s = state;
  for (size_t i = 0; i < in->n; i++)
    mu[i] = s->mu + yield_stress(s, in->pressure[i]) *
                        regularised_g(s->m, in->strain_rate[i]);
  return BREACH_OK;
}

/* d/dp' is tan(phi) g for p' >= 0 (at p' = 0 the derivative from above, so
 * that Newton sees the friction a compressed state will have) and 0 in
 * tension. */
static int visco_rigid_derivatives(const void *state,
                                   const struct breach_constitutive_batch *in,
                                   double *dmu_drate, double *dmu_dpressure,
                                   breach_ctx *ctx)
{
  const struct visco_rigid *s = state;
  for (size_t i = 0; i < in->n; i++) {
    double r = in->strain_rate[i], p = in->pressure[i];
    if (dmu_drate)
      dmu_drate[i] = yield_stress(s, p) * regularised_dg(s->m, r);
    if (dmu_dpressure)
      dmu_dpressure[i] = p >= 0 ? s->tan_phi * regularised_g(s->m, r) : 0.0;
  }
  return BREACH_OK;
}

static const struct breach_constitutive_methods visco_rigid_methods = {
  .head = BREACH_CONSTITUTIVE_HEAD(sizeof(struct visco_rigid), visco_rigid_init, NULL),
  .viscosity = visco_rigid_viscosity,
  .derivatives = visco_rigid_derivatives,
};

static const struct breach_plugin visco_rigid_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "visco-rigid",
  .kind = BREACH_KIND_CONSTITUTIVE,
  .summary = "Bingham with a Mohr-Coulomb yield stress c + p' tan(phi), "
             "regularised with exp(-m rate) (thesis eq. 2.23-2.27)",
  .params = visco_rigid_params,
  .methods = &visco_rigid_methods,
  .example = "{viscosity: 10, friction_deg: 40, regularisation: 1000, "
             "cohesion: 50}",
};

BREACH_PLUGIN_DEFINE(visco_rigid_plugin)
