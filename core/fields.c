/* Field registry: declarations merged by name, storage, history, rollback,
 * particle resizing, SUNDIALS views and non-finite traps. */
#include "fields.h"

#include "ctx.h"
#include "scene.h"

#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <nvector/nvector_serial.h>
#include <omp.h>

/* Longest field name: names become HDF5 dataset names and CSV column
 * headers, and appear in one-line messages. */
#define FIELD_NAME_MAX 63
/* Most components per entity: a 3D fourth-order tensor has 81; more is a
 * declaration mistake (probably a count passed for ncomp). */
#define FIELD_MAX_COMPONENTS 81
/* [particles] capacity reserved at allocation, so that the first seeding of
 * a small run does not reallocate. */
#define PARTICLE_INITIAL_CAPACITY 256
/* [values] below this size a parallel region costs more than the scan. */
#define SCAN_PARALLEL_MIN 65536
/* [values] the scan tests a block without branching (so it vectorises) and
 * looks for the index only in a block that holds a bad value. */
#define SCAN_BLOCK 1024

struct declaration {
  char *who;
  char *where;             /* scene location of the declarer's entry, or "" */
  int ncomp;               /* as declared: -1 for the mesh dimension */
  unsigned access;         /* this declarer's access bits */
};

struct breach_field {
  breach_fields *owner;
  char *name;
  char *unit;
  char *doc;
  char *declarers;         /* "fluid, pfem2" */
  struct declaration *decl;
  size_t n_decl;
  enum breach_loc loc;
  int ncomp;               /* resolved at allocate */
  bool vector;             /* declared with ncomp -1 */
  int history;
  unsigned access;          /* every declarer's bits combined */
  bool restore;            /* rollback restores it (see fields.h) */
  double *data;            /* (history + 1) slots of capacity * ncomp */
  double *backup;          /* see fields.h; NULL when nothing to undo */
};

/* The registry itself, or one plugin instance's view of it: a view maps
 * the names its plugin uses through the scene's bindings and records the
 * instance as the declarer. */
struct binding {
  char *from;              /* the plugin's name */
  char *to;                /* the scene's name */
  char *where;             /* location of the binding in the scene */
  bool used;
};

struct breach_fields {
  breach_ctx *ctx;
  breach_fields *root;     /* views: the registry; the registry: NULL */
  char *who;               /* views: the instance */
  char *where;             /* views: the instance's scene entry */
  struct binding *bind;
  size_t n_bind;
  breach_fields **views;   /* the registry: the views it owns */
  size_t n_views;
  breach_field **list;
  size_t n;
  bool allocated;
  bool in_step;            /* a begin_step awaits its rollback */
  int dim;
  breach_idx n_nodes;
  breach_idx n_elems;
  breach_idx n_particles;
  breach_idx cap_particles;
  breach_idx backup_particles; /* particle count at the last begin_step */
};

static const char *who_or_kernel(const char *who)
{
  return who && *who ? who : "kernel";
}

static const char *loc_phrase(enum breach_loc loc)
{
  switch (loc) {
  case BREACH_LOC_NODE: return "on nodes";
  case BREACH_LOC_ELEM: return "on elements";
  case BREACH_LOC_PARTICLE: return "on particles";
  }
  return "at an unknown location";
}

static const char *loc_entity(enum breach_loc loc)
{
  switch (loc) {
  case BREACH_LOC_NODE: return "node";
  case BREACH_LOC_ELEM: return "element";
  case BREACH_LOC_PARTICLE: return "particle";
  }
  return "entity";
}

/* "1 component", "3 components" */
static void ncomp_phrase(char *buf, size_t size, int ncomp)
{
  snprintf(buf, size, "%d component%s", ncomp, ncomp == 1 ? "" : "s");
}

int breach_fields_create(breach_ctx *ctx, breach_fields **fields)
{
  *fields = breach_calloc(ctx, 1, sizeof **fields);
  if (!*fields) return BREACH_ERR_NOMEM;
  (*fields)->ctx = ctx;
  return BREACH_OK;
}

static void field_free(breach_field *f)
{
  if (!f) return;
  free(f->name);
  free(f->unit);
  free(f->doc);
  free(f->declarers);
  for (size_t i = 0; i < f->n_decl; i++) {
    free(f->decl[i].who);
    free(f->decl[i].where);
  }
  free(f->decl);
  free(f->data);
  free(f->backup);
  free(f);
}

static void view_free(breach_fields *v)
{
  if (!v) return;
  for (size_t i = 0; i < v->n_bind; i++) {
    free(v->bind[i].from);
    free(v->bind[i].to);
    free(v->bind[i].where);
  }
  free(v->bind);
  free(v->who);
  free(v->where);
  free(v);
}

