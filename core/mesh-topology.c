/* breach_mesh_finish: element checks and the derived topology (node and
 * element adjacency, boundary faces, normals, volumes, heights, bins).
 * Loops over elements or nodes run with OpenMP; every result is written by
 * the one iteration that owns it, so it does not depend on the thread
 * count. */
#include "mesh.h"

#include "ctx.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

/* [1] An element is degenerate when |volume| <= this times L^dim, L its
 * longest edge.  A well shaped element has |volume| ~ 0.1 L^dim; coordinates
 * carry a relative rounding error near 1e-16, so a volume twelve orders of
 * magnitude below that of a fair element is rounding noise of a flat one,
 * and such a sliver would wreck any solver long before that. */
#define DEGENERATE_TOL 1e-12

/* Faces of a simplex: face k is opposite local vertex k, listed so that the
 * right-hand normal of a positively oriented element points out of it (2D:
 * the segment a -> b has its outward normal on its right). */
static const int face2[3][2] = {{1, 2}, {2, 0}, {0, 1}};
static const int face3[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

static int n_threads(const breach_ctx *ctx)
{
  int t = breach_ctx_threads(ctx);
  return t > 0 ? t : omp_get_max_threads();
}

static const int *local_face(int dim, int k)
{
  return dim == 2 ? face2[k] : face3[k];
}

static double signed_volume(const struct breach_mesh *m, const breach_idx *v)
{
  const int dim = m->dim;
  const double *a = &m->x[(size_t)v[0] * (size_t)dim];
  const double *b = &m->x[(size_t)v[1] * (size_t)dim];
  const double *c = &m->x[(size_t)v[2] * (size_t)dim];
  if (dim == 2)
    return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]));
  const double *d = &m->x[(size_t)v[3] * 3];
  double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  double z[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
  return (u[0] * (w[1] * z[2] - w[2] * z[1]) - u[1] * (w[0] * z[2] - w[2] * z[0]) +
          u[2] * (w[0] * z[1] - w[1] * z[0])) / 6.0;
}

static double longest_edge(const struct breach_mesh *m, const breach_idx *v)
{
  const int dim = m->dim;
  double l2 = 0;
  for (int i = 0; i <= dim; i++)
    for (int j = i + 1; j <= dim; j++) {
      double s = 0;
      for (int d = 0; d < dim; d++) {
        double t = m->x[(size_t)v[i] * (size_t)dim + (size_t)d] -
                   m->x[(size_t)v[j] * (size_t)dim + (size_t)d];
        s += t * t;
      }
      if (s > l2) l2 = s;
    }
  return sqrt(l2);
}

/* Normal of face (a, b[, c]) scaled by its measure (length in 2D, area in
 * 3D); returns that measure. */
