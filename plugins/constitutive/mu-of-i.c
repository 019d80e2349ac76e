/* The mu(I) rheology of dense granular flow (Jop, Forterre & Pouliquen
 * 2006, Nature 441:727): the friction coefficient grows with the inertial
 * number I from a static value mu_s to a limit mu_2,
 *
 *     mu(I) = mu_s + (mu_2 - mu_s) / (I_0 / I + 1),
 *     I = rate d / sqrt(p' / rho_s),
 *
 * and the apparent viscosity is eta = mu(I) p' / rate.  That diverges at
 * rest; it is regularised exactly as the visco-rigid law (thesis eq. 2.25),
 * of which it is the rate-dependent extension:
 *
 *     eta = mu_min + mu(I) max(p', 0) (1 - exp(-m rate)) / rate,
 *
 * so that the shear stress eta rate = mu_min rate + mu(I) p' (1 - e^{-m
 * rate}) tends to Jop's mu(I) p' as m grows, is non-decreasing in the rate,
 * and eta and its derivatives stay finite at rate 0 (eta -> mu_min + m mu_s
 * p') and at p' -> 0 (eta -> mu_min, the viscosity of an unconfined
 * material).  With mu_2 = mu_s the law is visco-rigid without cohesion.
 *
 * Writing r = I / (I + I_0) = rate / (rate + rate_0), rate_0 = I_0
 * sqrt(p' / rho_s) / d the rate at which I = I_0, keeps every expression
 * bounded: mu(I) = mu_s + (mu_2 - mu_s) r, and I mu'(I) = (mu_2 - mu_s)
 * r (1 - r).  At rest and unconfined (rate = p' = 0) r is taken as 0, its
 * limit at rest. */
#include <breach/plugin.h>

#include "regularised.h"

#include <math.h>

struct mu_of_i {
  double mu_min;    /* [Pa s] viscosity without confinement */
  double mu_s;      /* [1] static friction coefficient tan(theta_s) */
  double dmu;       /* [1] mu_2 - mu_s */
  double i0;        /* [1] I_0 */
  double d;         /* [m] grain diameter */
  double rho_s;     /* [kg/m^3] grain density */
  double m;         /* [s] regularisation */
};

static const struct breach_param mu_of_i_params[] = {
  {.name = "viscosity", .type = BREACH_PARAM_DOUBLE, .unit = "Pa s",
   .def = NULL, .min = 0, .max = INFINITY,
   .flags = BREACH_PARAM_MIN_EXCLUSIVE,
   .doc = "mu_min, the viscosity where p' <= 0 (unconfined material) and "
          "a floor elsewhere"},
  {.name = "friction_deg", .type = BREACH_PARAM_ANGLE, .unit = "deg",
   .def = NULL, .min = 0, .max = 90, .flags = BREACH_PARAM_MAX_EXCLUSIVE,
   .doc = "static friction angle theta_s, mu_s = tan(theta_s) (glass beads "
          "in Jop et al. 2006: 20.9)"},
  {.name = "friction_limit_deg", .type = BREACH_PARAM_ANGLE, .unit = "deg",
   .def = NULL, .min = 0, .max = 90, .flags = BREACH_PARAM_MAX_EXCLUSIVE,
   .doc = "limit friction angle theta_2 >= theta_s at large I, mu_2 = "
          "tan(theta_2) (glass beads: 32.76)"},
  {.name = "inertial_number", .type = BREACH_PARAM_DOUBLE, .unit = "1",
   .def = "0.279", .min = 0, .max = INFINITY,
   .flags = BREACH_PARAM_MIN_EXCLUSIVE,
   .doc = "I_0, the inertial number halfway between mu_s and mu_2 (Jop et "
          "al. 2006: 0.279)"},
  {.name = "diameter", .type = BREACH_PARAM_DOUBLE, .unit = "m", .def = NULL,
   .min = 0, .max = INFINITY, .flags = BREACH_PARAM_MIN_EXCLUSIVE,
   .doc = "grain diameter d in I"},
  {.name = "grain_density", .type = BREACH_PARAM_DOUBLE, .unit = "kg/m^3",
   .def = NULL, .min = 0, .max = INFINITY,
   .flags = BREACH_PARAM_MIN_EXCLUSIVE,
   .doc = "density rho_s of the grains (not of the bulk) in I"},
  {.name = "regularisation", .type = BREACH_PARAM_DOUBLE, .unit = "s",
   .def = "1e5", .min = 0, .max = INFINITY,
   .flags = BREACH_PARAM_MIN_EXCLUSIVE,
   .doc = "m in 1 - exp(-m rate), as in visco-rigid"},
  BREACH_PARAM_END,
};