void breach_fields_destroy(breach_fields **fields)
{
  breach_fields *fs = *fields;
  if (!fs) return;
  for (size_t i = 0; i < fs->n_views; i++) view_free(fs->views[i]);
  free(fs->views);
  for (size_t i = 0; i < fs->n; i++) field_free(fs->list[i]);
  free(fs->list);
  free(fs);
  *fields = NULL;
}

static int check_name(breach_ctx *ctx, const char *name, const char *who)
{
  BREACH_CHECK(name && *name, ctx, BREACH_ERR_PLUGIN,
               "%s declares a field without a name", who);
  size_t len = strlen(name);
  bool ok = len <= FIELD_NAME_MAX && (isalpha((unsigned char)name[0]) ||
                                      name[0] == '_');
  for (size_t i = 0; ok && i < len; i++)
    ok = isalnum((unsigned char)name[i]) || name[i] == '_';
  BREACH_CHECK(ok, ctx, BREACH_ERR_PLUGIN,
               "%s declares field '%s': a field name is a letter or '_' "
               "followed by letters, digits or '_' (at most %d)", who, name,
               FIELD_NAME_MAX);
  return BREACH_OK;
}

static int add_declaration(breach_ctx *ctx, breach_field *f, const char *who,
                           const char *where, int ncomp, unsigned access)
{
  for (size_t i = 0; i < f->n_decl; i++)
    if (strcmp(f->decl[i].who, who) == 0) {
      if (f->decl[i].ncomp < 0) f->decl[i].ncomp = ncomp;
      /* a required read by one declaration wins over an optional one */
      unsigned optional = f->decl[i].access & access & BREACH_FIELD_OPTIONAL;
      f->decl[i].access = ((f->decl[i].access | access) &
                           ~(unsigned)BREACH_FIELD_OPTIONAL) | optional;
      return BREACH_OK;
    }
  struct declaration *d =
      breach_realloc(ctx, f->decl, f->n_decl + 1, sizeof *d);
  if (!d) return BREACH_ERR_NOMEM;
  f->decl = d;
  d[f->n_decl].who = breach_strdup(ctx, who);
  d[f->n_decl].where = breach_strdup(ctx, where ? where : "");
  if (!d[f->n_decl].who || !d[f->n_decl].where) {
    free(d[f->n_decl].who);
    free(d[f->n_decl].where);
    return BREACH_ERR_NOMEM;
  }
  d[f->n_decl].ncomp = ncomp;
  d[f->n_decl].access = access;
  f->n_decl++;

  size_t old = f->declarers ? strlen(f->declarers) : 0;
  char *s = breach_realloc(ctx, f->declarers, old + strlen(who) + 3, 1);
  if (!s) return BREACH_ERR_NOMEM;
  if (old)
    sprintf(s + old, ", %s", who);
  else
    strcpy(s, who);
  f->declarers = s;
  return BREACH_OK;
}

/* "scene.yaml:12:5: " for a declaration made from a scene entry, or "". */
static const char *where_prefix(char *buf, size_t size, const char *where)
{
  if (where && *where)
    snprintf(buf, size, "%s: ", where);
  else
    buf[0] = '\0';
  return buf;
}

/* The declaration that writes f, or NULL. */
static const struct declaration *writer_of(const breach_field *f)
{
  for (size_t i = 0; i < f->n_decl; i++)
    if (f->decl[i].access & BREACH_FIELD_WRITE) return &f->decl[i];
  return NULL;
}

