/* Mesh quality figures (angles, volumes, heights), the summary logged on
 * load, and the memory a mesh holds. */
#include "mesh.h"

#include "ctx.h"

#include <math.h>
#include <string.h>

static const double rad_to_deg = 180.0 / M_PI;

static double clamp_unit(double c) { return c < -1 ? -1 : (c > 1 ? 1 : c); }

/* Smallest and largest interior angle of a triangle [rad]. */
static void triangle_angles(const double *p[3], double *amin, double *amax)
{
  *amin = INFINITY;
  *amax = -INFINITY;
  for (int i = 0; i < 3; i++) {
    const double *a = p[i], *b = p[(i + 1) % 3], *c = p[(i + 2) % 3];
    double u[2] = {b[0] - a[0], b[1] - a[1]}, w[2] = {c[0] - a[0], c[1] - a[1]};
    double ang = acos(clamp_unit((u[0] * w[0] + u[1] * w[1]) /
                                 (hypot(u[0], u[1]) * hypot(w[0], w[1]))));
    if (ang < *amin) *amin = ang;
    if (ang > *amax) *amax = ang;
  }
}

/* Smallest and largest dihedral angle of a tetrahedron [rad]. */
static void tet_angles(const double *p[4], double *amin, double *amax)
{
  static const int faces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  double n[4][3];
  for (int k = 0; k < 4; k++) {
    const double *a = p[faces[k][0]], *b = p[faces[k][1]], *c = p[faces[k][2]];
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    n[k][0] = u[1] * w[2] - u[2] * w[1];
    n[k][1] = u[2] * w[0] - u[0] * w[2];
    n[k][2] = u[0] * w[1] - u[1] * w[0];
    double s = sqrt(n[k][0] * n[k][0] + n[k][1] * n[k][1] + n[k][2] * n[k][2]);
    for (int d = 0; d < 3; d++) n[k][d] /= s;
  }
  *amin = INFINITY;
  *amax = -INFINITY;
  /* faces i and j meet at an edge; the interior angle there is pi minus
   * the angle between their outward normals */
  for (int i = 0; i < 4; i++)
    for (int j = i + 1; j < 4; j++) {
      double c = n[i][0] * n[j][0] + n[i][1] * n[j][1] + n[i][2] * n[j][2];
      double ang = M_PI - acos(clamp_unit(c));
      if (ang < *amin) *amin = ang;
      if (ang > *amax) *amax = ang;
    }
}

void breach_mesh_quality(const struct breach_mesh *m,
                         struct breach_mesh_quality *q)
{
  memset(q, 0, sizeof *q);
  q->worst_elem = -1;
  if (!m || m->n_elems == 0) return;
  const int dim = m->dim, nv = dim + 1;
  double amin = INFINITY, amax = -INFINITY;
  double vmin = INFINITY, vmax = -INFINITY, hmin = INFINITY, hmax = -INFINITY;
  breach_idx worst = -1;
#pragma omp parallel
  {
    double t_amin = INFINITY, t_amax = -INFINITY;
    double t_vmin = INFINITY, t_vmax = -INFINITY;
    double t_hmin = INFINITY, t_hmax = -INFINITY;
    breach_idx t_worst = -1;
#pragma omp for schedule(static) nowait
    for (breach_idx e = 0; e < m->n_elems; e++) {
      const double *p[4];
      for (int j = 0; j < nv; j++)
        p[j] = &m->x[(size_t)m->elem[(size_t)e * (size_t)nv + (size_t)j] * (size_t)dim];
      double lo, hi;
      if (dim == 2)
        triangle_angles(p, &lo, &hi);
      else
        tet_angles(p, &lo, &hi);
      /* the first (lowest index) element wins ties: static schedule hands
       * each thread increasing indices */
      if (lo < t_amin) {
        t_amin = lo;
        t_worst = e;
      }
      if (hi > t_amax) t_amax = hi;
      if (m->elem_volume) {
        t_vmin = fmin(t_vmin, m->elem_volume[e]);
        t_vmax = fmax(t_vmax, m->elem_volume[e]);
      }
      if (m->elem_hmin) {
        t_hmin = fmin(t_hmin, m->elem_hmin[e]);
        t_hmax = fmax(t_hmax, m->elem_hmin[e]);
      }
    }
#pragma omp critical(breach_mesh_quality)
    {
      if (t_worst >= 0 &&
          (t_amin < amin || (t_amin == amin && t_worst < worst))) {
        amin = t_amin;
        worst = t_worst;
      }
      amax = fmax(amax, t_amax);
      vmin = fmin(vmin, t_vmin);
      vmax = fmax(vmax, t_vmax);
      hmin = fmin(hmin, t_hmin);
      hmax = fmax(hmax, t_hmax);
    }
  }
  q->min_angle_deg = amin * rad_to_deg;
  q->max_angle_deg = amax * rad_to_deg;
  q->min_volume = m->elem_volume ? vmin : 0;
  q->max_volume = m->elem_volume ? vmax : 0;
  q->min_h = m->elem_hmin ? hmin : 0;
  q->max_h = m->elem_hmin ? hmax : 0;
  q->worst_elem = worst;
}

