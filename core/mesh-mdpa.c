/* Kratos .mdpa reader.
 *
 * Read: Nodes (id x y z), Elements <Name> (id property n1 .. nk), Conditions
 * <Name> and SubModelPart blocks (nested, with SubModelPartNodes, -Elements
 * and -Conditions).  The geometry of an element or condition block comes
 * from its name (...2D3N: triangle, ...3D4N: tetrahedron, ...2D2N: line,
 * ...3D3N: triangle face).  Every other block (ModelPartData, Properties,
 * Tables, NodalData, ElementalData, Geometries, Mesh, ...) is skipped, nested
 * blocks included.
 *
 * Sub-model parts become groups, tagged 1, 2, ... in order of appearance
 * (a nested part is named "parent.child"):
 * - a part that lists elements is a region: its elements get its tag;
 * - a part that lists conditions is a boundary: its conditions become
 *   tagged faces;
 * - a part that lists only nodes is a boundary made of the boundary faces
 *   whose nodes are all in it.
 * An entity listed by several parts keeps the tag of the last one, so a
 * nested part overrides its parent. */
#include "mesh.h"

#include "ctx.h"

#include <errno.h>
#include <inttypes.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

/* Values kept per line; data lines have at most 6 (id, property, 4 nodes)
 * and lines of skipped blocks are only looked at for Begin and End. */
#define LINE_TOKENS 16

/* Longest number or name accepted. */
#define TOKEN_BYTES 128

/* Deepest nesting of blocks: real files nest sub-model parts a few levels;
 * a bound keeps a corrupt file from growing the stack without end. */
#define MAX_DEPTH 64

struct line {
  const char *tok[LINE_TOKENS];
  size_t len[LINE_TOKENS];
  int n;
  bool more;               /* the line has more than LINE_TOKENS tokens */
};

/* Entities as read, resolved once the whole file is read. */
struct entities {
  int nv;                  /* nodes per entity (elements: 3 or 4) */
  size_t n, cap;
  int64_t *id;
  int64_t *node;           /* nv node ids each */
  int *line;
  unsigned char *nvs;      /* conditions: nodes of each (2, 3 or other) */
};

struct ref_list {
  size_t n, cap;
  int64_t *id;
  int *line;
};

struct part {
  char *name;
  struct ref_list nodes, elems, conds;
};

struct reader {
  breach_ctx *ctx;
  const char *name;
  const char *p, *end;
  int line;
  const char *block;       /* for messages */
  size_t n_nodes, cap_nodes;
  int64_t *node_id;
  double *xyz;
  int elem_dim;            /* 0 until the first element block */
  struct entities elems, conds;
  struct part *parts;
  int n_parts, cap_parts;
};

BREACH_PRINTF(2, 3)
static int fail(struct reader *r, const char *fmt, ...)
{
  char msg[512];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  return BREACH_ERROR(r->ctx, BREACH_ERR_INPUT, "%s:%d: %s%s%s", r->name,
                      r->line, r->block ? r->block : "", r->block ? ": " : "",
                      msg);
}

/* Next line with at least one token (comments after // removed);
 * false at the end of the data. */
static bool next_line(struct reader *r, struct line *l)
{
  while (r->p < r->end) {
    const char *s = r->p;
    const char *e = memchr(s, '\n', (size_t)(r->end - s));
    if (!e) e = r->end;
    r->p = e < r->end ? e + 1 : e;
    r->line++;
    l->n = 0;
    l->more = false;
    const char *c = s;
    while (c < e) {
      while (c < e && (*c == ' ' || *c == '\t' || *c == '\r')) c++;
      if (c >= e) break;
      if (c + 1 < e && c[0] == '/' && c[1] == '/') break;
      const char *t = c;
      while (c < e && *c != ' ' && *c != '\t' && *c != '\r' &&
             !(c + 1 < e && c[0] == '/' && c[1] == '/'))
        c++;
      if (l->n == LINE_TOKENS) {
        l->more = true;
        break;
      }
      l->tok[l->n] = t;
      l->len[l->n] = (size_t)(c - t);
      l->n++;
    }
    if (l->n > 0) return true;
  }
  return false;
}

static bool tok_is(const struct line *l, int i, const char *word)
{
  return i < l->n && l->len[i] == strlen(word) &&
         memcmp(l->tok[i], word, l->len[i]) == 0;
}

static int tok_copy(struct reader *r, const struct line *l, int i, char *buf)
{
  if (l->len[i] >= TOKEN_BYTES) return fail(r, "value too long");
  memcpy(buf, l->tok[i], l->len[i]);
  buf[l->len[i]] = '\0';
  return BREACH_OK;
}

