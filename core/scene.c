/* Scene files: YAML parsed with libyaml's event API into a tree whose every
 * node knows its file, line and column; scalar conversions with units; key
 * checks with suggestions for typos. */
#include "scene.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdalign.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <yaml.h>

#include "ctx.h"

/* Deepest nesting of maps and sequences accepted.  Real scenes stay below
 * ten; the bound keeps the tree walks' recursion shallow on hostile files. */
#define SCENE_MAX_DEPTH 64
/* Arena chunk size [bytes]: a typical scene fits in one or two. */
#define ARENA_CHUNK_BYTES 65536
/* Longest dotted section path named in "unknown key ... in <path>". */
#define SECTION_PATH_BYTES 256

struct arena_chunk {
  struct arena_chunk *next;
  size_t used, cap;
  alignas(max_align_t) unsigned char data[];
};

struct breach_snode {
  enum breach_snode_kind kind;
  bool used;     /* the entry this node is the value of was asked for */
  bool selector; /* the value of the key that names a plugin (`law:`) */
  int line, col; /* 1-based */
  const char *where;
  const char *text;   /* scalars (NULL nodes too: "~", "") */
  size_t n;           /* entries of a map, items of a sequence */
  breach_snode **items;  /* map values, sequence items */
  breach_snode **keys;   /* map keys, scalars */
  breach_snode *next;    /* collection being parsed: keys and values in turn */
};

struct breach_scene {
  struct arena_chunk *arena;
  breach_snode *root;
  const char *name;
  const char *dir;
  bool labelled; /* every node's location is `name` (no line, no column) */
};

static void *arena_alloc(breach_ctx *ctx, breach_scene *s, size_t bytes)
{
  const size_t align = alignof(max_align_t);
  bytes = (bytes + align - 1) / align * align;
  struct arena_chunk *c = s->arena;
  if (!c || c->cap - c->used < bytes) {
    size_t cap = bytes > ARENA_CHUNK_BYTES ? bytes : ARENA_CHUNK_BYTES;
    c = breach_calloc(ctx, 1, sizeof *c + cap);
    if (!c) return NULL;
    c->cap = cap;
    c->next = s->arena;
    s->arena = c;
  }
  void *p = c->data + c->used;
  c->used += bytes;
  return p;
}

static char *arena_strndup(breach_ctx *ctx, breach_scene *s, const char *t,
                           size_t len)
{
  char *d = arena_alloc(ctx, s, len + 1);
  if (!d) return NULL;
  memcpy(d, t, len);
  d[len] = '\0';
  return d;
}

void breach_scene_destroy(breach_scene **pscene)
{
  breach_scene *s = *pscene;
  if (!s) return;
  for (struct arena_chunk *c = s->arena, *next; c; c = next) {
    next = c->next;
    free(c);
  }
  free(s);
  *pscene = NULL;
}

/* ------------------------------------------------------------------------ */
/* Building the tree from libyaml events. */

struct frame {
  breach_snode *node;
  breach_snode *head, *tail; /* children in order (maps: key, value, ...) */
  size_t count;              /* children so far */
};

struct builder {
  breach_ctx *ctx;
  breach_scene *scene;
  const char *text;
  size_t len;
  struct frame stack[SCENE_MAX_DEPTH];
  int depth;
  int documents;
};

static breach_snode *node_new(struct builder *b, enum breach_snode_kind kind,
                              const yaml_mark_t *mark)
{
  breach_snode *n = arena_alloc(b->ctx, b->scene, sizeof *n);
  if (!n) return NULL;
  memset(n, 0, sizeof *n);
  n->kind = kind;
  n->line = (int)(mark->line < INT_MAX ? mark->line + 1 : INT_MAX);
  n->col = (int)(mark->column < INT_MAX ? mark->column + 1 : INT_MAX);
  if (b->scene->labelled) {
    n->where = b->scene->name;
    return n;
  }
  int len = snprintf(NULL, 0, "%s:%d:%d", b->scene->name, n->line, n->col);
  char *where = arena_alloc(b->ctx, b->scene, (size_t)len + 1);
  if (!where) return NULL;
  snprintf(where, (size_t)len + 1, "%s:%d:%d", b->scene->name, n->line, n->col);
  n->where = where;
  return n;
}

