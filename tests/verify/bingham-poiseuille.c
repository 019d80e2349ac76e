/* Bingham plane Poiseuille flow (VALIDATION.md case 12): the regularised
 * `bingham` law, evaluated through breach_constitutive_eval, in the steady
 * 1D channel problem
 *
 *     d/dy (mu~(|du/dy|) du/dy) = -G,   u(-h) = u(h) = 0,
 *
 * with h = 0.5 m, G = 1 Pa/m, mu = 1 Pa s, tau_y = 0.2 Pa, for m = 100,
 * 1000, 10000 s on three grids.  Target: plug velocity within 1 % at
 * m = 1000, and its error falling like 1/m.
 *
 * The exact (unregularised) solution.  Integrating once with the symmetry
 * du/dy = 0 at y = 0, the shear stress is tau = -G y: statically
 * determined.  The material yields where |tau| > tau_y, i.e. outside the
 * plug |y| <= y0 = tau_y / G = 0.2 m, so the yield surface lies h - y0 =
 * 0.3 m from each wall.  Outside the plug mu du/dy = -(G y - tau_y) (y > 0),
 * and with u(h) = 0
 *
 *     u(y) = G (h^2 - y^2) / (2 mu) - tau_y (h - y) / mu,   y0 <= y <= h,
 *
 * so the plug moves at u_p = u(y0) = G (h - y0)^2 / (2 mu) = 0.3^2 / 2 =
 * 0.045 m/s.  With s = h - y the distance from the wall, u = s (0.3 - s/2),
 * whose integral over 0 <= s <= 0.3 is 0.0135 - 0.0045 = 0.009; the plug
 * carries y0 u_p = 0.009; over the full channel Q = 2 (0.009 + 0.009) =
 * 0.036 m^2/s (Buckingham-Reiner: Q = 2 G h^3 / (3 mu) (1 - 3 xi / 2 +
 * xi^3 / 2) with xi = y0 / h = 0.4 gives the same).
 *
 * Discretisation: finite volumes, N cells of width dy = 2h / N, velocities
 * at cell centres, the shear stress tau_f = mu~(|s_f|) s_f on faces with
 * s_f the centred gradient (half a cell at the walls).  Newton on
 * R_i = tau_{i+1} - tau_i + G dy with the consistent tangent
 * d tau / d s = mu~ + |s| d mu~ / d rate (positive): a symmetric
 * tridiagonal system, solved by elimination.  The yield surface is placed
 * where the computed |tau| crosses tau_y (the stress criterion); in 1D that
 * checks the discrete stress balance rather than the regularisation. */
#include "ctx.h"
#include "registry.h"
#include "scene.h"
#include "test.h"

#include <stdlib.h>
#include <string.h>

#define HALF_WIDTH 0.5 /* [m] h */
#define GRADIENT 1.0   /* [Pa/m] G, the driving pressure gradient */
#define VISCOSITY 1.0  /* [Pa s] mu */
#define YIELD 0.2      /* [Pa] tau_y */
#define PLUG_EXACT 0.045  /* [m/s] G (h - tau_y / G)^2 / (2 mu) */
#define YIELD_EXACT 0.3   /* [m] h - tau_y / G, from the wall */
#define FLOW_EXACT 0.036  /* [m^2/s] Buckingham-Reiner, full channel */

/* [1] VALIDATION.md: the plug velocity at m = 1000 within 1 % */
#define PLUG_TOL_M1000 0.01
/* [1] the error ratio between m = 100 and m = 1000 on the finest grid:
 * 10 for an error ~1/m; the next order (~1/m^2 relative, ~1/m^2 log m)
 * moves it by a few per cent */
#define RATIO_MIN 9.0
#define RATIO_MAX 11.0
/* [1] yield surface against h - tau_y / G: the converged finite-volume
 * balance makes the face stresses exactly linear in y, so only the
 * Newton tolerance and round-off remain */
#define YIELD_REL_TOL 1e-9
/* Newton: converged when the largest update is below this fraction of the
 * largest velocity (round-off level of the tridiagonal solve); the
 * iteration cap is far above what the laws here need (< 40) */
#define NEWTON_REL_TOL 1e-13
#define NEWTON_MAX_ITERATIONS 200