static int tok_id(struct reader *r, const struct line *l, int i,
                  const char *what, int64_t *out)
{
  char buf[TOKEN_BYTES];
  BREACH_CALL(tok_copy(r, l, i, buf));
  char *end;
  errno = 0;
  long long v = strtoll(buf, &end, 10);
  if (*end || end == buf || errno || v < 0)
    return fail(r, "expected a non-negative integer (%s), got '%s'", what, buf);
  *out = v;
  return BREACH_OK;
}

static int tok_double(struct reader *r, const struct line *l, int i,
                      const char *what, double *out)
{
  char buf[TOKEN_BYTES];
  BREACH_CALL(tok_copy(r, l, i, buf));
  char *end;
  *out = strtod(buf, &end);
  if (*end || end == buf)
    return fail(r, "expected a number (%s), got '%s'", what, buf);
  return BREACH_OK;
}

/* Grow an array of `size`-byte items so that it holds n + 1. */
static int grow(breach_ctx *ctx, void **p, size_t n, size_t *cap, size_t size)
{
  if (n < *cap) return BREACH_OK;
  size_t c = *cap ? 2 * *cap : 256;
  void *q = breach_realloc(ctx, *p, c, size);
  if (!q) return BREACH_ERR_NOMEM;
  *p = q;
  *cap = c;
  return BREACH_OK;
}

/* Skip a block whose Begin line was just read, nested blocks included. */
static int skip_block(struct reader *r, const char *what)
{
  int start = r->line, depth = 1;
  struct line l;
  while (next_line(r, &l)) {
    if (tok_is(&l, 0, "Begin")) depth++;
    if (tok_is(&l, 0, "End") && --depth == 0) return BREACH_OK;
  }
  return BREACH_ERROR(r->ctx, BREACH_ERR_INPUT, "%s: unexpected end of file "
                      "in Begin %s (opened at line %d)", r->name, what, start);
}

static int truncated(struct reader *r, const char *what, int start)
{
  return BREACH_ERROR(r->ctx, BREACH_ERR_INPUT, "%s: unexpected end of file "
                      "in Begin %s (opened at line %d)", r->name, what, start);
}

static int read_nodes(struct reader *r)
{
  int start = r->line;
  r->block = "Nodes";
  struct line l;
  while (next_line(r, &l)) {
    if (tok_is(&l, 0, "End")) {
      r->block = NULL;
      return BREACH_OK;
    }
    if (l.n != 4 || l.more)
      return fail(r, "expected 'id x y z', got %d values", l.more ? LINE_TOKENS : l.n);
    size_t cap = r->cap_nodes;
    BREACH_CALL(grow(r->ctx, (void **)&r->node_id, r->n_nodes, &cap, sizeof *r->node_id));
    cap = r->cap_nodes;
    BREACH_CALL(grow(r->ctx, (void **)&r->xyz, r->n_nodes, &cap, 3 * sizeof *r->xyz));
    r->cap_nodes = cap;
    BREACH_CALL(tok_id(r, &l, 0, "node id", &r->node_id[r->n_nodes]));
    for (int k = 0; k < 3; k++)
      BREACH_CALL(tok_double(r, &l, 1 + k, "coordinate", &r->xyz[3 * r->n_nodes + (size_t)k]));
    if (r->n_nodes + 1 >= (size_t)INT32_MAX) return fail(r, "too many nodes");
    r->n_nodes++;
  }
  return truncated(r, "Nodes", start);
}

/* Geometry in a Kratos name: the last "<d>D<n>N" ("Element2D3N" -> 2, 3). */
static bool name_geometry(const char *name, size_t len, int *dim, int *nodes)
{
  bool found = false;
  for (size_t i = 0; i + 3 < len; i++) {
    if ((name[i] != '2' && name[i] != '3') || name[i + 1] != 'D') continue;
    size_t j = i + 2;
    int n = 0;
    while (j < len && name[j] >= '0' && name[j] <= '9' && n < 1000)
      n = 10 * n + (name[j++] - '0');
    if (j == i + 2 || j >= len || name[j] != 'N') continue;
    *dim = name[i] - '0';
    *nodes = n;
    found = true;
  }
  return found;
}

