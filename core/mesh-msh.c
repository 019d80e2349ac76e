/* Gmsh .msh 4.1 reader, ASCII and binary.
 *
 * Sections read: $MeshFormat, $PhysicalNames, $Entities (entity -> physical
 * tag), $Nodes, $Elements; any other section is skipped.  Elements of the
 * highest dimension present become the mesh elements, with region = the
 * first physical tag of their entity; elements one dimension lower with a
 * physical tag become tagged faces.  Node tags may be sparse.
 *
 * The reader works on bytes in memory and checks every count against what
 * the rest of the file could hold before allocating, so a corrupt header
 * cannot ask for terabytes; every error names the file, the section and the
 * line (ASCII) or byte offset (binary). */
#include "mesh.h"

#include "ctx.h"

#include <errno.h>
#include <inttypes.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

/* Longest ASCII number or keyword accepted; a longer token is an error. */
#define TOKEN_BYTES 128

/* Longest physical name kept (the rest is an error, not silently cut). */
#define NAME_BYTES 256

enum {
  MSH_LINE = 1,
  MSH_TRIANGLE = 2,
  MSH_TETRAHEDRON = 4,
  MSH_POINT = 15,
};

struct elem_type {
  int type, dim, nodes;
  const char *name;
};

/* Gmsh element types breach may meet; only the linear simplices (and
 * points, which are skipped) are accepted. */
static const struct elem_type elem_types[] = {
    {1, 1, 2, "2-node line"},          {2, 2, 3, "3-node triangle"},
    {3, 2, 4, "4-node quadrangle"},    {4, 3, 4, "4-node tetrahedron"},
    {5, 3, 8, "8-node hexahedron"},    {6, 3, 6, "6-node prism"},
    {7, 3, 5, "5-node pyramid"},       {8, 1, 3, "3-node line"},
    {9, 2, 6, "6-node triangle"},      {10, 2, 9, "9-node quadrangle"},
    {11, 3, 10, "10-node tetrahedron"}, {15, 0, 1, "1-node point"},
    {16, 2, 8, "8-node quadrangle"},
};

/* One list of elements of one type, growing as blocks are read. */
struct elem_list {
  int nv;
  size_t n, cap;
  breach_idx *nodes;
  int *tag;
  int64_t *id;
};

struct entity_phys {
  int tag;
  int phys;
};

struct reader {
  breach_ctx *ctx;
  const char *name;
  const unsigned char *begin, *p, *end;
  int line;
  bool binary, swap;
  bool offsets;            /* a binary file: errors give byte offsets */
  const char *section;
  /* first physical tag of each entity, by dimension */
  struct entity_phys *ent[4];
  size_t n_ent[4];
  bool have_entities, have_nodes, have_elements;
  struct breach_mesh_raw raw;
  struct breach_idmap nodes;
  struct elem_list lines, triangles, tets;
};

BREACH_PRINTF(2, 3)
static int fail(struct reader *r, const char *fmt, ...)
{
  char msg[512];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  const char *sec = r->section ? r->section : "";
  const char *sep = r->section ? ": " : "";
  if (r->offsets)
    return BREACH_ERROR(r->ctx, BREACH_ERR_INPUT, "%s: byte %zu: %s%s%s",
                        r->name, (size_t)(r->p - r->begin), sec, sep, msg);
  return BREACH_ERROR(r->ctx, BREACH_ERR_INPUT, "%s:%d: %s%s%s", r->name,
                      r->line, sec, sep, msg);
}

static int truncated(struct reader *r)
{
  if (r->section)
    return BREACH_ERROR(r->ctx, BREACH_ERR_INPUT, "%s: unexpected end of file "
                        "in %s", r->name, r->section);
  return BREACH_ERROR(r->ctx, BREACH_ERR_INPUT, "%s: unexpected end of file",
                      r->name);
}

static size_t remaining(const struct reader *r) { return (size_t)(r->end - r->p); }

static void skip_space(struct reader *r)
{
  while (r->p < r->end && (*r->p == ' ' || *r->p == '\t' || *r->p == '\n' ||
                           *r->p == '\r')) {
    if (*r->p == '\n') r->line++;
    r->p++;
  }
}