static const double ms[] = {100, 1000, 10000};          /* [s] */
static const int cells[] = {500, 2000, 8000};
#define NM (sizeof ms / sizeof *ms)
#define NG (sizeof cells / sizeof *cells)

struct result {
  double plug, yield, flow; /* [m/s], [m] from the wall, [m^2/s] */
  int iterations;
};

/* The bingham law with regularisation m; the scene stays alive with it. */
static int make_bingham(breach_ctx *ctx, double m, breach_scene **scene,
                        struct breach_instance **law)
{
  const struct breach_plugin *plugin;
  BREACH_CALL(breach_registry_load(ctx, BREACH_KIND_CONSTITUTIVE, "bingham",
                                   &plugin));
  char yaml[128];
  snprintf(yaml, sizeof yaml, "viscosity: %.17g\nyield_stress: %.17g\n"
           "regularisation: %.17g\n", VISCOSITY, YIELD, m);
  BREACH_CALL(breach_scene_parse(ctx, "bingham.yaml", yaml, strlen(yaml),
                                 scene));
  return breach_instance_create_from(ctx, plugin, breach_scene_root(*scene),
                                     "bingham", law);
}

/* Face gradients s (n + 1 faces) of the cell velocities u (n cells). */
static void gradients(int n, double dy, const double *u, double *s)
{
  s[0] = u[0] / (dy / 2);
  for (int f = 1; f < n; f++) s[f] = (u[f] - u[f - 1]) / dy;
  s[n] = -u[n - 1] / (dy / 2);
}