static int add_entity(struct reader *r, struct entities *ents, const struct line *l,
                      int nv, const char *what)
{
  if (l->n != 2 + nv || l->more)
    return fail(r, "expected 'id property' and %d node ids, got %d values", nv,
                l->more ? LINE_TOKENS : l->n);
  size_t cap = ents->cap;
  BREACH_CALL(grow(r->ctx, (void **)&ents->id, ents->n, &cap, sizeof *ents->id));
  cap = ents->cap;
  BREACH_CALL(grow(r->ctx, (void **)&ents->line, ents->n, &cap, sizeof *ents->line));
  cap = ents->cap;
  BREACH_CALL(grow(r->ctx, (void **)&ents->nvs, ents->n, &cap, 1));
  cap = ents->cap;
  BREACH_CALL(grow(r->ctx, (void **)&ents->node, ents->n, &cap, 4 * sizeof *ents->node));
  ents->cap = cap;
  int64_t prop;
  BREACH_CALL(tok_id(r, l, 0, what, &ents->id[ents->n]));
  BREACH_CALL(tok_id(r, l, 1, "property id", &prop));
  for (int k = 0; k < 4; k++) ents->node[4 * ents->n + (size_t)k] = -1;
  for (int k = 0; k < nv && k < 4; k++)
    BREACH_CALL(tok_id(r, l, 2 + k, "node id", &ents->node[4 * ents->n + (size_t)k]));
  ents->line[ents->n] = r->line;
  ents->nvs[ents->n] = (unsigned char)nv;
  if (ents->n + 1 >= (size_t)INT32_MAX) return fail(r, "too many entries");
  ents->n++;
  return BREACH_OK;
}

static int read_entities(struct reader *r, const struct line *begin, bool elements)
{
  int start = r->line;
  const char *what = elements ? "Elements" : "Conditions";
  r->block = what;
  if (begin->n < 3) return fail(r, "Begin %s needs a name ('Begin %s Element2D3N')",
                                what, what);
  int dim = 0, nv = 0;
  char name[TOKEN_BYTES];
  BREACH_CALL(tok_copy(r, begin, 2, name));
  if (!name_geometry(name, strlen(name), &dim, &nv))
    return fail(r, "cannot tell the geometry of '%s' (expected a name ending "
                "in 2D3N, 3D4N, 2D2N or 3D3N)", name);
  bool keep;
  if (elements) {
    if (!((dim == 2 && nv == 3) || (dim == 3 && nv == 4)))
      return fail(r, "'%s' (%dD, %d nodes) is not supported: breach reads "
                  "triangles (2D3N) and tetrahedra (3D4N)", name, dim, nv);
    if (r->elem_dim && r->elem_dim != dim)
      return fail(r, "'%s' mixes %dD elements into a %dD mesh", name, dim,
                  r->elem_dim);
    r->elem_dim = dim;
    keep = true;
  } else {
    if (nv > 4)
      return fail(r, "'%s' (%dD, %d nodes) is not supported", name, dim, nv);
    /* faces are segments in 2D and triangles in 3D; other conditions
     * (points, quadrilaterals) carry no face and are read but unused */
    keep = true;
  }
  struct line l;
  while (next_line(r, &l)) {
    if (tok_is(&l, 0, "End")) {
      r->block = NULL;
      return BREACH_OK;
    }
    if (keep) BREACH_CALL(add_entity(r, elements ? &r->elems : &r->conds, &l, nv,
                                     elements ? "element id" : "condition id"));
  }
  return truncated(r, what, start);
}

static int read_refs(struct reader *r, struct ref_list *list, const char *what)
{
  int start = r->line;
  r->block = what;
  struct line l;
  while (next_line(r, &l)) {
    if (tok_is(&l, 0, "End")) {
      r->block = NULL;
      return BREACH_OK;
    }
    if (l.more) return fail(r, "more than %d ids on one line", LINE_TOKENS);
    for (int i = 0; i < l.n; i++) {
      size_t cap = list->cap;
      BREACH_CALL(grow(r->ctx, (void **)&list->id, list->n, &cap, sizeof *list->id));
      cap = list->cap;
      BREACH_CALL(grow(r->ctx, (void **)&list->line, list->n, &cap, sizeof *list->line));
      list->cap = cap;
      BREACH_CALL(tok_id(r, &l, i, "id", &list->id[list->n]));
      list->line[list->n] = r->line;
      if (list->n + 1 >= (size_t)INT32_MAX) return fail(r, "too many ids");
      list->n++;
    }
  }
  return truncated(r, what, start);
}