/* Next whitespace-delimited token into buf (NUL-terminated). */
static int token(struct reader *r, char *buf, size_t size)
{
  skip_space(r);
  if (r->p >= r->end) return truncated(r);
  size_t n = 0;
  while (r->p < r->end && *r->p > ' ') {
    if (n + 1 >= size) return fail(r, "token too long");
    buf[n++] = (char)*r->p++;
  }
  if (n == 0) return fail(r, "unexpected control character (byte 0x%02x)", *r->p);
  buf[n] = '\0';
  return BREACH_OK;
}

/* Rest of the current line, for the ASCII header of a binary file. */
static void skip_line(struct reader *r)
{
  while (r->p < r->end && *r->p != '\n') r->p++;
  if (r->p < r->end) {
    r->p++;
    r->line++;
  }
}

static int ascii_int64(struct reader *r, const char *what, int64_t *out)
{
  char buf[TOKEN_BYTES];
  BREACH_CALL(token(r, buf, sizeof buf));
  char *end;
  errno = 0;
  long long v = strtoll(buf, &end, 10);
  if (*end || end == buf || errno)
    return fail(r, "expected an integer (%s), got '%s'", what, buf);
  *out = v;
  return BREACH_OK;
}

static void bswap(void *p, size_t n)
{
  unsigned char *b = p;
  for (size_t i = 0; i < n / 2; i++) {
    unsigned char t = b[i];
    b[i] = b[n - 1 - i];
    b[n - 1 - i] = t;
  }
}

static int binary_read(struct reader *r, void *out, size_t n)
{
  if (remaining(r) < n) return truncated(r);
  memcpy(out, r->p, n);
  if (r->swap) bswap(out, n);
  r->p += n;
  return BREACH_OK;
}

/* A count or tag: size_t in binary files. */
static int read_size(struct reader *r, const char *what, int64_t *out)
{
  if (!r->binary) {
    BREACH_CALL(ascii_int64(r, what, out));
  } else {
    uint64_t v;
    BREACH_CALL(binary_read(r, &v, sizeof v));
    if (v > INT64_MAX) return fail(r, "%s %" PRIu64 " is out of range", what, v);
    *out = (int64_t)v;
  }
  if (*out < 0) return fail(r, "%s must not be negative, got %" PRId64, what, *out);
  return BREACH_OK;
}

/* An int in binary files (dimensions, entity tags, types). */
static int read_int(struct reader *r, const char *what, int *out)
{
  if (r->binary) {
    int32_t v;
    BREACH_CALL(binary_read(r, &v, sizeof v));
    *out = v;
    return BREACH_OK;
  }
  int64_t v;
  BREACH_CALL(ascii_int64(r, what, &v));
  if (v < INT32_MIN || v > INT32_MAX)
    return fail(r, "%s %" PRId64 " is out of range", what, v);
  *out = (int)v;
  return BREACH_OK;
}

static int read_double(struct reader *r, const char *what, double *out)
{
  if (r->binary) return binary_read(r, out, sizeof *out);
  char buf[TOKEN_BYTES];
  BREACH_CALL(token(r, buf, sizeof buf));
  char *end;
  *out = strtod(buf, &end);
  if (*end || end == buf) return fail(r, "expected a number (%s), got '%s'", what, buf);
  return BREACH_OK;
}

/* A count of items each taking at least `min_bytes` in this file: refuse
 * one the rest of the file cannot hold. */
static int check_count(struct reader *r, int64_t n, size_t min_bytes,
                       const char *what)
{
  if ((uint64_t)n > remaining(r) / min_bytes || n >= INT32_MAX)
    return fail(r, "%s %" PRId64 " is more than the rest of the file can hold "
                "(corrupt or truncated file)", what, n);
  return BREACH_OK;
}

/* Smallest size of an item of k numbers: ASCII "1 " per number. */
static size_t item_bytes(const struct reader *r, size_t ints, size_t sizes,
                         size_t doubles)
{
  if (!r->binary) return 2 * (ints + sizes + doubles);
  return 4 * ints + 8 * sizes + 8 * doubles;
}

static int expect_end(struct reader *r, const char *end_name)
{
  char buf[TOKEN_BYTES];
  BREACH_CALL(token(r, buf, sizeof buf));
  if (strcmp(buf, end_name) != 0)
    return fail(r, "expected %s, got '%.40s' (more data than the section's "
                "counts announce?)", end_name, buf);
  return BREACH_OK;
}

