/* Conformance of every resistance law on the plugin path.
 *
 * Each plugin file resistance-*.so (except test plugins, resistance-test-*)
 * is loaded through the registry, configured (defaults, or the parameters
 * of its descriptor's `example` for laws that need some), and checked on a grid of
 * porosity, grain diameter and speed:
 *   vanishes at n = 1; finite and non-negative; monotone in |u|; slope
 *   consistent with a centred difference of drop; secant * |u| == drop;
 *   quadratic coefficients (when provided) independent of |u| and
 *   reproducing drop;
 * and, for the laws this test knows, against its formula computed here
 * independently (Ergun against the thesis' eq. 2.10-2.11 written with the
 * permeability; `custom` with Ergun's expression against `ergun`). */
#include "ctx.h"
#include "registry.h"
#include "scene.h"
#include "test.h"

#include <string.h>

/* [Pa/m] largest |drop| accepted at n = 1: zero up to round-off */
#define CLEAR_WATER_TOL 1e-9
/* [1] relative step of the test's own centred difference: small enough for
 * truncation (~step^2 ~ 1e-10), large enough for round-off (~eps/step) */
#define FD_STEP_REL 1e-5
/* [1] slope against that difference: both error sources are far smaller;
 * a wrong derivative (a missing factor 2, a wrong exponent) is far larger */
#define SLOPE_REL_TOL 1e-6
/* [1] identities evaluated with the same operations in another order */
#define IDENTITY_REL_TOL 1e-13
/* [1] a formula evaluated independently, in a different algebraic form */
#define FORMULA_REL_TOL 1e-12

static const double grid_n[] = {0.2, 0.3, 0.4, 0.45, 0.6, 0.8, 0.95, 0.999,
                                1.0};
static const double grid_D[] = {0.002, 0.035, 0.4};            /* [m] */
static const double grid_u[] = {0.0,  1e-4, 1e-3, 0.01, 0.05, /* [m/s] */
                                0.1,  0.3,  0.7,  1.0,  2.0};
#define NN (sizeof grid_n / sizeof *grid_n)
#define ND (sizeof grid_D / sizeof *grid_D)
#define NU (sizeof grid_u / sizeof *grid_u)
#define NPTS (NN * ND * NU)

static const double rho = 1000.0; /* [kg/m^3] water */
static const double mu = 1.0e-3;  /* [Pa s] water at 20 C */

struct grid {
  double n[NPTS], D[NPTS], u[NPTS];
  struct breach_resistance_batch in;
};

static void grid_fill(struct grid *g)
{
  size_t k = 0;
  for (size_t a = 0; a < NN; a++)
    for (size_t b = 0; b < ND; b++)
      for (size_t c = 0; c < NU; c++, k++) {
        g->n[k] = grid_n[a];
        g->D[k] = grid_D[b];
        g->u[k] = grid_u[c];
      }
  g->in = (struct breach_resistance_batch){.n = NPTS, .porosity = g->n,
                                           .diameter = g->D, .speed = g->u,
                                           .density = rho, .viscosity = mu};
}

static double rel_err(double x, double ref)
{
  double scale = fmax(fabs(x), fabs(ref));
  return scale > 0 ? fabs(x - ref) / scale : 0.0;
}

/* ------------------------------------------------------------------------ */
/* Per-law formulas, written independently of the plugins. */

/* Thesis eq. 2.10-2.11: k = n^3 D^2 / (150 (1-n)^2),
 * i = mu/k u + 1.75/sqrt(150) rho / (sqrt(k) n^1.5) u^2. */
static double ergun_thesis(double n, double D, double u)
{
  if (n >= 1) return 0;
  double k = n * n * n * D * D / (150 * (1 - n) * (1 - n));
  return mu / k * u + 1.75 / sqrt(150.0) * rho / (sqrt(k) * pow(n, 1.5)) * u * u;
}

