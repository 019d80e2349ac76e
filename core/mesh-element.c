/* Linear simplex elements: shape-function gradients and barycentric
 * coordinates, for the kernel and the plugins' element loops.  Both run
 * per element in hot loops: no allocation, no error state. */
#include "mesh.h"

#include <math.h>

double breach_mesh_gradients(const struct breach_mesh *m, breach_idx e,
                             double *grad)
{
  const int dim = m->dim, nv = dim + 1;
  const breach_idx *v = m->elem + (size_t)e * (size_t)nv;
  const double *x0 = m->x + (size_t)v[0] * (size_t)dim;
  double J[3][3]; /* J[r][c] = x_{c+1}[r] - x_0[r] */
  for (int c = 0; c < dim; c++)
    for (int r = 0; r < dim; r++)
      J[r][c] = m->x[(size_t)v[c + 1] * (size_t)dim + (size_t)r] - x0[r];
  double det, inv[3][3];
  if (dim == 2) {
    det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
    inv[0][0] = J[1][1] / det;
    inv[0][1] = -J[0][1] / det;
    inv[1][0] = -J[1][0] / det;
    inv[1][1] = J[0][0] / det;
  } else {
    det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) -
          J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
          J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++) {
        /* cofactor of J[c][r] over det: the adjugate's (r, c) entry */
        int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3,
            c2 = (r + 2) % 3;
        inv[r][c] = (J[r1][c1] * J[r2][c2] - J[r1][c2] * J[r2][c1]) / det;
      }
  }
  /* row k of J^-1 is grad N_{k+1}; N_0 = 1 - sum, so grad N_0 = -sum */
  for (int c = 0; c < dim; c++) grad[c] = 0;
  for (int k = 0; k < dim; k++)
    for (int c = 0; c < dim; c++) {
      grad[(size_t)(k + 1) * (size_t)dim + (size_t)c] = inv[k][c];
      grad[c] -= inv[k][c];
    }
  return fabs(det) / (dim == 2 ? 2.0 : 6.0);
}

/* From the gradients rather than Cramer's rule, so that interpolation
 * weights and element gradients round alike: l_k = grad N_k . (x - x_0). */
void breach_mesh_barycentric(const struct breach_mesh *m, breach_idx e,
                             const double *x, double *l)
{
  const int dim = m->dim;
  double grad[4 * 3]; /* (dim + 1) * dim, dim <= 3 */
  breach_mesh_gradients(m, e, grad);
  const double *x0 = m->x + (size_t)m->elem[(size_t)e * (size_t)(dim + 1)] * (size_t)dim;
  double sum = 0;
  for (int k = 1; k <= dim; k++) {
    l[k] = 0;
    for (int d = 0; d < dim; d++) l[k] += grad[k * dim + d] * (x[d] - x0[d]);
    sum += l[k];
  }
  l[0] = 1.0 - sum;
}
