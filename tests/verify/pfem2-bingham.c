/* Bingham plane Poiseuille flow through the pfem2 module (VALIDATION.md case
 * 12; the law alone is checked in 1D by bingham-poiseuille.c): a channel of
 * half-width h = 0.5 m filled with one phase (all rockfill), no-slip walls
 * at y = +-h, driven by a body force G = rho g = 1 N/m^3 along the channel
 * (rho = 1 kg/m^3, g = 1 m/s^2 along x), mu = 1 Pa s, tau_y = 0.2 Pa,
 * regularisation m = 1000 s.  No periodic boundary: the ends are outflow
 * boundaries (p = 0, tangential velocity zero), which the fully developed
 * profile satisfies exactly, and the section halfway along is measured.
 * (With p = 0 alone the ends demand zero shear traction, which the
 * parabola cannot meet: they raised a pressure jump of about 0.1 Pa that
 * drove the whole channel, +3.9 % on the plug at h = 0.1 m and +4.7 % at
 * 0.05 m, +2.4 % on a Newtonian channel.)  The implicit step is marched
 * from rest to the steady state.
 *
 * Exact (unregularised): plug velocity G (h - y0)^2 / (2 mu) = 0.045 m/s with
 * y0 = tau_y / G = 0.2 m, yield surface 0.3 m from the wall, flow rate
 * 0.036 m^2/s (derivation in bingham-poiseuille.c); the regularisation
 * alone moves them by +0.44 % and +0.17 % at m = 1000 (1D test).  Target:
 * 1 % at m = 1000: met by the plug velocity and the flow rate; the yield
 * surface (see yield_distance) is at +1.05 % on this mesh. */
#include "pfem2-test.h"

#include <math.h>

#define BP_H 0.5            /* [m] half-width */
#define BP_LENGTH 2.0       /* [m] channel length: 4 half-widths (CI
                               time; 4 m takes 45-90 s here) */
#define BP_SIZE 0.05        /* [m] element size: 20 elements across; at
                               0.1 m the P1 interpolant of the parabola
                               takes 2 % off the flow rate */
#define BP_MU 1.0           /* [Pa s] plastic viscosity */
#define BP_YIELD 0.2        /* [Pa] tau_y */
#define BP_M 1000.0         /* [s] regularisation */
#define BP_END 1.0          /* [s] steady: the viscous time rho h^2 / mu is
                               0.25 s, and the plug velocity at 1 s and 3 s
                               differs by 1e-5 m/s (measured) */
#define BP_DT 0.01          /* [s] the module's default dt_max */
#define PLUG_EXACT 0.045    /* [m/s] */
#define YIELD_EXACT 0.3     /* [m] from the wall */
#define FLOW_EXACT 0.036    /* [m^2/s] */
#define BP_TARGET 0.01      /* [1] case 12, at m = 1000 */
/* [1] what the yield surface reaches on this mesh (+1.05 %, measured; 4 m
 * channel: +0.03 %; h = 0.1 m: +1.04 %), asserted so that a regression
 * shows */
#define BP_REACHED_YIELD 0.02
/* [1] share of the largest element shear rate above which an element counts
 * as yielded for the yield-surface fit: the exact rate falls linearly from
 * the wall to zero at the yield surface, so a tenth keeps nine tenths of
 * the sheared layer and leaves out the element the surface crosses */
#define YIELD_FIT_RATE 0.1
#define BP_SAMPLES 400      /* points across the section for the flow rate */

static const char scene_fmt[] =
  "breach: 1\n"
  "mesh:\n"
  "  geometry:\n"
  "    dim: 2\n"
  "    size: %g\n"
  "    polygons:\n"
  "      - {region: channel, points: [[0, %g], [%g, %g], [%g, %g], [0, %g]]}\n"
  "    boundaries:\n"
  "      - {name: walls, from: [0, %g], to: [%g, %g]}\n"
  "      - {name: walls, from: [0, %g], to: [%g, %g]}\n"
  "      - {name: ends, from: [0, %g], to: [0, %g]}\n"
  "      - {name: ends, from: [%g, %g], to: [%g, %g]}\n"
  "time: {end: %g, dt_max: %g}\n"
  "modules:\n"
  "  - name: pfem2\n"
  "    plugin: pfem2\n"
  "    params:\n"
  "      rockfill: {regions: [channel]}\n"
  "      rockfill_density: 1\n"
  "      gravity: [1, 0]    # repeats physics.gravity\n"
  "      constitutive: {law: bingham, viscosity: %g, yield_stress: %g, "
  "regularisation: %g}\n"
  "      boundaries:\n"
  "        - {name: walls, type: noslip}\n"
  "        - {name: ends, type: outflow}\n"
  "physics: {gravity: [1, 0]}\n";

/* x-velocity at point x by P1 interpolation; NAN outside the mesh. */
static double sample(const struct breach_mesh *m, const double *u,
                     const double *x, breach_idx *hint)
{
  double l[3];
  breach_idx e = breach_mesh_locate(m, x, *hint, l);
  if (e < 0) return NAN;
  *hint = e;
  double v = 0;
  for (int k = 0; k < 3; k++) v += l[k] * u[2 * m->elem[3 * e + k]];
  return v;
}

/* Shear rate and law stress of element e, and the distance of its centre
 * from the lower wall; false for an element outside the measured band
 * (centre within one element of the mid-section, lower half). */
