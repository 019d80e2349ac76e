/* `breach conformance`: the checks every module and transfer must pass,
 * run from outside the kernel, on the public API only, so that an
 * out-of-tree author runs them on a plugin exactly as the suite does:
 *
 *   rollback  a step attempted by every module and transfer and then
 *             rejected (breach_run_reject_next) leaves every field the
 *             rollback restores and every module's and transfer's save()
 *             byte for byte as before the attempt, and the run then
 *             continues bit for bit as one that never attempted it;
 *   restart   N steps, a checkpoint file, M steps; a fresh run restarted
 *             from the file and M steps: the same state, bit for bit;
 *   nonfinite a NaN written into a field the plugin writes, right after it
 *             advanced (breach_run_inject_nan), is trapped: one line naming
 *             the plugin's instance, the field and the entity, the attempt
 *             undone, and the run continues without a NaN;
 *   threads   the run with 1 and with 2 OpenMP threads: the same state, bit
 *             for bit.
 *
 * Each plugin runs on the scene of its descriptor's `example` (a module
 * without one on a default scene: a meshed unit square, the module alone).
 * "The same state" is the run's in-memory snapshot (breach_run_snapshot):
 * every field with its history, every save(), and the scheduler's clock
 * where the compared runs took the same steps. */
/* nftw */
#define _XOPEN_SOURCE 700

#include "conformance.h"

#include <errno.h>
#include <ftw.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Steps before the state under test (N: past the start, where much is
 * still zero) and after it (M >= 2: a field with history then holds only
 * values computed after the restart or the rollback). */
#define STEPS_BEFORE 3
#define STEPS_AFTER 2
/* The thread count compared with one thread. */
#define THREADS_MANY 2
/* Plugins the driver skips unless named: deliberately broken test plugins
 * that prove it reports a failure. */
#define BROKEN_PREFIX "test-broken-"

/* Without `example`: a module alone on a meshed unit square. */
static const char default_scene[] =
  "breach: 1\n"
  "mesh:\n"
  "  geometry:\n"
  "    dim: 2\n"
  "    size: 0.25\n"
  "    polygons:\n"
  "      - {region: box, points: [[0, 0], [1, 0], [1, 1], [0, 1]]}\n"
  "time: {end: 1, dt_max: 0.01}\n"
  "modules:\n"
  "  - plugin: %s\n";

struct candidate {
  char *name;
  char *path;
  enum breach_kind kind;
  char *example;
};

struct scan {
  struct candidate *list;
  size_t n, cap;
  bool nomem;
};

/* snprintf, without the compiler's guesses at truncation: every buffer
 * here holds a message, and a long one is cut. */
BREACH_PRINTF(3, 4)
static void format(char *buf, size_t size, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, size, fmt, ap);
  va_end(ap);
}

static char *dup_or_null(const char *s) { return s ? strdup(s) : NULL; }

static void collect(void *user, const struct breach_plugin_entry *e)
{
  struct scan *s = user;
  if (!e->plugin || s->nomem) return;
  if (s->n == s->cap) {
    size_t cap = s->cap ? 2 * s->cap : 32;
    struct candidate *l = realloc(s->list, cap * sizeof *l);
    if (!l) {
      s->nomem = true;
      return;
    }
    s->list = l;
    s->cap = cap;
  }
  struct candidate *c = &s->list[s->n++];
  c->name = strdup(e->plugin->name);
  c->path = strdup(e->path);
  c->kind = e->plugin->kind;
  c->example = dup_or_null(e->plugin->example);
  if (!c->name || !c->path || (e->plugin->example && !c->example)) s->nomem = true;
}

/* ------------------------------------------------------------------------ */
/* Comparing snapshots */

enum compare_mode {
  COMPARE_ALL,        /* the same steps: everything, the clock included */
  COMPARE_STATE,      /* other attempts behind: all but the clock */
  COMPARE_ROLLBACK,   /* what a rollback restores: restored fields, saves */
};