static int solve(breach_ctx *ctx, const struct breach_instance *law, int n,
                 struct result *res)
{
  double dy = 2 * HALF_WIDTH / n;
  size_t nf = (size_t)n + 1;
  double *u = calloc((size_t)n, sizeof *u), *s = calloc(nf, sizeof *s);
  double *rate = calloc(nf, sizeof *rate), *p = calloc(nf, sizeof *p);
  double *mu = calloc(nf, sizeof *mu), *dmu = calloc(nf, sizeof *dmu);
  double *c = calloc(nf, sizeof *c), *r = calloc((size_t)n, sizeof *r);
  double *w = calloc((size_t)n, sizeof *w);
  int rc = u && s && rate && p && mu && dmu && c && r && w
               ? BREACH_OK : BREACH_ERR_NOMEM;
  struct breach_constitutive_batch in = {nf, rate, p};
  struct breach_constitutive_result out = {mu, dmu, NULL};
  res->iterations = 0;
  bool converged = false;
  while (!rc && !converged && res->iterations < NEWTON_MAX_ITERATIONS) {
    res->iterations++;
    gradients(n, dy, u, s);
    for (size_t f = 0; f < nf; f++) rate[f] = fabs(s[f]);
    rc = breach_constitutive_eval(law, &in, &out);
    if (rc) break;
    /* tau_f = mu s_f; c_f = (d tau / d s) / (face distance) */
    for (size_t f = 0; f < nf; f++) {
      double d = f == 0 || f == nf - 1 ? dy / 2 : dy;
      c[f] = (mu[f] + rate[f] * dmu[f]) / d;
    }
    for (int i = 0; i < n; i++)
      r[i] = -(mu[i + 1] * s[i + 1] - mu[i] * s[i] + GRADIENT * dy);
    /* J du = -R, J tridiagonal: diagonal -(c_i + c_{i+1}), off-diagonals
     * c_i (left) and c_{i+1} (right); forward elimination, back
     * substitution */
    double diag = -(c[0] + c[1]);
    w[0] = c[1] / diag;
    r[0] /= diag;
    for (int i = 1; i < n; i++) {
      diag = -(c[i] + c[i + 1]) - c[i] * w[i - 1];
      w[i] = c[i + 1] / diag;
      r[i] = (r[i] - c[i] * r[i - 1]) / diag;
    }
    for (int i = n - 2; i >= 0; i--) r[i] -= w[i] * r[i + 1];
    double du = 0, umax = 0;
    for (int i = 0; i < n; i++) {
      u[i] += r[i];
      du = fmax(du, fabs(r[i]));
      umax = fmax(umax, fabs(u[i]));
    }
    converged = du <= NEWTON_REL_TOL * umax;
  }
  if (!rc) {
    T_CHECK_MSG(converged, "bingham on %d cells: Newton did not converge in %d "
                "iterations", n, res->iterations);
    gradients(n, dy, u, s);
    for (size_t f = 0; f < nf; f++) rate[f] = fabs(s[f]);
    rc = breach_constitutive_eval(law, &in, &out);
  }
  if (!rc) {
    res->plug = 0;
    res->flow = 0;
    for (int i = 0; i < n; i++) {
      res->plug = fmax(res->plug, u[i]);
      res->flow += u[i] * dy;
    }
    /* first face from the lower wall where |tau| <= tau_y, interpolated */
    res->yield = NAN;
    double prev = mu[0] * rate[0], yprev = 0;
    for (size_t f = 1; f < nf; f++) {
      double tau = mu[f] * rate[f], y = f * dy;
      if (tau <= YIELD) {
        res->yield = yprev + (prev - YIELD) / (prev - tau) * (y - yprev);
        break;
      }
      prev = tau;
      yprev = y;
    }
  }
  free(u); free(s); free(rate); free(p); free(mu); free(dmu); free(c);
  free(r); free(w);
  return rc;
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  static struct result res[NM][NG];
  printf("Bingham plane Poiseuille, h = %g m, G = %g Pa/m, mu = %g Pa s, "
         "tau_y = %g Pa; exact plug %g m/s, yield surface %g m from the "
         "wall, flow rate %g m^2/s\n", HALF_WIDTH, GRADIENT, VISCOSITY, YIELD,
         PLUG_EXACT, YIELD_EXACT, FLOW_EXACT);
  printf("%8s %6s %5s %12s %10s %12s %10s %10s\n", "m [s]", "cells", "its",
         "plug [m/s]", "plug err", "yield [m]", "yield err", "Q err");
  for (size_t a = 0; a < NM; a++) {
    breach_scene *scene = NULL;
    struct breach_instance *law = NULL;
    T_OK(ctx, make_bingham(ctx, ms[a], &scene, &law));
    for (size_t b = 0; law && b < NG; b++) {
      struct result *x = &res[a][b];
      T_OK(ctx, solve(ctx, law, cells[b], x));
      printf("%8g %6d %5d %12.8f %+10.3e %12.8f %+10.3e %+10.3e\n", ms[a],
             cells[b], x->iterations, x->plug, x->plug / PLUG_EXACT - 1,
             x->yield, x->yield / YIELD_EXACT - 1, x->flow / FLOW_EXACT - 1);
    }
    breach_instance_destroy(&law);
    breach_scene_destroy(&scene);
  }
  /* the finest grid: errors of the regularisation alone */
  double e100 = res[0][NG - 1].plug / PLUG_EXACT - 1;
  double e1000 = res[1][NG - 1].plug / PLUG_EXACT - 1;
  double e10000 = res[2][NG - 1].plug / PLUG_EXACT - 1;
  printf("plug velocity error ratios: m 100 / 1000 = %.3f, 1000 / 10000 = "
         "%.3f (1/m: 10)\n", e100 / e1000, e1000 / e10000);
  for (size_t a = 0; a < NM; a++)
    for (size_t b = 0; b < NG; b++)
      T_CHECK_MSG(fabs(res[a][b].yield / YIELD_EXACT - 1) <= YIELD_REL_TOL,
                  "yield surface %.12g m from the wall at m = %g, %d cells, "
                  "not %g", res[a][b].yield, ms[a], cells[b], YIELD_EXACT);
  T_CHECK_MSG(fabs(e1000) <= PLUG_TOL_M1000, "plug velocity at m = 1000 is "
              "off by %.3g %% (target 1 %%)", 100 * e1000);
  T_CHECK_MSG(e100 / e1000 >= RATIO_MIN && e100 / e1000 <= RATIO_MAX,
              "plug error ratio between m = 100 and 1000 is %.3f, not ~10 "
              "(1/m)", e100 / e1000);
  T_CHECK_MSG(e1000 / e10000 >= RATIO_MIN && e1000 / e10000 <= RATIO_MAX,
              "plug error ratio between m = 1000 and 10000 is %.3f, not ~10",
              e1000 / e10000);
  breach_ctx_destroy(&ctx);
  return t_done("bingham-poiseuille");
}