static int read_part(struct reader *r, const struct line *begin, const char *parent,
                     int depth)
{
  int start = r->line;
  r->block = "SubModelPart";
  if (depth >= MAX_DEPTH) return fail(r, "sub-model parts nested deeper than %d", MAX_DEPTH);
  if (begin->n < 3) return fail(r, "Begin SubModelPart needs a name");
  char own[TOKEN_BYTES];
  BREACH_CALL(tok_copy(r, begin, 2, own));
  if (r->n_parts == r->cap_parts) {
    int cap = r->cap_parts ? 2 * r->cap_parts : 8;
    struct part *p = breach_realloc(r->ctx, r->parts, (size_t)cap, sizeof *p);
    if (!p) return BREACH_ERR_NOMEM;
    r->parts = p;
    r->cap_parts = cap;
  }
  int k = r->n_parts++;
  struct part *part = &r->parts[k];
  memset(part, 0, sizeof *part);
  size_t len = (parent ? strlen(parent) + 1 : 0) + strlen(own) + 1;
  part->name = breach_calloc(r->ctx, len, 1);
  if (!part->name) return BREACH_ERR_NOMEM;
  snprintf(part->name, len, "%s%s%s", parent ? parent : "", parent ? "." : "", own);
  struct line l;
  while (next_line(r, &l)) {
    r->block = "SubModelPart";
    if (tok_is(&l, 0, "End")) {
      r->block = NULL;
      return BREACH_OK;
    }
    if (!tok_is(&l, 0, "Begin") || l.n < 2)
      return fail(r, "expected a Begin or End line in sub-model part '%s'",
                  r->parts[k].name);
    if (tok_is(&l, 1, "SubModelPartNodes")) {
      BREACH_CALL(read_refs(r, &r->parts[k].nodes, "SubModelPartNodes"));
    } else if (tok_is(&l, 1, "SubModelPartElements")) {
      BREACH_CALL(read_refs(r, &r->parts[k].elems, "SubModelPartElements"));
    } else if (tok_is(&l, 1, "SubModelPartConditions")) {
      BREACH_CALL(read_refs(r, &r->parts[k].conds, "SubModelPartConditions"));
    } else if (tok_is(&l, 1, "SubModelPart")) {
      /* the parts array may move: pass a copy of the parent's name */
      char *name = breach_strdup(r->ctx, r->parts[k].name);
      if (!name) return BREACH_ERR_NOMEM;
      int rc = read_part(r, &l, name, depth + 1);
      free(name);
      BREACH_CALL(rc);
    } else {
      char what[TOKEN_BYTES];
      BREACH_CALL(tok_copy(r, &l, 1, what));
      BREACH_CALL(skip_block(r, what));
    }
  }
  return truncated(r, "SubModelPart", start);
}

static int read_blocks(struct reader *r)
{
  struct line l;
  while (next_line(r, &l)) {
    r->block = NULL;
    if (!tok_is(&l, 0, "Begin") || l.n < 2)
      return fail(r, "expected a 'Begin <block>' line");
    if (tok_is(&l, 1, "Nodes")) {
      BREACH_CALL(read_nodes(r));
    } else if (tok_is(&l, 1, "Elements")) {
      BREACH_CALL(read_entities(r, &l, true));
    } else if (tok_is(&l, 1, "Conditions")) {
      BREACH_CALL(read_entities(r, &l, false));
    } else if (tok_is(&l, 1, "SubModelPart")) {
      BREACH_CALL(read_part(r, &l, NULL, 0));
    } else {
      char what[TOKEN_BYTES];
      BREACH_CALL(tok_copy(r, &l, 1, what));
      BREACH_CALL(skip_block(r, what));
    }
  }
  r->block = NULL;
  return BREACH_OK;
}

/* ------------------------------------------------------------------------ */
/* Resolution of ids into a raw mesh */

struct maps {
  struct breach_idmap node, elem, cond;
  breach_idx *cond_face;   /* face index of each condition, or -1 */
};

static int add_group(breach_ctx *ctx, struct breach_mesh_raw *raw, int tag,
                     int dim, const char *name)
{
  struct breach_mesh_group *g = breach_realloc(ctx, raw->groups,
                                               (size_t)raw->n_groups + 1, sizeof *g);
  if (!g) return BREACH_ERR_NOMEM;
  raw->groups = g;
  g[raw->n_groups].tag = tag;
  g[raw->n_groups].dim = dim;
  g[raw->n_groups].name = breach_strdup(ctx, name);
  if (!g[raw->n_groups].name) return BREACH_ERR_NOMEM;
  raw->n_groups++;
  return BREACH_OK;
}