/* ------------------------------------------------------------------------ */

static int read_format(struct reader *r)
{
  char version[TOKEN_BYTES];
  int64_t file_type, data_size;
  BREACH_CALL(token(r, version, sizeof version));
  if (strcmp(version, "4.1") != 0)
    return fail(r, "not a Gmsh 4.1 file (version %s; re-export with -format "
                "msh41)", version);
  BREACH_CALL(ascii_int64(r, "file-type", &file_type));
  BREACH_CALL(ascii_int64(r, "data-size", &data_size));
  if (file_type != 0 && file_type != 1)
    return fail(r, "file-type must be 0 (ASCII) or 1 (binary), got %" PRId64,
                file_type);
  if (data_size != 8)
    return fail(r, "data-size %" PRId64 " is not supported (size_t must be 8 "
                "bytes)", data_size);
  if (file_type == 1) {
    skip_line(r);
    r->binary = true;
    r->offsets = true;
    int32_t one;
    BREACH_CALL(binary_read(r, &one, sizeof one));
    if (one != 1) {
      bswap(&one, sizeof one);
      if (one != 1)
        return fail(r, "bad endianness marker (expected the int 1)");
      r->swap = true;
    }
  }
  return expect_end(r, "$EndMeshFormat");
}

static int read_quoted(struct reader *r, char *buf, size_t size)
{
  skip_space(r);
  if (r->p >= r->end) return truncated(r);
  if (*r->p != '"') return fail(r, "expected a quoted name");
  r->p++;
  size_t n = 0;
  while (r->p < r->end && *r->p != '"') {
    if (*r->p == '\n') return fail(r, "unterminated name");
    if (n + 1 >= size) return fail(r, "name longer than %d bytes", NAME_BYTES - 1);
    buf[n++] = (char)*r->p++;
  }
  if (r->p >= r->end) return truncated(r);
  r->p++;
  buf[n] = '\0';
  return BREACH_OK;
}

static int read_physical_names(struct reader *r)
{
  /* always ASCII, also in binary files */
  bool was_binary = r->binary;
  r->binary = false;
  int64_t n;
  int rc = ascii_int64(r, "number of names", &n);
  if (rc == BREACH_OK && n < 0) rc = fail(r, "negative number of names");
  if (rc == BREACH_OK) rc = check_count(r, n, 6, "number of names");
  if (rc == BREACH_OK) {
    for (int i = 0; i < r->raw.n_groups; i++) free(r->raw.groups[i].name);
    free(r->raw.groups);
    r->raw.n_groups = 0;
    r->raw.groups = breach_calloc(r->ctx, (size_t)n, sizeof *r->raw.groups);
    if (!r->raw.groups) rc = BREACH_ERR_NOMEM;
  }
  for (int64_t i = 0; rc == BREACH_OK && i < n; i++) {
    int64_t dim, tag;
    char name[NAME_BYTES];
    rc = ascii_int64(r, "dimension", &dim);
    if (rc == BREACH_OK) rc = ascii_int64(r, "physical tag", &tag);
    if (rc == BREACH_OK && (dim < 0 || dim > 3))
      rc = fail(r, "physical group dimension %" PRId64 " is not 0..3", dim);
    if (rc == BREACH_OK && (tag < INT32_MIN || tag > INT32_MAX))
      rc = fail(r, "physical tag %" PRId64 " is out of range", tag);
    if (rc == BREACH_OK) rc = read_quoted(r, name, sizeof name);
    if (rc == BREACH_OK) {
      struct breach_mesh_group *g = &r->raw.groups[r->raw.n_groups];
      g->dim = (int)dim;
      g->tag = (int)tag;
      g->name = breach_strdup(r->ctx, name);
      if (!g->name) rc = BREACH_ERR_NOMEM;
      else r->raw.n_groups++;
    }
  }
  if (rc == BREACH_OK) rc = expect_end(r, "$EndPhysicalNames");
  r->binary = was_binary;
  return rc;
}

