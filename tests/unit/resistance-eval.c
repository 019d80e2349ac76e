/* breach_resistance_eval: fallbacks for optional methods (finite-difference
 * slope, secant at |u| = 0), result checks naming the first bad point, and
 * propagation of a law's own status and message.  The laws are defined here,
 * so this test needs no plugin loading. */
#include "ctx.h"
#include "test.h"

#include <string.h>

/* [1] relative error accepted for the kernel's finite-difference slope:
 * second-order differences are exact for this quadratic law up to
 * round-off, ~eps / cbrt(eps) ~ 4e-11 relative */
#define FD_SLOPE_REL_TOL 1e-9

enum mode { MODE_GOOD, MODE_NAN, MODE_NEGATIVE, MODE_FAIL, MODE_SILENT };

struct law {
  double a, b;
  enum mode mode;
  size_t bad; /* point that goes wrong */
};

static int law_drop(const void *state, const struct breach_resistance_batch *in,
                    double *drop, breach_ctx *ctx)
{
  const struct law *s = state;
  for (size_t i = 0; i < in->n; i++) {
    double u = in->speed[i], m = 1 - in->porosity[i];
    drop[i] = m * (s->a + s->b * u) * u;
  }
  if (in->n > s->bad) {
    if (s->mode == MODE_NAN) drop[s->bad] = NAN;
    if (s->mode == MODE_NEGATIVE) drop[s->bad] = -3.5;
  }
  if (s->mode == MODE_FAIL)
    return BREACH_ERROR(ctx, BREACH_RETRY, "resistance 'law': table lookup "
                        "out of range at point %zu", s->bad);
  if (s->mode == MODE_SILENT) return BREACH_ERR_PLUGIN;
  return BREACH_OK;
}

static const struct breach_resistance_methods drop_only = {
  .head = BREACH_RESISTANCE_HEAD(sizeof(struct law), NULL, NULL),
  .drop = law_drop,
};
static const struct breach_plugin drop_only_plugin = {
  .abi = BREACH_ABI,
  .name = "custom",
  .kind = BREACH_KIND_RESISTANCE,
  .methods = &drop_only,
};
static const struct breach_resistance_methods no_drop = {
  .head = BREACH_RESISTANCE_HEAD(0, NULL, NULL),
};
static const struct breach_plugin no_drop_plugin = {
  .abi = BREACH_ABI,
  .name = "empty",
  .kind = BREACH_KIND_RESISTANCE,
  .methods = &no_drop,
};

/* A table as a plugin built against an older minor would have it: its
 * head's size ends before `slope`.  The member beyond it holds a function
 * that must never be called (BREACH_HAS guards every optional call). */
static int slope_called;
static int never_slope(const void *state,
                       const struct breach_resistance_batch *in, double *slope,
                       breach_ctx *ctx)
{
  slope_called++;
  return BREACH_ERR_INTERNAL;
}
static const struct breach_resistance_methods short_table = {
  .head = {.version = BREACH_RESISTANCE_VERSION,
           .size = offsetof(struct breach_resistance_methods, slope),
           .state_size = sizeof(struct law)},
  .drop = law_drop,
  .slope = never_slope,
};
static const struct breach_plugin short_plugin = {
  .abi = BREACH_ABI,
  .name = "short",
  .kind = BREACH_KIND_RESISTANCE,
  .methods = &short_table,
};

enum { NP = 24 };