static int merge(breach_fields *fs, breach_field *f,
                 const struct breach_field_spec *spec, const char *who,
                 const char *where)
{
  breach_ctx *ctx = fs->ctx;
  const struct declaration *first = &f->decl[0];
  char at[512];
  where_prefix(at, sizeof at, where);
  const struct declaration *w = writer_of(f);
  if (w && (spec->access & BREACH_FIELD_WRITE) && strcmp(w->who, who) != 0)
    return BREACH_ERROR(ctx, BREACH_ERR_PLUGIN, "%sfield '%s' has two "
                        "writers: %s and %s%s%s; a field has one writer (bind "
                        "one of them to another name with fields: {%s: "
                        "NEW_NAME})", at, f->name, who, w->who,
                        *w->where ? " at " : "", w->where, f->name);
  BREACH_CHECK(spec->loc == f->loc, ctx, BREACH_ERR_PLUGIN,
               "%sfield '%s': %s declares it %s, %s%s%s %s", at, f->name, who,
               loc_phrase(spec->loc), first->who,
               *first->where ? " at " : "", first->where, loc_phrase(f->loc));
  if (spec->ncomp >= 0) {
    for (size_t i = 0; i < f->n_decl; i++) {
      int other = f->decl[i].ncomp;
      if (other >= 0 && other != spec->ncomp) {
        char a[64], b[64];
        ncomp_phrase(a, sizeof a, other);
        ncomp_phrase(b, sizeof b, spec->ncomp);
        return BREACH_ERROR(ctx, BREACH_ERR_PLUGIN,
                            "%sfield '%s': %s declares %s, %s%s%s declares %s",
                            at, f->name, who, b, f->decl[i].who,
                            *f->decl[i].where ? " at " : "", f->decl[i].where,
                            a);
      }
    }
  }
  if (spec->unit && *spec->unit) {
    if (!f->unit || !*f->unit) {
      free(f->unit);
      f->unit = breach_strdup(ctx, spec->unit);
      if (!f->unit) return BREACH_ERR_NOMEM;
    } else {
      BREACH_CHECK(strcmp(f->unit, spec->unit) == 0, ctx, BREACH_ERR_PLUGIN,
                   "%sfield '%s': %s declares unit '%s', %s%s%s declares '%s'",
                   at, f->name, who, spec->unit, first->who,
                   *first->where ? " at " : "", first->where, f->unit);
    }
  }
  if ((!f->doc || !*f->doc) && spec->doc && *spec->doc) {
    free(f->doc);
    f->doc = breach_strdup(ctx, spec->doc);
    if (!f->doc) return BREACH_ERR_NOMEM;
  }
  if (spec->history > f->history) f->history = spec->history;
  f->access |= spec->access;
  if (spec->ncomp < 0) f->vector = true;
  return add_declaration(ctx, f, who, where, spec->ncomp, spec->access);
}

/* The name a view's plugin means by `name`: its binding, or itself. */
static const char *bound_name(breach_fields *view, const char *name,
                              bool mark)
{
  for (size_t i = 0; view && i < view->n_bind; i++)
    if (strcmp(view->bind[i].from, name) == 0) {
      if (mark) view->bind[i].used = true;
      return view->bind[i].to;
    }
  return name;
}

int breach_fields_declare_sized(breach_fields *fs,
                                const struct breach_field_spec *spec_given,
                                size_t spec_size, const char *who_in)
{
  breach_ctx *ctx = fs->ctx;
  /* a plugin built against an older minor passes a shorter declaration:
   * the members it does not know are zero */
  struct breach_field_spec full = {0};
  memcpy(&full, spec_given, spec_size < sizeof full ? spec_size : sizeof full);
  const char *where = NULL;
  if (fs->root) {
    /* a plugin's view: the scene's name for the field, the instance as the
     * declarer */
    full.name = spec_given->name ? bound_name(fs, spec_given->name, true) : NULL;
    who_in = fs->who;
    where = fs->where;
    fs = fs->root;
  }
  const struct breach_field_spec *spec = &full;
  const char *who = who_or_kernel(who_in);
  BREACH_CALL(check_name(ctx, spec->name, who));
  BREACH_CHECK(!fs->allocated, ctx, BREACH_ERR_PLUGIN,
               "%s declares field '%s' after the fields were allocated "
               "(declare fields in init)", who, spec->name);
  BREACH_CHECK(spec->loc == BREACH_LOC_NODE || spec->loc == BREACH_LOC_ELEM ||
               spec->loc == BREACH_LOC_PARTICLE, ctx, BREACH_ERR_PLUGIN,
               "%s declares field '%s' with unknown location %d", who,
               spec->name, (int)spec->loc);
  BREACH_CHECK(spec->ncomp == -1 ||
               (spec->ncomp >= 1 && spec->ncomp <= FIELD_MAX_COMPONENTS),
               ctx, BREACH_ERR_PLUGIN,
               "%s declares field '%s' with %d components (1 to %d, or -1 "
               "for the mesh dimension)", who, spec->name, spec->ncomp,
               FIELD_MAX_COMPONENTS);
  BREACH_CHECK(spec->history >= 0 && spec->history <= BREACH_FIELD_MAX_HISTORY,
               ctx, BREACH_ERR_PLUGIN,
               "%s declares field '%s' with history %d (0 to %d previous "
               "steps)", who, spec->name, spec->history,
               BREACH_FIELD_MAX_HISTORY);

  breach_field *f = breach_fields_find(fs, spec->name);
  if (f) return merge(fs, f, spec, who, where);

  breach_field **list = breach_realloc(ctx, fs->list, fs->n + 1, sizeof *list);
  if (!list) return BREACH_ERR_NOMEM;
  fs->list = list;
  f = breach_calloc(ctx, 1, sizeof *f);
  if (!f) return BREACH_ERR_NOMEM;
  f->owner = fs;
  f->loc = spec->loc;
  f->ncomp = spec->ncomp;
  f->vector = spec->ncomp < 0;
  f->history = spec->history;
  f->access = spec->access;
  f->name = breach_strdup(ctx, spec->name);
  f->unit = breach_strdup(ctx, spec->unit);
  f->doc = breach_strdup(ctx, spec->doc);
  if (!f->name || !f->unit || !f->doc ||
      add_declaration(ctx, f, who, where, spec->ncomp, spec->access) != 0) {
    field_free(f);
    return BREACH_ERR_NOMEM;
  }
  list[fs->n++] = f;
  return BREACH_OK;
}