static int read_entities(struct reader *r)
{
  if (r->have_entities) return fail(r, "second $Entities section");
  if (r->have_nodes || r->have_elements)
    return fail(r, "$Entities must come before $Nodes and $Elements");
  r->have_entities = true;
  int64_t count[4];
  for (int d = 0; d < 4; d++) BREACH_CALL(read_size(r, "number of entities", &count[d]));
  for (int d = 0; d < 4; d++) {
    BREACH_CALL(check_count(r, count[d], item_bytes(r, 1, 1, d ? 6 : 3),
                            "number of entities"));
    r->ent[d] = breach_calloc(r->ctx, (size_t)count[d], sizeof *r->ent[d]);
    if (!r->ent[d]) return BREACH_ERR_NOMEM;
    for (int64_t i = 0; i < count[d]; i++) {
      int tag;
      double box[6];
      int64_t n_phys;
      BREACH_CALL(read_int(r, "entity tag", &tag));
      for (int k = 0; k < (d ? 6 : 3); k++)
        BREACH_CALL(read_double(r, "entity bounds", &box[k]));
      BREACH_CALL(read_size(r, "number of physical tags", &n_phys));
      BREACH_CALL(check_count(r, n_phys, item_bytes(r, 1, 0, 0),
                              "number of physical tags"));
      int first = 0;
      for (int64_t k = 0; k < n_phys; k++) {
        int phys;
        BREACH_CALL(read_int(r, "physical tag", &phys));
        if (k == 0) first = phys;
      }
      r->ent[d][i].tag = tag;
      r->ent[d][i].phys = first;
      if (d > 0) {
        int64_t n_bound;
        BREACH_CALL(read_size(r, "number of bounding entities", &n_bound));
        BREACH_CALL(check_count(r, n_bound, item_bytes(r, 1, 0, 0),
                                "number of bounding entities"));
        for (int64_t k = 0; k < n_bound; k++) {
          int b;
          BREACH_CALL(read_int(r, "bounding entity", &b));
        }
      }
    }
    r->n_ent[d] = (size_t)count[d];
  }
  return expect_end(r, "$EndEntities");
}

static int entity_physical(const struct reader *r, int dim, int tag)
{
  if (dim < 0 || dim > 3) return 0;
  for (size_t i = 0; i < r->n_ent[dim]; i++)
    if (r->ent[dim][i].tag == tag) return r->ent[dim][i].phys;
  return 0;
}

static int read_nodes(struct reader *r)
{
  if (r->have_nodes) return fail(r, "second $Nodes section");
  r->have_nodes = true;
  int64_t n_blocks, n_nodes, min_tag, max_tag;
  BREACH_CALL(read_size(r, "number of entity blocks", &n_blocks));
  BREACH_CALL(read_size(r, "number of nodes", &n_nodes));
  BREACH_CALL(read_size(r, "smallest node tag", &min_tag));
  BREACH_CALL(read_size(r, "largest node tag", &max_tag));
  BREACH_CALL(check_count(r, n_blocks, item_bytes(r, 3, 1, 0), "number of entity blocks"));
  BREACH_CALL(check_count(r, n_nodes, item_bytes(r, 0, 1, 3), "number of nodes"));
  struct breach_mesh_raw *raw = &r->raw;
  raw->xyz = breach_calloc(r->ctx, (size_t)n_nodes, 3 * sizeof *raw->xyz);
  raw->node_id = breach_calloc(r->ctx, (size_t)n_nodes, sizeof *raw->node_id);
  if (!raw->xyz || !raw->node_id) return BREACH_ERR_NOMEM;
  int64_t filled = 0;
  for (int64_t b = 0; b < n_blocks; b++) {
    int edim, etag, parametric;
    int64_t n;
    BREACH_CALL(read_int(r, "entity dimension", &edim));
    BREACH_CALL(read_int(r, "entity tag", &etag));
    BREACH_CALL(read_int(r, "parametric flag", &parametric));
    BREACH_CALL(read_size(r, "number of nodes in block", &n));
    if (edim < 0 || edim > 3)
      return fail(r, "entity dimension %d is not 0..3", edim);
    if (parametric != 0 && parametric != 1)
      return fail(r, "parametric flag must be 0 or 1, got %d", parametric);
    if (n > n_nodes - filled)
      return fail(r, "node blocks hold more than the %" PRId64 " nodes "
                  "announced", n_nodes);
    int n_param = parametric ? edim : 0;
    BREACH_CALL(check_count(r, n, item_bytes(r, 0, 1, 3 + (size_t)n_param),
                            "number of nodes in block"));
    for (int64_t i = 0; i < n; i++) {
      int64_t tag;
      BREACH_CALL(read_size(r, "node tag", &tag));
      raw->node_id[filled + i] = tag;
    }
    for (int64_t i = 0; i < n; i++) {
      double *x = &raw->xyz[3 * (size_t)(filled + i)];
      for (int k = 0; k < 3; k++) BREACH_CALL(read_double(r, "coordinate", &x[k]));
      for (int k = 0; k < n_param; k++) {
        double u;
        BREACH_CALL(read_double(r, "parametric coordinate", &u));
      }
    }
    filled += n;
  }
  if (filled != n_nodes)
    return fail(r, "node blocks hold %" PRId64 " nodes, the header announces "
                "%" PRId64, filled, n_nodes);
  raw->n_nodes = (breach_idx)n_nodes;
  int64_t dup;
  int rc = breach_idmap_build(r->ctx, &r->nodes, raw->node_id, (size_t)n_nodes, &dup);
  if (rc == BREACH_ERR_INPUT) return fail(r, "node tag %" PRId64 " appears twice", dup);
  BREACH_CALL(rc);
  return expect_end(r, "$EndNodes");
}