int main(void)
{
  breach_ctx *ctx = t_ctx();
  struct law state = {.a = 4.0e3, .b = 2.5e4, .mode = MODE_GOOD, .bad = 17};
  struct breach_instance law = {.plugin = &drop_only_plugin, .state = &state,
                                .ctx = ctx};
  double n[NP], D[NP], u[NP], drop[NP], slope[NP], secant[NP];
  for (int i = 0; i < NP; i++) {
    n[i] = 0.3 + 0.7 * (i % 4) / 3.0; /* includes n = 1 */
    D[i] = 0.035;
    u[i] = i < 4 ? 0.0 : 0.01 * (i - 3) * (i - 3);
  }
  n[17] = 0.4;
  u[17] = 0.2;
  struct breach_resistance_batch in = {.n = NP, .porosity = n, .diameter = D,
                                       .speed = u, .density = 1000,
                                       .viscosity = 1e-3};
  struct breach_resistance_result out = {drop, slope, secant};
  T_OK(ctx, breach_resistance_eval(&law, &in, &out));
  double worst = 0;
  for (int i = 0; i < NP; i++) {
    double m = 1 - n[i];
    double exact = m * (state.a + 2 * state.b * u[i]);
    T_CLOSE(drop[i], m * (state.a + state.b * u[i]) * u[i], 1e-12 * drop[i]);
    T_CLOSE(slope[i], exact, FD_SLOPE_REL_TOL * exact);
    if (exact > 0) worst = fmax(worst, fabs(slope[i] - exact) / exact);
    /* the secant's limit at |u| = 0 is the slope there */
    double sec = u[i] > 0 ? drop[i] / u[i] : m * state.a;
    T_CLOSE(secant[i], sec, FD_SLOPE_REL_TOL * sec);
    T_CHECK(secant[i] * u[i] == drop[i] || u[i] > 0);
  }
  printf("finite-difference slope: max relative error %.2e\n", worst);

  /* secant alone: the slope is needed at |u| = 0 only, into scratch */
  struct breach_resistance_result only_secant = {.secant = secant};
  memset(secant, 0, sizeof secant);
  T_OK(ctx, breach_resistance_eval(&law, &in, &only_secant));
  T_CLOSE(secant[0], (1 - n[0]) * state.a, FD_SLOPE_REL_TOL * state.a);
  T_CLOSE(secant[9], drop[9] / u[9], 1e-15 * secant[9]);

  state.mode = MODE_NAN;
  T_ERR(ctx, breach_resistance_eval(&law, &in, &out), BREACH_ERR_NONFINITE,
        "resistance 'custom': drop is NaN at point 17 (n = 0.4, D = 0.035 m, "
        "|u| = 0.2 m/s)");
  state.mode = MODE_NEGATIVE;
  T_ERR(ctx, breach_resistance_eval(&law, &in, &out), BREACH_ERR_NONFINITE,
        "drop is negative (-3.5 Pa/m) at point 17");
  state.mode = MODE_FAIL;
  T_ERR(ctx, breach_resistance_eval(&law, &in, &out), BREACH_RETRY,
        "table lookup out of range at point 17");
  state.mode = MODE_SILENT;
  T_ERR(ctx, breach_resistance_eval(&law, &in, &out), BREACH_ERR_PLUGIN,
        "resistance 'custom': drop failed (BREACH_ERR_PLUGIN)");

  state.mode = MODE_GOOD;
  n[5] = 1.3;
  T_ERR(ctx, breach_resistance_eval(&law, &in, &out), BREACH_ERR_INPUT,
        "bad input at point 5 (n = 1.3");
  n[5] = 0.5;
  u[6] = NAN;
  T_ERR(ctx, breach_resistance_eval(&law, &in, &out), BREACH_ERR_INPUT,
        "bad input at point 6");
  u[6] = 0.1;
  in.viscosity = -1;
  T_ERR(ctx, breach_resistance_eval(&law, &in, &out), BREACH_ERR_INPUT,
        "viscosity -1 Pa s must be positive");
  in.viscosity = 1e-3;

  /* the member past the table's size is not called: the slope is the
   * finite-difference fallback */
  struct breach_instance shorter = {.plugin = &short_plugin, .state = &state,
                                    .ctx = ctx};
  T_CHECK(!BREACH_HAS(&short_table, slope) && BREACH_HAS(&short_table, drop));
  T_OK(ctx, breach_resistance_eval(&shorter, &in, &out));
  T_CHECK(slope_called == 0);
  T_CLOSE(slope[9], (1 - n[9]) * (state.a + 2 * state.b * u[9]),
          FD_SLOPE_REL_TOL * slope[9]);

  struct breach_instance empty = {.plugin = &no_drop_plugin, .state = &state,
                                  .ctx = ctx};
  T_ERR(ctx, breach_resistance_eval(&empty, &in, &out), BREACH_ERR_PLUGIN,
        "resistance 'empty': method table version 2 without drop");

  breach_ctx_destroy(&ctx);
  return t_done("resistance-eval");
}