/* "fields/NAME/SLOT": NAME into buf; false for other keys. */
static bool field_key(const char *key, char *buf, size_t size, int *slot)
{
  if (strncmp(key, "fields/", 7) != 0) return false;
  const char *name = key + 7, *last = strrchr(name, '/');
  if (!last) return false;
  format(buf, size, "%.*s", (int)(last - name), name);
  *slot = atoi(last + 1);
  return true;
}

/* The first difference between snapshots a and b, in `why`; false when
 * they agree. */
static bool differ(const breach_run *run, const breach_checkpoint *a,
                   const breach_checkpoint *b, enum compare_mode mode,
                   char *why, size_t size)
{
  size_t ca = 0, cb = 0;
  const char *ka, *kb;
  const void *da, *db;
  size_t na, nb;
  for (;;) {
    bool more_a = breach_snapshot_next(a, &ca, &ka, &da, &na);
    bool more_b = breach_snapshot_next(b, &cb, &kb, &db, &nb);
    if (!more_a && !more_b) return false;
    if (more_a != more_b || strcmp(ka, kb) != 0) {
      format(why, size, "the saved entries differ: '%s' against '%s'",
               more_a ? ka : "(end)", more_b ? kb : "(end)");
      return true;
    }
    if (mode != COMPARE_ALL && strncmp(ka, "scheduler/", 10) == 0) continue;
    char name[256];
    int slot = 0;
    bool field = field_key(ka, name, sizeof name, &slot);
    if (mode == COMPARE_ROLLBACK && field && !breach_run_field_restored(run, name))
      continue;
    if (na == nb && memcmp(da, db, na) == 0) continue;
    if (na != nb) {
      format(why, size, "'%s' holds %zu bytes, then %zu", ka, na, nb);
      return true;
    }
    if (field) {
      const double *xa = da, *xb = db;
      size_t i = 0;
      while (i < na / sizeof(double) && memcmp(&xa[i], &xb[i], sizeof *xa) == 0) i++;
      format(why, size, "field '%s' (history slot %d) differs at value %zu: "
               "%.17g against %.17g", name, slot, i, xa[i], xb[i]);
      return true;
    }
    const unsigned char *pa = da, *pb = db;
    size_t i = 0;
    while (i < na && pa[i] == pb[i]) i++;
    format(why, size, "saved state '%s' differs at byte %zu of %zu", ka, i,
             na);
    return true;
  }
}

/* The first non-finite field value of a snapshot, in `why`. */
static bool has_nonfinite(const breach_checkpoint *s, char *why, size_t size)
{
  size_t c = 0, n;
  const char *key;
  const void *data;
  while (breach_snapshot_next(s, &c, &key, &data, &n)) {
    char name[256];
    int slot;
    if (!field_key(key, name, sizeof name, &slot)) continue;
    const double *x = data;
    for (size_t i = 0; i < n / sizeof(double); i++)
      if (!isfinite(x[i])) {
        format(why, size, "field '%s' (history slot %d) is %g at value "
                 "%zu after the run continued", name, slot, x[i], i);
        return true;
      }
  }
  return false;
}

/* ------------------------------------------------------------------------ */
/* Runs */

struct subject {
  breach_ctx *ctx;
  const struct candidate *c;
  char scene[4096];
  char dir[4096];        /* scratch directory of this plugin */
  char message[1024];    /* why a run could not be set up or stepped */
};

static int open_run(struct subject *s, const char *tag, const char *restart,
                    int threads, breach_run **run)
{
  char out[4200];
  format(out, sizeof out, "%s/%s", s->dir, tag);
  struct breach_run_options o = {.version = BREACH_RUN_OPTIONS_VERSION,
                                 .output_dir = out, .restart = restart,
                                 .progress = BREACH_PROGRESS_NONE,
                                 .overwrite = true};
  breach_ctx_set_threads(s->ctx, threads);
  int rc = breach_run_open(s->ctx, s->scene, &o, run);
  if (rc)
    format(s->message, sizeof s->message, "the example does not open: %s",
             breach_error_message(s->ctx));
  return rc;
}