static int resolve_nodes(struct reader *r, const struct maps *mp,
                         const struct entities *ents, size_t i, int nv,
                         breach_idx *out, const char *what)
{
  for (int k = 0; k < nv; k++) {
    int64_t id = ents->node[4 * i + (size_t)k];
    breach_idx v = breach_idmap_find(&mp->node, id);
    if (v < 0) {
      r->line = ents->line[i];
      return fail(r, "%s %" PRId64 " references unknown node %" PRId64, what,
                  ents->id[i], id);
    }
    out[k] = v;
  }
  return BREACH_OK;
}

static int build_maps(struct reader *r, struct maps *mp)
{
  int64_t dup;
  int rc = breach_idmap_build(r->ctx, &mp->node, r->node_id, r->n_nodes, &dup);
  if (rc == BREACH_ERR_INPUT)
    return BREACH_ERROR(r->ctx, rc, "%s: Nodes: node %" PRId64 " is defined "
                        "twice", r->name, dup);
  BREACH_CALL(rc);
  rc = breach_idmap_build(r->ctx, &mp->elem, r->elems.id, r->elems.n, &dup);
  if (rc == BREACH_ERR_INPUT)
    return BREACH_ERROR(r->ctx, rc, "%s: Elements: element %" PRId64 " is "
                        "defined twice", r->name, dup);
  BREACH_CALL(rc);
  rc = breach_idmap_build(r->ctx, &mp->cond, r->conds.id, r->conds.n, &dup);
  if (rc == BREACH_ERR_INPUT)
    return BREACH_ERROR(r->ctx, rc, "%s: Conditions: condition %" PRId64 " is "
                        "defined twice", r->name, dup);
  return rc;
}