static const struct elem_type *find_type(int type)
{
  for (size_t i = 0; i < sizeof elem_types / sizeof elem_types[0]; i++)
    if (elem_types[i].type == type) return &elem_types[i];
  return NULL;
}

static int list_grow(breach_ctx *ctx, struct elem_list *l, size_t extra)
{
  if (l->n + extra <= l->cap) return BREACH_OK;
  size_t cap = l->cap ? l->cap : 64;
  while (cap < l->n + extra) cap *= 2;
  breach_idx *nodes = breach_realloc(ctx, l->nodes, cap * (size_t)l->nv, sizeof *nodes);
  if (!nodes) return BREACH_ERR_NOMEM;
  l->nodes = nodes;
  int *tag = breach_realloc(ctx, l->tag, cap, sizeof *tag);
  if (!tag) return BREACH_ERR_NOMEM;
  l->tag = tag;
  int64_t *id = breach_realloc(ctx, l->id, cap, sizeof *id);
  if (!id) return BREACH_ERR_NOMEM;
  l->id = id;
  l->cap = cap;
  return BREACH_OK;
}

static void list_free(struct elem_list *l)
{
  free(l->nodes);
  free(l->tag);
  free(l->id);
}

static int read_elements(struct reader *r)
{
  if (r->have_elements) return fail(r, "second $Elements section");
  if (!r->have_nodes) return fail(r, "$Elements must come after $Nodes");
  r->have_elements = true;
  int64_t n_blocks, n_elems, min_tag, max_tag;
  BREACH_CALL(read_size(r, "number of entity blocks", &n_blocks));
  BREACH_CALL(read_size(r, "number of elements", &n_elems));
  BREACH_CALL(read_size(r, "smallest element tag", &min_tag));
  BREACH_CALL(read_size(r, "largest element tag", &max_tag));
  BREACH_CALL(check_count(r, n_blocks, item_bytes(r, 3, 1, 0), "number of entity blocks"));
  BREACH_CALL(check_count(r, n_elems, item_bytes(r, 0, 2, 0), "number of elements"));
  int64_t total = 0;
  for (int64_t b = 0; b < n_blocks; b++) {
    int edim, etag, type;
    int64_t n;
    BREACH_CALL(read_int(r, "entity dimension", &edim));
    BREACH_CALL(read_int(r, "entity tag", &etag));
    BREACH_CALL(read_int(r, "element type", &type));
    BREACH_CALL(read_size(r, "number of elements in block", &n));
    const struct elem_type *t = find_type(type);
    if (!t) return fail(r, "unknown element type %d", type);
    if (type != MSH_LINE && type != MSH_TRIANGLE && type != MSH_TETRAHEDRON &&
        type != MSH_POINT)
      return fail(r, "element type %d (%s) is not supported: breach reads "
                  "linear triangles and tetrahedra (re-mesh with "
                  "-order 1 and without recombination)", type, t->name);
    if (t->dim != edim)
      return fail(r, "element type %d (%s) in an entity of dimension %d",
                  type, t->name, edim);
    if (n > n_elems - total)
      return fail(r, "element blocks hold more than the %" PRId64 " elements "
                  "announced", n_elems);
    BREACH_CALL(check_count(r, n, item_bytes(r, 0, 1 + (size_t)t->nodes, 0),
                            "number of elements in block"));
    struct elem_list *l = type == MSH_LINE       ? &r->lines
                          : type == MSH_TRIANGLE ? &r->triangles
                          : type == MSH_TETRAHEDRON ? &r->tets
                                                    : NULL;
    int phys = entity_physical(r, edim, etag);
    if (l) BREACH_CALL(list_grow(r->ctx, l, (size_t)n));
    for (int64_t i = 0; i < n; i++) {
      int64_t id;
      breach_idx v[4];
      BREACH_CALL(read_size(r, "element tag", &id));
      for (int k = 0; k < t->nodes; k++) {
        int64_t tag;
        BREACH_CALL(read_size(r, "node tag", &tag));
        breach_idx idx = breach_idmap_find(&r->nodes, tag);
        if (idx < 0)
          return fail(r, "element %" PRId64 " references unknown node %" PRId64,
                      id, tag);
        if (k < 4) v[k] = idx;
      }
      if (!l) continue;
      memcpy(&l->nodes[l->n * (size_t)l->nv], v, (size_t)l->nv * sizeof *v);
      l->tag[l->n] = phys;
      l->id[l->n] = id;
      l->n++;
    }
    total += n;
  }
  if (total != n_elems)
    return fail(r, "element blocks hold %" PRId64 " elements, the header "
                "announces %" PRId64, total, n_elems);
  return expect_end(r, "$EndElements");
}