/* n steps; a run at its end time before them is an error: the example is
 * too short for the checks. */
static int steps(struct subject *s, breach_run *run, int n)
{
  for (int i = 0; i < n; i++) {
    long before = breach_run_steps(run);
    int rc = breach_run_step(run);
    if (rc) {
      format(s->message, sizeof s->message, "step %ld of the example "
               "failed: %s", before + 1, breach_error_message(s->ctx));
      return rc;
    }
    if (breach_run_steps(run) == before) {
      format(s->message, sizeof s->message, "the example ends after %ld "
               "steps; the checks take %d (make time.end longer)", before,
               STEPS_BEFORE + STEPS_AFTER + 2);
      return BREACH_ERR_INPUT;
    }
  }
  return BREACH_OK;
}

static int snapshot(struct subject *s, breach_run *run, breach_checkpoint **snap)
{
  int rc = breach_run_snapshot(run, snap);
  if (rc)
    format(s->message, sizeof s->message, "cannot take a snapshot: %s",
             breach_error_message(s->ctx));
  return rc;
}

/* Results of the four checks: NULL while passing, else the reason. */
struct results {
  char rollback[1200], restart[1200], nonfinite[1200], threads[1200];
  bool rollback_bad, restart_bad, nonfinite_bad, threads_bad, nonfinite_skip;
};

/* Record the first reason a check fails. */
BREACH_PRINTF(3, 4)
static void set(bool *bad, char *reason, const char *fmt, ...)
{
  if (*bad) return;
  *bad = true;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(reason, 1200, fmt, ap);
  va_end(ap);
}

/* The reference: N steps, a checkpoint file, M steps. */
static int reference(struct subject *s, const char *ckpt, breach_checkpoint **ref)
{
  breach_run *run = NULL;
  int rc = open_run(s, "reference", NULL, 1, &run);
  if (!rc) rc = steps(s, run, STEPS_BEFORE);
  if (!rc && breach_run_checkpoint(run, ckpt))
    format(s->message, sizeof s->message, "cannot write a checkpoint: %s",
             breach_error_message(s->ctx)), rc = BREACH_ERR_IO;
  if (!rc) rc = steps(s, run, STEPS_AFTER);
  if (!rc) rc = snapshot(s, run, ref);
  breach_run_destroy(&run);
  return rc;
}

/* Whether msg names `what` followed by a non-digit (an entity number). */
static bool names_number(const char *msg, long number)
{
  char text[32];
  format(text, sizeof text, " %ld", number);
  for (const char *p = strstr(msg, text); p; p = strstr(p + 1, text))
    if (p[strlen(text)] < '0' || p[strlen(text)] > '9') return true;
  return false;
}

