/* Element geometry services: shape-function gradients (layout, exact
 * values on a known triangle, reproduction of a linear function, the
 * measure against the stored volume) and barycentric coordinates (vertices,
 * reproduction of the point, a point outside), in 2D and 3D. */
#include "mesh.h"
#include "test.h"

#include <string.h>

/* One element with the given vertices (dim + 1 points, interleaved). */
static struct breach_mesh *one_element(breach_ctx *ctx, int dim, const double *x)
{
  struct breach_mesh *m;
  T_OK(ctx, breach_mesh_create(ctx, dim, dim + 1, 1, &m));
  memcpy(m->x, x, (size_t)(dim * (dim + 1)) * sizeof *x);
  for (int k = 0; k <= dim; k++) m->elem[k] = k;
  T_OK(ctx, breach_mesh_finish(ctx, m));
  return m;
}

/* A linear function f(x) = c + g . x is reproduced: sum_k f(x_k) grad N_k
 * = g, and the gradients sum to zero. */
static void check_linear(const struct breach_mesh *m, const double *grad)
{
  const int dim = m->dim;
  const double c = 0.7, g[3] = {1.5, -2.0, 0.25};
  for (int d = 0; d < dim; d++) {
    double sum = 0, fsum = 0;
    for (int k = 0; k <= dim; k++) {
      const double *xk = &m->x[m->elem[k] * dim];
      double f = c;
      for (int j = 0; j < dim; j++) f += g[j] * xk[j];
      sum += grad[k * dim + d];
      fsum += f * grad[k * dim + d];
    }
    T_CLOSE(sum, 0.0, 1e-12);
    T_CLOSE(fsum, g[d], 1e-12);
  }
}

/* Barycentric coordinates of the vertices are unit vectors; those of an
 * inside point sum to 1 and reproduce it; `outside` has a negative one. */
static void check_bary(const struct breach_mesh *m, const double *inside,
                       const double *outside)
{
  const int dim = m->dim, nv = dim + 1;
  double l[4];
  for (int k = 0; k < nv; k++) {
    breach_mesh_barycentric(m, 0, &m->x[m->elem[k] * dim], l);
    for (int j = 0; j < nv; j++) T_CLOSE(l[j], j == k ? 1.0 : 0.0, 1e-14);
  }
  breach_mesh_barycentric(m, 0, inside, l);
  double sum = 0;
  for (int k = 0; k < nv; k++) {
    T_CHECK(l[k] > 0 && l[k] < 1);
    sum += l[k];
  }
  T_CLOSE(sum, 1.0, 1e-14);
  for (int d = 0; d < dim; d++) {
    double x = 0;
    for (int k = 0; k < nv; k++) x += l[k] * m->x[m->elem[k] * dim + d];
    T_CLOSE(x, inside[d], 1e-14);
  }
  breach_mesh_barycentric(m, 0, outside, l);
  double lmin = l[0];
  for (int k = 1; k < nv; k++) lmin = fmin(lmin, l[k]);
  T_CHECK(lmin < 0);
  /* the same element as breach_mesh_locate sees it */
  double ll[4];
  T_CHECK(breach_mesh_locate(m, inside, -1, ll) == 0);
  breach_mesh_barycentric(m, 0, inside, l);
  T_CHECK(memcmp(l, ll, (size_t)nv * sizeof *l) == 0);
}

static void test_2d(breach_ctx *ctx)
{
  /* right triangle with legs 2 (x) and 1 (y): N1 = x / 2, N2 = y */
  const double x[6] = {0, 0, 2, 0, 0, 1};
  struct breach_mesh *m = one_element(ctx, 2, x);
  double grad[6];
  double area = breach_mesh_gradients(m, 0, grad);
  const double expect[6] = {-0.5, -1, 0.5, 0, 0, 1};
  for (int i = 0; i < 6; i++) T_CLOSE(grad[i], expect[i], 1e-15);
  T_CLOSE(area, 1.0, 1e-15);
  T_CLOSE(area, m->elem_volume[0], 1e-15);
  check_linear(m, grad);
  check_bary(m, (const double[]){0.5, 0.25}, (const double[]){1.5, 0.5});
  breach_mesh_destroy(&m);

  /* a skewed, translated triangle */
  const double y[6] = {10.1, -3.2, 11.7, -2.9, 10.4, -1.1};
  m = one_element(ctx, 2, y);
  area = breach_mesh_gradients(m, 0, grad);
  T_CLOSE(area, m->elem_volume[0], 1e-12);
  check_linear(m, grad);
  check_bary(m, (const double[]){10.7, -2.4}, (const double[]){9.0, -3.0});
  breach_mesh_destroy(&m);
}

static void test_3d(breach_ctx *ctx)
{
  const double x[12] = {0.2, 0.1, 0.0, 1.3, 0.2, 0.1, 0.1, 0.9, 0.2, 0.3, 0.2, 1.1};
  struct breach_mesh *m = one_element(ctx, 3, x);
  double grad[12];
  double vol = breach_mesh_gradients(m, 0, grad);
  T_CHECK(vol > 0);
  T_CLOSE(vol, m->elem_volume[0], 1e-14);
  check_linear(m, grad);
  check_bary(m, (const double[]){0.45, 0.35, 0.35}, (const double[]){2.0, 2.0, 2.0});
  breach_mesh_destroy(&m);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  test_2d(ctx);
  test_3d(ctx);
  breach_ctx_destroy(&ctx);
  return t_done("mesh-element");
}