breach_field *breach_fields_find(breach_fields *fs, const char *name)
{
  if (!fs || !name) return NULL;
  if (fs->root) {
    name = bound_name(fs, name, false);
    fs = fs->root;
  }
  for (size_t i = 0; i < fs->n; i++)
    if (strcmp(fs->list[i]->name, name) == 0) return fs->list[i];
  return NULL;
}

/* Entities a slot has room for. */
static breach_idx field_capacity(const breach_field *f)
{
  const breach_fields *fs = f->owner;
  switch (f->loc) {
  case BREACH_LOC_NODE: return fs->n_nodes;
  case BREACH_LOC_ELEM: return fs->n_elems;
  case BREACH_LOC_PARTICLE: return fs->cap_particles;
  }
  return 0;
}

static size_t slot_stride(const breach_field *f)
{
  return (size_t)field_capacity(f) * (size_t)f->ncomp;
}

/* Whether rollback restores a field: a STATE field, and every field a
 * plugin writes, except one its writer recomputes (RECOMPUTED) that no
 * other plugin reads (a pure output: a reader could otherwise see a
 * rejected attempt's values before the writer runs again). */
static bool restores(const breach_field *f)
{
  if (f->access & BREACH_FIELD_STATE) return true;
  const struct declaration *w = writer_of(f);
  if (!w) return false;
  if (!(w->access & BREACH_FIELD_RECOMPUTED)) return true;
  for (size_t i = 0; i < f->n_decl; i++)
    if (&f->decl[i] != w && (f->decl[i].access & BREACH_FIELD_READ)) return true;
  return false;
}

/* Particle fields whose values rollback restores. */
static bool particle_backed(const breach_field *f)
{
  return f->loc == BREACH_LOC_PARTICLE && (f->history > 0 || f->restore);
}

/* Values the backup buffer holds. */
static size_t backup_size(const breach_field *f)
{
  if (f->loc == BREACH_LOC_PARTICLE)
    return particle_backed(f) ? (size_t)(f->history + 1) * slot_stride(f) : 0;
  if (f->history > 0 || f->restore) return slot_stride(f);
  return 0;
}

int breach_fields_allocate(breach_fields *fs, breach_idx n_nodes,
                           breach_idx n_elems, int dim)
{
  breach_ctx *ctx = fs->ctx;
  BREACH_CHECK(!fs->allocated, ctx, BREACH_ERR_INTERNAL,
               "fields are already allocated");
  BREACH_CHECK(dim == 2 || dim == 3, ctx, BREACH_ERR_ARG,
               "fields: mesh dimension %d (2 or 3)", dim);
  BREACH_CHECK(n_nodes >= 0 && n_elems >= 0, ctx, BREACH_ERR_ARG,
               "fields: negative entity count (%ld nodes, %ld elements)",
               (long)n_nodes, (long)n_elems);
  for (size_t i = 0; i < fs->n; i++) {
    breach_field *f = fs->list[i];
    const struct declaration *fixed = NULL;
    for (size_t k = 0; k < f->n_decl && !fixed; k++)
      if (f->decl[k].ncomp >= 0) fixed = &f->decl[k];
    for (size_t k = 0; fixed && k < f->n_decl; k++)
      BREACH_CHECK(f->decl[k].ncomp >= 0 || fixed->ncomp == dim, ctx,
                   BREACH_ERR_PLUGIN,
                   "field '%s': %s declares %d component%s, %s declares a "
                   "vector (%d components in this %dD mesh)", f->name,
                   fixed->who, fixed->ncomp, fixed->ncomp == 1 ? "" : "s",
                   f->decl[k].who, dim, dim);
  }
  for (size_t i = 0; i < fs->n; i++) {
    breach_field *f = fs->list[i];
    f->ncomp = dim;
    for (size_t k = 0; k < f->n_decl; k++)
      if (f->decl[k].ncomp >= 0) f->ncomp = f->decl[k].ncomp;
  }
  fs->dim = dim;
  fs->n_nodes = n_nodes;
  fs->n_elems = n_elems;
  fs->n_particles = 0;
  fs->cap_particles = PARTICLE_INITIAL_CAPACITY;
  for (size_t i = 0; i < fs->n; i++) fs->list[i]->restore = restores(fs->list[i]);
  for (size_t i = 0; i < fs->n; i++) {
    breach_field *f = fs->list[i];
    f->data = breach_calloc(ctx, (size_t)(f->history + 1) * slot_stride(f),
                            sizeof(double));
    if (!f->data) return BREACH_ERR_NOMEM;
    size_t nb = backup_size(f);
    if (nb) {
      f->backup = breach_calloc(ctx, nb, sizeof(double));
      if (!f->backup) return BREACH_ERR_NOMEM;
    }
  }
  fs->allocated = true;
  return BREACH_OK;
}