static int mu_of_i_init(void *state, const struct breach_env *env)
{
  const breach_params *params = env->params;
  breach_ctx *ctx = env->ctx;
  struct mu_of_i *s = state;
  double theta_s = breach_param_angle(params, "friction_deg");
  double theta_2 = breach_param_angle(params, "friction_limit_deg");
  BREACH_CHECK(theta_2 >= theta_s, ctx, BREACH_ERR_INPUT, "%s: mu-of-i: "
               "friction_limit_deg = %g must be >= friction_deg = %g",
               breach_snode_where(breach_param_node(params,
                                                    "friction_limit_deg")),
               theta_2 * 180 / M_PI, theta_s * 180 / M_PI);
  s->mu_min = breach_param_double(params, "viscosity");
  s->mu_s = tan(theta_s);
  s->dmu = tan(theta_2) - s->mu_s;
  s->i0 = breach_param_double(params, "inertial_number");
  s->d = breach_param_double(params, "diameter");
  s->rho_s = breach_param_double(params, "grain_density");
  s->m = breach_param_double(params, "regularisation");
  return BREACH_OK;
}

/* r = I / (I + I_0) at (rate, p >= 0); *rate0 [1/s] receives the rate at
 * which I = I_0. */
static double mu_of_i_r(const struct mu_of_i *s, double rate, double p,
                        double *rate0)
{
  *rate0 = s->i0 * sqrt(p / s->rho_s) / s->d;
  return rate + *rate0 > 0 ? rate / (rate + *rate0) : 0.0;
}

static int mu_of_i_viscosity(const void *state,
                             const struct breach_constitutive_batch *in,
                             double *mu, breach_ctx *ctx)
{
  const struct mu_of_i *s = state;
  for (size_t i = 0; i < in->n; i++) {
    double rate = in->strain_rate[i], p = fmax(in->pressure[i], 0.0);
    double rate0;
    double friction = s->mu_s + s->dmu * mu_of_i_r(s, rate, p, &rate0);
    mu[i] = s->mu_min + friction * p * regularised_g(s->m, rate);
  }
  return BREACH_OK;
}

/* With g = (1 - e^{-m rate}) / rate:
 *   d eta / d rate = p' (mu(I) g' + g mu'(I) I / rate),
 *     I mu'(I) / rate = (mu_2 - mu_s) (1 - r) / (rate + rate_0);
 *   d eta / d p' = g (mu(I) - I mu'(I) / 2)   (I ~ p'^-1/2),
 * at p' = 0 from above; both 0 in tension. */
static int mu_of_i_derivatives(const void *state,
                               const struct breach_constitutive_batch *in,
                               double *dmu_drate, double *dmu_dpressure,
                               breach_ctx *ctx)
{
  const struct mu_of_i *s = state;
  for (size_t i = 0; i < in->n; i++) {
    double rate = in->strain_rate[i], p = in->pressure[i];
    double dr = 0, dp = 0;
    if (p >= 0) {
      double rate0, r = mu_of_i_r(s, rate, p, &rate0);
      double friction = s->mu_s + s->dmu * r;
      double g = regularised_g(s->m, rate);
      if (p > 0)
        dr = p * (friction * regularised_dg(s->m, rate) +
                  g * s->dmu * (1 - r) / (rate + rate0));
      dp = g * (friction - 0.5 * s->dmu * r * (1 - r));
    }
    if (dmu_drate) dmu_drate[i] = dr;
    if (dmu_dpressure) dmu_dpressure[i] = dp;
  }
  return BREACH_OK;
}

static const struct breach_constitutive_methods mu_of_i_methods = {
  .head = BREACH_CONSTITUTIVE_HEAD(sizeof(struct mu_of_i), mu_of_i_init, NULL),
  .viscosity = mu_of_i_viscosity,
  .derivatives = mu_of_i_derivatives,
};

static const struct breach_plugin mu_of_i_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "mu-of-i",
  .kind = BREACH_KIND_CONSTITUTIVE,
  .summary = "mu(I) granular rheology (Jop, Forterre & Pouliquen 2006), "
             "regularised at rest as visco-rigid",
  .params = mu_of_i_params,
  .methods = &mu_of_i_methods,
  .example = "{viscosity: 0.01, friction_deg: 25, friction_limit_deg: 35, "
             "inertial_number: 0.3, diameter: 0.05, grain_density: 2650, "
             "regularisation: 1000}",
};

BREACH_PLUGIN_DEFINE(mu_of_i_plugin)
