/* Mesh object: creation, destruction, loading by extension, groups, and the
 * pieces the readers share (raw meshes, id maps, whole-file reads). */
#include "mesh.h"

#include "ctx.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <strings.h>

/* Ids are stored in a dense table when the id range is at most this many
 * times the number of ids (plus a small allowance): a lookup is then one
 * load, and a file with a few huge ids falls back to binary search instead
 * of allocating a table as large as the largest id. */
#define IDMAP_DENSE_FACTOR 4
#define IDMAP_DENSE_SLACK 1024

/* [1] A 2D mesh is accepted when every z differs from the first node's z by
 * at most this fraction of the largest x-y extent: exporters write z = 0
 * exactly, but a mesh moved or scaled by a tool may carry rounding noise. */
#define FLAT_Z_TOL 1e-9

int breach_mesh_create(breach_ctx *ctx, int dim, breach_idx n_nodes,
                       breach_idx n_elems, struct breach_mesh **out)
{
  *out = NULL;
  BREACH_CHECK(dim == 2 || dim == 3, ctx, BREACH_ERR_ARG,
               "mesh dimension must be 2 or 3, got %d", dim);
  BREACH_CHECK(n_nodes >= 0 && n_elems >= 0, ctx, BREACH_ERR_ARG,
               "negative mesh size (%d nodes, %d elements)", (int)n_nodes,
               (int)n_elems);
  struct breach_mesh *m = breach_calloc(ctx, 1, sizeof *m);
  if (!m) return BREACH_ERR_NOMEM;
  m->version = BREACH_MESH_VERSION;
  m->dim = dim;
  m->n_nodes = n_nodes;
  m->n_elems = n_elems;
  m->x = breach_calloc(ctx, (size_t)n_nodes * (size_t)dim, sizeof *m->x);
  m->elem = breach_calloc(ctx, (size_t)n_elems * (size_t)(dim + 1),
                          sizeof *m->elem);
  m->elem_region = breach_calloc(ctx, (size_t)n_elems, sizeof *m->elem_region);
  if (!m->x || !m->elem || !m->elem_region) {
    breach_mesh_destroy(&m);
    return BREACH_ERR_NOMEM;
  }
  *out = m;
  return BREACH_OK;
}

void breach_mesh_destroy(struct breach_mesh **pmesh)
{
  struct breach_mesh *m = *pmesh;
  if (!m) return;
  free(m->x);
  free(m->elem);
  free(m->elem_region);
  free(m->face);
  free(m->face_tag);
  for (int i = 0; i < m->n_groups; i++) free(m->groups[i].name);
  free(m->groups);
  breach_mesh_free_topology(m);
  free(m);
  *pmesh = NULL;
}

int breach_mesh_group_tag(const struct breach_mesh *mesh, const char *name,
                          int dim)
{
  if (!mesh || !name) return -1;
  for (int i = 0; i < mesh->n_groups; i++) {
    const struct breach_mesh_group *g = &mesh->groups[i];
    if ((dim < 0 || g->dim == dim) && g->name && strcmp(g->name, name) == 0)
      return g->tag;
  }
  return -1;
}

/* ------------------------------------------------------------------------ */
/* Loading */

int breach_mesh_read_file(breach_ctx *ctx, const char *path, char **data,
                          size_t *len)
{
  *data = NULL;
  *len = 0;
  FILE *f = fopen(path, "rb");
  BREACH_CHECK(f, ctx, BREACH_ERR_IO, "cannot open mesh '%s': %s", path,
               strerror(errno));
  /* a directory opens, and its "size" would be asked of the allocator */
  struct stat st;
  if (fstat(fileno(f), &st) == 0 && S_ISDIR(st.st_mode)) {
    fclose(f);
    return BREACH_ERROR(ctx, BREACH_ERR_IO, "cannot read mesh '%s': is a "
                        "directory", path);
  }
  int rc = BREACH_OK;
  char *buf = NULL;
  long size = -1;
  if (fseek(f, 0, SEEK_END) == 0) size = ftell(f);
  if (size < 0 || fseek(f, 0, SEEK_SET) != 0) {
    rc = BREACH_ERROR(ctx, BREACH_ERR_IO, "cannot read mesh '%s': %s", path,
                      strerror(errno));
    goto done;
  }
  buf = breach_realloc(ctx, NULL, (size_t)size + 1, 1);
  if (!buf) {
    rc = BREACH_ERR_NOMEM;
    goto done;
  }
  if (fread(buf, 1, (size_t)size, f) != (size_t)size) {
    rc = BREACH_ERROR(ctx, BREACH_ERR_IO, "cannot read mesh '%s': %s", path,
                      ferror(f) ? strerror(errno) : "file shrank while read");
    free(buf);
    buf = NULL;
    goto done;
  }
  buf[size] = '\0';
  *data = buf;
  *len = (size_t)size;
done:
  fclose(f);
  return rc;
}