bool breach_fields_allocated(const breach_fields *fs) { return fs->allocated; }
int breach_fields_dim(const breach_fields *fs) { return fs->dim; }
size_t breach_fields_count(const breach_fields *fs) { return fs->n; }

breach_field *breach_fields_at(breach_fields *fs, size_t i)
{
  return i < fs->n ? fs->list[i] : NULL;
}

double *breach_field_data(breach_field *f, int slot)
{
  if (!f || !f->data || slot < 0 || slot > f->history) return NULL;
  return f->data + (size_t)slot * slot_stride(f);
}

int breach_field_ncomp(const breach_field *f) { return f->ncomp; }

breach_idx breach_field_count(const breach_field *f)
{
  if (!f->owner->allocated) return 0;
  return f->loc == BREACH_LOC_PARTICLE ? f->owner->n_particles
                                       : field_capacity(f);
}

enum breach_loc breach_field_loc(const breach_field *f) { return f->loc; }
const char *breach_field_name(const breach_field *f) { return f->name; }
int breach_field_history(const breach_field *f) { return f->history; }
unsigned breach_field_access(const breach_field *f) { return f->access; }
const char *breach_field_unit(const breach_field *f) { return f->unit; }
const char *breach_field_doc(const breach_field *f) { return f->doc; }
bool breach_field_is_vector(const breach_field *f) { return f->vector; }
const char *breach_field_declarers(const breach_field *f)
{
  return f->declarers;
}

/* ------------------------------------------------------------------------ */
/* Particles */

breach_idx breach_fields_particle_count(const breach_fields *fs)
{
  if (fs->root) fs = fs->root;
  return fs->n_particles;
}

/* Move every particle field into blocks of new_cap particles per slot.
 * All blocks are allocated before any is replaced, so a failure leaves the
 * fields as they were. */
static int grow_particles(breach_fields *fs, breach_idx new_cap)
{
  breach_ctx *ctx = fs->ctx;
  double **blocks = breach_calloc(ctx, fs->n, sizeof *blocks);
  if (!blocks) return BREACH_ERR_NOMEM;
  int rc = BREACH_OK;
  for (size_t i = 0; i < fs->n && rc == 0; i++) {
    breach_field *f = fs->list[i];
    if (f->loc != BREACH_LOC_PARTICLE) continue;
    blocks[i] = breach_calloc(ctx, (size_t)(f->history + 1) *
                                       (size_t)new_cap * (size_t)f->ncomp,
                              sizeof(double));
    if (!blocks[i]) rc = BREACH_ERR_NOMEM;
  }
  for (size_t i = 0; i < fs->n && rc == 0; i++) {
    breach_field *f = fs->list[i];
    if (f->loc != BREACH_LOC_PARTICLE || !particle_backed(f)) continue;
    /* the packed backup keeps its prefix through realloc */
    double *b = breach_realloc(ctx, f->backup, (size_t)(f->history + 1) *
                                                   (size_t)new_cap *
                                                   (size_t)f->ncomp,
                               sizeof(double));
    if (!b) rc = BREACH_ERR_NOMEM;
    else f->backup = b;
  }
  if (rc) {
    for (size_t i = 0; i < fs->n; i++) free(blocks[i]);
    free(blocks);
    return rc;
  }
  for (size_t i = 0; i < fs->n; i++) {
    breach_field *f = fs->list[i];
    if (f->loc != BREACH_LOC_PARTICLE) continue;
    size_t old_stride = slot_stride(f);
    size_t new_stride = (size_t)new_cap * (size_t)f->ncomp;
    size_t used = (size_t)fs->n_particles * (size_t)f->ncomp;
    for (int k = 0; k <= f->history; k++)
      memcpy(blocks[i] + (size_t)k * new_stride,
             f->data + (size_t)k * old_stride, used * sizeof(double));
    free(f->data);
    f->data = blocks[i];
  }
  free(blocks);
  fs->cap_particles = new_cap;
  return BREACH_OK;
}