/* YAML's plain null scalars; a quoted "null" is a string. */
static bool plain_null(const char *t)
{
  return t[0] == '\0' || strcmp(t, "~") == 0 || strcmp(t, "null") == 0 ||
         strcmp(t, "Null") == 0 || strcmp(t, "NULL") == 0;
}

struct key_ref {
  const char *text;
  size_t index;
};

static int key_ref_cmp(const void *a, const void *b)
{
  const struct key_ref *x = a, *y = b;
  int c = strcmp(x->text, y->text);
  if (c) return c;
  return x->index < y->index ? -1 : x->index > y->index;
}

/* Duplicate keys are found by sorting, so that a hostile map with many keys
 * costs n log n, not n^2.  The duplicate reported is the earliest second
 * occurrence in the file. */
static int check_duplicates(struct builder *b, const breach_snode *map)
{
  if (map->n < 2) return BREACH_OK;
  struct key_ref *refs = breach_calloc(b->ctx, map->n, sizeof *refs);
  if (!refs) return BREACH_ERR_NOMEM;
  for (size_t i = 0; i < map->n; i++) refs[i] = (struct key_ref){map->keys[i]->text, i};
  qsort(refs, map->n, sizeof *refs, key_ref_cmp);
  size_t dup = SIZE_MAX, first = 0;
  for (size_t i = 1; i < map->n; i++) {
    if (strcmp(refs[i].text, refs[i - 1].text) != 0) continue;
    size_t j = i;
    while (j > 0 && strcmp(refs[j - 1].text, refs[i].text) == 0) j--;
    if (refs[i].index < dup) {
      dup = refs[i].index;
      first = refs[j].index;
    }
  }
  free(refs);
  if (dup == SIZE_MAX) return BREACH_OK;
  const breach_snode *k = map->keys[dup], *f = map->keys[first];
  return BREACH_ERROR(b->ctx, BREACH_ERR_INPUT,
                      "%s: duplicate key '%s' (first at %d:%d)", k->where,
                      k->text, f->line, f->col);
}

/* A collection is complete: move its children from the list to arrays. */
static int finish_collection(struct builder *b, struct frame *f)
{
  breach_snode *n = f->node;
  bool map = n->kind == BREACH_SNODE_MAP;
  n->n = map ? f->count / 2 : f->count;
  n->items = arena_alloc(b->ctx, b->scene, (n->n ? n->n : 1) * sizeof *n->items);
  if (!n->items) return BREACH_ERR_NOMEM;
  if (map) {
    n->keys = arena_alloc(b->ctx, b->scene, (n->n ? n->n : 1) * sizeof *n->keys);
    if (!n->keys) return BREACH_ERR_NOMEM;
  }
  breach_snode *c = f->head;
  for (size_t i = 0; i < n->n; i++) {
    if (map) {
      n->keys[i] = c;
      c = c->next;
    }
    n->items[i] = c;
    c = c->next;
  }
  return map ? check_duplicates(b, n) : BREACH_OK;
}

static int attach(struct builder *b, breach_snode *n)
{
  if (b->depth == 0) {
    b->scene->root = n;
    return BREACH_OK;
  }
  struct frame *f = &b->stack[b->depth - 1];
  if (f->node->kind == BREACH_SNODE_MAP && f->count % 2 == 0) {
    BREACH_CHECK(n->kind == BREACH_SNODE_SCALAR || n->kind == BREACH_SNODE_NULL,
                 b->ctx, BREACH_ERR_INPUT, "%s: a key must be a plain name, "
                 "not a map or a sequence", n->where);
    BREACH_CHECK(n->text[0] != '\0', b->ctx, BREACH_ERR_INPUT,
                 "%s: empty key", n->where);
    n->kind = BREACH_SNODE_SCALAR;
  }
  if (f->tail)
    f->tail->next = n;
  else
    f->head = n;
  f->tail = n;
  f->count++;
  return BREACH_OK;
}