/* The last path component, for messages. */
static const char *base_name(const char *path)
{
  const char *s = strrchr(path, '/');
  return s ? s + 1 : path;
}

static bool has_extension(const char *path, const char *ext)
{
  size_t n = strlen(path), e = strlen(ext);
  return n > e && strcasecmp(path + n - e, ext) == 0;
}

int breach_mesh_load_opts(breach_ctx *ctx, const char *path,
                          const struct breach_mesh_options *opts,
                          struct breach_mesh **mesh)
{
  *mesh = NULL;
  bool msh = has_extension(path, ".msh");
  bool mdpa = has_extension(path, ".mdpa");
  BREACH_CHECK(msh || mdpa, ctx, BREACH_ERR_INPUT,
               "mesh '%s': unknown format (expected a Gmsh .msh or a Kratos "
               ".mdpa file)", path);
  breach_timer *timer = breach_timer_get(ctx, "mesh/read");
  breach_timer_start(timer);
  char *data;
  size_t len;
  int rc = breach_mesh_read_file(ctx, path, &data, &len);
  if (rc == BREACH_OK) {
    if (msh)
      rc = breach_mesh_parse_msh(ctx, base_name(path), data, len, opts, mesh);
    else
      rc = breach_mesh_parse_mdpa(ctx, base_name(path), data, len, opts, mesh);
    free(data);
  }
  breach_timer_stop(timer);
  return rc;
}

int breach_mesh_load(breach_ctx *ctx, const char *path,
                     struct breach_mesh **mesh)
{
  return breach_mesh_load_opts(ctx, path, NULL, mesh);
}

int breach_mesh_read_msh(breach_ctx *ctx, const char *path,
                         struct breach_mesh **mesh)
{
  *mesh = NULL;
  char *data;
  size_t len;
  BREACH_CALL(breach_mesh_read_file(ctx, path, &data, &len));
  int rc = breach_mesh_parse_msh(ctx, base_name(path), data, len, NULL, mesh);
  free(data);
  return rc;
}

int breach_mesh_read_mdpa(breach_ctx *ctx, const char *path,
                          struct breach_mesh **mesh)
{
  *mesh = NULL;
  char *data;
  size_t len;
  BREACH_CALL(breach_mesh_read_file(ctx, path, &data, &len));
  int rc = breach_mesh_parse_mdpa(ctx, base_name(path), data, len, NULL, mesh);
  free(data);
  return rc;
}

/* ------------------------------------------------------------------------ */
/* Id maps */

static int cmp_id_pair(const void *a, const void *b)
{
  const int64_t *x = a, *y = b;
  return (x[0] > y[0]) - (x[0] < y[0]);
}

int breach_idmap_build(breach_ctx *ctx, struct breach_idmap *map,
                       const int64_t *ids, size_t n, int64_t *dup)
{
  memset(map, 0, sizeof *map);
  map->n = n;
  if (n == 0) return BREACH_OK;
  int64_t lo = ids[0], hi = ids[0];
  for (size_t i = 1; i < n; i++) {
    if (ids[i] < lo) lo = ids[i];
    if (ids[i] > hi) hi = ids[i];
  }
  /* hi - lo cannot overflow: ids are non-negative int64 from the readers */
  uint64_t range = (uint64_t)(hi - lo) + 1;
  if (range <= (uint64_t)n * IDMAP_DENSE_FACTOR + IDMAP_DENSE_SLACK) {
    map->lo = lo;
    map->n_dense = (size_t)range;
    map->dense = breach_realloc(ctx, NULL, map->n_dense, sizeof *map->dense);
    if (!map->dense) return BREACH_ERR_NOMEM;
    memset(map->dense, 0xff, map->n_dense * sizeof *map->dense);
    for (size_t i = 0; i < n; i++) {
      breach_idx *slot = &map->dense[ids[i] - lo];
      if (*slot >= 0) {
        *dup = ids[i];
        breach_idmap_free(map);
        return BREACH_ERR_INPUT;
      }
      *slot = (breach_idx)i;
    }
    return BREACH_OK;
  }
  int64_t *pairs = breach_calloc(ctx, n, 2 * sizeof *pairs);
  map->sorted_id = breach_calloc(ctx, n, sizeof *map->sorted_id);
  map->sorted_idx = breach_calloc(ctx, n, sizeof *map->sorted_idx);
  if (!pairs || !map->sorted_id || !map->sorted_idx) {
    free(pairs);
    breach_idmap_free(map);
    return BREACH_ERR_NOMEM;
  }
  for (size_t i = 0; i < n; i++) {
    pairs[2 * i] = ids[i];
    pairs[2 * i + 1] = (int64_t)i;
  }
  qsort(pairs, n, 2 * sizeof *pairs, cmp_id_pair);
  for (size_t i = 0; i < n; i++) {
    if (i > 0 && pairs[2 * i] == pairs[2 * i - 2]) {
      *dup = pairs[2 * i];
      free(pairs);
      breach_idmap_free(map);
      return BREACH_ERR_INPUT;
    }
    map->sorted_id[i] = pairs[2 * i];
    map->sorted_idx[i] = (breach_idx)pairs[2 * i + 1];
  }
  free(pairs);
  return BREACH_OK;
}