static double face_normal(const struct breach_mesh *m, const breach_idx *f,
                          double *n)
{
  const int dim = m->dim;
  const double *a = &m->x[(size_t)f[0] * (size_t)dim];
  const double *b = &m->x[(size_t)f[1] * (size_t)dim];
  if (dim == 2) {
    n[0] = b[1] - a[1];
    n[1] = -(b[0] - a[0]);
    return hypot(n[0], n[1]);
  }
  const double *c = &m->x[(size_t)f[2] * 3];
  double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  n[0] = 0.5 * (u[1] * w[2] - u[2] * w[1]);
  n[1] = 0.5 * (u[2] * w[0] - u[0] * w[2]);
  n[2] = 0.5 * (u[0] * w[1] - u[1] * w[0]);
  return sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

double breach_mesh_face(const struct breach_mesh *mesh, breach_idx e, int k,
                        breach_idx *nodes, double *normal)
{
  const int dim = mesh->dim;
  const int *lf = local_face(dim, k);
  for (int j = 0; j < dim; j++)
    nodes[j] = mesh->elem[(size_t)e * (size_t)(dim + 1) + (size_t)lf[j]];
  const double area = face_normal(mesh, nodes, normal);
  for (int d = 0; d < dim && area > 0; d++) normal[d] /= area;
  return area;
}

/* "5 8 9": the ids of n nodes as the source wrote them. */
static const char *node_list(char *buf, size_t size,
                             const struct breach_mesh_source *src,
                             const breach_idx *v, int n)
{
  size_t off = 0;
  buf[0] = '\0';
  for (int i = 0; i < n && off < size; i++) {
    long long id = src->node_id ? (long long)src->node_id[v[i]] : (long long)v[i];
    int w = snprintf(buf + off, size - off, "%s%lld", i ? " " : "", id);
    if (w < 0) break;
    off += (size_t)w;
  }
  return buf;
}

static long long elem_name(const struct breach_mesh_source *src, breach_idx e)
{
  return src->elem_id ? (long long)src->elem_id[e] : (long long)e;
}

void breach_mesh_free_topology(struct breach_mesh *m)
{
  free(m->n2e_ptr);
  free(m->n2e);
  free(m->n2n_ptr);
  free(m->n2n);
  free(m->e2e);
  free(m->bface);
  free(m->bface_elem);
  free(m->bface_tag);
  free(m->bface_normal);
  free(m->bface_area);
  free(m->node_normal);
  free(m->elem_volume);
  free(m->elem_hmin);
  breach_mesh_bins_destroy(&m->bins);
  m->n2e_ptr = m->n2e = m->n2n_ptr = m->n2n = m->e2e = NULL;
  m->bface = m->bface_elem = NULL;
  m->bface_tag = NULL;
  m->bface_normal = m->bface_area = m->node_normal = NULL;
  m->elem_volume = m->elem_hmin = NULL;
  m->n_bfaces = 0;
}

static int check_entities(breach_ctx *ctx, const struct breach_mesh *m,
                          const struct breach_mesh_source *src)
{
  const int dim = m->dim, nv = dim + 1;
  for (size_t i = 0; i < (size_t)m->n_nodes * (size_t)dim; i++) {
    if (!isfinite(m->x[i])) {
      breach_idx v = (breach_idx)(i / (size_t)dim);
      return BREACH_ERROR(ctx, BREACH_ERR_INPUT,
                          "%s: node %lld has a non-finite coordinate",
                          src->name, src->node_id ? (long long)src->node_id[v]
                                                  : (long long)v);
    }
  }
  for (breach_idx e = 0; e < m->n_elems; e++)
    for (int j = 0; j < nv; j++) {
      breach_idx v = m->elem[(size_t)e * (size_t)nv + (size_t)j];
      BREACH_CHECK(v >= 0 && v < m->n_nodes, ctx, BREACH_ERR_INPUT,
                   "%s: element %lld uses node index %d, outside 0..%d",
                   src->name, elem_name(src, e), (int)v, (int)m->n_nodes - 1);
    }
  for (breach_idx f = 0; f < m->n_faces; f++)
    for (int j = 0; j < dim; j++) {
      breach_idx v = m->face[(size_t)f * (size_t)dim + (size_t)j];
      BREACH_CHECK(v >= 0 && v < m->n_nodes, ctx, BREACH_ERR_INPUT,
                   "%s: face %lld uses node index %d, outside 0..%d",
                   src->name, src->face_id ? (long long)src->face_id[f]
                                           : (long long)f,
                   (int)v, (int)m->n_nodes - 1);
    }
  return BREACH_OK;
}

/* Volumes; flips inverted elements when asked; refuses degenerate ones and
 * (unless flipped) inverted ones, naming the first by index. */
static int check_volumes(breach_ctx *ctx, struct breach_mesh *m,
                         const struct breach_mesh_source *src)
{
  const int dim = m->dim, nv = dim + 1;
  const bool reorient = src->reorient;
  breach_idx first_bad = m->n_elems;
  const breach_idx ne = m->n_elems;
#pragma omp parallel for num_threads(n_threads(ctx)) reduction(min : first_bad) schedule(static)
  for (breach_idx e = 0; e < ne; e++) {
    breach_idx *v = &m->elem[(size_t)e * (size_t)nv];
    double vol = signed_volume(m, v);
    double l = longest_edge(m, v);
    if (!(fabs(vol) > DEGENERATE_TOL * pow(l, dim))) {
      if (e < first_bad) first_bad = e;
    } else if (vol < 0) {
      if (reorient) {
        breach_idx t = v[0];
        v[0] = v[1];
        v[1] = t;
        vol = -vol;
      } else if (e < first_bad) {
        first_bad = e;
      }
    }
    m->elem_volume[e] = vol;
  }
  if (first_bad == m->n_elems) return BREACH_OK;
  char nodes[160];
  const breach_idx *v = &m->elem[(size_t)first_bad * (size_t)nv];
  node_list(nodes, sizeof nodes, src, v, nv);
  double vol = m->elem_volume[first_bad];
  if (vol < 0 && fabs(vol) > DEGENERATE_TOL * pow(longest_edge(m, v), dim))
    return BREACH_ERROR(ctx, BREACH_ERR_INPUT,
                        "%s: element %lld (nodes %s) is inverted (volume %g "
                        "m^%d); the mesh: option 'reorient: true' flips such "
                        "elements", src->name, elem_name(src, first_bad),
                        nodes, vol, dim);
  return BREACH_ERROR(ctx, BREACH_ERR_INPUT,
                      "%s: element %lld (nodes %s) is degenerate (%s %g m^%d)",
                      src->name, elem_name(src, first_bad), nodes,
                      dim == 2 ? "area" : "volume", vol, dim);
}

static int build_n2e(breach_ctx *ctx, struct breach_mesh *m)
{
  const int nv = m->dim + 1;
  const size_t total = (size_t)m->n_elems * (size_t)nv;
  BREACH_CHECK(total < (size_t)INT32_MAX, ctx, BREACH_ERR_INPUT,
               "mesh too large: %zu element-node pairs exceed the 32-bit "
               "index range", total);
  m->n2e_ptr = breach_calloc(ctx, (size_t)m->n_nodes + 1, sizeof *m->n2e_ptr);
  m->n2e = breach_calloc(ctx, total, sizeof *m->n2e);
  if (!m->n2e_ptr || !m->n2e) return BREACH_ERR_NOMEM;
  for (size_t k = 0; k < total; k++) m->n2e_ptr[m->elem[k] + 1]++;
  for (breach_idx i = 0; i < m->n_nodes; i++) m->n2e_ptr[i + 1] += m->n2e_ptr[i];
  breach_idx *fill = breach_calloc(ctx, (size_t)m->n_nodes + 1, sizeof *fill);
  if (!fill) return BREACH_ERR_NOMEM;
  memcpy(fill, m->n2e_ptr, (size_t)m->n_nodes * sizeof *fill);
  for (breach_idx e = 0; e < m->n_elems; e++)
    for (int j = 0; j < nv; j++)
      m->n2e[fill[m->elem[(size_t)e * (size_t)nv + (size_t)j]]++] = e;
  free(fill);
  return BREACH_OK;
}

static void sort_small(breach_idx *a, breach_idx n)
{
  for (breach_idx i = 1; i < n; i++) {
    breach_idx t = a[i], j = i;
    while (j > 0 && a[j - 1] > t) {
      a[j] = a[j - 1];
      j--;
    }
    a[j] = t;
  }
}

static int build_n2n(breach_ctx *ctx, struct breach_mesh *m)
{
  const int nv = m->dim + 1;
  const breach_idx nn = m->n_nodes;
  /* every element around node i contributes at most nv nodes to its row,
   * and a node of no element has itself: row i starts at n2e_ptr[i] nv + i */
  size_t bound = (size_t)m->n2e_ptr[nn] * (size_t)nv + (size_t)nn;
  breach_idx *tmp = breach_calloc(ctx, bound, sizeof *tmp);
  breach_idx *count = breach_calloc(ctx, (size_t)nn + 1, sizeof *count);
  m->n2n_ptr = breach_calloc(ctx, (size_t)nn + 1, sizeof *m->n2n_ptr);
  if (!tmp || !count || !m->n2n_ptr) {
    free(tmp);
    free(count);
    return BREACH_ERR_NOMEM;
  }
#pragma omp parallel for num_threads(n_threads(ctx)) schedule(static)
  for (breach_idx i = 0; i < nn; i++) {
    breach_idx *row = &tmp[(size_t)m->n2e_ptr[i] * (size_t)nv + (size_t)i];
    breach_idx n = 0;
    for (breach_idx k = m->n2e_ptr[i]; k < m->n2e_ptr[i + 1]; k++)
      for (int j = 0; j < nv; j++)
        row[n++] = m->elem[(size_t)m->n2e[k] * (size_t)nv + (size_t)j];
    if (n == 0) row[n++] = i; /* an isolated node still couples to itself */
    sort_small(row, n);
    breach_idx u = 0;
    for (breach_idx k = 0; k < n; k++)
      if (u == 0 || row[k] != row[u - 1]) row[u++] = row[k];
    count[i] = u;
  }
  for (breach_idx i = 0; i < nn; i++) m->n2n_ptr[i + 1] = m->n2n_ptr[i] + count[i];
  m->n2n = breach_calloc(ctx, (size_t)m->n2n_ptr[nn], sizeof *m->n2n);
  if (!m->n2n) {
    free(tmp);
    free(count);
    return BREACH_ERR_NOMEM;
  }
#pragma omp parallel for num_threads(n_threads(ctx)) schedule(static)
  for (breach_idx i = 0; i < nn; i++)
    memcpy(&m->n2n[m->n2n_ptr[i]], &tmp[(size_t)m->n2e_ptr[i] * (size_t)nv + (size_t)i],
           (size_t)count[i] * sizeof *m->n2n);
  free(tmp);
  free(count);
  return BREACH_OK;
}

static bool elem_has(const breach_idx *v, int nv, breach_idx node)
{
  for (int j = 0; j < nv; j++)
    if (v[j] == node) return true;
  return false;
}

/* Elements other than `self` that contain all `n` nodes of f: the first in
 * *found, the count returned (stops counting at 2). */
static int elems_with_face(const struct breach_mesh *m, const breach_idx *f,
                           int n, breach_idx self, breach_idx *found)
{
  const int nv = m->dim + 1;
  int count = 0;
  *found = -1;
  for (breach_idx k = m->n2e_ptr[f[0]]; k < m->n2e_ptr[f[0] + 1]; k++) {
    breach_idx e = m->n2e[k];
    if (e == self) continue;
    const breach_idx *v = &m->elem[(size_t)e * (size_t)nv];
    bool all = true;
    for (int j = 1; j < n && all; j++) all = elem_has(v, nv, f[j]);
    if (!all) continue;
    if (count++ == 0) *found = e;
    if (count == 2) break;
  }
  return count;
}

static void face_nodes(const struct breach_mesh *m, breach_idx e, int k,
                       breach_idx *f)
{
  const int dim = m->dim, nv = dim + 1;
  const int *lf = local_face(dim, k);
  for (int j = 0; j < dim; j++) f[j] = m->elem[(size_t)e * (size_t)nv + (size_t)lf[j]];
}

static int build_e2e(breach_ctx *ctx, struct breach_mesh *m,
                     const struct breach_mesh_source *src)
{
  const int dim = m->dim, nv = dim + 1;
  const breach_idx ne = m->n_elems;
  m->e2e = breach_calloc(ctx, (size_t)ne * (size_t)nv, sizeof *m->e2e);
  if (!m->e2e) return BREACH_ERR_NOMEM;
  breach_idx first_bad = ne;
#pragma omp parallel for num_threads(n_threads(ctx)) reduction(min : first_bad) schedule(static)
  for (breach_idx e = 0; e < ne; e++) {
    for (int k = 0; k < nv; k++) {
      breach_idx f[3], other;
      face_nodes(m, e, k, f);
      int c = elems_with_face(m, f, dim, e, &other);
      if (c > 1 && e < first_bad) first_bad = e;
      m->e2e[(size_t)e * (size_t)nv + (size_t)k] = other;
    }
  }
  if (first_bad == ne) return BREACH_OK;
  for (int k = 0; k < nv; k++) {
    breach_idx f[3], other;
    face_nodes(m, first_bad, k, f);
    if (elems_with_face(m, f, dim, first_bad, &other) > 1) {
      char nodes[160];
      return BREACH_ERROR(ctx, BREACH_ERR_INPUT,
                          "%s: the face (nodes %s) of element %lld is shared "
                          "by more than two elements (overlapping or "
                          "duplicated elements)", src->name,
                          node_list(nodes, sizeof nodes, src, f, dim),
                          elem_name(src, first_bad));
    }
  }
  return BREACH_ERROR(ctx, BREACH_ERR_INTERNAL, "%s: inconsistent neighbour "
                      "search", src->name);
}

/* Boundary faces, their tags from the read faces, normals and areas. */
static int build_boundary(breach_ctx *ctx, struct breach_mesh *m,
                          const struct breach_mesh_source *src)
{
  const int dim = m->dim, nv = dim + 1;
  breach_idx nb = 0;
  for (size_t k = 0; k < (size_t)m->n_elems * (size_t)nv; k++)
    if (m->e2e[k] < 0) nb++;
  m->n_bfaces = nb;
  m->bface = breach_calloc(ctx, (size_t)nb * (size_t)dim, sizeof *m->bface);
  m->bface_elem = breach_calloc(ctx, (size_t)nb, sizeof *m->bface_elem);
  m->bface_tag = breach_calloc(ctx, (size_t)nb, sizeof *m->bface_tag);
  m->bface_normal = breach_calloc(ctx, (size_t)nb * (size_t)dim,
                                  sizeof *m->bface_normal);
  m->bface_area = breach_calloc(ctx, (size_t)nb, sizeof *m->bface_area);
  m->node_normal = breach_calloc(ctx, (size_t)m->n_nodes * (size_t)dim,
                                 sizeof *m->node_normal);
  /* boundary face of (element, local face), -1 inside */
  breach_idx *bface_of = breach_calloc(ctx, (size_t)m->n_elems * (size_t)nv,
                                       sizeof *bface_of);
  if (!m->bface || !m->bface_elem || !m->bface_tag || !m->bface_normal ||
      !m->bface_area || !m->node_normal || !bface_of) {
    free(bface_of);
    return BREACH_ERR_NOMEM;
  }
  breach_idx b = 0;
  for (breach_idx e = 0; e < m->n_elems; e++)
    for (int k = 0; k < nv; k++) {
      size_t ek = (size_t)e * (size_t)nv + (size_t)k;
      bface_of[ek] = -1;
      if (m->e2e[ek] >= 0) continue;
      face_nodes(m, e, k, &m->bface[(size_t)b * (size_t)dim]);
      m->bface_elem[b] = e;
      bface_of[ek] = b++;
    }

  int rc = BREACH_OK;
  for (breach_idx t = 0; t < m->n_faces; t++) {
    const breach_idx *f = &m->face[(size_t)t * (size_t)dim];
    breach_idx e;
    int c = elems_with_face(m, f, dim, -1, &e);
    if (c == 0) {
      char nodes[160];
      rc = BREACH_ERROR(ctx, BREACH_ERR_INPUT,
                        "%s: tagged face %lld (nodes %s) is not a face of any "
                        "element", src->name,
                        src->face_id ? (long long)src->face_id[t] : (long long)t,
                        node_list(nodes, sizeof nodes, src, f, dim));
      break;
    }
    if (c > 1) continue; /* an internal interface: kept in face only */
    const breach_idx *v = &m->elem[(size_t)e * (size_t)nv];
    int k = 0;
    while (k < nv) {
      bool in = false;
      for (int j = 0; j < dim; j++) in = in || f[j] == v[k];
      if (!in) break;
      k++;
    }
    breach_idx bf = k < nv ? bface_of[(size_t)e * (size_t)nv + (size_t)k] : -1;
    if (bf >= 0 && m->bface_tag[bf] == 0) m->bface_tag[bf] = m->face_tag[t];
  }
  free(bface_of);
  if (rc != BREACH_OK) return rc;

#pragma omp parallel for num_threads(n_threads(ctx)) schedule(static)
  for (breach_idx i = 0; i < nb; i++) {
    double n[3];
    double a = face_normal(m, &m->bface[(size_t)i * (size_t)dim], n);
    m->bface_area[i] = a;
    for (int d = 0; d < dim; d++) m->bface_normal[(size_t)i * (size_t)dim + (size_t)d] = n[d] / a;
  }
  /* sequential: a node gathers from several faces, in face order */
  for (breach_idx i = 0; i < nb; i++)
    for (int j = 0; j < dim; j++) {
      breach_idx v = m->bface[(size_t)i * (size_t)dim + (size_t)j];
      for (int d = 0; d < dim; d++)
        m->node_normal[(size_t)v * (size_t)dim + (size_t)d] +=
            m->bface_area[i] * m->bface_normal[(size_t)i * (size_t)dim + (size_t)d];
    }
#pragma omp parallel for num_threads(n_threads(ctx)) schedule(static)
  for (breach_idx v = 0; v < m->n_nodes; v++) {
    double *n = &m->node_normal[(size_t)v * (size_t)dim];
    double s = 0;
    for (int d = 0; d < dim; d++) s += n[d] * n[d];
    s = sqrt(s);
    /* opposite faces meeting at a node (a cusp) cancel: leave it 0 */
    for (int d = 0; d < dim; d++) n[d] = s > 0 ? n[d] / s : 0.0;
  }
  return BREACH_OK;
}

static void build_hmin(breach_ctx *ctx, struct breach_mesh *m)
{
  const int dim = m->dim, nv = dim + 1;
  const breach_idx ne = m->n_elems;
#pragma omp parallel for num_threads(n_threads(ctx)) schedule(static)
  for (breach_idx e = 0; e < ne; e++) {
    double amax = 0;
    for (int k = 0; k < nv; k++) {
      breach_idx f[3];
      double n[3];
      face_nodes(m, e, k, f);
      double a = face_normal(m, f, n);
      if (a > amax) amax = a;
    }
    m->elem_hmin[e] = dim * m->elem_volume[e] / amax;
  }
}

int breach_mesh_finish_source(breach_ctx *ctx, struct breach_mesh *m,
                              const struct breach_mesh_source *given)
{
  struct breach_mesh_source src = given ? *given : (struct breach_mesh_source){0};
  if (!src.name) src.name = "mesh";
  BREACH_CHECK(m && (m->dim == 2 || m->dim == 3), ctx, BREACH_ERR_ARG,
               "%s: mesh dimension must be 2 or 3", src.name);
  BREACH_CHECK(m->n_elems > 0, ctx, BREACH_ERR_INPUT, "%s: the mesh has no "
               "elements", src.name);
  breach_timer *timer = breach_timer_get(ctx, "mesh/topology");
  breach_timer_start(timer);
  breach_mesh_free_topology(m);
  int rc = check_entities(ctx, m, &src);
  if (rc == BREACH_OK) {
    m->elem_volume = breach_calloc(ctx, (size_t)m->n_elems, sizeof *m->elem_volume);
    m->elem_hmin = breach_calloc(ctx, (size_t)m->n_elems, sizeof *m->elem_hmin);
    if (!m->elem_volume || !m->elem_hmin) rc = BREACH_ERR_NOMEM;
  }
  if (rc == BREACH_OK) rc = check_volumes(ctx, m, &src);
  if (rc == BREACH_OK) rc = build_n2e(ctx, m);
  if (rc == BREACH_OK) rc = build_n2n(ctx, m);
  if (rc == BREACH_OK) rc = build_e2e(ctx, m, &src);
  if (rc == BREACH_OK) rc = build_boundary(ctx, m, &src);
  if (rc == BREACH_OK) build_hmin(ctx, m);
  breach_timer_stop(timer);
  if (rc == BREACH_OK) {
    breach_timer *bt = breach_timer_get(ctx, "mesh/bins");
    breach_timer_start(bt);
    rc = breach_mesh_bins_build(ctx, m);
    breach_timer_stop(bt);
  }
  if (rc != BREACH_OK) breach_mesh_free_topology(m);
  return rc;
}

int breach_mesh_finish(breach_ctx *ctx, struct breach_mesh *mesh)
{
  return breach_mesh_finish_source(ctx, mesh, NULL);
}
