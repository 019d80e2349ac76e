/* Setting up a run from a scene: plugins, mesh, fields, modules, transfers,
 * output.  Everything a scene asks for is checked here, before the first
 * step, so that a run either starts with a valid setup or stops with one
 * line saying where the scene is wrong. */
/* nftw */
#define _XOPEN_SOURCE 700

#include "run.h"

#include <errno.h>
#include <ftw.h>
#include <libgen.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ctx.h"
#include "fields.h"
#include "mesh.h"
#include "output.h"
#include "physics.h"
#include "registry.h"

/* The scene format this kernel reads (`breach: 1` at the top of a scene). */
#define SCENE_FORMAT_VERSION 1

/* A step this much smaller than the largest allowed one means the solver
 * cannot advance: stop rather than crawl (default of time.dt_min). */
#define DT_MIN_FRACTION 1e-6

static const char *const top_keys[] = {
  "breach", "title", "description", "plugins", "mesh", "time", "modules",
  "transfers", "output", "checkpoint", "physics", "coupling", NULL};

static const struct breach_param time_schema[] = {
  {"start", BREACH_PARAM_DOUBLE, "s", "0", 0, 0, 0, NULL, 0,
   "simulated time at the start"},
  {"end", BREACH_PARAM_DOUBLE, "s", NULL, 0, 0, 0, NULL, 0,
   "simulated time at which the run stops"},
  {"dt_max", BREACH_PARAM_DOUBLE, "s", NULL, 0, INFINITY,
   BREACH_PARAM_MIN_EXCLUSIVE, NULL, 0, "largest time step"},
  {"dt_initial", BREACH_PARAM_DOUBLE, "s", "0", 0, INFINITY, 0, NULL, 0,
   "first time step (0: dt_max); modules may ask for less"},
  {"dt_min", BREACH_PARAM_DOUBLE, "s", "0", 0, INFINITY, 0, NULL, 0,
   "the run fails when a step must shrink below this (0: 1e-6 dt_max)"},
  {"growth", BREACH_PARAM_DOUBLE, "1", "1.2", 1, INFINITY, 0, NULL, 0,
   "largest ratio of a step to the previous one (1.2 as in the reference "
   "solver)"},
  {"reduction", BREACH_PARAM_DOUBLE, "1", "0.3", 0, 1,
   BREACH_PARAM_MIN_EXCLUSIVE | BREACH_PARAM_MAX_EXCLUSIVE, NULL, 0,
   "factor applied to a rejected step before retrying (0.3 as in the "
   "reference solver)"},
  {"max_retries", BREACH_PARAM_INT, NULL, "10", 0, 1000, 0, NULL, 0,
   "rejections of one step before the run fails"},
  {"max_subcycle", BREACH_PARAM_INT, NULL, "100", 1, 1000000, 0, NULL, 0,
   "largest number of steps an automatically sub-cycled module skips"},
  BREACH_PARAM_END,
};

static const struct breach_param checkpoint_schema[] = {
  {"every", BREACH_PARAM_DOUBLE, "s", "0", 0, INFINITY, 0, NULL, 0,
   "simulated time between checkpoints (0: none)"},
  {"wall", BREACH_PARAM_DOUBLE, "s", "0", 0, INFINITY, 0, NULL, 0,
   "wall-clock time between checkpoints (0: none)"},
  {"file", BREACH_PARAM_STRING, NULL, "checkpoint.h5", 0, 0, 0, NULL, 0,
   "checkpoint file name inside the output directory"},
  BREACH_PARAM_END,
};

static const struct breach_param coupling_schema[] = {
  {"iterations", BREACH_PARAM_INT, NULL, "1", 1, 10000, 0, NULL, 0,
   "most sweeps of the modules and transfers within one step (1: no "
   "iterations, the explicit staggered coupling)"},
  {"tolerance", BREACH_PARAM_DOUBLE, "1", "1e-6", 0, 1,
   BREACH_PARAM_MIN_EXCLUSIVE, NULL, 0,
   "relative change of the transfer-written fields between two sweeps "
   "(2-norm of the change over 2-norm of the new value) that ends the "
   "iterations"},
  {"relaxation", BREACH_PARAM_CHOICE, NULL, "aitken", 0, 0, 0,
   "aitken|constant|none", 0,
   "how the next iterate is formed from the last sweep: Aitken's dynamic "
   "factor, the constant omega, or the sweep's output as it is"},
  {"omega", BREACH_PARAM_DOUBLE, "1", "0.5", 0, 1, BREACH_PARAM_MIN_EXCLUSIVE,
   NULL, 0, "relaxation factor: the constant one, or Aitken's first of each "
   "step (0.5: halves the first correction, safe for a strongly coupled "
   "pair)"},
  BREACH_PARAM_END,
};

/* `subcycle: {policy: motion, ...}`: the thesis' rule (appendix B: the
 * rockfill is advanced every 100 water steps until it moves, then every
 * 10). */