breach_idx breach_idmap_find(const struct breach_idmap *map, int64_t id)
{
  if (map->dense) {
    if (id < map->lo || (uint64_t)(id - map->lo) >= map->n_dense) return -1;
    return map->dense[id - map->lo];
  }
  size_t lo = 0, hi = map->sorted_id ? map->n : 0;
  while (lo < hi) {
    size_t mid = lo + (hi - lo) / 2;
    if (map->sorted_id[mid] < id)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo < map->n && map->sorted_id && map->sorted_id[lo] == id
             ? map->sorted_idx[lo]
             : -1;
}

void breach_idmap_free(struct breach_idmap *map)
{
  free(map->dense);
  free(map->sorted_id);
  free(map->sorted_idx);
  memset(map, 0, sizeof *map);
}

/* ------------------------------------------------------------------------ */
/* Raw meshes */

void breach_mesh_raw_free(struct breach_mesh_raw *raw)
{
  free(raw->xyz);
  free(raw->node_id);
  free(raw->elem);
  free(raw->elem_region);
  free(raw->elem_id);
  free(raw->face);
  free(raw->face_tag);
  free(raw->face_id);
  for (int i = 0; i < raw->n_groups; i++) free(raw->groups[i].name);
  free(raw->groups);
  for (int i = 0; i < raw->n_node_sets; i++) free(raw->node_sets[i].node);
  free(raw->node_sets);
  memset(raw, 0, sizeof *raw);
}

static int check_flat(breach_ctx *ctx, const struct breach_mesh_raw *raw,
                      const breach_idx *new_index)
{
  double lo[2] = {0, 0}, hi[2] = {0, 0}, z0 = 0;
  bool first = true;
  for (breach_idx i = 0; i < raw->n_nodes; i++) {
    if (new_index[i] < 0) continue;
    const double *p = &raw->xyz[3 * (size_t)i];
    if (first) {
      lo[0] = hi[0] = p[0];
      lo[1] = hi[1] = p[1];
      z0 = p[2];
      first = false;
    }
    for (int d = 0; d < 2; d++) {
      if (p[d] < lo[d]) lo[d] = p[d];
      if (p[d] > hi[d]) hi[d] = p[d];
    }
  }
  double extent = hi[0] - lo[0] > hi[1] - lo[1] ? hi[0] - lo[0] : hi[1] - lo[1];
  double tol = FLAT_Z_TOL * extent;
  for (breach_idx i = 0; i < raw->n_nodes; i++) {
    if (new_index[i] < 0) continue;
    double z = raw->xyz[3 * (size_t)i + 2];
    BREACH_CHECK(fabs(z - z0) <= tol, ctx, BREACH_ERR_INPUT,
                 "%s: node %lld has z = %g but the mesh is 2D and the first "
                 "node has z = %g (2D meshes must lie in a plane z = const)",
                 raw->name, (long long)raw->node_id[i], z, z0);
  }
  return BREACH_OK;
}

/* Tag the boundary faces whose nodes all lie in a node set, and list them
 * with the tagged faces. */
static int apply_node_sets(breach_ctx *ctx, const struct breach_mesh_raw *raw,
                           const breach_idx *new_index, struct breach_mesh *m)
{
  if (raw->n_node_sets == 0) return BREACH_OK;
  const int dim = m->dim;
  unsigned char *in = breach_calloc(ctx, (size_t)m->n_nodes, 1);
  if (!in) return BREACH_ERR_NOMEM;
  int rc = BREACH_OK;
  for (int s = 0; s < raw->n_node_sets && rc == BREACH_OK; s++) {
    const struct breach_mesh_node_set *set = &raw->node_sets[s];
    memset(in, 0, (size_t)m->n_nodes);
    for (breach_idx i = 0; i < set->n; i++) {
      breach_idx v = new_index[set->node[i]];
      if (v >= 0) in[v] = 1;
    }
    breach_idx hits = 0;
    for (int pass = 0; pass < 2; pass++) {
      for (breach_idx f = 0; f < m->n_bfaces; f++) {
        const breach_idx *fv = &m->bface[(size_t)f * (size_t)dim];
        bool all = true;
        for (int j = 0; j < dim; j++) all = all && in[fv[j]];
        if (!all) continue;
        if (pass == 0) {
          hits++;
          continue;
        }
        m->bface_tag[f] = set->tag;
        memcpy(&m->face[(size_t)m->n_faces * (size_t)dim], fv,
               (size_t)dim * sizeof *fv);
        m->face_tag[m->n_faces++] = set->tag;
      }
      if (pass == 1) break;
      size_t n = (size_t)m->n_faces + (size_t)hits;
      breach_idx *face = breach_realloc(ctx, m->face, n * (size_t)dim, sizeof *face);
      if (face) m->face = face;
      int *tag = face ? breach_realloc(ctx, m->face_tag, n, sizeof *tag) : NULL;
      if (tag) m->face_tag = tag;
      if (!face || !tag) {
        rc = BREACH_ERR_NOMEM;
        break;
      }
    }
  }
  free(in);
  return rc;
}

/* Two nodes closer than this fraction of the bounding box's diagonal are
 * coincident: far below any element size a mesh generator makes, far above
 * the rounding of coordinates written with 16 significant digits. */
#define COINCIDENT_NODE_TOL_REL 1e-12

/* A node in the sweep: its x and its raw index. */
struct sweep_node {
  double x;
  breach_idx i;
};

static int cmp_sweep(const void *a, const void *b)
{
  double xa = ((const struct sweep_node *)a)->x;
  double xb = ((const struct sweep_node *)b)->x;
  return (xa > xb) - (xa < xb);
}

/* Coincident nodes with different ids split the mesh where it should be
 * joined: the elements on either side share no node, and nothing crosses
 * between them.  The mesh is kept (a deliberate seam is possible), with
 * one warning giving the count and the first pair.  Nodes sorted by x, each
 * compared with those following it within the tolerance in x. */
static int warn_coincident(breach_ctx *ctx, const struct breach_mesh_raw *raw,
                           const breach_idx *new_index)
{
  size_t n = 0;
  for (breach_idx i = 0; i < raw->n_nodes; i++) n += new_index[i] >= 0;
  if (n < 2) return BREACH_OK;
  struct sweep_node *order = breach_calloc(ctx, n, sizeof *order);
  if (!order) return BREACH_ERR_NOMEM;
  double lo[3] = {INFINITY, INFINITY, INFINITY};
  double hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  size_t k = 0;
  for (breach_idx i = 0; i < raw->n_nodes; i++) {
    if (new_index[i] < 0) continue;
    order[k++] = (struct sweep_node){raw->xyz[3 * (size_t)i], i};
    for (int d = 0; d < 3; d++) {
      lo[d] = fmin(lo[d], raw->xyz[3 * (size_t)i + (size_t)d]);
      hi[d] = fmax(hi[d], raw->xyz[3 * (size_t)i + (size_t)d]);
    }
  }
  double diag = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) +
                     (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                     (hi[2] - lo[2]) * (hi[2] - lo[2]));
  double tol = COINCIDENT_NODE_TOL_REL * diag;
  qsort(order, n, sizeof *order, cmp_sweep);
  size_t count = 0;
  breach_idx first_a = -1, first_b = -1;
  for (size_t a = 0; a < n; a++) {
    const double *xa = raw->xyz + 3 * (size_t)order[a].i;
    for (size_t b = a + 1; b < n; b++) {
      const double *xb = raw->xyz + 3 * (size_t)order[b].i;
      if (xb[0] - xa[0] > tol) break;
      double dy = xb[1] - xa[1], dz = xb[2] - xa[2];
      if (fabs(dy) > tol || fabs(dz) > tol) continue;
      double dx = xb[0] - xa[0];
      if (dx * dx + dy * dy + dz * dz > tol * tol) continue;
      if (count++ == 0) {
        first_a = order[a].i < order[b].i ? order[a].i : order[b].i;
        first_b = order[a].i < order[b].i ? order[b].i : order[a].i;
      }
    }
  }
  free(order);
  if (count) {
    char where[BREACH_POINT_TEXT_BYTES];
    breach_format_point(where, sizeof where, raw->xyz + 3 * (size_t)first_a,
                        raw->dim);
    breach_log(ctx, BREACH_LOG_WARN, "mesh", "%s: %zu pair%s of coincident "
               "nodes (closer than %g m), which split the mesh there: the "
               "first are nodes %lld and %lld at %s; merge them in the mesh "
               "generator unless the seam is meant", raw->name, count,
               count == 1 ? "" : "s", tol, (long long)raw->node_id[first_a],
               (long long)raw->node_id[first_b], where);
  }
  return BREACH_OK;
}

