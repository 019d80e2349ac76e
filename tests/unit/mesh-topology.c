/* Mesh topology: counts, adjacency, boundary faces and normals on a
 * hand-built 2x2 square and a cube of six tetrahedra; element checks;
 * results independent of the thread count. */
#include "mesh.h"
#include "test.h"

#include <stdlib.h>
#include <string.h>

/* The square [0,2]^2 as a 3x3 grid of nodes, each cell cut into two
 * counter-clockwise triangles. */
static struct breach_mesh *square(breach_ctx *ctx)
{
  struct breach_mesh *m;
  T_OK(ctx, breach_mesh_create(ctx, 2, 9, 8, &m));
  for (int j = 0; j < 3; j++)
    for (int i = 0; i < 3; i++) {
      m->x[2 * (3 * j + i)] = i;
      m->x[2 * (3 * j + i) + 1] = j;
    }
  int e = 0;
  for (int j = 0; j < 2; j++)
    for (int i = 0; i < 2; i++) {
      int a = 3 * j + i, b = a + 1, c = a + 4, d = a + 3;
      breach_idx t[6] = {a, b, c, a, c, d};
      memcpy(&m->elem[3 * e], t, sizeof t);
      m->elem_region[e] = 1 + (i + j) % 2;
      m->elem_region[e + 1] = m->elem_region[e];
      e += 2;
    }
  return m;
}

/* The unit cube cut into six tetrahedra along its diagonal (0,0,0)-(1,1,1),
 * each positively oriented. */
