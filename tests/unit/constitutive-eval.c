/* breach_constitutive_eval: the finite-difference fallback for laws
 * without derivatives (one-sided at rate 0 and next to p' = 0), the use of
 * a law's own derivatives, input checks, output checks naming the first bad
 * point, and propagation of a law's status and message.  The laws are
 * defined here, so this test needs no plugin loading. */
#include "ctx.h"
#include "test.h"

#include <string.h>

/* [1] relative error accepted for the kernel's second-order differences on
 * this smooth law: truncation ~(cbrt(eps))^2 ~ 4e-11 relative and
 * round-off of the same order; a first-order formula at rate 0 would be
 * off by ~k h ~ 1e-9 of the step's scale and a wrong one by O(1) */
#define FD_REL_TOL 1e-8
/* [1] round-off allowance: a difference quotient of mu with step h cannot
 * beat ~eps mu / h, and the kernel's step is ~cbrt(eps) max(x, floor)
 * (floors 1e-4 1/s and 1 Pa), so the allowance is this factor (~30
 * eps^(2/3)) times mu / max(x, floor) */
#define FD_ROUNDOFF 1e-9
#define RATE_FLOOR 1e-4    /* [1/s] at least the kernel's step floor */
#define PRESSURE_FLOOR 1.0 /* [Pa] idem */

enum mode { MODE_GOOD, MODE_NAN, MODE_ZERO, MODE_FAIL, MODE_SILENT,
            MODE_DERIV_NAN };

/* mu = a + b max(p, 0) / (1 + k rate): smooth in the rate, a kink at
 * p = 0 as in the pressure-dependent laws. */
struct law {
  double a, b, k;
  enum mode mode;
  size_t bad; /* the point that goes wrong */
};

static int law_viscosity(const void *state,
                         const struct breach_constitutive_batch *in,
                         double *mu, breach_ctx *ctx)
{
  const struct law *s = state;
  for (size_t i = 0; i < in->n; i++)
    mu[i] = s->a + s->b * fmax(in->pressure[i], 0) /
                       (1 + s->k * in->strain_rate[i]);
  if (in->n > s->bad) {
    if (s->mode == MODE_NAN) mu[s->bad] = NAN;
    if (s->mode == MODE_ZERO) mu[s->bad] = 0;
  }
  if (s->mode == MODE_FAIL)
    return BREACH_ERROR(ctx, BREACH_RETRY, "constitutive 'law': table "
                        "lookup out of range at point %zu", s->bad);
  if (s->mode == MODE_SILENT) return BREACH_ERR_PLUGIN;
  return BREACH_OK;
}

/* Marks its values so that the test can tell them from differences. */
static int law_derivatives(const void *state,
                           const struct breach_constitutive_batch *in,
                           double *dr, double *dp, breach_ctx *ctx)
{
  const struct law *s = state;
  for (size_t i = 0; i < in->n; i++) {
    if (dr) dr[i] = -1.0;
    if (dp) dp[i] = 2.0;
  }
  if (s->mode == MODE_DERIV_NAN && dr && in->n > s->bad) dr[s->bad] = NAN;
  return BREACH_OK;
}

static const struct breach_constitutive_methods viscosity_only = {
  .head = BREACH_CONSTITUTIVE_HEAD(sizeof(struct law), NULL, NULL),
  .viscosity = law_viscosity,
};
static const struct breach_plugin viscosity_only_plugin = {
  .abi = BREACH_ABI,
  .name = "law",
  .kind = BREACH_KIND_CONSTITUTIVE,
  .methods = &viscosity_only,
};
static const struct breach_constitutive_methods with_derivatives = {
  .head = BREACH_CONSTITUTIVE_HEAD(sizeof(struct law), NULL, NULL),
  .viscosity = law_viscosity,
  .derivatives = law_derivatives,
};
static const struct breach_plugin with_derivatives_plugin = {
  .abi = BREACH_ABI,
  .name = "law",
  .kind = BREACH_KIND_CONSTITUTIVE,
  .methods = &with_derivatives,
};
static const struct breach_constitutive_methods no_viscosity = {
  .head = BREACH_CONSTITUTIVE_HEAD(0, NULL, NULL),
};
static const struct breach_plugin no_viscosity_plugin = {
  .abi = BREACH_ABI,
  .name = "empty",
  .kind = BREACH_KIND_CONSTITUTIVE,
  .methods = &no_viscosity,
};
static const struct breach_plugin wrong_kind_plugin = {
  .abi = BREACH_ABI,
  .name = "ergun",
  .kind = BREACH_KIND_RESISTANCE,
  .methods = &with_derivatives,
};

enum { NP = 24 };