int breach_fields_resize_particles(breach_fields *fs, breach_idx n)
{
  if (fs->root) fs = fs->root;
  breach_ctx *ctx = fs->ctx;
  BREACH_CHECK(fs->allocated, ctx, BREACH_ERR_INTERNAL,
               "particles resized before the fields were allocated");
  BREACH_CHECK(n >= 0, ctx, BREACH_ERR_ARG,
               "particle count %ld is negative", (long)n);
  if (n > fs->cap_particles) {
    breach_idx cap = fs->cap_particles;
    /* doubling keeps the number of reallocations logarithmic */
    breach_idx grown = cap > INT32_MAX / 2 ? INT32_MAX : 2 * cap;
    BREACH_CALL(grow_particles(fs, n > grown ? n : grown));
  }
  if (n > fs->n_particles) {
    for (size_t i = 0; i < fs->n; i++) {
      breach_field *f = fs->list[i];
      if (f->loc != BREACH_LOC_PARTICLE) continue;
      size_t from = (size_t)fs->n_particles * (size_t)f->ncomp;
      size_t len = (size_t)(n - fs->n_particles) * (size_t)f->ncomp;
      for (int k = 0; k <= f->history; k++)
        memset(breach_field_data(f, k) + from, 0, len * sizeof(double));
    }
  }
  fs->n_particles = n;
  return BREACH_OK;
}

/* ------------------------------------------------------------------------ */
/* History */

int breach_fields_begin_step(breach_fields *fs)
{
  BREACH_CHECK(fs->allocated, fs->ctx, BREACH_ERR_INTERNAL,
               "fields: begin_step before allocation");
  for (size_t i = 0; i < fs->n; i++) {
    breach_field *f = fs->list[i];
    size_t stride = slot_stride(f);
    if (f->loc == BREACH_LOC_PARTICLE) {
      if (!particle_backed(f)) continue;
      size_t used = (size_t)fs->n_particles * (size_t)f->ncomp;
      for (int k = 0; k <= f->history; k++)
        memcpy(f->backup + (size_t)k * used, f->data + (size_t)k * stride,
               used * sizeof(double));
      for (int k = f->history; k >= 1; k--)
        memcpy(f->data + (size_t)k * stride, f->data + (size_t)(k - 1) * stride,
               used * sizeof(double));
    } else if (f->history > 0) {
      memcpy(f->backup, f->data + (size_t)f->history * stride,
             stride * sizeof(double));
      for (int k = f->history; k >= 1; k--)
        memcpy(f->data + (size_t)k * stride, f->data + (size_t)(k - 1) * stride,
               stride * sizeof(double));
    } else if (f->restore) {
      memcpy(f->backup, f->data, stride * sizeof(double));
    }
  }
  fs->backup_particles = fs->n_particles;
  fs->in_step = true;
  return BREACH_OK;
}

int breach_fields_rollback(breach_fields *fs)
{
  BREACH_CHECK(fs->in_step, fs->ctx, BREACH_ERR_INTERNAL,
               "fields: rollback without a step to undo");
  /* the capacity never shrinks, so the count at begin_step still fits */
  fs->n_particles = fs->backup_particles;
  for (size_t i = 0; i < fs->n; i++) {
    breach_field *f = fs->list[i];
    size_t stride = slot_stride(f);
    if (f->loc == BREACH_LOC_PARTICLE) {
      if (!particle_backed(f)) continue;
      size_t used = (size_t)fs->n_particles * (size_t)f->ncomp;
      for (int k = 0; k <= f->history; k++)
        memcpy(f->data + (size_t)k * stride, f->backup + (size_t)k * used,
               used * sizeof(double));
    } else if (f->history > 0) {
      for (int k = 1; k <= f->history; k++)
        memcpy(f->data + (size_t)(k - 1) * stride, f->data + (size_t)k * stride,
               stride * sizeof(double));
      memcpy(f->data + (size_t)f->history * stride, f->backup,
             stride * sizeof(double));
    } else if (f->restore) {
      memcpy(f->data, f->backup, stride * sizeof(double));
    }
  }
  fs->in_step = false;
  return BREACH_OK;
}

size_t breach_fields_bytes(const breach_fields *fs)
{
  size_t bytes = 0;
  if (!fs->allocated) return 0;
  for (size_t i = 0; i < fs->n; i++) {
    const breach_field *f = fs->list[i];
    bytes += ((size_t)(f->history + 1) * slot_stride(f) + backup_size(f)) *
             sizeof(double);
  }
  return bytes;
}

/* ------------------------------------------------------------------------ */
/* Views and checks */