static int refuse_anchor(struct builder *b, const yaml_char_t *anchor,
                         const yaml_mark_t *mark)
{
  BREACH_CHECK(!anchor, b->ctx, BREACH_ERR_INPUT,
               "%s:%zu:%zu: YAML anchors and aliases are not supported; write "
               "the value out", b->scene->name, mark->line + 1,
               mark->column + 1);
  return BREACH_OK;
}

static int on_scalar(struct builder *b, const yaml_event_t *ev)
{
  BREACH_CALL(refuse_anchor(b, ev->data.scalar.anchor, &ev->start_mark));
  const char *value = (const char *)ev->data.scalar.value;
  size_t len = ev->data.scalar.length;
  BREACH_CHECK(memchr(value, '\0', len) == NULL, b->ctx, BREACH_ERR_INPUT,
               "%s:%zu:%zu: value contains a NUL character", b->scene->name,
               ev->start_mark.line + 1, ev->start_mark.column + 1);
  breach_snode *n = node_new(b, BREACH_SNODE_SCALAR, &ev->start_mark);
  if (!n) return BREACH_ERR_NOMEM;
  char *text = arena_strndup(b->ctx, b->scene, value, len);
  if (!text) return BREACH_ERR_NOMEM;
  n->text = text;
  if (ev->data.scalar.style == YAML_PLAIN_SCALAR_STYLE && plain_null(text))
    n->kind = BREACH_SNODE_NULL;
  return attach(b, n);
}

static int on_start(struct builder *b, const yaml_event_t *ev,
                    enum breach_snode_kind kind)
{
  const yaml_char_t *anchor = kind == BREACH_SNODE_MAP
                                  ? ev->data.mapping_start.anchor
                                  : ev->data.sequence_start.anchor;
  BREACH_CALL(refuse_anchor(b, anchor, &ev->start_mark));
  breach_snode *n = node_new(b, kind, &ev->start_mark);
  if (!n) return BREACH_ERR_NOMEM;
  BREACH_CALL(attach(b, n));
  BREACH_CHECK(b->depth < SCENE_MAX_DEPTH, b->ctx, BREACH_ERR_INPUT,
               "%s: nesting deeper than %d levels", n->where, SCENE_MAX_DEPTH);
  b->stack[b->depth++] = (struct frame){n, NULL, NULL, 0};
  return BREACH_OK;
}

static int on_end(struct builder *b)
{
  struct frame *f = &b->stack[--b->depth];
  return finish_collection(b, f);
}

/* Line and column of a byte offset, for reader errors that carry only the
 * offset. */
static void offset_position(const char *text, size_t len, size_t offset,
                            size_t *line, size_t *col)
{
  *line = 1;
  *col = 1;
  for (size_t i = 0; i < offset && i < len; i++) {
    if (text[i] == '\n') {
      ++*line;
      *col = 1;
    } else {
      ++*col;
    }
  }
}