/* Darcy with a Kozeny-Carman permeability of constant C = 5 theta. */
static double darcy_kc(double C, double n, double D, double u)
{
  if (n >= 1) return 0;
  double k = n * n * n * D * D / (C * (1 - n) * (1 - n));
  return mu / k * u;
}

/* Forchheimer with Ergun's porosity scaling around n_ref = 0.4 (the
 * plugin's default) and the coefficients of its `example`. */
static double forchheimer_ref(double n, double u)
{
  const double alpha = 2.0e3, beta = 3.0e4, r = 0.4;
  if (n >= 1) return 0;
  double fa = (1 - n) * (1 - n) / pow(n, 3) / ((1 - r) * (1 - r) / pow(r, 3));
  double fb = (1 - n) / pow(n, 3) / ((1 - r) / pow(r, 3));
  return alpha * fa * u + beta * fb * u * u;
}

static double exponential_ref(double n, double u)
{
  return n >= 1 ? 0 : 4.0e4 * pow(u, 1.85);
}

/* The expected drop at point k for the laws this test knows; false for a
 * law it does not know. */
static bool expected_drop(const char *law, const struct grid *g, size_t k,
                          double *drop)
{
  double n = g->n[k], D = g->D[k], u = g->u[k];
  if (!strcmp(law, "ergun") || !strcmp(law, "custom"))
    *drop = ergun_thesis(n, D, u);
  else if (!strcmp(law, "darcy"))
    *drop = darcy_kc(150, n, D, u);
  else if (!strcmp(law, "kozeny-carman"))
    *drop = darcy_kc(5 * 30, n, D, u);
  else if (!strcmp(law, "forchheimer"))
    *drop = forchheimer_ref(n, u);
  else if (!strcmp(law, "exponential"))
    *drop = exponential_ref(n, u);
  else
    return false;
  return true;
}

/* ------------------------------------------------------------------------ */

struct errors {
  double slope, secant, quadratic, formula;
};