/* The hooked run: rollback, then the NaN trap. */
static void hooked(struct subject *s, const breach_checkpoint *ref,
                   const char *who, struct results *r)
{
  breach_ctx *ctx = s->ctx;
  breach_run *run = NULL;
  breach_checkpoint *before = NULL, *after = NULL;
  char why[1100];
  int rc = open_run(s, "hooked", NULL, 1, &run);
  if (!rc) rc = steps(s, run, STEPS_BEFORE);
  if (!rc) rc = snapshot(s, run, &before);
  if (rc) {
    set(&r->rollback_bad, r->rollback, "%s", s->message);
    set(&r->nonfinite_bad, r->nonfinite, "%s", s->message);
    goto done;
  }
  breach_run_reject_next(run);
  rc = breach_run_step(run);
  if (rc != BREACH_RETRY) {
    format(why, sizeof why, "the rejected attempt returned %s: %s",
             breach_status_name(rc), breach_error_message(ctx));
    set(&r->rollback_bad, r->rollback, "%s", why);
  } else if (!snapshot(s, run, &after) &&
             differ(run, before, after, COMPARE_ROLLBACK, why, sizeof why)) {
    set(&r->rollback_bad, r->rollback, "after a rejected step, %s", why);
  }
  breach_error_clear(ctx);
  breach_run_snapshot_destroy(&after);
  if (!r->rollback_bad) {
    if (steps(s, run, STEPS_AFTER) || snapshot(s, run, &after))
      set(&r->rollback_bad, r->rollback, "%s", s->message);
    else if (differ(run, ref, after, COMPARE_STATE, why, sizeof why))
      set(&r->rollback_bad, r->rollback, "the run does not continue bit for "
          "bit after a rejected step: %s", why);
  } else if (steps(s, run, STEPS_AFTER)) {
    set(&r->nonfinite_bad, r->nonfinite, "%s", s->message);
    goto done;
  }
  breach_run_snapshot_destroy(&after);
  breach_run_snapshot_destroy(&before);

  const char *field = NULL;
  breach_idx entity = 0;
  if (breach_run_inject_nan(run, who, &field, &entity)) {
    r->nonfinite_skip = true;
    format(r->nonfinite, sizeof r->nonfinite, "%s", breach_error_message(ctx));
    breach_error_clear(ctx);
    goto done;
  }
  char field_name[256];
  format(field_name, sizeof field_name, "%s", field);
  if (snapshot(s, run, &before)) {
    set(&r->nonfinite_bad, r->nonfinite, "%s", s->message);
    goto done;
  }
  rc = breach_run_step(run);
  char msg[1024];
  format(msg, sizeof msg, "%s", breach_error_message(ctx));
  breach_error_clear(ctx);
  char quoted[300];
  format(quoted, sizeof quoted, "'%s'", field_name);
  if (rc == BREACH_OK) {
    format(why, sizeof why, "a NaN written into '%s' at entity %ld after "
             "'%s' ran was not trapped", field_name, (long)entity, who);
    set(&r->nonfinite_bad, r->nonfinite, "%s", why);
  } else if (rc != BREACH_RETRY) {
    format(why, sizeof why, "the trapped NaN stopped the run (%s): %s",
             breach_status_name(rc), msg);
    set(&r->nonfinite_bad, r->nonfinite, "%s", why);
  } else if (strchr(msg, '\n') || !strstr(msg, who) || !strstr(msg, quoted) ||
             !names_number(msg, (long)entity)) {
    format(why, sizeof why, "the trap's message does not name '%s', field "
             "'%s' and entity %ld on one line: %s", who, field_name,
             (long)entity, msg);
    set(&r->nonfinite_bad, r->nonfinite, "%s", why);
  } else if (snapshot(s, run, &after)) {
    set(&r->nonfinite_bad, r->nonfinite, "%s", s->message);
  } else if (differ(run, before, after, COMPARE_ROLLBACK, why, sizeof why)) {
    set(&r->nonfinite_bad, r->nonfinite, "after the trapped NaN, %s", why);
  } else {
    breach_run_snapshot_destroy(&after);
    if (steps(s, run, 1) || snapshot(s, run, &after))
      set(&r->nonfinite_bad, r->nonfinite, "%s", s->message);
    else if (has_nonfinite(after, why, sizeof why))
      set(&r->nonfinite_bad, r->nonfinite, "%s", why);
  }
done:
  breach_run_snapshot_destroy(&after);
  breach_run_snapshot_destroy(&before);
  breach_run_destroy(&run);
}

/* A fresh run restarted from the reference's checkpoint. */
static void restarted(struct subject *s, const breach_checkpoint *ref,
                      const char *ckpt, struct results *r)
{
  breach_run *run = NULL;
  breach_checkpoint *snap = NULL;
  char why[1100];
  if (open_run(s, "reference", ckpt, 1, &run) || steps(s, run, STEPS_AFTER) ||
      snapshot(s, run, &snap))
    set(&r->restart_bad, r->restart, "%s", s->message);
  else if (differ(run, ref, snap, COMPARE_ALL, why, sizeof why))
    set(&r->restart_bad, r->restart, "restarted from a checkpoint, %s", why);
  breach_run_snapshot_destroy(&snap);
  breach_run_destroy(&run);
}