static int yaml_failure(struct builder *b, const yaml_parser_t *p)
{
  if (p->error == YAML_MEMORY_ERROR)
    return BREACH_ERROR(b->ctx, BREACH_ERR_NOMEM, "%s: out of memory while "
                        "parsing YAML", b->scene->name);
  const char *problem = p->problem ? p->problem : "malformed input";
  if (p->error == YAML_READER_ERROR) {
    size_t line, col;
    offset_position(b->text, b->len, p->problem_offset, &line, &col);
    if (p->problem_value >= 0)
      return BREACH_ERROR(b->ctx, BREACH_ERR_INPUT, "%s:%zu:%zu: YAML syntax "
                          "error: %s (byte 0x%02x)", b->scene->name, line, col,
                          problem, (unsigned)p->problem_value);
    return BREACH_ERROR(b->ctx, BREACH_ERR_INPUT, "%s:%zu:%zu: YAML syntax "
                        "error: %s", b->scene->name, line, col, problem);
  }
  size_t line = p->problem_mark.line + 1, col = p->problem_mark.column + 1;
  if (p->context)
    return BREACH_ERROR(b->ctx, BREACH_ERR_INPUT, "%s:%zu:%zu: YAML syntax "
                        "error: %s (%s at %zu:%zu)", b->scene->name, line, col,
                        problem, p->context, p->context_mark.line + 1,
                        p->context_mark.column + 1);
  return BREACH_ERROR(b->ctx, BREACH_ERR_INPUT, "%s:%zu:%zu: YAML syntax "
                      "error: %s", b->scene->name, line, col, problem);
}

static int on_event(struct builder *b, const yaml_event_t *ev)
{
  switch (ev->type) {
  case YAML_DOCUMENT_START_EVENT:
    BREACH_CHECK(b->documents == 0, b->ctx, BREACH_ERR_INPUT,
                 "%s:%zu:%zu: a scene holds one YAML document; this is a "
                 "second one", b->scene->name, ev->start_mark.line + 1,
                 ev->start_mark.column + 1);
    b->documents++;
    return BREACH_OK;
  case YAML_ALIAS_EVENT:
    return refuse_anchor(b, ev->data.alias.anchor, &ev->start_mark);
  case YAML_SCALAR_EVENT:
    return on_scalar(b, ev);
  case YAML_SEQUENCE_START_EVENT:
    return on_start(b, ev, BREACH_SNODE_SEQ);
  case YAML_MAPPING_START_EVENT:
    return on_start(b, ev, BREACH_SNODE_MAP);
  case YAML_SEQUENCE_END_EVENT:
  case YAML_MAPPING_END_EVENT:
    return on_end(b);
  default:
    return BREACH_OK;
  }
}

static int build(struct builder *b)
{
  yaml_parser_t parser;
  if (!yaml_parser_initialize(&parser))
    return BREACH_ERROR(b->ctx, BREACH_ERR_NOMEM, "%s: cannot initialise the "
                        "YAML parser", b->scene->name);
  yaml_parser_set_input_string(&parser, (const unsigned char *)b->text, b->len);
  int rc = BREACH_OK;
  for (bool done = false; !done && rc == BREACH_OK;) {
    yaml_event_t ev;
    if (!yaml_parser_parse(&parser, &ev)) {
      rc = yaml_failure(b, &parser);
      break;
    }
    done = ev.type == YAML_STREAM_END_EVENT;
    rc = on_event(b, &ev);
    yaml_event_delete(&ev);
  }
  yaml_parser_delete(&parser);
  if (rc == BREACH_OK && !b->scene->root) {
    /* an empty file: an empty document */
    yaml_mark_t start = {0, 0, 0};
    b->scene->root = node_new(b, BREACH_SNODE_NULL, &start);
    if (!b->scene->root) return BREACH_ERR_NOMEM;
    b->scene->root->text = "";
  }
  return rc;
}

static int scene_new(breach_ctx *ctx, const char *name, breach_scene **out)
{
  breach_scene *s = breach_calloc(ctx, 1, sizeof *s);
  if (!s) return BREACH_ERR_NOMEM;
  *out = s;
  size_t len = strlen(name);
  char *copy = arena_strndup(ctx, s, name, len);
  if (!copy) return BREACH_ERR_NOMEM;
  s->name = copy;
  const char *slash = strrchr(name, '/');
  if (!slash)
    s->dir = ".";
  else if (slash == name)
    s->dir = "/";
  else
    s->dir = arena_strndup(ctx, s, name, (size_t)(slash - name));
  return s->dir ? BREACH_OK : BREACH_ERR_NOMEM;
}