static void check_law(breach_ctx *ctx, const char *law, struct grid *g)
{
  struct t_law m;
  int rc = t_make_law(ctx, BREACH_KIND_RESISTANCE, law,
                      t_plugin_example(ctx, BREACH_KIND_RESISTANCE, law), &m);
  T_CHECK_MSG(rc == 0, "%s: cannot create the law: %s (give its descriptor "
              "an `example`)", law, breach_error_message(ctx));
  if (rc) return;
  const struct breach_resistance_methods *meth = m.inst->plugin->methods;

  static double drop[NPTS], slope[NPTS], secant[NPTS], a[NPTS], b[NPTS];
  static double fd_hi[NPTS], fd_lo[NPTS], u_hi[NPTS], u_lo[NPTS];
  struct breach_resistance_result out = {drop, slope, secant};
  T_OK(ctx, breach_resistance_eval(m.inst, &g->in, &out));

  /* the test's own centred difference of drop (points with |u| > 0) */
  for (size_t k = 0; k < NPTS; k++) {
    u_hi[k] = g->u[k] * (1 + FD_STEP_REL);
    u_lo[k] = g->u[k] * (1 - FD_STEP_REL);
  }
  struct breach_resistance_batch shifted = g->in;
  struct breach_resistance_result r_hi = {.drop = fd_hi}, r_lo = {.drop = fd_lo};
  shifted.speed = u_hi;
  T_OK(ctx, breach_resistance_eval(m.inst, &shifted, &r_hi));
  shifted.speed = u_lo;
  T_OK(ctx, breach_resistance_eval(m.inst, &shifted, &r_lo));

  bool quad = BREACH_HAS(meth, quadratic);
  if (quad) T_OK(ctx, meth->quadratic(m.inst->state, &g->in, a, b, ctx));

  struct errors err = {0};
  for (size_t k = 0; k < NPTS; k++) {
    double n = g->n[k], u = g->u[k];
    T_CHECK_MSG(isfinite(drop[k]) && drop[k] >= 0 && isfinite(slope[k]) &&
                    slope[k] >= 0 && isfinite(secant[k]) && secant[k] >= 0,
                "%s: bad value at point %zu: drop %g, slope %g, secant %g",
                law, k, drop[k], slope[k], secant[k]);
    if (n == 1)
      T_CHECK_MSG(fabs(drop[k]) <= CLEAR_WATER_TOL, "%s: drop %g Pa/m at "
                  "n = 1, D = %g m, |u| = %g m/s", law, drop[k], g->D[k], u);
    /* grid speeds increase within each (n, D) block */
    if (k % NU > 0)
      T_CHECK_MSG(drop[k] >= drop[k - 1], "%s: drop decreases from %g to %g "
                  "Pa/m between |u| = %g and %g m/s (n = %g, D = %g m)", law,
                  drop[k - 1], drop[k], g->u[k - 1], u, n, g->D[k]);
    if (u > 0) {
      double fd = (fd_hi[k] - fd_lo[k]) / (u_hi[k] - u_lo[k]);
      double e = rel_err(slope[k], fd);
      err.slope = fmax(err.slope, e);
      T_CHECK_MSG(e <= SLOPE_REL_TOL, "%s: slope %.10g but the difference "
                  "of drop gives %.10g at point %zu", law, slope[k], fd, k);
      e = rel_err(secant[k] * u, drop[k]);
      err.secant = fmax(err.secant, e);
      T_CHECK_MSG(e <= IDENTITY_REL_TOL, "%s: secant * |u| = %.17g != drop "
                  "%.17g at point %zu", law, secant[k] * u, drop[k], k);
    } else {
      T_CHECK_MSG(secant[k] == slope[k], "%s: secant %g at |u| = 0 is not the "
                  "slope %g there", law, secant[k], slope[k]);
    }
    if (quad) {
      double e = rel_err((a[k] + b[k] * u) * u, drop[k]);
      err.quadratic = fmax(err.quadratic, e);
      T_CHECK_MSG(e <= IDENTITY_REL_TOL && a[k] >= 0 && b[k] >= 0,
                  "%s: a = %g, b = %g do not reproduce drop %g at point %zu",
                  law, a[k], b[k], drop[k], k);
      T_CHECK_MSG(k % NU == 0 || (a[k] == a[k - 1] && b[k] == b[k - 1]),
                  "%s: quadratic coefficients depend on |u| at point %zu",
                  law, k);
    }
    double ref;
    if (expected_drop(law, g, k, &ref)) {
      double e = rel_err(drop[k], ref);
      err.formula = fmax(err.formula, e);
      T_CHECK_MSG(e <= FORMULA_REL_TOL, "%s: drop %.17g, formula %.17g at "
                  "point %zu (n = %g, D = %g m, |u| = %g m/s)", law, drop[k],
                  ref, k, n, g->D[k], u);
    }
  }
  printf("%-14s %zu points; max relative errors: slope vs difference %.1e, "
         "secant %.1e, quadratic %s%.1e, formula %.1e\n",
         law, (size_t)NPTS, err.slope, err.secant, quad ? "" : "(none) ",
         err.quadratic, err.formula);
  t_unmake_law(&m);
}

/* `custom` with Ergun's expression against `ergun` itself. */
static void check_custom_is_ergun(breach_ctx *ctx, struct grid *g)
{
  struct t_law c, e;
  T_OK(ctx, t_make_law(ctx, BREACH_KIND_RESISTANCE, "custom",
                       t_plugin_example(ctx, BREACH_KIND_RESISTANCE, "custom"), &c));
  T_OK(ctx, t_make_law(ctx, BREACH_KIND_RESISTANCE, "ergun", NULL, &e));
  if (!c.inst || !e.inst) return;
  static double dc[NPTS], sc[NPTS], de[NPTS], se[NPTS];
  T_OK(ctx, breach_resistance_eval(c.inst, &g->in,
                                   &(struct breach_resistance_result){dc, sc,
                                                                      NULL}));
  T_OK(ctx, breach_resistance_eval(e.inst, &g->in,
                                   &(struct breach_resistance_result){de, se,
                                                                      NULL}));
  double worst = 0;
  for (size_t k = 0; k < NPTS; k++)
    worst = fmax(worst, fmax(rel_err(dc[k], de[k]), rel_err(sc[k], se[k])));
  T_CHECK_MSG(worst <= FORMULA_REL_TOL, "custom (Ergun's expression) differs "
              "from ergun by %g relative", worst);
  printf("custom with Ergun's expression vs ergun: max relative difference "
         "%.1e (drop and slope)\n", worst);
  t_unmake_law(&c);
  t_unmake_law(&e);
}