static void threaded(struct subject *s, const breach_checkpoint *ref,
                     struct results *r)
{
  breach_run *run = NULL;
  breach_checkpoint *snap = NULL;
  char why[1100];
  if (open_run(s, "threads", NULL, THREADS_MANY, &run) ||
      steps(s, run, STEPS_BEFORE + STEPS_AFTER) || snapshot(s, run, &snap))
    set(&r->threads_bad, r->threads, "%s", s->message);
  else if (differ(run, ref, snap, COMPARE_ALL, why, sizeof why)) {
    char text[1100];
    format(text, sizeof text, "with %d threads and 1, %s", THREADS_MANY, why);
    set(&r->threads_bad, r->threads, "%s", text);
  }
  breach_run_snapshot_destroy(&snap);
  breach_run_destroy(&run);
}

/* The instance of the plugin in its example: found by opening it once. */
static int find_instance(struct subject *s, char *who, size_t size)
{
  breach_run *run = NULL;
  BREACH_CALL(open_run(s, "probe", NULL, 1, &run));
  const char *name = breach_run_instance_of(run, (int)s->c->kind, s->c->name);
  if (name) format(who, size, "%s", name);
  else
    format(s->message, sizeof s->message, "its example scene has no %s "
             "using plugin '%s'", breach_kind_name(s->c->kind), s->c->name);
  breach_run_destroy(&run);
  return name ? BREACH_OK : BREACH_ERR_INPUT;
}

static int write_scene(struct subject *s)
{
  FILE *f = fopen(s->scene, "w");
  if (!f) {
    format(s->message, sizeof s->message, "cannot write %s: %s", s->scene,
             strerror(errno));
    return BREACH_ERR_IO;
  }
  if (s->c->example) fputs(s->c->example, f);
  else fprintf(f, default_scene, s->c->name);
  return fclose(f) == 0 ? BREACH_OK : BREACH_ERR_IO;
}

static void print_line(const struct candidate *c, const char *check, bool bad,
                       const char *reason, int *failed)
{
  printf("%-9s %-22s %-10s %s%s\n", breach_kind_name(c->kind), c->name, check,
         bad ? "FAIL: " : "ok", bad ? reason : "");
  if (bad) (*failed)++;
}

static void check_plugin(breach_ctx *ctx, const struct candidate *c,
                         const char *root, int *failed, int *passed)
{
  struct subject s = {.ctx = ctx, .c = c};
  struct results r = {0};
  format(s.dir, sizeof s.dir, "%s/%s-%s", root, breach_kind_name(c->kind),
           c->name);
  format(s.scene, sizeof s.scene, "%s/example.yaml", s.dir);
  char ckpt[4200], who[256] = "";
  format(ckpt, sizeof ckpt, "%s/checkpoint.h5", s.dir);
  breach_checkpoint *ref = NULL;
  int rc = mkdir(s.dir, 0777) == 0 ? BREACH_OK : BREACH_ERR_IO;
  if (rc) format(s.message, sizeof s.message, "cannot create %s: %s", s.dir,
                   strerror(errno));
  if (!rc && !c->example && c->kind == BREACH_KIND_TRANSFER) {
    format(s.message, sizeof s.message, "no `example` scene in the "
             "descriptor (a transfer needs the modules that feed it)");
    rc = BREACH_ERR_INPUT;
  }
  if (!rc) rc = write_scene(&s);
  if (!rc) rc = find_instance(&s, who, sizeof who);
  if (!rc) rc = reference(&s, ckpt, &ref);
  breach_error_clear(ctx);
  if (rc) {
    set(&r.rollback_bad, r.rollback, "%s", s.message);
    set(&r.restart_bad, r.restart, "%s", s.message);
    set(&r.nonfinite_bad, r.nonfinite, "%s", s.message);
    set(&r.threads_bad, r.threads, "%s", s.message);
  } else {
    hooked(&s, ref, who, &r);
    breach_error_clear(ctx);
    restarted(&s, ref, ckpt, &r);
    breach_error_clear(ctx);
    threaded(&s, ref, &r);
    breach_error_clear(ctx);
  }
  breach_run_snapshot_destroy(&ref);
  int before = *failed;
  print_line(c, "rollback", r.rollback_bad, r.rollback, failed);
  print_line(c, "restart", r.restart_bad, r.restart, failed);
  if (r.nonfinite_skip)
    printf("%-9s %-22s %-10s skip: %s\n", breach_kind_name(c->kind), c->name,
           "nonfinite", r.nonfinite);
  else
    print_line(c, "nonfinite", r.nonfinite_bad, r.nonfinite, failed);
  print_line(c, "threads", r.threads_bad, r.threads, failed);
  *passed += 4 - (*failed - before) - (r.nonfinite_skip ? 1 : 0);
  fflush(stdout);
}