static int parse_text(breach_ctx *ctx, const char *name, bool labelled,
                      const char *text, size_t len, breach_scene **scene)
{
  *scene = NULL;
  breach_scene *s = NULL;
  int rc = scene_new(ctx, name, &s);
  if (rc == BREACH_OK) {
    s->dir = ".";
    s->labelled = labelled;
    struct builder b = {.ctx = ctx, .scene = s, .text = text, .len = len};
    rc = build(&b);
  }
  if (rc != BREACH_OK) {
    breach_scene_destroy(&s);
    return rc;
  }
  *scene = s;
  return BREACH_OK;
}

int breach_scene_parse(breach_ctx *ctx, const char *name, const char *text,
                       size_t len, breach_scene **scene)
{
  return parse_text(ctx, name, false, text, len, scene);
}

int breach_scene_parse_labelled(breach_ctx *ctx, const char *label,
                                const char *text, size_t len,
                                breach_scene **scene)
{
  return parse_text(ctx, label, true, text, len, scene);
}

/* The whole file in memory, NUL-terminated. */
static int read_file(breach_ctx *ctx, const char *path, char **text,
                     size_t *len)
{
  *text = NULL;
  FILE *f = fopen(path, "rb");
  BREACH_CHECK(f, ctx, BREACH_ERR_IO, "cannot read scene '%s': %s", path,
               strerror(errno));
  size_t cap = 4096, n = 0;
  char *buf = breach_calloc(ctx, cap, 1);
  int rc = buf ? BREACH_OK : BREACH_ERR_NOMEM;
  while (rc == BREACH_OK) {
    if (cap - n < 2) {
      char *bigger = breach_realloc(ctx, buf, cap, 2);
      if (!bigger) {
        rc = BREACH_ERR_NOMEM;
        break;
      }
      buf = bigger;
      cap *= 2;
    }
    size_t got = fread(buf + n, 1, cap - n - 1, f);
    n += got;
    if (got == 0) {
      if (ferror(f))
        rc = BREACH_ERROR(ctx, BREACH_ERR_IO, "cannot read scene '%s': %s",
                          path, strerror(errno));
      break;
    }
  }
  fclose(f);
  if (rc != BREACH_OK) {
    free(buf);
    return rc;
  }
  buf[n] = '\0';
  *text = buf;
  *len = n;
  return BREACH_OK;
}

int breach_scene_load(breach_ctx *ctx, const char *path, breach_scene **scene)
{
  *scene = NULL;
  char *text = NULL;
  size_t len = 0;
  BREACH_CALL(read_file(ctx, path, &text, &len));
  breach_scene *s = NULL;
  int rc = scene_new(ctx, path, &s);
  if (rc == BREACH_OK) {
    struct builder b = {.ctx = ctx, .scene = s, .text = text, .len = len};
    rc = build(&b);
  }
  free(text);
  if (rc != BREACH_OK) {
    breach_scene_destroy(&s);
    return rc;
  }
  *scene = s;
  return BREACH_OK;
}

const breach_snode *breach_scene_root(const breach_scene *scene)
{
  return scene ? scene->root : NULL;
}

const char *breach_scene_dir(const breach_scene *scene)
{
  return scene ? scene->dir : ".";
}

/* ------------------------------------------------------------------------ */
/* Tree access.  Nodes are created mutable and only handed out as const, so
 * marking an entry as used through a const pointer is well defined. */

enum breach_snode_kind breach_snode_kind(const breach_snode *n)
{
  return n ? n->kind : BREACH_SNODE_NULL;
}

size_t breach_snode_size(const breach_snode *n)
{
  return n && (n->kind == BREACH_SNODE_MAP || n->kind == BREACH_SNODE_SEQ)
             ? n->n
             : 0;
}

/* A map entry read by position counts as used: a reader that walks a map
 * sees every key and answers for them. */