static const struct breach_param subcycle_motion_schema[] = {
  {"policy", BREACH_PARAM_CHOICE, NULL, NULL, 0, 0, 0, "motion|adaptive", 0,
   "how the cycle length is chosen"},
  {"rest", BREACH_PARAM_INT, NULL, "100", 1, 1000000, 0, NULL, 0,
   "steps per cycle while the module's material is at rest (100 as in the "
   "thesis)"},
  {"moving", BREACH_PARAM_INT, NULL, "10", 1, 1000000, 0, NULL, 0,
   "steps per cycle while it moves (10 as in the thesis)"},
  {"speed", BREACH_PARAM_DOUBLE, "m/s", "1e-3", 0, INFINITY,
   BREACH_PARAM_MIN_EXCLUSIVE, NULL, 0,
   "largest speed of the material (the module's motion) above which it "
   "counts as moving"},
  BREACH_PARAM_END,
};

/* `subcycle: {policy: adaptive, ...}`. */
static const struct breach_param subcycle_adaptive_schema[] = {
  {"policy", BREACH_PARAM_CHOICE, NULL, NULL, 0, 0, 0, "motion|adaptive", 0,
   "how the cycle length is chosen"},
  {"fraction", BREACH_PARAM_DOUBLE, "1", "0.5", 0, 1,
   BREACH_PARAM_MIN_EXCLUSIVE, NULL, 0,
   "largest distance the material may travel in one cycle, over the "
   "smallest element height: the other modules see its geometry frozen "
   "for the cycle, so it should move less than a cell (0.5, a CFL-like "
   "margin)"},
  {"max", BREACH_PARAM_INT, NULL, "0", 0, 1000000, 0, NULL, 0,
   "largest cycle (0: time.max_subcycle)"},
  BREACH_PARAM_END,
};

static const char *const module_keys[] = {"name", "plugin", "subcycle",
                                          "params", "fields", NULL};
static const char *const transfer_keys[] = {"name", "plugin", "after",
                                            "params", "fields", NULL};
static const char *const plugins_keys[] = {"path", NULL};

/* 64-bit FNV-1a of the scene text: a restart warns when the scene changed. */
static uint64_t hash_file(const char *path)
{
  const uint64_t fnv_offset = 14695981039346656037ull, fnv_prime = 1099511628211ull;
  uint64_t h = fnv_offset;
  FILE *f = fopen(path, "rb");
  if (!f) return 0;
  int c;
  while ((c = getc(f)) != EOF) h = (h ^ (uint64_t)(unsigned char)c) * fnv_prime;
  fclose(f);
  return h;
}

static char *join_path(breach_ctx *ctx, const char *dir, const char *rel)
{
  if (rel[0] == '/' || !dir || !*dir || strcmp(dir, ".") == 0)
    return breach_strdup(ctx, rel);
  size_t n = strlen(dir) + strlen(rel) + 2;
  char *p = breach_calloc(ctx, n, 1);
  if (p) snprintf(p, n, "%s/%s", dir, rel);
  return p;
}

static int read_plugin_paths(breach_run *run, const breach_snode *node)
{
  breach_ctx *ctx = run->ctx;
  BREACH_CALL(breach_snode_check_keys(ctx, node, plugins_keys, "plugins"));
  const breach_snode *path = breach_snode_get(node, "path");
  if (!path) return BREACH_OK;
  if (breach_snode_kind(path) == BREACH_SNODE_SCALAR) {
    char *dir = join_path(ctx, breach_scene_dir(run->scene), breach_snode_text(path));
    if (!dir) return BREACH_ERR_NOMEM;
    int rc = breach_ctx_insert_plugin_path(ctx, 0, dir);
    free(dir);
    return rc;
  }
  BREACH_CHECK(breach_snode_kind(path) == BREACH_SNODE_SEQ, ctx, BREACH_ERR_INPUT,
               "%s: plugins.path is a directory or a list of directories",
               breach_snode_where(path));
  for (size_t i = 0; i < breach_snode_size(path); i++) {
    const breach_snode *d = breach_snode_at(path, i);
    BREACH_CHECK(breach_snode_text(d), ctx, BREACH_ERR_INPUT,
                 "%s: expected a directory", breach_snode_where(d));
    char *dir = join_path(ctx, breach_scene_dir(run->scene), breach_snode_text(d));
    if (!dir) return BREACH_ERR_NOMEM;
    int rc = breach_ctx_insert_plugin_path(ctx, i, dir);
    free(dir);
    BREACH_CALL(rc);
  }
  return BREACH_OK;
}