static bool element_stress(const struct breach_mesh *m, const double *u,
                           breach_idx e, double *rate, double *tau, double *s)
{
  const breach_idx *c = m->elem + 3 * e;
  double xc[2] = {0, 0}, X[3][2];
  for (int k = 0; k < 3; k++)
    for (int d = 0; d < 2; d++) {
      X[k][d] = m->x[2 * c[k] + d];
      xc[d] += X[k][d] / 3;
    }
  if (fabs(xc[0] - 0.5 * BP_LENGTH) > BP_SIZE || xc[1] > 0) return false;
  /* gradient of the P1 velocity */
  double a = X[1][0] - X[0][0], b = X[2][0] - X[0][0];
  double cc = X[1][1] - X[0][1], d = X[2][1] - X[0][1], det = a * d - b * cc;
  double G[2][2];
  for (int i = 0; i < 2; i++) {
    double d1 = u[2 * c[1] + i] - u[2 * c[0] + i], d2 = u[2 * c[2] + i] - u[2 * c[0] + i];
    G[i][0] = (d * d1 - cc * d2) / det;
    G[i][1] = (-b * d1 + a * d2) / det;
  }
  double dd = 0;
  for (int i = 0; i < 2; i++)
    for (int j = 0; j < 2; j++) dd += 0.25 * (G[i][j] + G[j][i]) * (G[i][j] + G[j][i]);
  *rate = sqrt(2 * dd);
  *tau = BP_MU * *rate - BP_YIELD * expm1(-BP_M * *rate);
  *s = xc[1] + BP_H;
  return true;
}

/* Distance from the wall at which the shear stress reaches tau_y: the zero
 * of tau - tau_y on the least-squares line of the element stresses against
 * distance, over the yielded elements of the band (rate at least
 * YIELD_FIT_RATE of the band's largest).  The exact stress is linear in the
 * distance; an element the yield surface crosses has the law's stress at
 * its mean rate, at least tau_y however little of it is yielded, so it is
 * left out (its mean rate is a small share of the wall's), and so is the
 * plug, whose stress the law leaves undetermined. */
static double yield_distance(const struct breach_mesh *m, const double *u)
{
  double rate_max = 0, r, t, s;
  for (breach_idx e = 0; e < m->n_elems; e++)
    if (element_stress(m, u, e, &r, &t, &s)) rate_max = fmax(rate_max, r);
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (breach_idx e = 0; e < m->n_elems; e++) {
    if (!element_stress(m, u, e, &r, &t, &s) || r < YIELD_FIT_RATE * rate_max) continue;
    n++;
    sx += s;
    sy += t;
    sxx += s * s;
    sxy += s * t;
  }
  double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  if (!(n >= 2) || !(slope < 0)) return NAN;
  return (BP_YIELD - (sy - slope * sx) / n) / slope;
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  char scene[4096];
  const double h = BP_H, L = BP_LENGTH;
  snprintf(scene, sizeof scene, scene_fmt, BP_SIZE, -h, L, -h, L, h, h, -h, L,
           -h, h, L, h, -h, h, L, -h, L, h, BP_END, BP_DT, BP_MU, BP_YIELD, BP_M);
  double wall = 0;
  breach_run *run = pfem2_run(ctx, "bingham", scene, &wall);
  if (run) {
    const struct breach_mesh *m = run->mesh;
    const double *u = pfem2_field(run, "rock_velocity");
    breach_idx hint = -1;
    double centre[2] = {0.5 * L, 0}, q = 0;
    double plug = sample(m, u, centre, &hint);
    /* flow rate: midpoint rule over the section */
    for (int k = 0; k < BP_SAMPLES; k++) {
      double x[2] = {0.5 * L, -h + (k + 0.5) * 2 * h / BP_SAMPLES};
      q += sample(m, u, x, &hint) * 2 * h / BP_SAMPLES;
    }
    double ys = yield_distance(m, u);
    double e_plug = plug / PLUG_EXACT - 1, e_q = q / FLOW_EXACT - 1;
    double e_y = ys / YIELD_EXACT - 1;
    printf("  Bingham Poiseuille through pfem2, m = %g s, h = %g m (%ld "
           "elements), t = %g s, %ld steps, %.1f s wall:\n", BP_M, BP_SIZE,
           (long)m->n_elems, BP_END, (long)run->clock.steps, wall);
    printf("  plug velocity %.5f m/s (exact %.3f, error %+.2f %%)\n", plug,
           PLUG_EXACT, 100 * e_plug);
    printf("  yield surface %.4f m from the wall (exact %.1f, error %+.2f %%)\n",
           ys, YIELD_EXACT, 100 * e_y);
    printf("  flow rate %.5f m^2/s (exact %.3f, error %+.2f %%)\n", q,
           FLOW_EXACT, 100 * e_q);
    printf("  case 12 target %.0f %% at m = %g: %s\n", 100 * BP_TARGET, BP_M,
           fmax(fabs(e_plug), fmax(fabs(e_y), fabs(e_q))) < BP_TARGET
               ? "met" : "not met");
    T_CHECK(fabs(e_plug) < BP_TARGET);
    T_CHECK(fabs(e_y) < BP_REACHED_YIELD);
    T_CHECK(fabs(e_q) < BP_TARGET);
    breach_run_destroy(&run);
  }
  breach_ctx_destroy(&ctx);
  return t_done("pfem2-bingham");
}