const breach_snode *breach_snode_at(const breach_snode *n, size_t i)
{
  if (i >= breach_snode_size(n)) return NULL;
  breach_snode *c = n->items[i];
  if (n->kind == BREACH_SNODE_MAP) c->used = true;
  return c;
}

const char *breach_snode_key(const breach_snode *n, size_t i)
{
  if (!n || n->kind != BREACH_SNODE_MAP || i >= n->n) return NULL;
  return n->keys[i]->text;
}

const breach_snode *breach_snode_get(const breach_snode *map, const char *key)
{
  if (!map || map->kind != BREACH_SNODE_MAP || !key) return NULL;
  for (size_t i = 0; i < map->n; i++) {
    if (strcmp(map->keys[i]->text, key) == 0) {
      map->items[i]->used = true;
      return map->items[i];
    }
  }
  return NULL;
}

const char *breach_snode_text(const breach_snode *n)
{
  return n && n->kind == BREACH_SNODE_SCALAR ? n->text : NULL;
}

const char *breach_snode_where(const breach_snode *n)
{
  return n ? n->where : "(no location)";
}

int breach_snode_plugin_name(breach_ctx *ctx, const breach_snode *node,
                             const char **name)
{
  *name = NULL;
  BREACH_CHECK(node, ctx, BREACH_ERR_ARG, "no plugin given");
  if (node->kind == BREACH_SNODE_SCALAR) {
    *name = node->text;
    return BREACH_OK;
  }
  BREACH_CHECK(node->kind == BREACH_SNODE_MAP, ctx, BREACH_ERR_INPUT,
               "%s: expected a plugin name or a map with 'law: <name>'",
               node->where);
  static const char *const selectors[] = {"law", "plugin", "name"};
  for (size_t k = 0; k < sizeof selectors / sizeof selectors[0]; k++) {
    breach_snode *v = (breach_snode *)breach_snode_get(node, selectors[k]);
    if (!v) continue;
    BREACH_CHECK(v->kind == BREACH_SNODE_SCALAR, ctx, BREACH_ERR_INPUT,
                 "%s: expected a plugin name after '%s:'", v->where,
                 selectors[k]);
    v->selector = true;
    *name = v->text;
    return BREACH_OK;
  }
  return BREACH_ERROR(ctx, BREACH_ERR_INPUT, "%s: this map does not say which "
                      "plugin it is: add 'law: <name>'", node->where);
}

const breach_snode *breach_snode_key_node(const breach_snode *map, size_t i)
{
  if (!map || map->kind != BREACH_SNODE_MAP || i >= map->n) return NULL;
  return map->keys[i];
}

bool breach_snode_is_selector(const breach_snode *value)
{
  return value && value->selector;
}

/* ------------------------------------------------------------------------ */
/* Scalar conversions. */

static const char *kind_phrase(const breach_snode *n)
{
  switch (breach_snode_kind(n)) {
  case BREACH_SNODE_MAP:
    return "a map";
  case BREACH_SNODE_SEQ:
    return "a sequence";
  case BREACH_SNODE_NULL:
    return "nothing";
  case BREACH_SNODE_SCALAR:
    break;
  }
  return "a value";
}

/* YAML 1.1 spellings of infinity and not-a-number, which strtod does not
 * know but a user may write. */
static bool yaml_nonfinite(const char *t)
{
  if (*t == '+' || *t == '-') t++;
  return strcasecmp(t, ".inf") == 0 || strcasecmp(t, ".nan") == 0;
}