static int skip_section(struct reader *r, const char *name)
{
  char end_name[TOKEN_BYTES + 4];
  snprintf(end_name, sizeof end_name, "$End%s", name + 1);
  size_t len = strlen(end_name);
  const unsigned char *q = r->p;
  while (q + len <= r->end) {
    const unsigned char *hit = memchr(q, '$', (size_t)(r->end - q));
    if (!hit || hit + len > r->end) break;
    if (memcmp(hit, end_name, len) == 0 &&
        (hit + len == r->end || hit[len] <= ' ')) {
      for (const unsigned char *c = r->p; c < hit; c++) r->line += *c == '\n';
      r->p = hit + len;
      return BREACH_OK;
    }
    q = hit + 1;
  }
  r->p = r->end;
  return truncated(r);
}

static void take_list(struct elem_list *l, breach_idx **nodes, int **tag,
                      int64_t **id)
{
  *nodes = l->nodes;
  *tag = l->tag;
  *id = l->id;
  l->nodes = NULL;
  l->tag = NULL;
  l->id = NULL;
}

/* Faces: the physically tagged elements of dimension dim - 1. */
static int take_faces(struct reader *r, struct elem_list *l)
{
  struct breach_mesh_raw *raw = &r->raw;
  size_t n = 0;
  for (size_t i = 0; i < l->n; i++) n += l->tag[i] != 0;
  raw->face = breach_calloc(r->ctx, n, (size_t)l->nv * sizeof *raw->face);
  raw->face_tag = breach_calloc(r->ctx, n, sizeof *raw->face_tag);
  raw->face_id = breach_calloc(r->ctx, n, sizeof *raw->face_id);
  if (!raw->face || !raw->face_tag || !raw->face_id) return BREACH_ERR_NOMEM;
  size_t k = 0;
  for (size_t i = 0; i < l->n; i++) {
    if (l->tag[i] == 0) continue;
    memcpy(&raw->face[k * (size_t)l->nv], &l->nodes[i * (size_t)l->nv],
           (size_t)l->nv * sizeof *raw->face);
    raw->face_tag[k] = l->tag[i];
    raw->face_id[k] = l->id[i];
    k++;
  }
  raw->n_faces = (breach_idx)n;
  return BREACH_OK;
}

/* Keep the groups of the mesh's dimension and the one below. */
static void keep_groups(struct breach_mesh_raw *raw)
{
  int k = 0;
  for (int i = 0; i < raw->n_groups; i++) {
    struct breach_mesh_group g = raw->groups[i];
    if (g.dim == raw->dim || g.dim == raw->dim - 1)
      raw->groups[k++] = g;
    else
      free(g.name);
  }
  raw->n_groups = k;
}