static int resolve(struct reader *r, struct maps *mp, struct breach_mesh_raw *raw)
{
  if (r->elem_dim == 0)
    return BREACH_ERROR(r->ctx, BREACH_ERR_INPUT, "%s: no Elements block with "
                        "triangles or tetrahedra", r->name);
  const int dim = r->elem_dim, nv = dim + 1;
  BREACH_CALL(build_maps(r, mp));
  raw->dim = dim;
  raw->n_nodes = (breach_idx)r->n_nodes;
  raw->xyz = r->xyz;
  raw->node_id = r->node_id;
  r->xyz = NULL;
  r->node_id = NULL;
  raw->n_elems = (breach_idx)r->elems.n;
  raw->elem = breach_calloc(r->ctx, r->elems.n, (size_t)nv * sizeof *raw->elem);
  raw->elem_region = breach_calloc(r->ctx, r->elems.n, sizeof *raw->elem_region);
  raw->elem_id = breach_calloc(r->ctx, r->elems.n, sizeof *raw->elem_id);
  mp->cond_face = breach_calloc(r->ctx, r->conds.n, sizeof *mp->cond_face);
  if (!raw->elem || !raw->elem_region || !raw->elem_id || !mp->cond_face)
    return BREACH_ERR_NOMEM;
  r->block = "Elements";
  for (size_t i = 0; i < r->elems.n; i++) {
    raw->elem_id[i] = r->elems.id[i];
    BREACH_CALL(resolve_nodes(r, mp, &r->elems, i, nv, &raw->elem[i * (size_t)nv],
                              "element"));
  }
  /* faces: conditions of nv - 1 nodes, tagged below by their parts */
  size_t n_faces = 0;
  for (size_t i = 0; i < r->conds.n; i++) n_faces += r->conds.nvs[i] == dim;
  raw->face = breach_calloc(r->ctx, n_faces, (size_t)dim * sizeof *raw->face);
  raw->face_tag = breach_calloc(r->ctx, n_faces, sizeof *raw->face_tag);
  raw->face_id = breach_calloc(r->ctx, n_faces, sizeof *raw->face_id);
  if (!raw->face || !raw->face_tag || !raw->face_id) return BREACH_ERR_NOMEM;
  r->block = "Conditions";
  breach_idx nf = 0;
  for (size_t i = 0; i < r->conds.n; i++) {
    mp->cond_face[i] = -1;
    if (r->conds.nvs[i] != dim) continue;
    BREACH_CALL(resolve_nodes(r, mp, &r->conds, i, dim,
                              &raw->face[(size_t)nf * (size_t)dim], "condition"));
    raw->face_id[nf] = r->conds.id[i];
    mp->cond_face[i] = nf++;
  }
  raw->n_faces = nf;

  for (int k = 0; k < r->n_parts; k++) {
    struct part *p = &r->parts[k];
    int tag = k + 1;
    r->block = "SubModelPartElements";
    for (size_t i = 0; i < p->elems.n; i++) {
      breach_idx e = breach_idmap_find(&mp->elem, p->elems.id[i]);
      r->line = p->elems.line[i];
      if (e < 0)
        return fail(r, "sub-model part '%s' lists unknown element %" PRId64,
                    p->name, p->elems.id[i]);
      raw->elem_region[e] = tag;
    }
    r->block = "SubModelPartConditions";
    for (size_t i = 0; i < p->conds.n; i++) {
      breach_idx c = breach_idmap_find(&mp->cond, p->conds.id[i]);
      r->line = p->conds.line[i];
      if (c < 0)
        return fail(r, "sub-model part '%s' lists unknown condition %" PRId64,
                    p->name, p->conds.id[i]);
      if (mp->cond_face[c] >= 0) raw->face_tag[mp->cond_face[c]] = tag;
    }
    r->block = "SubModelPartNodes";
    for (size_t i = 0; i < p->nodes.n; i++) {
      r->line = p->nodes.line[i];
      if (breach_idmap_find(&mp->node, p->nodes.id[i]) < 0)
        return fail(r, "sub-model part '%s' lists unknown node %" PRId64,
                    p->name, p->nodes.id[i]);
    }
    if (p->elems.n) BREACH_CALL(add_group(r->ctx, raw, tag, dim, p->name));
    if (p->conds.n) BREACH_CALL(add_group(r->ctx, raw, tag, dim - 1, p->name));
    if (p->nodes.n && !p->elems.n && !p->conds.n) {
      BREACH_CALL(add_group(r->ctx, raw, tag, dim - 1, p->name));
      struct breach_mesh_node_set *s = breach_realloc(
          r->ctx, raw->node_sets, (size_t)raw->n_node_sets + 1, sizeof *s);
      if (!s) return BREACH_ERR_NOMEM;
      raw->node_sets = s;
      s = &s[raw->n_node_sets++];
      s->tag = tag;
      s->n = (breach_idx)p->nodes.n;
      s->node = breach_calloc(r->ctx, p->nodes.n, sizeof *s->node);
      if (!s->node) return BREACH_ERR_NOMEM;
      for (size_t i = 0; i < p->nodes.n; i++)
        s->node[i] = breach_idmap_find(&mp->node, p->nodes.id[i]);
    }
  }
  /* untagged conditions are not boundary groups: drop them */
  breach_idx kept = 0;
  for (breach_idx f = 0; f < raw->n_faces; f++) {
    if (raw->face_tag[f] == 0) continue;
    memmove(&raw->face[(size_t)kept * (size_t)dim], &raw->face[(size_t)f * (size_t)dim],
            (size_t)dim * sizeof *raw->face);
    raw->face_tag[kept] = raw->face_tag[f];
    raw->face_id[kept] = raw->face_id[f];
    kept++;
  }
  raw->n_faces = kept;
  r->block = NULL;
  return BREACH_OK;
}

static void entities_free(struct entities *e)
{
  free(e->id);
  free(e->node);
  free(e->line);
  free(e->nvs);
}

int breach_mesh_parse_mdpa(breach_ctx *ctx, const char *name,
                           const void *data, size_t len,
                           const struct breach_mesh_options *opts,
                           struct breach_mesh **mesh)
{
  *mesh = NULL;
  struct reader r = {
      .ctx = ctx,
      .name = name,
      .p = data,
      .end = (const char *)data + len,
  };
  struct breach_mesh_raw raw = {.name = name};
  struct maps mp = {0};
  int rc = read_blocks(&r);
  if (rc == BREACH_OK) rc = resolve(&r, &mp, &raw);
  if (rc == BREACH_OK) rc = breach_mesh_raw_build(ctx, &raw, opts, mesh);
  breach_idmap_free(&mp.node);
  breach_idmap_free(&mp.elem);
  breach_idmap_free(&mp.cond);
  free(mp.cond_face);
  breach_mesh_raw_free(&raw);
  free(r.node_id);
  free(r.xyz);
  entities_free(&r.elems);
  entities_free(&r.conds);
  for (int k = 0; k < r.n_parts; k++) {
    struct part *p = &r.parts[k];
    free(p->name);
    free(p->nodes.id);
    free(p->nodes.line);
    free(p->elems.id);
    free(p->elems.line);
    free(p->conds.id);
    free(p->conds.line);
  }
  free(r.parts);
  return rc;
}