int breach_snode_double(breach_ctx *ctx, const breach_snode *n,
                        const char *unit, double *out)
{
  BREACH_CHECK(n, ctx, BREACH_ERR_ARG, "no value given");
  BREACH_CHECK(n->kind == BREACH_SNODE_SCALAR, ctx, BREACH_ERR_INPUT,
               "%s: expected a number, got %s", n->where, kind_phrase(n));
  const char *t = n->text;
  char *end;
  errno = 0;
  double v = strtod(t, &end);
  BREACH_CHECK(!yaml_nonfinite(t), ctx, BREACH_ERR_INPUT,
               "%s: '%s' is not a finite number", n->where, t);
  BREACH_CHECK(end != t && !isspace((unsigned char)*t), ctx, BREACH_ERR_INPUT,
               "%s: expected a number, got '%s'", n->where, t);
  BREACH_CHECK(isfinite(v), ctx, BREACH_ERR_INPUT,
               "%s: '%s' is not a finite number", n->where, t);
  while (*end == ' ' || *end == '\t') end++;
  if (*end) {
    BREACH_CHECK(unit, ctx, BREACH_ERR_INPUT, "%s: expected a plain number, "
                 "got '%s'", n->where, t);
    double factor;
    if (breach_unit_factor(ctx, end, unit, &factor) != BREACH_OK) {
      char why[512];
      snprintf(why, sizeof why, "%s", breach_error_message(ctx));
      int code = breach_error_code(ctx);
      return BREACH_ERROR(ctx, code, "%s: %s", n->where, why);
    }
    v *= factor;
    BREACH_CHECK(isfinite(v), ctx, BREACH_ERR_INPUT, "%s: '%s' in %s is not "
                 "a finite number", n->where, t, unit);
  }
  *out = v;
  return BREACH_OK;
}

int breach_snode_int(breach_ctx *ctx, const breach_snode *n, long *out)
{
  BREACH_CHECK(n, ctx, BREACH_ERR_ARG, "no value given");
  BREACH_CHECK(n->kind == BREACH_SNODE_SCALAR, ctx, BREACH_ERR_INPUT,
               "%s: expected an integer, got %s", n->where, kind_phrase(n));
  const char *t = n->text;
  char *end;
  errno = 0;
  long v = strtol(t, &end, 10);
  BREACH_CHECK(end != t && *end == '\0' && !isspace((unsigned char)*t), ctx,
               BREACH_ERR_INPUT, "%s: expected an integer, got '%s'", n->where,
               t);
  BREACH_CHECK(errno != ERANGE, ctx, BREACH_ERR_INPUT,
               "%s: integer '%s' is too large", n->where, t);
  *out = v;
  return BREACH_OK;
}

int breach_snode_bool(breach_ctx *ctx, const breach_snode *n, bool *out)
{
  static const char *const yes[] = {"true", "yes", "on"};
  static const char *const no[] = {"false", "no", "off"};
  BREACH_CHECK(n, ctx, BREACH_ERR_ARG, "no value given");
  BREACH_CHECK(n->kind == BREACH_SNODE_SCALAR, ctx, BREACH_ERR_INPUT,
               "%s: expected true or false, got %s", n->where, kind_phrase(n));
  for (size_t i = 0; i < sizeof yes / sizeof yes[0]; i++) {
    if (strcasecmp(n->text, yes[i]) == 0) {
      *out = true;
      return BREACH_OK;
    }
    if (strcasecmp(n->text, no[i]) == 0) {
      *out = false;
      return BREACH_OK;
    }
  }
  return BREACH_ERROR(ctx, BREACH_ERR_INPUT, "%s: expected true or false, got "
                      "'%s'", n->where, n->text);
}

int breach_snode_doubles(breach_ctx *ctx, const breach_snode *n,
                         const char *unit, double *out, size_t max,
                         size_t *len)
{
  *len = 0;
  BREACH_CHECK(n, ctx, BREACH_ERR_ARG, "no value given");
  BREACH_CHECK(n->kind == BREACH_SNODE_SEQ, ctx, BREACH_ERR_INPUT,
               "%s: expected a list of numbers [a, b, ...], got %s", n->where,
               n->kind == BREACH_SNODE_SCALAR ? "a single value" : kind_phrase(n));
  BREACH_CHECK(n->n <= max, ctx, BREACH_ERR_INPUT, "%s: expected at most %zu "
               "numbers, got %zu", n->where, max, n->n);
  for (size_t i = 0; i < n->n; i++)
    BREACH_CALL(breach_snode_double(ctx, n->items[i], unit, &out[i]));
  *len = n->n;
  return BREACH_OK;
}