void *breach_field_nvector(breach_ctx *ctx, breach_field *field, int slot)
{
  double *d = breach_field_data(field, slot);
  if (!d) {
    BREACH_ERROR(ctx, BREACH_ERR_ARG,
                 "field '%s': no slot %d (history %d%s)", field->name, slot,
                 field->history,
                 field->owner->allocated ? "" : ", not allocated yet");
    return NULL;
  }
  SUNContext sunctx = breach_ctx_sunctx(ctx);
  if (!sunctx) return NULL;
  sunindextype len =
      (sunindextype)breach_field_count(field) * (sunindextype)field->ncomp;
  N_Vector v = N_VMake_Serial(len, d, sunctx);
  if (!v)
    BREACH_ERROR(ctx, BREACH_ERR_EXTERNAL,
                 "field '%s': SUNDIALS cannot make a serial vector", field->name);
  return v;
}

/* " (x = 0.5, y = 0.25)" for nodes, the centroid for elements, "" else. */
static void where_text(char *buf, size_t size, const struct breach_mesh *mesh,
                       enum breach_loc loc, breach_idx e)
{
  buf[0] = '\0';
  if (!mesh || loc == BREACH_LOC_PARTICLE) return;
  double x[3] = {0, 0, 0};
  int dim = mesh->dim;
  if (loc == BREACH_LOC_NODE) {
    if (e >= mesh->n_nodes) return;
    for (int d = 0; d < dim; d++) x[d] = mesh->x[(size_t)e * dim + d];
  } else {
    if (e >= mesh->n_elems) return;
    for (int v = 0; v <= dim; v++) {
      breach_idx node = mesh->elem[(size_t)e * (dim + 1) + v];
      for (int d = 0; d < dim; d++)
        x[d] += mesh->x[(size_t)node * dim + d] / (dim + 1);
    }
  }
  if (dim == 2)
    snprintf(buf, size, " (%sx = %g, y = %g)",
             loc == BREACH_LOC_ELEM ? "centroid " : "", x[0], x[1]);
  else
    snprintf(buf, size, " (%sx = %g, y = %g, z = %g)",
             loc == BREACH_LOC_ELEM ? "centroid " : "", x[0], x[1], x[2]);
}

int breach_field_check_finite(breach_ctx *ctx, const struct breach_mesh *mesh,
                              breach_field *field, double t, const char *who)
{
  const double *d = breach_field_data(field, 0);
  BREACH_CHECK(d, ctx, BREACH_ERR_ARG, "%s: field '%s' is not allocated",
               who_or_kernel(who), field->name);
  long n = (long)breach_field_count(field) * field->ncomp;
  long bad = n;
  long n_blocks = (n + SCAN_BLOCK - 1) / SCAN_BLOCK;
  int threads = breach_ctx_threads(ctx);
  if (threads <= 0) threads = omp_get_max_threads();
  /* the smallest bad index, whatever the thread count */
#pragma omp parallel for reduction(min : bad) num_threads(threads) \
    schedule(static) if (n >= SCAN_PARALLEL_MIN)
  for (long b = 0; b < n_blocks; b++) {
    long lo = b * SCAN_BLOCK, hi = lo + SCAN_BLOCK < n ? lo + SCAN_BLOCK : n;
    bool any = false;
    for (long i = lo; i < hi; i++) any |= !isfinite(d[i]);
    for (long i = lo; any && i < hi; i++)
      if (!isfinite(d[i])) {
        if (i < bad) bad = i;
        break;
      }
  }
  if (bad == n) return BREACH_OK;

  breach_idx e = (breach_idx)(bad / field->ncomp);
  int c = (int)(bad % field->ncomp);
  double v = d[bad];
  char comp[48] = "";
  if (field->ncomp > 1)
    snprintf(comp, sizeof comp, " (component %d of %d)", c, field->ncomp);
  char where[128];
  where_text(where, sizeof where, mesh, field->loc, e);
  return BREACH_ERROR(ctx, BREACH_ERR_NONFINITE,
                      "%s: field '%s'%s is %s at %s %ld%s at t = %.9g s",
                      who_or_kernel(who), field->name, comp,
                      isnan(v) ? "NaN" : v > 0 ? "+inf" : "-inf",
                      loc_entity(field->loc), (long)e, where, t);
}

/* ------------------------------------------------------------------------ */
/* Views and the coupling contract */