int main(void)
{
  breach_ctx *ctx = t_ctx();
  struct law state = {.a = 3.0, .b = 0.5, .k = 20.0, .mode = MODE_GOOD,
                      .bad = 17};
  struct breach_instance law = {.plugin = &viscosity_only_plugin,
                                .state = &state, .ctx = ctx};
  /* rates from 0 and 1e-14 to 1e3 1/s; pressures in tension, at and next
   * to 0 on both sides, and in compression */
  static const double pressures[] = {-1e3, -1e-7, 0, 1e-7, 0.5, 1e4};
  double r[NP], p[NP], mu[NP], dr[NP], dp[NP];
  for (int i = 0; i < NP; i++) {
    r[i] = i < 2 ? i * 1e-14 : pow(10.0, -6 + 9.0 * (i - 2) / (NP - 3));
    p[i] = pressures[i % 6];
  }
  r[17] = 0.2;
  p[17] = 2e4;
  struct breach_constitutive_batch in = {.n = NP, .strain_rate = r,
                                         .pressure = p};
  struct breach_constitutive_result out = {mu, dr, dp};
  T_OK(ctx, breach_constitutive_eval(&law, &in, &out));
  double worst_r = 0, worst_p = 0;
  for (int i = 0; i < NP; i++) {
    double q = 1 + state.k * r[i], pp = fmax(p[i], 0);
    double exact_r = -state.b * pp * state.k / (q * q);
    double exact_p = p[i] >= 0 ? state.b / q : 0; /* from above at p = 0 */
    T_CLOSE(mu[i], state.a + state.b * pp / q, 1e-15 * mu[i]);
    double round_r = FD_ROUNDOFF * mu[i] / fmax(r[i], RATE_FLOOR);
    double round_p = FD_ROUNDOFF * mu[i] / fmax(fabs(p[i]), PRESSURE_FLOOR);
    T_CLOSE(dr[i], exact_r, FD_REL_TOL * fabs(exact_r) + round_r);
    T_CLOSE(dp[i], exact_p, FD_REL_TOL * fabs(exact_p) + round_p);
    /* the figure printed: where round-off cannot dominate */
    if (round_r < 1e-3 * fabs(exact_r))
      worst_r = fmax(worst_r, fabs(dr[i] / exact_r - 1));
    if (round_p < 1e-3 * fabs(exact_p))
      worst_p = fmax(worst_p, fabs(dp[i] / exact_p - 1));
  }
  printf("finite-difference derivatives: max relative error %.2e (rate), "
         "%.2e (pressure)\n", worst_r, worst_p);

  /* one derivative alone, without the viscosity: into scratch */
  struct breach_constitutive_result only_dp = {.dmu_dpressure = dp};
  memset(dp, 0, sizeof dp);
  T_OK(ctx, breach_constitutive_eval(&law, &in, &only_dp));
  T_CLOSE(dp[17], state.b / (1 + state.k * r[17]), FD_REL_TOL);

  /* a law's own derivatives are used, and only the ones asked for */
  struct breach_instance lawd = law;
  lawd.plugin = &with_derivatives_plugin;
  dp[4] = 7;
  struct breach_constitutive_result no_dp = {mu, dr, NULL};
  T_OK(ctx, breach_constitutive_eval(&lawd, &in, &no_dp));
  T_CHECK(dr[4] == -1.0 && dp[4] == 7);

  state.mode = MODE_NAN;
  T_ERR(ctx, breach_constitutive_eval(&law, &in, &out), BREACH_ERR_NONFINITE,
        "constitutive 'law': viscosity is NaN at point 17 (strain rate 0.2 "
        "1/s, pressure 20000 Pa)");
  state.mode = MODE_ZERO;
  T_ERR(ctx, breach_constitutive_eval(&law, &in, &out), BREACH_ERR_PLUGIN,
        "viscosity is not positive (0 Pa s) at point 17");
  state.mode = MODE_FAIL;
  T_ERR(ctx, breach_constitutive_eval(&law, &in, &out), BREACH_RETRY,
        "table lookup out of range at point 17");
  state.mode = MODE_SILENT;
  T_ERR(ctx, breach_constitutive_eval(&law, &in, &out), BREACH_ERR_PLUGIN,
        "constitutive 'law': viscosity failed (BREACH_ERR_PLUGIN)");
  state.mode = MODE_DERIV_NAN;
  T_ERR(ctx, breach_constitutive_eval(&lawd, &in, &out),
        BREACH_ERR_NONFINITE, "d viscosity / d strain rate is NaN at point "
        "17 (strain rate 0.2 1/s");

  state.mode = MODE_GOOD;
  r[3] = -1;
  T_ERR(ctx, breach_constitutive_eval(&law, &in, &out), BREACH_ERR_INPUT,
        "constitutive 'law': strain rate is -1 at point 3 (must be >= 0 "
        "1/s)");
  r[3] = NAN;
  T_ERR(ctx, breach_constitutive_eval(&law, &in, &out), BREACH_ERR_NONFINITE,
        "constitutive 'law': strain rate is NaN at point 3");
  r[3] = 1e-3;
  p[5] = -INFINITY;
  T_ERR(ctx, breach_constitutive_eval(&law, &in, &out), BREACH_ERR_NONFINITE,
        "constitutive 'law': pressure is infinite at point 5");
  p[5] = 1;

  struct breach_constitutive_batch none = {.n = 0};
  T_OK(ctx, breach_constitutive_eval(&law, &none, &out));
  struct breach_instance empty = {.plugin = &no_viscosity_plugin,
                                  .state = &state, .ctx = ctx};
  T_ERR(ctx, breach_constitutive_eval(&empty, &in, &out), BREACH_ERR_PLUGIN,
        "constitutive 'empty': method table version 2 without viscosity");
  struct breach_instance wrong = {.plugin = &wrong_kind_plugin,
                                  .state = &state, .ctx = ctx};
  T_ERR(ctx, breach_constitutive_eval(&wrong, &in, &out), BREACH_ERR_ARG,
        "constitutive 'ergun': not a constitutive law");

  breach_ctx_destroy(&ctx);
  return t_done("constitutive-eval");
}