/* ------------------------------------------------------------------------ */
/* Key checks and suggestions. */

static int unknown_key(breach_ctx *ctx, const breach_snode *key,
                       const char *section, const char *suggestion)
{
  char in[SECTION_PATH_BYTES + 8] = "";
  if (section && *section) snprintf(in, sizeof in, " in %s", section);
  if (suggestion)
    return BREACH_ERROR(ctx, BREACH_ERR_INPUT, "%s: unknown key '%s'%s (did "
                        "you mean '%s'?)", key->where, key->text, in,
                        suggestion);
  return BREACH_ERROR(ctx, BREACH_ERR_INPUT, "%s: unknown key '%s'%s",
                      key->where, key->text, in);
}

int breach_snode_check_keys(breach_ctx *ctx, const breach_snode *map,
                            const char *const *keys, const char *section)
{
  if (!map || map->kind == BREACH_SNODE_NULL) return BREACH_OK;
  BREACH_CHECK(map->kind == BREACH_SNODE_MAP, ctx, BREACH_ERR_INPUT,
               "%s: expected a map%s%s, got %s", map->where,
               section ? " for " : "", section ? section : "",
               map->kind == BREACH_SNODE_SCALAR ? "a single value"
                                                : kind_phrase(map));
  size_t nkeys = 0;
  while (keys[nkeys]) nkeys++;
  for (size_t i = 0; i < map->n; i++) {
    if (map->items[i]->selector) continue;
    const char *k = map->keys[i]->text;
    bool known = false;
    for (size_t j = 0; j < nkeys && !known; j++) known = strcmp(k, keys[j]) == 0;
    if (!known)
      return unknown_key(ctx, map->keys[i], section,
                         breach_suggest(k, keys, nkeys));
  }
  return BREACH_OK;
}

/* The first unused entry below n; `path` names n ("" at the top).  Depth is
 * bounded by SCENE_MAX_DEPTH, so the recursion is too. */
static int check_unused(breach_ctx *ctx, const breach_snode *n,
                        const char *path)
{
  char sub[SECTION_PATH_BYTES];
  if (n->kind == BREACH_SNODE_SEQ) {
    for (size_t i = 0; i < n->n; i++) {
      snprintf(sub, sizeof sub, "%s[%zu]", path, i);
      BREACH_CALL(check_unused(ctx, n->items[i], sub));
    }
  }
  if (n->kind != BREACH_SNODE_MAP) return BREACH_OK;
  for (size_t i = 0; i < n->n; i++) {
    if (n->items[i]->used) continue;
    /* the keys somebody did ask for are the ones a typo was meant as */
    const char **known = breach_calloc(ctx, n->n, sizeof *known);
    if (!known) return BREACH_ERR_NOMEM;
    size_t nknown = 0;
    for (size_t j = 0; j < n->n; j++)
      if (n->items[j]->used && !n->items[j]->selector)
        known[nknown++] = n->keys[j]->text;
    const char *suggestion = breach_suggest(n->keys[i]->text, known, nknown);
    int rc = unknown_key(ctx, n->keys[i], path, suggestion);
    free(known);
    return rc;
  }
  for (size_t i = 0; i < n->n; i++) {
    snprintf(sub, sizeof sub, "%s%s%s", path, *path ? "." : "",
             n->keys[i]->text);
    BREACH_CALL(check_unused(ctx, n->items[i], sub));
  }
  return BREACH_OK;
}

int breach_scene_check_unused(breach_ctx *ctx, const breach_scene *scene)
{
  if (!scene || !scene->root) return BREACH_OK;
  return check_unused(ctx, scene->root, "");
}