static int read_all(struct reader *r)
{
  char buf[TOKEN_BYTES];
  bool have_format = false;
  for (;;) {
    skip_space(r);
    if (r->p >= r->end) break;
    r->section = NULL;
    BREACH_CALL(token(r, buf, sizeof buf));
    if (buf[0] != '$') {
      if (!have_format) return fail(r, "not a Gmsh file (no $MeshFormat)");
      return fail(r, "expected a section such as $Nodes, got '%.40s'", buf);
    }
    if (!have_format && strcmp(buf, "$MeshFormat") != 0)
      return fail(r, "not a Gmsh file (%.40s before $MeshFormat)", buf);
    static const char *const known[] = {"$MeshFormat", "$PhysicalNames",
                                        "$Entities", "$Nodes", "$Elements"};
    r->section = NULL;
    for (size_t i = 0; i < sizeof known / sizeof known[0]; i++)
      if (strcmp(buf, known[i]) == 0) r->section = known[i];
    if (!r->section) {
      if (strncmp(buf, "$End", 4) == 0) return fail(r, "unexpected %.40s", buf);
      BREACH_CALL(skip_section(r, buf));
      continue;
    }
    /* binary data start right after the header line's newline */
    if (r->binary && r->p < r->end && *r->p == '\r') r->p++;
    if (r->binary && r->p < r->end && *r->p == '\n') {
      r->p++;
      r->line++;
    }
    if (strcmp(buf, "$MeshFormat") == 0) {
      if (have_format) return fail(r, "second $MeshFormat");
      BREACH_CALL(read_format(r));
      have_format = true;
    } else if (strcmp(buf, "$PhysicalNames") == 0) {
      BREACH_CALL(read_physical_names(r));
    } else if (strcmp(buf, "$Entities") == 0) {
      BREACH_CALL(read_entities(r));
    } else if (strcmp(buf, "$Nodes") == 0) {
      BREACH_CALL(read_nodes(r));
    } else {
      BREACH_CALL(read_elements(r));
    }
  }
  r->section = NULL;
  if (!have_format) return fail(r, "not a Gmsh file (no $MeshFormat)");
  if (!r->have_nodes) return BREACH_ERROR(r->ctx, BREACH_ERR_INPUT, "%s: no "
                                          "$Nodes section", r->name);
  if (!r->have_elements) return BREACH_ERROR(r->ctx, BREACH_ERR_INPUT, "%s: no "
                                             "$Elements section", r->name);
  struct breach_mesh_raw *raw = &r->raw;
  struct elem_list *cells = r->tets.n ? &r->tets : &r->triangles;
  struct elem_list *faces = r->tets.n ? &r->triangles : &r->lines;
  if (cells->n == 0)
    return BREACH_ERROR(r->ctx, BREACH_ERR_INPUT, "%s: no triangles or "
                        "tetrahedra in $Elements", r->name);
  raw->dim = r->tets.n ? 3 : 2;
  raw->n_elems = (breach_idx)cells->n;
  take_list(cells, &raw->elem, &raw->elem_region, &raw->elem_id);
  BREACH_CALL(take_faces(r, faces));
  keep_groups(raw);
  return BREACH_OK;
}

int breach_mesh_parse_msh(breach_ctx *ctx, const char *name, const void *data,
                          size_t len, const struct breach_mesh_options *opts,
                          struct breach_mesh **mesh)
{
  *mesh = NULL;
  struct reader r = {
      .ctx = ctx,
      .name = name,
      .begin = data,
      .p = data,
      .end = (const unsigned char *)data + len,
      .line = 1,
  };
  r.raw.name = name;
  r.lines.nv = 2;
  r.triangles.nv = 3;
  r.tets.nv = 4;
  int rc = read_all(&r);
  breach_idmap_free(&r.nodes);
  for (int d = 0; d < 4; d++) free(r.ent[d]);
  list_free(&r.lines);
  list_free(&r.triangles);
  list_free(&r.tets);
  if (rc == BREACH_OK) rc = breach_mesh_raw_build(ctx, &r.raw, opts, mesh);
  breach_mesh_raw_free(&r.raw);
  return rc;
}