void breach_mesh_report(breach_ctx *ctx, const struct breach_mesh *m)
{
  if (!breach_log_enabled(ctx, BREACH_LOG_INFO, "mesh")) return;
  const char *what = m->dim == 2 ? "triangles" : "tetrahedra";
  breach_log(ctx, BREACH_LOG_INFO, "mesh", "%dD: %d nodes, %d %s, %d boundary "
             "faces, %d tagged faces", m->dim, (int)m->n_nodes, (int)m->n_elems,
             what, (int)m->n_bfaces, (int)m->n_faces);
  for (int g = 0; g < m->n_groups; g++) {
    const struct breach_mesh_group *grp = &m->groups[g];
    long count = 0;
    if (grp->dim == m->dim) {
      for (breach_idx e = 0; e < m->n_elems; e++) count += m->elem_region[e] == grp->tag;
      breach_log(ctx, BREACH_LOG_INFO, "mesh", "region '%s' (tag %d): %ld "
                 "elements", grp->name, grp->tag, count);
    } else {
      for (breach_idx f = 0; f < m->n_bfaces; f++)
        count += m->bface_tag && m->bface_tag[f] == grp->tag;
      breach_log(ctx, BREACH_LOG_INFO, "mesh", "boundary '%s' (tag %d): %ld "
                 "boundary faces", grp->name, grp->tag, count);
    }
  }
  struct breach_mesh_quality q;
  breach_mesh_quality(m, &q);
  breach_log(ctx, BREACH_LOG_INFO, "mesh", "quality: %s angles %.1f to %.1f "
             "deg (smallest in element %d), volumes %.3g to %.3g m^%d, "
             "heights %.3g to %.3g m", m->dim == 2 ? "interior" : "dihedral",
             q.min_angle_deg, q.max_angle_deg, (int)q.worst_elem, q.min_volume,
             q.max_volume, m->dim, q.min_h, q.max_h);
}

size_t breach_mesh_bytes(const struct breach_mesh *m)
{
  if (!m) return 0;
  const size_t dim = (size_t)m->dim, nv = dim + 1;
  const size_t nn = (size_t)m->n_nodes, ne = (size_t)m->n_elems;
  const size_t nf = (size_t)m->n_faces, nb = (size_t)m->n_bfaces;
  size_t b = sizeof *m;
  b += nn * dim * sizeof(double) + ne * nv * sizeof(breach_idx) + ne * sizeof(int);
  b += nf * dim * sizeof(breach_idx) + nf * sizeof(int);
  for (int g = 0; g < m->n_groups; g++)
    b += sizeof m->groups[g] + (m->groups[g].name ? strlen(m->groups[g].name) + 1 : 0);
  if (m->n2e_ptr) b += (nn + 1) * sizeof(breach_idx) + (size_t)m->n2e_ptr[nn] * sizeof(breach_idx);
  if (m->n2n_ptr) b += (nn + 1) * sizeof(breach_idx) + (size_t)m->n2n_ptr[nn] * sizeof(breach_idx);
  if (m->e2e) b += ne * nv * sizeof(breach_idx);
  if (m->bface)
    b += nb * (dim * sizeof(breach_idx) + sizeof(breach_idx) + sizeof(int) +
               dim * sizeof(double) + sizeof(double));
  if (m->node_normal) b += nn * dim * sizeof(double);
  if (m->elem_volume) b += ne * sizeof(double);
  if (m->elem_hmin) b += ne * sizeof(double);
  return b + breach_mesh_bins_bytes(m->bins);
}
