/* fluid-levelset: edge operators, computed once per mesh.
 *
 * Each node gathers the contributions of the elements around it into its
 * own CSR row, so the build is parallel over nodes and deterministic. */
#include "fluid.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Position of column j in row i of the node graph (rows are sorted). */
static breach_idx row_find(const struct breach_mesh *m, breach_idx i,
                           breach_idx j)
{
  breach_idx lo = m->n2n_ptr[i], hi = m->n2n_ptr[i + 1] - 1;
  while (lo <= hi) {
    breach_idx mid = lo + (hi - lo) / 2;
    if (m->n2n[mid] == j) return mid;
    if (m->n2n[mid] < j) lo = mid + 1;
    else hi = mid - 1;
  }
  return -1;
}

int fluid_edges_build(struct fluid *f)
{
  const struct breach_mesh *m = f->mesh;
  struct fluid_edges *e = &f->e;
  const int d = m->dim, nv = d + 1;
  const breach_idx n = m->n_nodes;
  e->nnz = m->n2n_ptr[n];
  const size_t nnz = (size_t)e->nnz, dd = (size_t)d;
  e->gij = breach_alloc(f->ctx, nnz * dd, sizeof *e->gij, f->name);
  e->gji = breach_alloc(f->ctx, nnz * dd, sizeof *e->gji, f->name);
  e->lap = breach_alloc(f->ctx, nnz * dd * dd, sizeof *e->lap, f->name);
  e->lsc = breach_alloc(f->ctx, nnz, sizeof *e->lsc, f->name);
  e->diag = breach_alloc(f->ctx, (size_t)n, sizeof *e->diag, f->name);
  e->mass = breach_alloc(f->ctx, (size_t)n, sizeof *e->mass, f->name);
  e->hmin = breach_alloc(f->ctx, (size_t)n, sizeof *e->hmin, f->name);
  e->havg = breach_alloc(f->ctx, (size_t)n, sizeof *e->havg, f->name);
  if (!(e->gij && e->gji && e->lap && e->lsc && e->diag && e->mass && e->hmin &&
        e->havg))
    return BREACH_ERR_NOMEM;
  int bad = 0;
#pragma omp parallel for schedule(static) reduction(| : bad)
  for (breach_idx i = 0; i < n; i++) {
    double grad[(FLUID_MAX_DIM + 1) * FLUID_MAX_DIM];
    double hmin = INFINITY, mass = 0;
    for (breach_idx q = m->n2e_ptr[i]; q < m->n2e_ptr[i + 1]; q++) {
      breach_idx el = m->n2e[q];
      const breach_idx *v = m->elem + (size_t)el * (size_t)nv;
      breach_mesh_gradients(m, el, grad);
      double vol = m->elem_volume[el];
      int li = 0;
      while (li < nv && v[li] != i) li++;
      const double *gi = grad + (size_t)li * dd;
      mass += vol / nv;
      hmin = fmin(hmin, m->elem_hmin[el]);
      for (int lj = 0; lj < nv; lj++) {
        breach_idx k = row_find(m, i, v[lj]);
        if (k < 0) {
          bad = 1;
          continue;
        }
        const double *gj = grad + (size_t)lj * dd;
        double dot = 0;
        for (int a = 0; a < d; a++) {
          e->gij[(size_t)k * dd + (size_t)a] += gj[a] * vol / nv;
          e->gji[(size_t)k * dd + (size_t)a] += gi[a] * vol / nv;
          dot += gi[a] * gj[a];
          for (int c = 0; c < d; c++)
            e->lap[((size_t)k * dd + (size_t)a) * dd + (size_t)c] +=
                gi[a] * gj[c] * vol;
        }
        e->lsc[k] += dot * vol;
      }
    }
    e->diag[i] = row_find(m, i, i);
    if (e->diag[i] < 0) bad = 1;
    e->mass[i] = mass;
    e->hmin[i] = hmin;
    e->havg[i] = d == 2 ? sqrt(2.0 * mass) : cbrt(6.0 * mass);
  }
  BREACH_CHECK(!bad, f->ctx, BREACH_ERR_INTERNAL, "%s: the mesh's node graph "
               "misses a node pair of an element", f->name);
  for (breach_idx i = 0; i < n; i++)
    BREACH_CHECK(e->mass[i] > 0, f->ctx, BREACH_ERR_INPUT, "%s: node %ld "
                 "belongs to no element", f->name, (long)i);
  return BREACH_OK;
}

void fluid_edges_free(struct fluid_edges *e)
{
  free(e->gij);
  free(e->gji);
  free(e->lap);
  free(e->lsc);
  free(e->diag);
  free(e->mass);
  free(e->hmin);
  free(e->havg);
  memset(e, 0, sizeof *e);
}