static struct breach_mesh *cube(breach_ctx *ctx)
{
  static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                  {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  struct breach_mesh *m;
  T_OK(ctx, breach_mesh_create(ctx, 3, 8, 6, &m));
  for (int v = 0; v < 8; v++)
    for (int d = 0; d < 3; d++) m->x[3 * v + d] = (v >> d) & 1;
  for (int t = 0; t < 6; t++) {
    int v = 0;
    m->elem[4 * t] = 0;
    for (int k = 0; k < 3; k++) {
      v |= 1 << perms[t][k];
      m->elem[4 * t + k + 1] = v;
    }
    static const bool odd[6] = {false, true, true, false, false, true};
    if (odd[t]) { /* odd permutations are negatively oriented */
      breach_idx s = m->elem[4 * t];
      m->elem[4 * t] = m->elem[4 * t + 1];
      m->elem[4 * t + 1] = s;
    }
  }
  return m;
}

static void check_e2e(const struct breach_mesh *m)
{
  const int nv = m->dim + 1;
  for (breach_idx e = 0; e < m->n_elems; e++)
    for (int k = 0; k < nv; k++) {
      breach_idx f = m->e2e[e * nv + k];
      if (f < 0) continue;
      int back = 0;
      for (int j = 0; j < nv; j++) back += m->e2e[f * nv + j] == e;
      T_CHECK_MSG(back == 1, "e2e not symmetric between %d and %d", (int)e, (int)f);
      /* the shared face holds every vertex of e except vertex k */
      for (int j = 0; j < nv; j++) {
        if (j == k) continue;
        int found = 0;
        for (int i = 0; i < nv; i++) found += m->elem[f * nv + i] == m->elem[e * nv + j];
        T_CHECK(found == 1);
      }
    }
}

/* breach_mesh_face: face k of e is the face opposite vertex k, its unit
 * normal points away from that vertex, the measures of the faces weighted
 * by their normals close (sum A n = 0 over a simplex), and a neighbour sees
 * the shared face with the opposite normal and the same measure. */
static void check_faces(const struct breach_mesh *m)
{
  const int dim = m->dim, nv = dim + 1;
  for (breach_idx e = 0; e < m->n_elems; e++) {
    double closure[3] = {0, 0, 0};
    for (int k = 0; k < nv; k++) {
      breach_idx fn[3];
      double n[3], len = 0, away = 0;
      const double a = breach_mesh_face(m, e, k, fn, n);
      const breach_idx opp = m->elem[e * nv + k];
      T_CHECK(a > 0);
      for (int j = 0; j < dim; j++) T_CHECK(fn[j] != opp);
      for (int d = 0; d < dim; d++) {
        len += n[d] * n[d];
        away += n[d] * (m->x[fn[0] * dim + d] - m->x[opp * dim + d]);
        closure[d] += a * n[d];
      }
      T_CLOSE(len, 1.0, 1e-12);
      T_CHECK(away > 0);
      const breach_idx f = m->e2e[e * nv + k];
      if (f < 0) continue;
      for (int j = 0; j < nv; j++) {
        if (m->e2e[f * nv + j] != e) continue;
        breach_idx gn[3];
        double g[3];
        T_CLOSE(breach_mesh_face(m, f, j, gn, g), a, 1e-12);
        for (int d = 0; d < dim; d++) T_CLOSE(g[d], -n[d], 1e-12);
      }
    }
    for (int d = 0; d < dim; d++) T_CLOSE(closure[d], 0.0, 1e-12);
  }
}

/* Outward normals: a step along the normal from the face centre leaves the
 * mesh, a step against it stays inside; n2n rows sorted and contain self. */
static void check_boundary(const struct breach_mesh *m, double step)
{
  const int dim = m->dim;
  for (breach_idx f = 0; f < m->n_bfaces; f++) {
    double c[3] = {0, 0, 0}, out[3], in[3];
    for (int j = 0; j < dim; j++)
      for (int d = 0; d < dim; d++) c[d] += m->x[m->bface[f * dim + j] * dim + d] / dim;
    double len = 0;
    for (int d = 0; d < dim; d++) {
      out[d] = c[d] + step * m->bface_normal[f * dim + d];
      in[d] = c[d] - step * m->bface_normal[f * dim + d];
      len += m->bface_normal[f * dim + d] * m->bface_normal[f * dim + d];
    }
    T_CLOSE(len, 1.0, 1e-12);
    T_CHECK(breach_mesh_locate(m, out, -1, NULL) == -1);
    T_CHECK(breach_mesh_locate(m, in, -1, NULL) == m->bface_elem[f]);
  }
  for (breach_idx i = 0; i < m->n_nodes; i++) {
    bool self = false;
    for (breach_idx k = m->n2n_ptr[i]; k < m->n2n_ptr[i + 1]; k++) {
      self = self || m->n2n[k] == i;
      if (k > m->n2n_ptr[i]) T_CHECK(m->n2n[k] > m->n2n[k - 1]);
    }
    T_CHECK(self);
  }
}

static void test_square(breach_ctx *ctx)
{
  struct breach_mesh *m = square(ctx);
  T_OK(ctx, breach_mesh_finish(ctx, m));
  T_CHECK(m->n_bfaces == 8);
  /* nnz of node->node = nodes + 2 edges; Euler: edges = V + F - 1 */
  breach_idx edges = (m->n2n_ptr[m->n_nodes] - m->n_nodes) / 2;
  T_CHECK(edges == m->n_nodes + m->n_elems - 1);
  T_CHECK(edges == 16);
  T_CHECK(m->n2e_ptr[4 + 1] - m->n2e_ptr[4] == 6); /* centre node */
  check_e2e(m);
  check_faces(m);
  check_boundary(m, 1e-3);
  double vol = 0, perim = 0;
  for (breach_idx e = 0; e < m->n_elems; e++) {
    vol += m->elem_volume[e];
    T_CLOSE(m->elem_hmin[e], sqrt(0.5), 1e-12);
  }
  for (breach_idx f = 0; f < m->n_bfaces; f++) perim += m->bface_area[f];
  T_CLOSE(vol, 4.0, 1e-12);
  T_CLOSE(perim, 8.0, 1e-12);
  /* node normals: a corner bisects, an edge node is the side's normal,
   * the centre has none */
  T_CLOSE(m->node_normal[0], -sqrt(0.5), 1e-12);
  T_CLOSE(m->node_normal[1], -sqrt(0.5), 1e-12);
  T_CLOSE(m->node_normal[2 * 1], 0.0, 1e-12);
  T_CLOSE(m->node_normal[2 * 1 + 1], -1.0, 1e-12);
  T_CHECK(m->node_normal[2 * 4] == 0 && m->node_normal[2 * 4 + 1] == 0);

  struct breach_mesh_quality q;
  breach_mesh_quality(m, &q);
  T_CLOSE(q.min_angle_deg, 45.0, 1e-9);
  T_CLOSE(q.max_angle_deg, 90.0, 1e-9);
  T_CLOSE(q.min_volume, 0.5, 1e-12);
  size_t bytes = breach_mesh_bytes(m);
  T_CHECK(bytes > 9 * 2 * sizeof(double) + 8 * 3 * sizeof(breach_idx));

  /* tagged faces: the bottom side, matched to boundary faces */
  m->n_faces = 2;
  m->face = calloc(4, sizeof *m->face);
  m->face_tag = calloc(2, sizeof *m->face_tag);
  breach_idx bottom[4] = {0, 1, 2, 1};
  memcpy(m->face, bottom, sizeof bottom);
  m->face_tag[0] = m->face_tag[1] = 7;
  T_OK(ctx, breach_mesh_finish(ctx, m)); /* rebuilds */
  int tagged = 0;
  for (breach_idx f = 0; f < m->n_bfaces; f++)
    if (m->bface_tag[f] == 7) {
      tagged++;
      T_CLOSE(m->bface_normal[2 * f + 1], -1.0, 1e-12);
    }
  T_CHECK(tagged == 2);
  /* an internal interface is allowed (kept in face, tags no boundary) */
  m->face[0] = 1;
  m->face[1] = 4;
  T_OK(ctx, breach_mesh_finish(ctx, m));
  tagged = 0;
  for (breach_idx f = 0; f < m->n_bfaces; f++) tagged += m->bface_tag[f] == 7;
  T_CHECK(tagged == 1);
  /* a face that is no face of any element */
  m->face[0] = 0;
  m->face[1] = 8;
  T_ERR(ctx, breach_mesh_finish(ctx, m), BREACH_ERR_INPUT,
        "tagged face 0 (nodes 0 8) is not a face of any element");
  breach_mesh_destroy(&m);
  T_CHECK(m == NULL);
}

static void test_cube(breach_ctx *ctx)
{
  struct breach_mesh *m = cube(ctx);
  int rc = breach_mesh_finish(ctx, m);
  T_OK(ctx, rc);
  if (rc) {
    breach_mesh_destroy(&m);
    return;
  }
  T_CHECK(m->n_bfaces == 12);
  breach_idx edges = (m->n2n_ptr[m->n_nodes] - m->n_nodes) / 2;
  T_CHECK(edges == 12 + 6 + 1);
  check_e2e(m);
  check_faces(m);
  check_boundary(m, 1e-3);
  double vol = 0, area = 0;
  for (breach_idx e = 0; e < m->n_elems; e++) vol += m->elem_volume[e];
  for (breach_idx f = 0; f < m->n_bfaces; f++) area += m->bface_area[f];
  T_CLOSE(vol, 1.0, 1e-12);
  T_CLOSE(area, 6.0, 1e-12);
  for (int d = 0; d < 3; d++) {
    T_CLOSE(m->node_normal[d], -1 / sqrt(3.0), 1e-12);
    T_CLOSE(m->node_normal[3 * 7 + d], 1 / sqrt(3.0), 1e-12);
  }
  struct breach_mesh_quality q;
  breach_mesh_quality(m, &q);
  T_CHECK(q.min_angle_deg > 30 && q.min_angle_deg < 90);
  T_CLOSE(q.max_angle_deg, 90.0, 1e-9);
  breach_mesh_destroy(&m);
}

static void test_bad_elements(breach_ctx *ctx)
{
  struct breach_mesh *m = square(ctx);
  breach_idx t = m->elem[3 * 5];
  m->elem[3 * 5] = m->elem[3 * 5 + 1];
  m->elem[3 * 5 + 1] = t;
  T_ERR(ctx, breach_mesh_finish(ctx, m), BREACH_ERR_INPUT,
        "mesh: element 5 (nodes 7 3 6) is inverted");
  struct breach_mesh_source src = {.name = "flip.msh", .reorient = true};
  T_OK(ctx, breach_mesh_finish_source(ctx, m, &src));
  T_CHECK(m->elem_volume[5] > 0);
  check_e2e(m);

  m->x[2 * 4] = 1; /* the centre node onto node 1: element 0 collapses */
  m->x[2 * 4 + 1] = 0;
  T_ERR(ctx, breach_mesh_finish(ctx, m), BREACH_ERR_INPUT,
        "element 0 (nodes 0 1 4) is degenerate (area 0 m^2)");
  m->x[2 * 4] = m->x[2 * 4 + 1] = 1;

  m->elem[0] = 42;
  T_ERR(ctx, breach_mesh_finish(ctx, m), BREACH_ERR_INPUT,
        "element 0 uses node index 42, outside 0..8");
  m->elem[0] = 0;
  m->x[3] = NAN;
  T_ERR(ctx, breach_mesh_finish(ctx, m), BREACH_ERR_INPUT,
        "node 1 has a non-finite coordinate");
  breach_mesh_destroy(&m);

  /* the same triangle twice: its faces are shared by three elements */
  m = square(ctx);
  memcpy(&m->elem[3 * 7], &m->elem[3 * 6], 3 * sizeof *m->elem);
  T_ERR(ctx, breach_mesh_finish(ctx, m), BREACH_ERR_INPUT,
        "shared by more than two elements");
  breach_mesh_destroy(&m);
  T_ERR(ctx, breach_mesh_create(ctx, 4, 1, 1, &m), BREACH_ERR_ARG, "dimension");
}

/* A perturbed n x n grid of the unit square. */
static struct breach_mesh *grid(breach_ctx *ctx, int n)
{
  struct breach_mesh *m;
  T_OK(ctx, breach_mesh_create(ctx, 2, (n + 1) * (n + 1), 2 * n * n, &m));
  srand(7);
  for (int j = 0; j <= n; j++)
    for (int i = 0; i <= n; i++) {
      double dx = 0, dy = 0;
      if (i > 0 && i < n && j > 0 && j < n) {
        dx = 0.2 / n * (rand() / (double)RAND_MAX - 0.5);
        dy = 0.2 / n * (rand() / (double)RAND_MAX - 0.5);
      }
      m->x[2 * (j * (n + 1) + i)] = (double)i / n + dx;
      m->x[2 * (j * (n + 1) + i) + 1] = (double)j / n + dy;
    }
  int e = 0;
  for (int j = 0; j < n; j++)
    for (int i = 0; i < n; i++) {
      int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      breach_idx t[6] = {a, b, c, a, c, d};
      memcpy(&m->elem[3 * e], t, sizeof t);
      e += 2;
    }
  return m;
}

static void test_threads(breach_ctx *ctx)
{
  struct breach_mesh *a = grid(ctx, 60), *b = grid(ctx, 60);
  breach_ctx_set_threads(ctx, 1);
  T_OK(ctx, breach_mesh_finish(ctx, a));
  breach_ctx_set_threads(ctx, 3);
  T_OK(ctx, breach_mesh_finish(ctx, b));
  breach_ctx_set_threads(ctx, 0);
  size_t nn = (size_t)a->n_nodes, ne = (size_t)a->n_elems;
  T_CHECK(a->n_bfaces == b->n_bfaces && a->n_bfaces == 240);
  T_CHECK(memcmp(a->n2n, b->n2n, (size_t)a->n2n_ptr[nn] * sizeof *a->n2n) == 0);
  T_CHECK(memcmp(a->e2e, b->e2e, ne * 3 * sizeof *a->e2e) == 0);
  T_CHECK(memcmp(a->node_normal, b->node_normal, nn * 2 * sizeof(double)) == 0);
  T_CHECK(memcmp(a->elem_hmin, b->elem_hmin, ne * sizeof(double)) == 0);
  T_CHECK(memcmp(a->bface_normal, b->bface_normal,
                 (size_t)a->n_bfaces * 2 * sizeof(double)) == 0);
  breach_mesh_destroy(&a);
  breach_mesh_destroy(&b);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  test_square(ctx);
  test_cube(ctx);
  test_bad_elements(ctx);
  test_threads(ctx);
  breach_ctx_destroy(&ctx);
  return t_done("mesh-topology");
}