int breach_mesh_raw_build(breach_ctx *ctx, struct breach_mesh_raw *raw,
                          const struct breach_mesh_options *opts,
                          struct breach_mesh **out)
{
  *out = NULL;
  const int dim = raw->dim, nv = dim + 1;
  BREACH_CHECK(raw->n_elems > 0, ctx, BREACH_ERR_INPUT,
               "%s: no triangles or tetrahedra in the mesh", raw->name);
  breach_idx *new_index = breach_calloc(ctx, (size_t)raw->n_nodes + 1,
                                        sizeof *new_index);
  if (!new_index) return BREACH_ERR_NOMEM;
  for (breach_idx i = 0; i < raw->n_nodes; i++) new_index[i] = -1;
  breach_idx n_used = 0;
  for (size_t k = 0; k < (size_t)raw->n_elems * (size_t)nv; k++) {
    breach_idx v = raw->elem[k];
    if (new_index[v] < 0) new_index[v] = n_used++;
  }
  struct breach_mesh *m = NULL;
  int64_t *node_id = NULL;
  int rc = BREACH_OK;
  for (breach_idx f = 0; f < raw->n_faces && rc == BREACH_OK; f++) {
    for (int j = 0; j < dim; j++) {
      breach_idx v = raw->face[(size_t)f * (size_t)dim + (size_t)j];
      if (new_index[v] < 0) {
        rc = BREACH_ERROR(ctx, BREACH_ERR_INPUT,
                          "%s: face %lld uses node %lld, which no element "
                          "uses", raw->name, (long long)raw->face_id[f],
                          (long long)raw->node_id[v]);
        break;
      }
    }
  }
  if (rc == BREACH_OK && dim == 2) rc = check_flat(ctx, raw, new_index);
  if (rc == BREACH_OK) rc = warn_coincident(ctx, raw, new_index);
  if (rc == BREACH_OK) rc = breach_mesh_create(ctx, dim, n_used, raw->n_elems, &m);
  if (rc == BREACH_OK) {
    node_id = breach_calloc(ctx, (size_t)n_used, sizeof *node_id);
    m->face = breach_calloc(ctx, (size_t)raw->n_faces * (size_t)dim,
                            sizeof *m->face);
    m->face_tag = breach_calloc(ctx, (size_t)raw->n_faces, sizeof *m->face_tag);
    if (!node_id || !m->face || !m->face_tag) rc = BREACH_ERR_NOMEM;
  }
  if (rc == BREACH_OK) {
    for (breach_idx i = 0; i < raw->n_nodes; i++) {
      breach_idx j = new_index[i];
      if (j < 0) continue;
      for (int d = 0; d < dim; d++)
        m->x[(size_t)j * (size_t)dim + (size_t)d] = raw->xyz[3 * (size_t)i + (size_t)d];
      node_id[j] = raw->node_id[i];
    }
    for (size_t k = 0; k < (size_t)raw->n_elems * (size_t)nv; k++)
      m->elem[k] = new_index[raw->elem[k]];
    memcpy(m->elem_region, raw->elem_region,
           (size_t)raw->n_elems * sizeof *m->elem_region);
    m->n_faces = raw->n_faces;
    for (size_t k = 0; k < (size_t)raw->n_faces * (size_t)dim; k++)
      m->face[k] = new_index[raw->face[k]];
    if (raw->n_faces) /* no faces: both arrays may be NULL */
      memcpy(m->face_tag, raw->face_tag, (size_t)raw->n_faces * sizeof *m->face_tag);
    m->groups = raw->groups;
    m->n_groups = raw->n_groups;
    raw->groups = NULL;
    raw->n_groups = 0;
    struct breach_mesh_source src = {
      .name = raw->name,
      .node_id = node_id,
      .elem_id = raw->elem_id,
      .face_id = raw->face_id,
      .reorient = opts && opts->reorient,
    };
    rc = breach_mesh_finish_source(ctx, m, &src);
  }
  if (rc == BREACH_OK) rc = apply_node_sets(ctx, raw, new_index, m);
  free(node_id);
  free(new_index);
  if (rc != BREACH_OK)
    breach_mesh_destroy(&m);
  else
    *out = m;
  return rc;
}