static int read_time(breach_run *run, const breach_snode *node)
{
  breach_ctx *ctx = run->ctx;
  BREACH_CHECK(node, ctx, BREACH_ERR_INPUT, "%s: the scene has no 'time' "
               "section (time.end and time.dt_max are required)",
               breach_snode_where(breach_scene_root(run->scene)));
  BREACH_CALL(breach_params_create(ctx, time_schema, node, "time", NULL, NULL,
                                   &run->time_params));
  const breach_params *p = run->time_params;
  run->t_start = breach_param_double(p, "start");
  run->t_end = breach_param_double(p, "end");
  run->dt_max = breach_param_double(p, "dt_max");
  run->dt_initial = breach_param_double(p, "dt_initial");
  run->dt_min = breach_param_double(p, "dt_min");
  run->growth = breach_param_double(p, "growth");
  run->reduction = breach_param_double(p, "reduction");
  run->max_retries = breach_param_int(p, "max_retries");
  run->max_subcycle = (int)breach_param_int(p, "max_subcycle");
  BREACH_CHECK(run->t_end > run->t_start, ctx, BREACH_ERR_INPUT,
               "%s: time.end = %g s must be after time.start = %g s",
               breach_snode_where(breach_param_node(p, "end")), run->t_end,
               run->t_start);
  if (run->dt_initial <= 0 || run->dt_initial > run->dt_max)
    run->dt_initial = run->dt_max;
  if (run->dt_min <= 0) run->dt_min = DT_MIN_FRACTION * run->dt_max;
  BREACH_CHECK(run->dt_min < run->dt_max, ctx, BREACH_ERR_INPUT,
               "%s: time.dt_min = %g s must be below time.dt_max = %g s",
               breach_snode_where(breach_param_node(p, "dt_min")), run->dt_min,
               run->dt_max);
  return BREACH_OK;
}

/* Open directories nftw may hold while removing the check's scratch tree. */
#define NFTW_FDS 16

static int remove_entry(const char *path, const struct stat *st, int type,
                        struct FTW *ftw)
{
  (void)st;
  (void)type;
  (void)ftw;
  return remove(path);
}

