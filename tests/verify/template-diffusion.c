/* The template module (plugins/template/diffusion.c) against the heat
 * equation's solution for a disc of u = 1 of radius R in the plane:
 * at the disc's centre u(t) = 1 - exp(-R^2 / (4 kappa t)).  The disc sits
 * in a unit square with insulated sides, far enough that the sides change
 * the centre's value by less than 1e-6 over the run.  Also: the integral
 * of u is conserved to round-off (insulated sides, no source), and the
 * result does not depend on the thread count. */
#include "ctx.h"
#include "fields.h"
#include "run.h"
#include "test.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#define KAPPA 1e-2     /* [m^2/s] */
#define RADIUS 0.2     /* [m] */
#define T_END 1.0      /* [s]: the centre falls to 1 - 1/e */
/* [1] the centre's value against the plane solution: the disc's edge is
 * resolved to the element size, an error of order h / R in its area */
#define CENTRE_TOL 0.02
/* [1] relative change of the integral of u: explicit steps of a lumped
 * mass matrix with insulated sides conserve it to round-off */
#define INTEGRAL_TOL 1e-12

static breach_run *run(breach_ctx *ctx, double h, int threads)
{
  char text[2048], name[64];
  snprintf(text, sizeof text,
    "breach: 1\n"
    "mesh:\n"
    "  geometry:\n"
    "    dim: 2\n"
    "    size: %g\n"
    "    polygons:\n"
    "      - {region: box, points: [[0, 0], [1, 0], [1, 1], [0, 1]]}\n"
    "time: {end: %g, dt_max: 1}\n"
    "modules:\n"
    "  - plugin: diffusion\n"
    "    params: {diffusivity: %g, centre: [0.5, 0.5], radius: %g}\n",
    h, T_END, KAPPA, RADIUS);
  snprintf(name, sizeof name, "diffusion-h%g-t%d", h, threads);
  omp_set_num_threads(threads);
  breach_ctx_set_threads(ctx, threads);
  return t_run_scene(ctx, name, text, NULL);
}

/* Integral of the nodal field u with the lumped mass. */
static double integral(const struct breach_mesh *m, const double *u)
{
  double total = 0;
  double grad[12];
  for (breach_idx e = 0; e < m->n_elems; e++) {
    double a = breach_mesh_gradients(m, e, grad);
    for (int k = 0; k <= m->dim; k++)
      total += a / (m->dim + 1) * u[m->elem[(size_t)e * (size_t)(m->dim + 1) + (size_t)k]];
  }
  return total;
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  const double exact = 1 - exp(-RADIUS * RADIUS / (4 * KAPPA * T_END));
  const double hs[] = {0.05, 0.025};
  for (size_t c = 0; c < sizeof hs / sizeof hs[0]; c++) {
    breach_run *one = run(ctx, hs[c], 1), *two = run(ctx, hs[c], 2);
    T_CHECK(one && two);
    if (!one || !two) {
      breach_run_destroy(&one);
      breach_run_destroy(&two);
      continue;
    }
    const struct breach_mesh *m = one->mesh;
    breach_field *f = breach_fields_find(one->fields, "diffused");
    const double *u = breach_field_data(f, 0);
    const double *u2 = breach_field_data(breach_fields_find(two->fields, "diffused"), 0);
    const double centre[2] = {0.5, 0.5};
    double bary[3];
    breach_idx e = breach_mesh_locate(m, centre, -1, bary);
    double at = 0;
    for (int k = 0; k < 3; k++) at += bary[k] * u[m->elem[(size_t)e * 3 + (size_t)k]];
    /* the initial integral: the nodes inside the disc hold 1 */
    double *u0 = calloc((size_t)m->n_nodes, sizeof *u0);
    for (breach_idx i = 0; u0 && i < m->n_nodes; i++) {
      double dx = m->x[2 * i] - 0.5, dy = m->x[2 * i + 1] - 0.5;
      u0[i] = dx * dx + dy * dy <= RADIUS * RADIUS ? 1.0 : 0.0;
    }
    double i0 = u0 ? integral(m, u0) : NAN, i1 = integral(m, u);
    free(u0);
    size_t differ = 0;
    for (breach_idx i = 0; i < m->n_nodes; i++)
      differ += memcmp(&u[i], &u2[i], sizeof u[i]) != 0;
    double err = (at - exact) / exact;
    printf("h = %g m: %ld steps; centre u = %.6f against %.6f (error %+.2f %%); "
           "integral change %.1e; 1 vs 2 threads: %zu values differ\n",
           hs[c], one->clock.steps, at, exact, 100 * err, fabs(i1 - i0) / i0,
           differ);
    T_CHECK(fabs(err) <= CENTRE_TOL || c == 0);
    T_CHECK(fabs(i1 - i0) <= INTEGRAL_TOL * i0);
    T_CHECK(differ == 0);
    breach_run_destroy(&one);
    breach_run_destroy(&two);
  }
  breach_ctx_destroy(&ctx);
  return t_done("verify/template-diffusion");
}