int breach_fields_view_create(breach_fields *fs, const char *who,
                              const char *where, const breach_snode *bindings,
                              breach_fields **out)
{
  breach_ctx *ctx = fs->ctx;
  *out = NULL;
  if (bindings)
    BREACH_CHECK(breach_snode_kind(bindings) == BREACH_SNODE_MAP, ctx,
                 BREACH_ERR_INPUT, "%s: %s: 'fields' maps the plugin's field "
                 "names to the scene's ({seepage_drag: drag})",
                 breach_snode_where(bindings), who);
  breach_fields **views =
      breach_realloc(ctx, fs->views, fs->n_views + 1, sizeof *views);
  if (!views) return BREACH_ERR_NOMEM;
  fs->views = views;
  breach_fields *v = breach_calloc(ctx, 1, sizeof *v);
  if (!v) return BREACH_ERR_NOMEM;
  views[fs->n_views++] = v;
  v->ctx = ctx;
  v->root = fs;
  v->who = breach_strdup(ctx, who);
  v->where = breach_strdup(ctx, where ? where : "");
  if (!v->who || !v->where) return BREACH_ERR_NOMEM;
  size_t n = bindings ? breach_snode_size(bindings) : 0;
  if (n) {
    v->bind = breach_calloc(ctx, n, sizeof *v->bind);
    if (!v->bind) return BREACH_ERR_NOMEM;
  }
  for (size_t i = 0; i < n; i++) {
    const breach_snode *to = breach_snode_at(bindings, i);
    const char *from = breach_snode_key(bindings, i);
    BREACH_CHECK(breach_snode_text(to), ctx, BREACH_ERR_INPUT, "%s: %s: "
                 "fields.%s is the scene's name for the field, a word",
                 breach_snode_where(to), who, from);
    breach_snode_get(bindings, from); /* mark used */
    for (size_t k = 0; k < v->n_bind; k++)
      BREACH_CHECK(strcmp(v->bind[k].to, breach_snode_text(to)) != 0, ctx,
                   BREACH_ERR_INPUT, "%s: %s: fields.%s and fields.%s both "
                   "bind to '%s'", breach_snode_where(to), who, v->bind[k].from,
                   from, breach_snode_text(to));
    struct binding *b = &v->bind[v->n_bind++];
    b->from = breach_strdup(ctx, from);
    b->to = breach_strdup(ctx, breach_snode_text(to));
    b->where = breach_strdup(ctx, breach_snode_where(breach_snode_key_node(bindings, i)));
    if (!b->from || !b->to || !b->where) return BREACH_ERR_NOMEM;
    BREACH_CALL(check_name(ctx, b->to, who));
  }
  *out = v;
  return BREACH_OK;
}

/* Names a view's plugin declared, for suggestions. */
static size_t declared_names(breach_fields *root, const char *who,
                             const char **names, size_t max)
{
  size_t n = 0;
  for (size_t i = 0; i < root->n && n < max; i++)
    for (size_t k = 0; k < root->list[i]->n_decl; k++)
      if (strcmp(root->list[i]->decl[k].who, who) == 0 && n < max)
        names[n++] = root->list[i]->name;
  return n;
}

int breach_fields_check_contract(breach_fields *fs)
{
  breach_ctx *ctx = fs->ctx;
  for (size_t i = 0; i < fs->n_views; i++) {
    breach_fields *v = fs->views[i];
    for (size_t k = 0; k < v->n_bind; k++) {
      if (v->bind[k].used) continue;
      const char *names[64];
      size_t n = declared_names(fs, v->who, names, 64);
      const char *hint = breach_suggest(v->bind[k].from, names, n);
      return BREACH_ERROR(ctx, BREACH_ERR_INPUT, "%s: %s: fields.%s binds a "
                          "field the plugin does not declare%s%s%s",
                          v->bind[k].where, v->who, v->bind[k].from,
                          hint ? " (did you mean '" : "", hint ? hint : "",
                          hint ? "'?)" : "");
    }
  }
  for (size_t i = 0; i < fs->n; i++) {
    const breach_field *f = fs->list[i];
    if (writer_of(f)) continue;
    for (size_t k = 0; k < f->n_decl; k++) {
      const struct declaration *d = &f->decl[k];
      if ((d->access & BREACH_FIELD_READ) && !(d->access & BREACH_FIELD_OPTIONAL))
        return BREACH_ERROR(ctx, BREACH_ERR_PLUGIN, "%s%sfield '%s', which %s "
                            "reads, has no writer: add the module or transfer "
                            "that computes it, or bind %s's name to a field "
                            "one writes (fields: {%s: NAME})", d->where,
                            *d->where ? ": " : "", f->name, d->who, d->who,
                            f->name);
    }
  }
  return BREACH_OK;
}

bool breach_field_has_writer(const breach_field *f)
{
  return f && writer_of(f) != NULL;
}

const char *breach_field_writer(const breach_field *f)
{
  const struct declaration *w = f ? writer_of(f) : NULL;
  return w ? w->who : NULL;
}

bool breach_field_restored(const breach_field *f) { return f->restore; }

void breach_field_declaration(const breach_field *f, size_t i, const char **who,
                              unsigned *access)
{
  *who = i < f->n_decl ? f->decl[i].who : NULL;
  *access = i < f->n_decl ? f->decl[i].access : 0;
}

size_t breach_field_declaration_count(const breach_field *f)
{
  return f->n_decl;
}