static int cmp_double(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* output.every and output.times belong to the scheduler; the output code
 * validates the rest of the section. */
static int read_output_times(breach_run *run, const breach_snode *node)
{
  breach_ctx *ctx = run->ctx;
  if (!node) return BREACH_OK;
  const breach_snode *every = breach_snode_get(node, "every");
  if (every) {
    BREACH_CALL(breach_snode_double(ctx, every, "s", &run->out_every));
    BREACH_CHECK(run->out_every > 0, ctx, BREACH_ERR_INPUT,
                 "%s: output.every must be positive", breach_snode_where(every));
  }
  const breach_snode *times = breach_snode_get(node, "times");
  if (times) {
    size_t n = breach_snode_size(times);
    BREACH_CHECK(breach_snode_kind(times) == BREACH_SNODE_SEQ, ctx,
                 BREACH_ERR_INPUT, "%s: output.times is a list of times",
                 breach_snode_where(times));
    run->out_times = breach_calloc(ctx, n, sizeof(double));
    if (!run->out_times) return BREACH_ERR_NOMEM;
    size_t len = 0;
    BREACH_CALL(breach_snode_doubles(ctx, times, "s", run->out_times, n, &len));
    /* a time the run never reaches would be skipped without a word */
    for (size_t k = 0; k < len; k++)
      BREACH_CHECK(run->out_times[k] >= run->t_start &&
                       run->out_times[k] <= run->t_end,
                   ctx, BREACH_ERR_INPUT, "%s: output.times[%zu] = %g s is "
                   "outside the run, from time.start = %g s to time.end = "
                   "%g s", breach_snode_where(breach_snode_at(times, k)), k,
                   run->out_times[k], run->t_start, run->t_end);
    run->n_out_times = len;
    qsort(run->out_times, len, sizeof(double), cmp_double);
  }
  return BREACH_OK;
}

static int read_checkpoint(breach_run *run, const breach_snode *node)
{
  breach_ctx *ctx = run->ctx;
  BREACH_CALL(breach_params_create(ctx, checkpoint_schema, node, "checkpoint",
                                   NULL, NULL, &run->ckpt_params));
  run->ckpt_every = breach_param_double(run->ckpt_params, "every");
  run->ckpt_wall = breach_param_double(run->ckpt_params, "wall");
  const char *file = breach_param_string(run->ckpt_params, "file");
  BREACH_CHECK(file && *file && !strchr(file, '/'), ctx, BREACH_ERR_INPUT,
               "%s: checkpoint.file is a file name inside the output directory",
               breach_snode_where(breach_param_node(run->ckpt_params, "file")));
  run->ckpt_path = join_path(ctx, run->output_dir, file);
  return run->ckpt_path ? BREACH_OK : BREACH_ERR_NOMEM;
}

/* The environment of a module or transfer, with its view of the fields
 * (names bound through the entry's `fields:` map). */
static int fill_env(breach_run *run, struct breach_env *env, const char *name,
                    const breach_params *params, const breach_snode *node)
{
  breach_fields *view = NULL;
  BREACH_CALL(breach_fields_view_create(run->fields, name,
                                        breach_snode_where(node),
                                        breach_snode_get(node, "fields"),
                                        &view));
  env->version = BREACH_ENV_VERSION;
  env->size = sizeof *env;
  env->ctx = run->ctx;
  env->physics = &run->physics.values;
  env->name = name;
  env->mesh = run->mesh;
  env->fields = view;
  env->params = params;
  env->node = node;
  env->output = NULL;       /* set once the output exists */
  env->output_dir = run->output_dir;
  return BREACH_OK;
}

/* Name, plugin and parameters of a module or transfer entry. */
static int read_entry(breach_run *run, const breach_snode *node,
                      enum breach_kind kind, const char *const *keys,
                      const char *section, char **name,
                      struct breach_instance **inst)
{
  breach_ctx *ctx = run->ctx;
  BREACH_CHECK(breach_snode_kind(node) == BREACH_SNODE_MAP, ctx, BREACH_ERR_INPUT,
               "%s: each entry of %s is a map with 'plugin' and 'params'",
               breach_snode_where(node), section);
  BREACH_CALL(breach_snode_check_keys(ctx, node, keys, section));
  const breach_snode *plugin_node = breach_snode_get(node, "plugin");
  BREACH_CHECK(plugin_node && breach_snode_text(plugin_node), ctx,
               BREACH_ERR_INPUT, "%s: %s entry without 'plugin'",
               breach_snode_where(node), section);
  const breach_snode *name_node = breach_snode_get(node, "name");
  const char *text = name_node ? breach_snode_text(name_node)
                               : breach_snode_text(plugin_node);
  BREACH_CHECK(text && *text, ctx, BREACH_ERR_INPUT, "%s: expected a name",
               breach_snode_where(name_node ? name_node : plugin_node));
  for (size_t i = 0; i < run->n_modules; i++)
    BREACH_CHECK(strcmp(run->modules[i].name, text) != 0, ctx, BREACH_ERR_INPUT,
                 "%s: a module named '%s' already exists (give each a "
                 "distinct 'name')", breach_snode_where(node), text);
  for (size_t i = 0; i < run->n_transfers; i++)
    BREACH_CHECK(strcmp(run->transfers[i].name, text) != 0, ctx,
                 BREACH_ERR_INPUT, "%s: a transfer named '%s' already exists",
                 breach_snode_where(node), text);
  *name = breach_strdup(ctx, text);
  if (!*name) return BREACH_ERR_NOMEM;

  const struct breach_plugin *plugin;
  int rc = breach_registry_load(ctx, kind, breach_snode_text(plugin_node), &plugin);
  if (rc) {
    char msg[1024];
    snprintf(msg, sizeof msg, "%s", breach_error_message(ctx));
    return BREACH_ERROR(ctx, rc, "%s: %s", breach_snode_where(plugin_node), msg);
  }
  const breach_snode *params = breach_snode_get(node, "params");
  return breach_instance_create_at(ctx, plugin, params, node, *name, inst);
}

/* `subcycle: {policy: ...}` of a module entry. */
static int read_subcycle_policy(breach_run *run, struct run_module *mod,
                                const breach_snode *sub)
{
  breach_ctx *ctx = run->ctx;
  const breach_snode *policy = breach_snode_get(sub, "policy");
  BREACH_CHECK(policy && breach_snode_text(policy), ctx, BREACH_ERR_INPUT,
               "%s: a subcycle map needs 'policy: motion' or 'policy: "
               "adaptive'", breach_snode_where(sub));
  bool adaptive = strcmp(breach_snode_text(policy), "adaptive") == 0;
  char owner[128];
  snprintf(owner, sizeof owner, "subcycle of module '%s'", mod->name);
  BREACH_CALL(breach_params_create(ctx, adaptive ? subcycle_adaptive_schema
                                                 : subcycle_motion_schema,
                                   sub, owner, NULL, NULL,
                                   &mod->subcycle_params));
  const breach_params *p = mod->subcycle_params;
  mod->subcycle = 0;
  if (adaptive) {
    mod->policy = RUN_SUBCYCLE_ADAPTIVE;
    mod->fraction = breach_param_double(p, "fraction");
    long max = breach_param_int(p, "max");
    mod->k_max = max > 0 ? (int)max : run->max_subcycle;
  } else {
    mod->policy = RUN_SUBCYCLE_MOTION;
    mod->rest = (int)breach_param_int(p, "rest");
    mod->moving = (int)breach_param_int(p, "moving");
    mod->speed = breach_param_double(p, "speed");
  }
  BREACH_CHECK(BREACH_HAS(mod->m, motion), ctx, BREACH_ERR_INPUT,
               "%s: subcycle policy '%s' follows the module's motion, and "
               "module '%s' (plugin %s) does not report one",
               breach_snode_where(policy), breach_snode_text(policy),
               mod->name, mod->inst->plugin->name);
  return BREACH_OK;
}

static int create_modules(breach_run *run, const breach_snode *node)
{
  breach_ctx *ctx = run->ctx;
  BREACH_CHECK(node && breach_snode_kind(node) == BREACH_SNODE_SEQ &&
               breach_snode_size(node) > 0, ctx, BREACH_ERR_INPUT,
               "%s: the scene needs a 'modules' list with at least one module",
               breach_snode_where(node ? node : breach_scene_root(run->scene)));
  size_t n = breach_snode_size(node);
  run->modules = breach_calloc(ctx, n, sizeof *run->modules);
  if (!run->modules) return BREACH_ERR_NOMEM;
  for (size_t i = 0; i < n; i++) {
    const breach_snode *entry = breach_snode_at(node, i);
    struct run_module *mod = &run->modules[i];
    char *name = NULL;
    struct breach_instance *inst = NULL;
    int rc = read_entry(run, entry, BREACH_KIND_MODULE, module_keys, "modules",
                        &name, &inst);
    mod->name = name;
    mod->inst = inst;
    run->n_modules++;
    if (rc) return rc;
    mod->m = inst->plugin->methods;
    mod->subcycle = 1;
    const breach_snode *sub = breach_snode_get(entry, "subcycle");
    if (sub && breach_snode_kind(sub) == BREACH_SNODE_MAP) {
      BREACH_CALL(read_subcycle_policy(run, mod, sub));
    } else if (sub) {
      const char *text = breach_snode_text(sub);
      long k = 0;
      if (text && strcmp(text, "auto") == 0) {
        mod->subcycle = 0;
        mod->policy = RUN_SUBCYCLE_AUTO;
        mod->k_max = run->max_subcycle;
      } else {
        BREACH_CALL(breach_snode_int(ctx, sub, &k));
        BREACH_CHECK(k >= 1 && k <= run->max_subcycle, ctx, BREACH_ERR_INPUT,
                     "%s: subcycle is 'auto', a step count in [1, %d] or a "
                     "policy {policy: motion|adaptive, ...}, got %ld",
                     breach_snode_where(sub), run->max_subcycle, k);
        mod->subcycle = (int)k;
      }
    }
    mod->k = mod->subcycle ? mod->subcycle : 1;
    char timer[96];
    snprintf(timer, sizeof timer, "module/%s", mod->name);
    mod->timer = breach_timer_get(ctx, timer);
    BREACH_CALL(fill_env(run, &mod->env, mod->name, inst->params, entry));
    BREACH_CALL(breach_instance_init(inst, &mod->env));
  }
  return BREACH_OK;
}

/* Initialise a transfer and note whether it writes a field no module
 * writes: such fields are a coupling's iterate.  Modules are initialised
 * before transfers, so a field that gains WRITE (or appears with it) in
 * this transfer's init is written by it. */
static int note_transfer_writes(breach_run *run, struct run_transfer *tr)
{
  breach_ctx *ctx = run->ctx;
  struct run_coupling *c = &run->coupling;
  size_t n_before = breach_fields_count(run->fields);
  unsigned *access = breach_scratch(ctx, "kernel/run-transfer-access", (n_before + 1) * sizeof *access);
  if (!access) return BREACH_ERR_NOMEM;
  for (size_t f = 0; f < n_before; f++)
    access[f] = breach_field_access(breach_fields_at(run->fields, f));
  BREACH_CALL(breach_instance_init(tr->inst, &tr->env));
  for (size_t f = 0; f < breach_fields_count(run->fields); f++) {
    breach_field *field = breach_fields_at(run->fields, f);
    unsigned now = breach_field_access(field);
    unsigned before = f < n_before ? access[f] : 0;
    if (!(now & BREACH_FIELD_WRITE) || (before & BREACH_FIELD_WRITE)) continue;
    breach_field **list = breach_realloc(ctx, c->fields, c->n_fields + 1,
                                         sizeof *list);
    if (!list) return BREACH_ERR_NOMEM;
    c->fields = list;
    c->fields[c->n_fields++] = field;
    if (!tr->writes) {
      size_t old = c->transfers ? strlen(c->transfers) : 0;
      char *names = breach_realloc(ctx, c->transfers, old + strlen(tr->name) + 3, 1);
      if (!names) return BREACH_ERR_NOMEM;
      snprintf(names + old, strlen(tr->name) + 3, "%s%s", old ? ", " : "",
               tr->name);
      c->transfers = names;
    }
    tr->writes = true;
  }
  return BREACH_OK;
}

static int read_coupling(breach_run *run, const breach_snode *node)
{
  struct run_coupling *c = &run->coupling;
  BREACH_CALL(breach_params_create(run->ctx, coupling_schema, node, "coupling",
                                   NULL, NULL, &c->params));
  c->iterations = breach_param_int(c->params, "iterations");
  c->tolerance = breach_param_double(c->params, "tolerance");
  const char *relax = breach_param_string(c->params, "relaxation");
  c->relaxation = strcmp(relax, "aitken") == 0     ? RUN_RELAX_AITKEN
                  : strcmp(relax, "constant") == 0 ? RUN_RELAX_CONSTANT
                                                   : RUN_RELAX_NONE;
  c->omega = breach_param_double(c->params, "omega");
  return BREACH_OK;
}

static int create_transfers(breach_run *run, const breach_snode *node)
{
  breach_ctx *ctx = run->ctx;
  if (!node) return BREACH_OK;
  BREACH_CHECK(breach_snode_kind(node) == BREACH_SNODE_SEQ, ctx, BREACH_ERR_INPUT,
               "%s: 'transfers' is a list", breach_snode_where(node));
  size_t n = breach_snode_size(node);
  run->transfers = breach_calloc(ctx, n ? n : 1, sizeof *run->transfers);
  if (!run->transfers) return BREACH_ERR_NOMEM;
  for (size_t i = 0; i < n; i++) {
    const breach_snode *entry = breach_snode_at(node, i);
    struct run_transfer *tr = &run->transfers[i];
    char *name = NULL;
    struct breach_instance *inst = NULL;
    int rc = read_entry(run, entry, BREACH_KIND_TRANSFER, transfer_keys,
                        "transfers", &name, &inst);
    tr->name = name;
    tr->inst = inst;
    run->n_transfers++;
    if (rc) return rc;
    tr->m = inst->plugin->methods;
    tr->after = (int)run->n_modules - 1;
    const breach_snode *after = breach_snode_get(entry, "after");
    if (after) {
      const char *text = breach_snode_text(after);
      int found = -1;
      const char *names[64];
      size_t n_names = 0;
      for (size_t k = 0; k < run->n_modules; k++) {
        if (text && strcmp(text, run->modules[k].name) == 0) found = (int)k;
        if (n_names < 64) names[n_names++] = run->modules[k].name;
      }
      if (found < 0) {
        const char *hint = text ? breach_suggest(text, names, n_names) : NULL;
        return BREACH_ERROR(ctx, BREACH_ERR_INPUT, "%s: transfer '%s' runs "
                            "after module '%s', which the scene does not "
                            "have%s%s%s", breach_snode_where(after), tr->name,
                            text ? text : "", hint ? " (did you mean '" : "",
                            hint ? hint : "", hint ? "'?)" : "");
      }
      tr->after = found;
    }
    char timer[96];
    snprintf(timer, sizeof timer, "transfer/%s", tr->name);
    tr->timer = breach_timer_get(ctx, timer);
    BREACH_CALL(fill_env(run, &tr->env, tr->name, inst->params, entry));
    BREACH_CALL(note_transfer_writes(run, tr));
  }
  return BREACH_OK;
}

static int choose_output_dir(breach_run *run, const struct breach_run_options *o,
                             const breach_snode *output)
{
  breach_ctx *ctx = run->ctx;
  if (o->output_dir) {
    run->output_dir = breach_strdup(ctx, o->output_dir);
  } else if (output && breach_snode_get(output, "dir")) {
    const breach_snode *d = breach_snode_get(output, "dir");
    BREACH_CHECK(breach_snode_text(d) && *breach_snode_text(d), ctx,
                 BREACH_ERR_INPUT, "%s: output.dir is a directory",
                 breach_snode_where(d));
    run->output_dir = breach_strdup(ctx, breach_snode_text(d));
  } else {
    /* out/<scene name>: the scene's file name without .yaml, or its
     * directory's name for scene.yaml */
    char *copy = breach_strdup(ctx, run->scene_path);
    if (!copy) return BREACH_ERR_NOMEM;
    char *base = basename(copy);
    char *dot = strrchr(base, '.');
    if (dot) *dot = '\0';
    char name[256];
    snprintf(name, sizeof name, "%s", base);
    if (strcmp(name, "scene") == 0) {
      char *copy2 = breach_strdup(ctx, run->scene_path);
      if (copy2) {
        snprintf(name, sizeof name, "%s", basename(dirname(copy2)));
        free(copy2);
      }
    }
    free(copy);
    size_t n = strlen(name) + 8;
    run->output_dir = breach_calloc(ctx, n, 1);
    if (run->output_dir) snprintf(run->output_dir, n, "out/%s", name);
  }
  return run->output_dir ? BREACH_OK : BREACH_ERR_NOMEM;
}

static int init_modules(breach_run *run)
{
  breach_ctx *ctx = run->ctx;
  for (size_t i = 0; i < run->n_modules; i++) {
    struct run_module *mod = &run->modules[i];
    mod->env.output = run->out;
    mod->t_last = run->t_start;
    if (BREACH_HAS(mod->m, start)) {
      int rc = mod->m->start(mod->inst->state, run->t_start);
      if (rc) {
        if (!breach_error_code(ctx))
          BREACH_ERROR(ctx, rc, "module '%s': start failed (%s)", mod->name,
                       breach_status_text(rc));
        return rc < 0 ? rc : BREACH_ERR_PLUGIN;
      }
    }
  }
  for (size_t i = 0; i < run->n_transfers; i++) {
    struct run_transfer *tr = &run->transfers[i];
    tr->env.output = run->out;
    if (BREACH_HAS(tr->m, start)) {
      int rc = tr->m->start(tr->inst->state, run->t_start);
      if (rc) {
        if (!breach_error_code(ctx))
          BREACH_ERROR(ctx, rc, "transfer '%s': start failed (%s)", tr->name,
                       breach_status_text(rc));
        return rc < 0 ? rc : BREACH_ERR_PLUGIN;
      }
    }
  }
  return BREACH_OK;
}

static int open_run(breach_run *run, const char *scene_path,
                    const struct breach_run_options *o)
{
  breach_ctx *ctx = run->ctx;
  run->scene_path = breach_strdup(ctx, scene_path);
  if (!run->scene_path) return BREACH_ERR_NOMEM;
  run->progress = o->progress;
  BREACH_CALL(breach_scene_load(ctx, scene_path, &run->scene));
  run->scene_hash = hash_file(scene_path);
  const breach_snode *root = breach_scene_root(run->scene);
  BREACH_CHECK(breach_snode_kind(root) == BREACH_SNODE_MAP, ctx, BREACH_ERR_INPUT,
               "%s: a scene is a map of sections (mesh, time, modules, ...)",
               breach_snode_where(root));
  BREACH_CALL(breach_snode_check_keys(ctx, root, top_keys, "the scene"));
  const breach_snode *format = breach_snode_get(root, "breach");
  if (format) {
    long v = 0;
    BREACH_CALL(breach_snode_int(ctx, format, &v));
    BREACH_CHECK(v == SCENE_FORMAT_VERSION, ctx, BREACH_ERR_INPUT,
                 "%s: scene format %ld is not supported (this breach reads "
                 "format %d)", breach_snode_where(format), v,
                 SCENE_FORMAT_VERSION);
  }
  breach_snode_get(root, "title");
  breach_snode_get(root, "description");
  const breach_snode *plugins = breach_snode_get(root, "plugins");
  if (plugins) BREACH_CALL(read_plugin_paths(run, plugins));

  const breach_snode *output = breach_snode_get(root, "output");
  BREACH_CALL(choose_output_dir(run, o, output));
  BREACH_CALL(read_time(run, breach_snode_get(root, "time")));
  BREACH_CALL(read_output_times(run, output));
  BREACH_CALL(read_checkpoint(run, breach_snode_get(root, "checkpoint")));
  BREACH_CALL(read_coupling(run, breach_snode_get(root, "coupling")));

  const breach_snode *mesh = breach_snode_get(root, "mesh");
  BREACH_CHECK(mesh, ctx, BREACH_ERR_INPUT, "%s: the scene has no 'mesh' "
               "section", breach_snode_where(root));
  breach_timer *t_mesh = breach_timer_get(ctx, "setup/mesh");
  breach_timer_start(t_mesh);
  BREACH_CALL(breach_mesh_from_scene(ctx, mesh, breach_scene_dir(run->scene),
                                     &run->mesh));
  breach_timer_stop(t_mesh);
  breach_mesh_report(ctx, run->mesh);
  BREACH_CALL(breach_physics_read(ctx, breach_snode_get(root, "physics"),
                                  run->mesh->dim, &run->physics));
  breach_ctx_set_physics(ctx, &run->physics);

  BREACH_CALL(breach_fields_create(ctx, &run->fields));
  BREACH_CALL(create_modules(run, breach_snode_get(root, "modules")));
  BREACH_CALL(create_transfers(run, breach_snode_get(root, "transfers")));
  BREACH_CALL(breach_fields_check_contract(run->fields));
  BREACH_CALL(breach_fields_allocate(run->fields, run->mesh->n_nodes,
                                     run->mesh->n_elems, run->mesh->dim));

  /* The output section is checked in full even when only checking, in a
   * scratch directory, so `breach check` finds a bad probe too. */
  char scratch[64] = "";
  const char *dir = run->output_dir;
  if (o->check_only) {
    snprintf(scratch, sizeof scratch, "/tmp/breach-check-XXXXXX");
    BREACH_CHECK(mkdtemp(scratch), ctx, BREACH_ERR_IO, "cannot create a "
                 "scratch directory: %s", strerror(errno));
    dir = scratch;
  }
  /* Everything is checked before a file is written: the output directory
   * (locked, and for a restart its files against the scene), the modules'
   * start, the checkpoint read back in full; only then are the files
   * created, or cut back to the restart time, and the program's own added
   * (the command's: scene and probe references). */
  int rc;
  if (o->restart && !o->check_only) {
    double t_restart = 0;
    rc = breach_run_checkpoint_time(ctx, o->restart, &t_restart);
    if (!rc)
      rc = breach_output_reopen(ctx, dir, run->mesh, run->fields, output,
                                t_restart, &run->out);
  } else {
    rc = breach_output_create(ctx, dir, run->mesh, run->fields, output,
                              o->overwrite || o->check_only, &run->out);
  }
  if (!rc) rc = init_modules(run);
  if (!rc) rc = breach_run_prepare(run);
  if (!rc) rc = breach_scene_check_unused(ctx, run->scene);
  if (!rc) run->clock.t = run->t_start;
  if (!rc && o->restart && !o->check_only)
    rc = breach_run_restore(run, o->restart);
  if (!rc) rc = breach_output_commit(run->out);
  if (!rc && o->version >= 2 && o->on_open) rc = o->on_open(o->hook_user, run, dir);
  if (o->check_only) {
    breach_output_destroy(&run->out);
    if (nftw(scratch, remove_entry, NFTW_FDS, FTW_DEPTH | FTW_PHYS) != 0)
      breach_log(ctx, BREACH_LOG_WARN, "run", "cannot remove %s", scratch);
    return rc;
  }
  return rc;
}

int breach_run_open(breach_ctx *ctx, const char *scene_path,
                    const struct breach_run_options *options,
                    breach_run **out)
{
  *out = NULL;
  struct breach_run_options defaults = {.version = BREACH_RUN_OPTIONS_VERSION};
  const struct breach_run_options *o = options ? options : &defaults;
  BREACH_CHECK(o->version >= 1, ctx, BREACH_ERR_ARG, "run options without a "
               "version");
  breach_run *run = breach_calloc(ctx, 1, sizeof *run);
  if (!run) return BREACH_ERR_NOMEM;
  run->ctx = ctx;
  if (o->version >= 2) {
    run->hook_user = o->hook_user;
    run->on_finish = o->on_finish;
  }
  int rc = open_run(run, scene_path, o);
  if (rc) {
    /* keep the message: destroying may log */
    char msg[1024];
    snprintf(msg, sizeof msg, "%s", breach_error_message(ctx));
    int code = breach_error_code(ctx) ? breach_error_code(ctx) : rc;
    breach_run_destroy(&run);
    if (!msg[0]) snprintf(msg, sizeof msg, "%s", breach_status_text(rc));
    breach_error_set(ctx, code, __FILE__, __LINE__, __func__, "%s", msg);
    return rc < 0 ? rc : BREACH_ERR_PLUGIN;
  }
  if (o->check_only) {
    breach_run_destroy(&run);
    return BREACH_OK;
  }
  *out = run;
  return BREACH_OK;
}

void breach_run_destroy(breach_run **prun)
{
  breach_run *run = *prun;
  if (!run) return;
  for (size_t i = 0; i < run->n_transfers; i++) {
    struct run_transfer *tr = &run->transfers[i];
    breach_instance_destroy(&tr->inst);
    free(tr->name);
  }
  free(run->transfers);
  breach_run_release(run);
  for (size_t i = 0; i < run->n_modules; i++) {
    struct run_module *mod = &run->modules[i];
    breach_params_destroy(&mod->subcycle_params, NULL);
    breach_instance_destroy(&mod->inst);
    free(mod->name);
  }
  free(run->modules);
  breach_output_destroy(&run->out);
  breach_fields_destroy(&run->fields);
  breach_mesh_destroy(&run->mesh);
  breach_params_destroy(&run->time_params, NULL);
  breach_params_destroy(&run->ckpt_params, NULL);
  if (breach_ctx_physics(run->ctx) == &run->physics)
    breach_ctx_set_physics(run->ctx, NULL);
  breach_physics_free(&run->physics);
  breach_scene_destroy(&run->scene);
  free(run->out_times);
  free(run->ckpt_path);
  free(run->output_dir);
  free(run->scene_path);
  free(run);
  *prun = NULL;
}

const struct breach_param *breach_run_time_schema(void) { return time_schema; }
const struct breach_param *breach_run_physics_schema(void)
{
  return breach_physics_schema();
}

const struct breach_param *breach_run_checkpoint_schema(void)
{
  return checkpoint_schema;
}
const struct breach_param *breach_run_coupling_schema(void)
{
  return coupling_schema;
}

double breach_run_time(const breach_run *run) { return run->clock.t; }
long breach_run_steps(const breach_run *run) { return run->clock.steps; }
const breach_scene *breach_run_scene(const breach_run *run) { return run->scene; }
void breach_run_interrupt(breach_run *run) { run->interrupted = 1; }

int breach_run_describe_fields(const breach_run *run, const char *instance,
                               FILE *out)
{
  static const char *const loc_names[] = {"node", "element", "particle"};
  size_t rows = 0;
  for (size_t i = 0; i < breach_fields_count(run->fields); i++) {
    breach_field *f = breach_fields_at(run->fields, i);
    for (size_t k = 0; k < breach_field_declaration_count(f); k++) {
      const char *who;
      unsigned access;
      breach_field_declaration(f, k, &who, &access);
      if (strcmp(who, instance) != 0) continue;
      if (!rows++)
        fprintf(out, "| field | access | location | components | unit | "
                     "description |\n| --- | --- | --- | --- | --- | --- |\n");
      char what[96];
      snprintf(what, sizeof what, "%s%s%s%s%s",
               access & BREACH_FIELD_WRITE ? "writes" : "reads",
               (access & BREACH_FIELD_OPTIONAL) ? ", optional" : "",
               (access & BREACH_FIELD_STATE) ? ", state" : "",
               (access & BREACH_FIELD_RECOMPUTED) ? ", recomputed" : "",
               breach_field_history(f) ? ", with history" : "");
      char comps[32];
      if (breach_field_is_vector(f))
        snprintf(comps, sizeof comps, "dim");
      else
        snprintf(comps, sizeof comps, "%d", breach_field_ncomp(f));
      const char *unit = breach_field_unit(f);
      const char *doc = breach_field_doc(f);
      fprintf(out, "| `%s` | %s | %s | %s | %s | %s |\n", breach_field_name(f),
              what, loc_names[breach_field_loc(f)], comps,
              unit && *unit ? unit : "", doc ? doc : "");
    }
  }
  if (!rows) fprintf(out, "No fields.\n");
  return BREACH_OK;
}