/* Bad configurations give one line naming the scene location. */
static void check_bad_configs(breach_ctx *ctx)
{
  struct t_law m;
  T_ERR(ctx, t_make_law(ctx, BREACH_KIND_RESISTANCE, "custom", "drop: \"150*mu*(1-n\"\n", &m),
        BREACH_ERR_INPUT, "conformance.yaml:1:7: custom: cannot parse drop");
  T_ERR(ctx, t_make_law(ctx, BREACH_KIND_RESISTANCE, "custom", "drop: \"(1-n)*u*g\"\n", &m),
        BREACH_ERR_INPUT, "unknown variable 'g' in drop (allowed: n, D, u, "
        "rho, mu)");
  T_ERR(ctx, t_make_law(ctx, BREACH_KIND_RESISTANCE, "custom", "drop: \"3.2 + (1-n)*u\"\n", &m),
        BREACH_ERR_INPUT, "custom: drop must vanish at n = 1 (clear water); "
        "got 3.2 Pa/m at n = 1, D = ");
  T_ERR(ctx, t_make_law(ctx, BREACH_KIND_RESISTANCE, "forchheimer", "alpha: 1\nbeta: 1\nscaling: erg\n",
                      &m),
        BREACH_ERR_INPUT, "conformance.yaml:3:10");
  T_ERR(ctx, t_make_law(ctx, BREACH_KIND_RESISTANCE, "ergun", "viscous: -150\n", &m), BREACH_ERR_INPUT,
        "conformance.yaml:1:10");

  /* the other forchheimer scaling: constant where n < 1 */
  T_OK(ctx, t_make_law(ctx, BREACH_KIND_RESISTANCE, "forchheimer",
                     "alpha: 2.0e3\nbeta: 3.0e4\nscaling: step\n", &m));
  if (!m.inst) return;
  double n[3] = {0.2, 0.7, 1.0}, D[3] = {0.03, 0.03, 0.03}, u[3] = {1, 1, 1};
  double d[3];
  struct breach_resistance_batch in = {3, n, D, u, rho, mu};
  T_OK(ctx, breach_resistance_eval(m.inst, &in,
                                   &(struct breach_resistance_result){d, NULL,
                                                                      NULL}));
  T_CLOSE(d[0], 2.0e3 + 3.0e4, 0);
  T_CLOSE(d[1], 2.0e3 + 3.0e4, 0);
  T_CLOSE(d[2], 0, 0);
  t_unmake_law(&m);
}

/* ------------------------------------------------------------------------ */

int main(void)
{
  breach_ctx *ctx = t_ctx();
  static struct grid g;
  grid_fill(&g);

  struct t_plugins f;
  t_find_plugins(ctx, BREACH_KIND_RESISTANCE, &f);
  /* the built-in laws must all be there */
  static const char *const builtin[] = {"darcy", "ergun", "forchheimer",
                                        "exponential", "custom"};
  for (size_t i = 0; i < sizeof builtin / sizeof *builtin; i++) {
    bool seen = false;
    for (size_t k = 0; k < f.n; k++) seen |= !strcmp(f.names[k], builtin[i]);
    T_CHECK_MSG(seen, "resistance law '%s' not found on the plugin path",
                builtin[i]);
  }
  for (size_t k = 0; k < f.n; k++) check_law(ctx, f.names[k], &g);
  check_custom_is_ergun(ctx, &g);
  check_bad_configs(ctx);

  breach_ctx_destroy(&ctx);
  return t_done("resistance-conformance");
}