static int remove_entry(const char *path, const struct stat *st, int flag,
                        struct FTW *ftw)
{
  (void)st;
  (void)flag;
  (void)ftw;
  return remove(path);
}

/* Remove the scratch tree. */
static void remove_tree(const char *path)
{
  if (nftw(path, remove_entry, 16, FTW_DEPTH | FTW_PHYS) != 0)
    fprintf(stderr, "breach: cannot remove %s\n", path);
}

static bool wanted(const struct candidate *c, int n, const char *const *names,
                   int *matched)
{
  if (n == 0)
    return (c->kind == BREACH_KIND_MODULE || c->kind == BREACH_KIND_TRANSFER) &&
           strncmp(c->name, BROKEN_PREFIX, strlen(BROKEN_PREFIX)) != 0;
  bool hit = false;
  for (int i = 0; i < n; i++) {
    char full[300];
    format(full, sizeof full, "%s-%s", breach_kind_name(c->kind), c->name);
    if (strcmp(names[i], c->name) == 0 || strcmp(names[i], full) == 0) {
      matched[i]++;
      hit = true;
    }
  }
  return hit;
}

int breach_conformance_main(breach_ctx *ctx, int n, const char *const *names,
                            int threads)
{
  struct scan scan = {0};
  int status = 0, failed = 0, passed = 0, plugins = 0;
  int *matched = calloc((size_t)n + 1, sizeof *matched);
  char root[] = "/tmp/breach-conformance-XXXXXX";
  bool have_root = false;
  if (!matched || breach_registry_scan(ctx, collect, &scan) || scan.nomem) {
    fprintf(stderr, "breach: error: %s\n", scan.nomem || !matched
                                               ? "out of memory"
                                               : breach_error_message(ctx));
    status = 1;
    goto done;
  }
  if (!mkdtemp(root)) {
    fprintf(stderr, "breach: error: cannot create a scratch directory: %s\n",
            strerror(errno));
    status = 1;
    goto done;
  }
  have_root = true;
  for (size_t i = 0; i < scan.n; i++) {
    const struct candidate *c = &scan.list[i];
    if (!wanted(c, n, names, matched)) continue;
    if (c->kind != BREACH_KIND_MODULE && c->kind != BREACH_KIND_TRANSFER) {
      printf("%-9s %-22s %-10s skip: laws are checked by the law conformance "
             "tests (tests/unit/*-conformance.c)\n", breach_kind_name(c->kind),
             c->name, "-");
      continue;
    }
    plugins++;
    check_plugin(ctx, c, root, &failed, &passed);
  }
  breach_ctx_set_threads(ctx, threads);
  for (int i = 0; i < n; i++)
    if (!matched[i]) {
      printf("%-9s %-22s %-10s FAIL: no plugin of that name on the search "
             "path\n", "?", names[i], "-");
      failed++;
    }
  printf("conformance: %d plugins, %d checks passed, %d failed\n", plugins,
         passed, failed);
  status = failed ? 1 : 0;
done:
  if (have_root) remove_tree(root);
  for (size_t i = 0; i < scan.n; i++) {
    free(scan.list[i].name);
    free(scan.list[i].path);
    free(scan.list[i].example);
  }
  free(scan.list);
  free(matched);
  return status;
}
