/* The scheduler: advances the modules of a run in time.
 *
 * A step.  Its size is the smallest of dt_max, growth x the last step,
 * every module's stable step (a sub-cycled module's over the steps left in
 * its cycle), the cap of a cycle being redone (below) and the time left to
 * the next output, checkpoint or end time.  The modules advance in the
 * scene's order, each followed by its transfers.  A module that rejects the
 * step (BREACH_RETRY), or a non-finite value in a field written when it
 * advanced, rolls every module and field back to the step's start (the
 * fields' one-step rollback) and the step is retried `reduction` times
 * smaller, up to max_retries times.
 *
 * Sub-cycling.  A module with a cycle of k steps advances once every k
 * scheduler steps, over the time accumulated since it last advanced.  k is
 * fixed (`subcycle: 4`) or chosen at the start of each cycle by a policy:
 * `auto` (as many steps as the module's stable step holds), `motion` (k =
 * rest while the module's motion() is at most `speed`, else moving: the
 * thesis' rockfill rule) or `adaptive` (the stable-step count, limited so
 * that the material travels at most `fraction` of the smallest element
 * height in one cycle).  A cycle also ends at every output, checkpoint and
 * the end time, so that what is written is a consistent state and no undo
 * ever crosses a write.
 *
 * Undoing a cycle.  At the start of each of its cycles a sub-cycled module
 * takes a snapshot of the whole run (every field with all its slots and
 * the particle count, the clock, every module's and transfer's cycle state
 * and their save()) into an in-memory checkpoint allocated at set-up.  When
 * the module rejects its advance at the cycle's end (or a non-finite value
 * appears then), the fast modules' steps since the cycle's start were
 * taken on a state the slow module cannot follow: the run goes back to the
 * snapshot (load() of every module and transfer, every field), and the
 * cycle is redone with every step capped at `reduction` times the failed
 * cycle's mean step, the same number of steps; the fast modules redo their
 * steps.  The cap holds until the module's next accepted advance; a cycle
 * rejected max_retries times, or whose cap falls below dt_min, stops the
 * run.  Counters of work done (rejections, undone cycles, coupling sweeps)
 * are not rewound.  With several sub-cycled modules, a snapshot newer than
 * the time gone back to is taken anew there.
 *
 * Coupling iterations (scene section `coupling`, iterations > 1).  The
 * iterate is every field a transfer writes that a sweep reads before its
 * writer runs (a field read only after its writer ran is recomputed
 * within the sweep).  After
 * the step's start is saved (fields, modules' and transfers' save) the step
 * is swept: modules and transfers as above.  The residual is the 2-norm of
 * (new - old) over the 2-norm of new, over all iterate values (the
 * absolute norm when new is zero).  Below the tolerance the sweep's state
 * is kept.  Otherwise the next iterate is old + omega (new - old), omega
 * being 1 (none), the constant, or Aitken's dynamic factor (Irons and
 * Tuck; Kuettler and Wall 2008): omega_k = -omega_(k-1) r_(k-1).(r_k -
 * r_(k-1)) / |r_k - r_(k-1)|^2, starting from `omega` at each step; the
 * modules and transfers are restored to the step's start, the iterate is
 * written into its fields and the step is swept again.  A step that does
 * not converge in `iterations` sweeps is rejected like any step
 * (BREACH_RETRY: a smaller step often couples more weakly); the run stops
 * with the residual reached, the tolerance and the transfers once the
 * retries or dt_min are exhausted.
 *
 * Nothing is allocated in the time loop: snapshots, iterate buffers and
 * field backups are sized at set-up (a snapshot's arena grows only when the
 * particle count outgrows it, like the fields themselves).
 */
#include "run.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ctx.h"
#include "fields.h"
#include "output.h"
#include "scene.h"

/* Times closer than this fraction of max(dt_max, |t|) are the same time
 * (an output or checkpoint is due): rounding of t, far below any step. */
#define TIME_SNAP_FRACTION 1e-9
/* A step that would stop closer than this fraction of itself short of its
 * stop time (an output, a checkpoint, the end) goes to it: far above the
 * rounding that adding steps to t accumulates between two stops (10^6
 * steps of 1e-3 s left t some 1e-11 s short of t = 1000 s, which then took
 * a sliver step of its own and wrote its output twice), far below any
 * change of the step that matters. */
#define STEP_SNAP_FRACTION 1e-6
/* A step that would leave less than a tenth of itself before its stop
 * time (t_stop - t < STEP_SPLIT dt) is split into two equal ones instead
 * of a full step and a sliver: the projection's pressure increment goes
 * as 1 / dt on what the wet set's change leaves of the divergence, and a
 * sliver step of 6e-5 s after 8e-3 s ones (dam A1 reaching its end time)
 * put a bottom head of -1 m into the last output.  A wider split (any
 * remainder below one step) changes the steps of most runs that write
 * often, to no gain. */
#define STEP_SPLIT 1.1
/* Wall time between progress updates on a terminal / in a log [s]. */
#define PROGRESS_LINE_PERIOD 0.25
#define PROGRESS_LOG_PERIOD 10.0

/* Bytes a snapshot arena starts with besides the fields' own: clocks and
 * module blobs of a small run fit, larger ones grow it once at set-up. */
#define MARK_RESERVE_EXTRA 65536

#define CLOCK_KEY "scheduler/clock"
#define MODULES_KEY "scheduler/modules"
#define SCENE_HASH_KEY "scheduler/scene_hash"
/* The modules' and transfers' names, one a line, in scene order: a restart
 * of a scene whose instances were renamed or reordered is refused. */
#define NAMES_KEY "scheduler/names"
/* Longest names list checked (64 instances of 60 characters fit). */
#define NAMES_MAX 4096
/* Context scratch buffer for the modules' clocks in checkpoints. */
#define SCHEDULER_SCRATCH_CLOCKS "kernel/scheduler-clocks"

static double next_output_time(const breach_run *run)
{
  double next = INFINITY;
  if (run->out_every > 0)
    next = run->t_start + (double)(run->clock.out_every_k + 1) * run->out_every;
  if ((size_t)run->clock.out_times_k < run->n_out_times)
    next = fmin(next, run->out_times[run->clock.out_times_k]);
  return next;
}

static double next_checkpoint_time(const breach_run *run)
{
  if (run->ckpt_every <= 0) return INFINITY;
  return run->t_start + (double)(run->clock.ckpt_k + 1) * run->ckpt_every;
}

/* [m/s] the module's motion at the end of its last accepted step. */
static int module_motion(breach_run *run, struct run_module *mod, double *speed)
{
  *speed = 0;
  int rc = mod->m->motion(mod->inst->state, speed);
  if (rc) {
    if (!breach_error_code(run->ctx))
      BREACH_ERROR(run->ctx, rc, "module '%s': motion failed", mod->name);
    return rc < 0 ? rc : BREACH_ERR_PLUGIN;
  }
  BREACH_CHECK(*speed >= 0 && isfinite(*speed), run->ctx, BREACH_ERR_PLUGIN,
               "module '%s' reported a motion of %g m/s at t = %g s",
               mod->name, *speed, run->clock.t);
  return BREACH_OK;
}

/* The cycle length of a policy-driven module at the start of its cycle.
 * d: its own stable step [s]; dt_fast: the step of the other modules [s]. */
static int choose_cycle(breach_run *run, struct run_module *mod, double d,
                        double dt_fast)
{
  double k = 1, speed = 0;
  switch (mod->policy) {
  case RUN_SUBCYCLE_FIXED:
    return BREACH_OK;
  case RUN_SUBCYCLE_AUTO:
    /* as many fast steps as the module's own stable step holds */
    if (!BREACH_HAS(mod->m, stable_dt)) return BREACH_OK;
    k = isfinite(d) ? floor(d / dt_fast) : mod->k_max;
    break;
  case RUN_SUBCYCLE_MOTION:
    BREACH_CALL(module_motion(run, mod, &speed));
    k = speed > mod->speed ? mod->moving : mod->rest;
    break;
  case RUN_SUBCYCLE_ADAPTIVE:
    BREACH_CALL(module_motion(run, mod, &speed));
    k = isfinite(d) ? floor(d / dt_fast) : mod->k_max;
    /* k dt speed <= fraction h_min: the others see the material frozen for
     * the cycle, so it may move only part of a cell */
    if (speed > 0) k = fmin(k, floor(mod->fraction * run->h_min / (speed * dt_fast)));
    break;
  }
  mod->k = (int)fmax(1.0, fmin(k, (double)(mod->k_max > 0 ? mod->k_max
                                                         : run->max_subcycle)));
  return BREACH_OK;
}

/* Smallest stable step over the modules; sub-cycled modules advance k steps
 * at once, so their limit on one scheduler step is dt / k. */
static int stable_dt(breach_run *run, double *dt)
{
  breach_ctx *ctx = run->ctx;
  double fast = INFINITY;
  for (size_t i = 0; i < run->n_modules; i++) {
    struct run_module *mod = &run->modules[i];
    if (!BREACH_HAS(mod->m, stable_dt) || mod->subcycle != 1) continue;
    double d = INFINITY;
    int rc = mod->m->stable_dt(mod->inst->state, run->clock.t, &d);
    if (rc) {
      if (!breach_error_code(ctx))
        BREACH_ERROR(ctx, rc, "module '%s': stable_dt failed", mod->name);
      return rc < 0 ? rc : BREACH_ERR_SOLVER;
    }
    BREACH_CHECK(d > 0 && !isnan(d), ctx, BREACH_ERR_PLUGIN, "module '%s' "
                 "returned a stable step of %g s at t = %g s", mod->name, d,
                 run->clock.t);
    fast = fmin(fast, d);
  }
  double dt_fast = fmin(fast, *dt);
  if (run->clock.dt_cap > 0) dt_fast = fmin(dt_fast, run->clock.dt_cap);
  for (size_t i = 0; i < run->n_modules; i++) {
    struct run_module *mod = &run->modules[i];
    if (mod->subcycle == 1) continue;
    double d = INFINITY;
    if (BREACH_HAS(mod->m, stable_dt))
      BREACH_CALL(mod->m->stable_dt(mod->inst->state, run->clock.t, &d));
    /* a cycle being redone keeps its length: only its steps shrink */
    if (mod->subcycle == 0 && mod->since == 0 && run->clock.cap_owner != (int)i)
      BREACH_CALL(choose_cycle(run, mod, d, dt_fast));
    double left = (double)(mod->k - mod->since);
    fast = fmin(fast, d / left);
  }
  *dt = fmin(*dt, fast);
  if (run->clock.dt_cap > 0) *dt = fmin(*dt, run->clock.dt_cap);
  return BREACH_OK;
}

/* A fatal status from a module or transfer: keep its message and say who
 * failed, where its scene entry is, and when. */
static int report_failure(breach_run *run, int rc, const breach_snode *node,
                          const char *who, double t)
{
  breach_ctx *ctx = run->ctx;
  char msg[1024];
  snprintf(msg, sizeof msg, "%s", breach_error_code(ctx)
                                      ? breach_error_message(ctx)
                                      : breach_status_text(rc));
  int code = breach_error_code(ctx) ? breach_error_code(ctx) : rc;
  breach_error_set(ctx, code < 0 ? code : BREACH_ERR_SOLVER, __FILE__,
                   __LINE__, __func__, "%s: %s failed in the step from t = "
                   "%g s: %s", breach_snode_where(node), who, t, msg);
  return rc < 0 ? rc : BREACH_ERR_SOLVER;
}

/* breach_run_inject_nan's NaN, once `who` advanced or applied. */
static void inject_nan_if_due(breach_run *run, const char *who)
{
  if (!run->hook_nan_who || strcmp(run->hook_nan_who, who) != 0) return;
  breach_field *f = run->hook_nan_field;
  run->hook_nan_who = NULL;
  run->hooked = true;
  if (run->hook_nan_entity >= breach_field_count(f)) return;
  breach_field_data(f, 0)[(size_t)run->hook_nan_entity *
                          (size_t)breach_field_ncomp(f)] = NAN;
}

/* One sweep of the step [t, t + dt]: every module due, each followed by its
 * transfers.  cycle_end: sub-cycled modules finish their cycle in this
 * step.  Returns 0, BREACH_RETRY (with the reason in `why` and in *who the
 * module that rejected, or whose transfer did) or a fatal code. */
static int sweep(breach_run *run, double dt, bool cycle_end, char *why,
                 size_t why_size, int *who)
{
  breach_ctx *ctx = run->ctx;
  const double t_new = run->clock.t + dt;
  for (size_t i = 0; i < run->n_modules; i++) run->modules[i].advanced = false;
  for (size_t k = 0; k < run->n_transfers; k++) run->transfers[k].applied = false;
  for (size_t i = 0; i < run->n_modules; i++) {
    struct run_module *mod = &run->modules[i];
    *who = (int)i;
    if (mod->since + 1 >= mod->k || t_new >= run->t_end || cycle_end) {
      breach_timer_start(mod->timer);
      int rc = mod->m->advance(mod->inst->state, mod->t_last, t_new - mod->t_last);
      breach_timer_stop(mod->timer);
      mod->advanced = true;
      if (rc > 0) {
        snprintf(why, why_size, "module '%s' rejected the step", mod->name);
        return BREACH_RETRY;
      }
      if (rc < 0) return report_failure(run, rc, mod->env.node, mod->name,
                                        mod->t_last);
      inject_nan_if_due(run, mod->name);
      for (size_t f = 0; f < breach_fields_count(run->fields); f++) {
        breach_field *field = breach_fields_at(run->fields, f);
        if (!(breach_field_access(field) & BREACH_FIELD_WRITE)) continue;
        rc = breach_field_check_finite(ctx, run->mesh, field, t_new, mod->name);
        if (rc) {
          snprintf(why, why_size, "%s", breach_error_message(ctx));
          breach_error_clear(ctx);
          return BREACH_RETRY;
        }
      }
    }
    for (size_t k = 0; k < run->n_transfers; k++) {
      struct run_transfer *tr = &run->transfers[k];
      if (tr->after != (int)i || !mod->advanced) continue;
      breach_timer_start(tr->timer);
      int rc = tr->m->apply(tr->inst->state, t_new, t_new - mod->t_last);
      tr->applied = true;
      breach_timer_stop(tr->timer);
      if (rc > 0) {
        snprintf(why, why_size, "transfer '%s' rejected the step", tr->name);
        return BREACH_RETRY;
      }
      if (rc < 0) return report_failure(run, rc, tr->env.node, tr->name,
                                        run->clock.t);
      inject_nan_if_due(run, tr->name);
      /* what a transfer writes is checked as a module's output is, before
       * the next module reads it */
      for (size_t f = 0; f < breach_fields_count(run->fields); f++) {
        breach_field *field = breach_fields_at(run->fields, f);
        const char *writer = breach_field_writer(field);
        if (!writer || strcmp(writer, tr->name) != 0) continue;
        rc = breach_field_check_finite(ctx, run->mesh, field, t_new, tr->name);
        if (rc) {
          snprintf(why, why_size, "%s", breach_error_message(ctx));
          breach_error_clear(ctx);
          return BREACH_RETRY;
        }
      }
    }
  }
  *who = -1;
  if (run->hook_reject) {
    run->hook_reject = false;
    run->hooked = true;
    snprintf(why, why_size, "step from t = %g s rejected on request "
             "(breach_run_reject_next)", run->clock.t);
    return BREACH_RETRY;
  }
  return BREACH_OK;
}

/* ------------------------------------------------------------------------ */
/* Run state in a checkpoint (a file, or a snapshot in memory) */

struct module_clock {
  double t_last;
  long since;
  int k;
  double mark_t;         /* [s] time of the module's cycle snapshot */
  long mark_steps;       /* accepted steps at that time, -1: none */
};

/* Clock and module clocks, only with `clock`; then fields, then every
 * module's and transfer's save(). */
static int save_state(breach_run *run, breach_checkpoint *cp, bool clock)
{
  breach_ctx *ctx = run->ctx;
  int rc = breach_checkpoint_save_fields(cp, run->fields);
  if (!rc && clock)
    rc = breach_checkpoint_put(cp, CLOCK_KEY, &run->clock, sizeof run->clock);
  struct module_clock *mc = breach_scratch(ctx, SCHEDULER_SCRATCH_CLOCKS, (run->n_modules + 1) * sizeof *mc);
  if (!mc) rc = BREACH_ERR_NOMEM;
  for (size_t i = 0; !rc && clock && i < run->n_modules; i++) {
    memset(&mc[i], 0, sizeof mc[i]);
    mc[i].t_last = run->modules[i].t_last;
    mc[i].since = run->modules[i].since;
    mc[i].k = run->modules[i].k;
    mc[i].mark_t = run->modules[i].mark_t;
    mc[i].mark_steps = run->modules[i].mark_steps;
  }
  if (!rc && clock)
    rc = breach_checkpoint_put(cp, MODULES_KEY, mc, run->n_modules * sizeof *mc);
  for (size_t i = 0; !rc && i < run->n_modules; i++) {
    struct run_module *mod = &run->modules[i];
    if (!BREACH_HAS(mod->m, save)) continue;
    char prefix[128];
    snprintf(prefix, sizeof prefix, "module/%s/", mod->name);
    breach_checkpoint_set_prefix(cp, prefix);
    rc = mod->m->save(mod->inst->state, cp);
    breach_checkpoint_set_prefix(cp, "");
  }
  for (size_t k = 0; !rc && k < run->n_transfers; k++) {
    struct run_transfer *tr = &run->transfers[k];
    if (!BREACH_HAS(tr->m, save)) continue;
    char prefix[128];
    snprintf(prefix, sizeof prefix, "transfer/%s/", tr->name);
    breach_checkpoint_set_prefix(cp, prefix);
    rc = tr->m->save(tr->inst->state, cp);
    breach_checkpoint_set_prefix(cp, "");
  }
  return rc;
}

/* The inverse of save_state.  path: the checkpoint's name in messages. */
static int load_state(breach_run *run, breach_checkpoint *cp, bool clock,
                      const char *path)
{
  breach_ctx *ctx = run->ctx;
  int rc = breach_checkpoint_load_fields(cp, run->fields);
  size_t bytes = sizeof run->clock;
  if (!rc && clock) rc = breach_checkpoint_get(cp, CLOCK_KEY, &run->clock, &bytes);
  struct module_clock *mc = breach_scratch(ctx, SCHEDULER_SCRATCH_CLOCKS, (run->n_modules + 1) * sizeof *mc);
  if (!mc) rc = rc ? rc : BREACH_ERR_NOMEM;
  bytes = run->n_modules * sizeof *mc;
  if (!rc && clock) rc = breach_checkpoint_get(cp, MODULES_KEY, mc, &bytes);
  if (!rc && clock && bytes != run->n_modules * sizeof *mc)
    rc = BREACH_ERROR(ctx, BREACH_ERR_INPUT, "checkpoint '%s' holds %zu "
                      "modules; the scene has %zu", path, bytes / sizeof *mc,
                      run->n_modules);
  for (size_t i = 0; !rc && i < run->n_modules; i++) {
    struct run_module *mod = &run->modules[i];
    if (clock) {
      mod->t_last = mc[i].t_last;
      mod->since = mc[i].since;
      mod->k = mc[i].k;
      mod->mark_t = mc[i].mark_t;
      mod->mark_steps = mc[i].mark_steps;
    }
    if (!BREACH_HAS(mod->m, load)) continue;
    char prefix[128];
    snprintf(prefix, sizeof prefix, "module/%s/", mod->name);
    breach_checkpoint_set_prefix(cp, prefix);
    rc = mod->m->load(mod->inst->state, cp);
    breach_checkpoint_set_prefix(cp, "");
  }
  for (size_t k = 0; !rc && k < run->n_transfers; k++) {
    struct run_transfer *tr = &run->transfers[k];
    if (!BREACH_HAS(tr->m, load)) continue;
    char prefix[128];
    snprintf(prefix, sizeof prefix, "transfer/%s/", tr->name);
    breach_checkpoint_set_prefix(cp, prefix);
    rc = tr->m->load(tr->inst->state, cp);
    breach_checkpoint_set_prefix(cp, "");
  }
  return rc;
}

/* ------------------------------------------------------------------------ */
/* Cycle snapshots */

static int take_mark(breach_run *run, struct run_module *mod)
{
  breach_checkpoint_memory_clear(mod->mark);
  mod->mark_t = run->clock.t;
  mod->mark_steps = run->clock.steps;
  BREACH_CALL(breach_output_csv_mark(run->out, mod->csv_marks, mod->n_csv_marks));
  return save_state(run, mod->mark, true);
}

/* Back to the start of module i's cycle, after its advance at the end of
 * the cycle, ending at t_new, was rejected for `why`. */
static int undo_cycle(breach_run *run, int i, double t_new, const char *why)
{
  breach_ctx *ctx = run->ctx;
  struct run_module *mod = &run->modules[i];
  const double t0 = mod->mark_t;
  const long steps = run->clock.steps - mod->mark_steps + 1;
  const long tries = run->clock.cap_owner == i ? run->clock.cycle_tries + 1 : 1;
  const double cap = run->reduction * (t_new - t0) / (double)steps;
  BREACH_CHECK(tries <= run->max_retries, ctx, BREACH_ERR_SOLVER,
               "cycle of module '%s' from t = %g s rejected %ld times "
               "(time.max_retries); last reason: %s", mod->name, t0, tries,
               why);
  BREACH_CHECK(cap >= run->dt_min, ctx, BREACH_ERR_SOLVER, "cycle of module "
               "'%s' from t = %g s rejected %ld times: dt = %g s fell below "
               "time.dt_min = %g s (last reason: %s)", mod->name, t0, tries,
               cap, run->dt_min, why);
  /* what counts work done survives the rewind */
  const struct run_clock now = run->clock;
  BREACH_CALL(load_state(run, mod->mark, true, "cycle snapshot"));
  /* the rows of the undone steps go too */
  BREACH_CALL(breach_output_csv_rewind(run->out, mod->csv_marks, mod->n_csv_marks));
  run->clock.rejected = now.rejected;
  run->clock.cycles_undone = now.cycles_undone + 1;
  run->clock.coupled_steps = now.coupled_steps;
  run->clock.iterations = now.iterations;
  run->clock.iterations_max = now.iterations_max;
  run->clock.residual_last = now.residual_last;
  run->clock.residual_max = now.residual_max;
  run->clock.dt_cap = cap;
  run->clock.cap_owner = i;
  run->clock.cycle_tries = tries;
  for (size_t j = 0; j < run->n_modules; j++) {
    struct run_module *other = &run->modules[j];
    if ((int)j != i && other->mark && other->mark_steps > mod->mark_steps)
      BREACH_CALL(take_mark(run, other));
  }
  breach_log(ctx, BREACH_LOG_DEBUG, "scheduler", "t = %g s: cycle of module "
             "'%s' from t = %g s (%ld steps) rejected (%s); redoing it with "
             "steps of at most %g s", t_new, mod->name, t0, steps, why, cap);
  return BREACH_OK;
}

/* ------------------------------------------------------------------------ */
/* Coupling iterations */

/* Position of a module or transfer in a sweep (modules in order, each
 * followed by its transfers), or -1. */
static long sweep_position(const breach_run *run, const char *name)
{
  long pos = 0;
  for (size_t i = 0; i < run->n_modules; i++) {
    if (strcmp(run->modules[i].name, name) == 0) return pos;
    pos++;
    for (size_t k = 0; k < run->n_transfers; k++) {
      if (run->transfers[k].after != (int)i) continue;
      if (strcmp(run->transfers[k].name, name) == 0) return pos;
      pos++;
    }
  }
  return -1;
}

/* Whether some plugin reads the field in a sweep before (or as) its writer
 * runs, so that the sweep starts from the previous sweep's value. */
static bool lagged(const breach_run *run, const breach_field *f)
{
  const char *writer = breach_field_writer(f);
  long p = writer ? sweep_position(run, writer) : -1;
  for (size_t k = 0; k < breach_field_declaration_count(f); k++) {
    const char *who;
    unsigned access;
    breach_field_declaration(f, k, &who, &access);
    if (!(access & BREACH_FIELD_READ)) continue;
    long q = sweep_position(run, who);
    if (q >= 0 && q <= p) return true;
  }
  return false;
}

static void iterate_read(struct run_coupling *c, double *to)
{
  size_t at = 0;
  for (size_t f = 0; f < c->n_fields; f++) {
    size_t n = (size_t)breach_field_count(c->fields[f]) *
               (size_t)breach_field_ncomp(c->fields[f]);
    memcpy(to + at, breach_field_data(c->fields[f], 0), n * sizeof *to);
    at += n;
  }
}

static void iterate_write(struct run_coupling *c, const double *from)
{
  size_t at = 0;
  for (size_t f = 0; f < c->n_fields; f++) {
    size_t n = (size_t)breach_field_count(c->fields[f]) *
               (size_t)breach_field_ncomp(c->fields[f]);
    memcpy(breach_field_data(c->fields[f], 0), from + at, n * sizeof *from);
    at += n;
  }
}

/* One attempt at the step [t, t + dt]: a sweep, or sweeps until the
 * coupling converges (see the top of the file). */
static int attempt(breach_run *run, double dt, bool cycle_end, char *why,
                   size_t why_size, int *who)
{
  struct run_coupling *c = &run->coupling;
  if (c->iterations <= 1) return sweep(run, dt, cycle_end, why, why_size, who);
  breach_checkpoint_memory_clear(c->start);
  BREACH_CALL(save_state(run, c->start, false));
  const size_t n = c->n_values;
  iterate_read(c, c->x);
  double omega = c->relaxation == RUN_RELAX_NONE ? 1.0 : c->omega;
  double residual = INFINITY;
  for (long it = 1; it <= c->iterations; it++) {
    if (it > 1) {
      BREACH_CALL(load_state(run, c->start, false, "step start"));
      iterate_write(c, c->x);
    }
    int rc = sweep(run, dt, cycle_end, why, why_size, who);
    if (rc) return rc;
    iterate_read(c, c->r);
    double rr = 0, nn = 0;
    for (size_t v = 0; v < n; v++) {
      nn += c->r[v] * c->r[v];
      c->r[v] -= c->x[v];
      rr += c->r[v] * c->r[v];
    }
    residual = nn > 0 ? sqrt(rr / nn) : sqrt(rr);
    run->clock.iterations++;
    if (residual <= c->tolerance) {
      run->clock.coupled_steps++;
      if (it > run->clock.iterations_max) run->clock.iterations_max = it;
      run->clock.residual_last = residual;
      run->clock.residual_max = fmax(run->clock.residual_max, residual);
      return BREACH_OK;
    }
    if (c->relaxation == RUN_RELAX_AITKEN && it > 1) {
      double num = 0, den = 0;
      for (size_t v = 0; v < n; v++) {
        double d = c->r[v] - c->r_prev[v];
        num += c->r_prev[v] * d;
        den += d * d;
      }
      if (den > 0) omega = -omega * num / den;
    }
    for (size_t v = 0; v < n; v++) {
      c->x[v] += omega * c->r[v];
      c->r_prev[v] = c->r[v];
    }
  }
  *who = -1;
  snprintf(why, why_size, "coupling did not converge in %ld sweeps in the "
           "step from t = %g s to %g s: residual %.3g > tolerance %g "
           "(transfers: %s)", c->iterations, run->clock.t, run->clock.t + dt,
           residual, c->tolerance, c->transfers);
  return BREACH_RETRY;
}

static int rollback(breach_run *run)
{
  BREACH_CALL(breach_fields_rollback(run->fields));
  for (size_t i = 0; i < run->n_modules; i++) {
    struct run_module *mod = &run->modules[i];
    if (!mod->advanced || !BREACH_HAS(mod->m, rollback)) continue;
    int rc = mod->m->rollback(mod->inst->state, mod->t_last);
    if (rc) return report_failure(run, rc, mod->env.node, mod->name,
                                  mod->t_last);
  }
  for (size_t k = 0; k < run->n_transfers; k++) {
    struct run_transfer *tr = &run->transfers[k];
    if (!tr->applied || !BREACH_HAS(tr->m, rollback)) continue;
    int rc = tr->m->rollback(tr->inst->state, run->clock.t);
    if (rc) return report_failure(run, rc, tr->env.node, tr->name,
                                  run->clock.t);
  }
  return BREACH_OK;
}

static int accept(breach_run *run, double t_new)
{
  run->clock.t = t_new;
  run->clock.steps++;
  int owner = run->clock.cap_owner;
  if (owner >= 0 && run->modules[owner].advanced) {
    run->clock.dt_cap = 0;
    run->clock.cap_owner = -1;
    run->clock.cycle_tries = 0;
  }
  for (size_t i = 0; i < run->n_modules; i++) {
    struct run_module *mod = &run->modules[i];
    if (mod->advanced) {
      mod->t_last = t_new;
      mod->since = 0;
      if (BREACH_HAS(mod->m, accept)) {
        int rc = mod->m->accept(mod->inst->state, t_new);
        if (rc) return report_failure(run, rc, mod->env.node, mod->name,
                                      run->clock.t);
      }
    } else {
      mod->since++;
    }
  }
  for (size_t k = 0; k < run->n_transfers; k++) {
    struct run_transfer *tr = &run->transfers[k];
    if (!tr->applied || !BREACH_HAS(tr->m, accept)) continue;
    int rc = tr->m->accept(tr->inst->state, t_new);
    if (rc) return report_failure(run, rc, tr->env.node, tr->name,
                                  run->clock.t);
  }
  return breach_output_probe(run->out, t_new);
}

static void format_duration(char *buf, size_t size, double s)
{
  if (!isfinite(s) || s < 0) {
    snprintf(buf, size, "--:--:--");
    return;
  }
  long total = (long)(s + 0.5);
  snprintf(buf, size, "%ld:%02ld:%02ld", total / 3600, (total / 60) % 60,
           total % 60);
}

static void progress(breach_run *run, double dt, bool final)
{
  if (run->progress == BREACH_PROGRESS_NONE) return;
  double now = breach_wtime();
  bool line = run->progress == BREACH_PROGRESS_LINE ||
              (run->progress == BREACH_PROGRESS_AUTO && isatty(STDERR_FILENO));
  double period = line ? PROGRESS_LINE_PERIOD : PROGRESS_LOG_PERIOD;
  if (!final && now - run->wall_last_progress < period) return;
  run->wall_last_progress = now;
  double wall = now - run->wall_start;
  long steps = run->clock.steps - run->steps_at_start;
  double rate = wall > 0 ? (double)steps / wall : 0.0;
  double done = run->clock.t - run->t_start;
  double eta = done > 0 ? wall * (run->t_end - run->clock.t) / done : INFINITY;
  char eta_text[32], wall_text[32];
  format_duration(eta_text, sizeof eta_text, eta);
  format_duration(wall_text, sizeof wall_text, wall);
  char text[256];
  snprintf(text, sizeof text, "t = %.6g / %.6g s  dt = %.3g s  step %ld  "
           "%.1f steps/s  elapsed %s  ETA %s", run->clock.t, run->t_end, dt,
           run->clock.steps, rate, wall_text, eta_text);
  if (line) {
    fprintf(stderr, "\r%-100s", text);
    if (final) fputc('\n', stderr);
    fflush(stderr);
    run->progress_line_open = !final;
  } else {
    breach_log(run->ctx, BREACH_LOG_INFO, "progress", "%s", text);
  }
}

static void end_progress_line(breach_run *run)
{
  if (run->progress_line_open) {
    fputc('\n', stderr);
    run->progress_line_open = false;
  }
}

/* Resident memory of the process [KiB] (VmRSS of /proc/self/status; 0
 * where there is none). */
static long resident_kib(void)
{
  FILE *f = fopen("/proc/self/status", "r");
  if (!f) return 0;
  char line[256];
  long kib = 0;
  while (fgets(line, sizeof line, f))
    if (sscanf(line, "VmRSS: %ld kB", &kib) == 1) break;
  fclose(f);
  return kib;
}

static void report(breach_run *run)
{
  breach_ctx *ctx = run->ctx;
  double wall = breach_wtime() - run->wall_start;
  breach_log(ctx, BREACH_LOG_INFO, "run", "t = %g s after %ld steps (%ld "
             "rejected) in %.3f s wall time", run->clock.t, run->clock.steps,
             run->clock.rejected, wall);
  if (run->clock.cycles_undone)
    breach_log(ctx, BREACH_LOG_INFO, "subcycle", "%ld cycles of sub-cycled "
               "modules undone and redone", run->clock.cycles_undone);
  if (run->coupling.iterations > 1)
    breach_log(ctx, BREACH_LOG_INFO, "coupling", "%ld sweeps over %ld steps "
               "(%.2f per step, at most %ld in one), last residual %.3g, "
               "largest %.3g (tolerance %g, relaxation %s)",
               run->clock.iterations, run->clock.coupled_steps,
               run->clock.coupled_steps
                   ? (double)run->clock.iterations / (double)run->clock.coupled_steps
                   : 0.0,
               run->clock.iterations_max, run->clock.residual_last,
               run->clock.residual_max, run->coupling.tolerance,
               breach_param_string(run->coupling.params, "relaxation"));
  for (size_t i = 0; i < run->n_modules; i++)
    if (BREACH_HAS(run->modules[i].m, report))
      run->modules[i].m->report(run->modules[i].inst->state);
  for (size_t k = 0; k < run->n_transfers; k++)
    if (BREACH_HAS(run->transfers[k].m, report))
      run->transfers[k].m->report(run->transfers[k].inst->state);
  run->rss_end_kib = resident_kib();
  /* [KiB/MiB] */
  const double kib_per_mib = 1024.0;
  if (run->rss_first_kib)
    breach_log(ctx, BREACH_LOG_INFO, "memory", "resident %.1f MiB after the "
               "first checkpoint (step %ld), %.1f MiB at the end (step %ld)",
               (double)run->rss_first_kib / kib_per_mib, run->rss_first_step,
               (double)run->rss_end_kib / kib_per_mib, run->clock.steps);
  else
    breach_log(ctx, BREACH_LOG_INFO, "memory", "resident %.1f MiB at the end",
               (double)run->rss_end_kib / kib_per_mib);
  for (size_t i = 0; i < breach_ctx_timer_count(ctx); i++) {
    breach_timer *t = breach_ctx_timer_at(ctx, i);
    if (!breach_timer_calls(t)) continue;
    breach_log(ctx, BREACH_LOG_INFO, "timers", "%-28s %10.3f s %6.1f %% "
               "%9ld calls", breach_timer_name(t), breach_timer_total(t),
               wall > 0 ? 100.0 * breach_timer_total(t) / wall : 0.0,
               breach_timer_calls(t));
  }
}

static int write_output_if_due(breach_run *run, bool force)
{
  double next = next_output_time(run);
  double t = run->clock.t;
  bool due = force;
  while (next <= t + TIME_SNAP_FRACTION * fmax(run->dt_max, fabs(t))) {
    due = true;
    if (run->out_every > 0 &&
        run->t_start + (double)(run->clock.out_every_k + 1) * run->out_every == next)
      run->clock.out_every_k++;
    else
      run->clock.out_times_k++;
    next = next_output_time(run);
  }
  if (!due) return BREACH_OK;
  breach_timer *timer = breach_timer_get(run->ctx, "output");
  breach_timer_start(timer);
  int rc = breach_output_write(run->out, t);
  for (size_t i = 0; !rc && i < run->n_modules; i++)
    if (BREACH_HAS(run->modules[i].m, output))
      rc = run->modules[i].m->output(run->modules[i].inst->state, t);
  if (!rc) rc = breach_output_flush(run->out);
  breach_timer_stop(timer);
  return rc;
}

static int checkpoint_if_due(breach_run *run)
{
  bool due = false;
  double next = next_checkpoint_time(run);
  while (next <= run->clock.t + TIME_SNAP_FRACTION * fmax(run->dt_max, run->clock.t)) {
    run->clock.ckpt_k++;
    next = next_checkpoint_time(run);
    due = true;
  }
  if (run->ckpt_wall > 0 && breach_wtime() - run->wall_last_ckpt >= run->ckpt_wall)
    due = true;
  if (!due) return BREACH_OK;
  run->wall_last_ckpt = breach_wtime();
  int rc = breach_run_checkpoint(run, run->ckpt_path);
  if (!rc && !run->rss_first_kib) {
    run->rss_first_kib = resident_kib();
    run->rss_first_step = run->clock.steps;
  }
  return rc;
}

/* One scheduler step with its retries. */
static int step(breach_run *run)
{
  breach_ctx *ctx = run->ctx;
  double dt = run->clock.dt_prev > 0 ? fmin(run->dt_max, run->growth * run->clock.dt_prev)
                                     : run->dt_initial;
  BREACH_CALL(stable_dt(run, &dt));
  const double t = run->clock.t;
  for (size_t i = 0; i < run->n_modules; i++) {
    struct run_module *mod = &run->modules[i];
    if (mod->mark && mod->since == 0 && mod->mark_steps != run->clock.steps)
      BREACH_CALL(take_mark(run, mod));
  }
  double t_stop = fmin(run->t_end, fmin(next_output_time(run), next_checkpoint_time(run)));
  char why[1024] = "";
  for (long tries = 0;; tries++) {
    BREACH_CHECK(dt >= run->dt_min, ctx, BREACH_ERR_SOLVER,
                 "step from t = %g s rejected %ld times: dt = %g s fell below "
                 "time.dt_min = %g s (last reason: %s)", t, tries, dt,
                 run->dt_min, why[0] ? why : "stable step too small");
    double t_new = t + dt;
    if (t_new >= t_stop - STEP_SNAP_FRACTION * dt) t_new = t_stop;
    /* no sliver before a stop: the step goes half way, and the next one
     * lands (STEP_SPLIT) */
    else if (t_stop - t < STEP_SPLIT * dt) t_new = t + 0.5 * (t_stop - t);
    double dt_try = t_new - t;
    BREACH_CALL(breach_fields_begin_step(run->fields));
    int who = -1;
    int rc = attempt(run, dt_try, t_new == t_stop, why, sizeof why, &who);
    if (rc == 0) {
      run->hooked = false; /* a NaN injected and not trapped shows in the state */
      BREACH_CALL(accept(run, t_new));
      /* a step cut short by an output time does not limit the next one */
      run->clock.dt_prev = t_new == t_stop && dt_try < dt ? dt : dt_try;
      progress(run, dt_try, false);
      return BREACH_OK;
    }
    if (rc < 0) return rc;
    breach_error_clear(ctx);
    run->clock.rejected++;
    if (run->hooked) {
      /* a test hook's rejection: back to the step's start, and the caller
       * looks at the state before any retry */
      run->hooked = false;
      run->hook_nan_who = NULL;
      BREACH_CALL(rollback(run));
      return BREACH_ERROR(ctx, BREACH_RETRY, "%s", why);
    }
    if (who >= 0 && run->modules[who].mark && run->modules[who].advanced) {
      /* a sub-cycled module rejected its cycle: back to the cycle's start */
      BREACH_CALL(breach_fields_rollback(run->fields));
      return undo_cycle(run, who, t_new, why);
    }
    BREACH_CALL(rollback(run));
    BREACH_CHECK(tries < run->max_retries, ctx, BREACH_ERR_SOLVER,
                 "step from t = %g s rejected %ld times (time.max_retries); "
                 "last reason: %s", t, tries + 1, why);
    breach_log(ctx, BREACH_LOG_DEBUG, "scheduler", "t = %g s: dt = %g s "
               "rejected (%s); retrying with %g s", t, dt_try, why,
               run->reduction * dt_try);
    dt = run->reduction * dt_try;
  }
}

/* OpenMP threads for the plugins' loops: the context's count, when set. */
static void apply_threads(const breach_run *run)
{
  if (breach_ctx_threads(run->ctx) > 0) omp_set_num_threads(breach_ctx_threads(run->ctx));
}

/* One turn of the time loop: a step, then what falls due. */
static int turn(breach_run *run)
{
  int rc = step(run);
  if (!rc) rc = write_output_if_due(run, run->clock.t >= run->t_end);
  if (!rc) rc = checkpoint_if_due(run);
  return rc;
}

int breach_run_step(breach_run *run)
{
  if (run->clock.t >= run->t_end) return BREACH_OK;
  apply_threads(run);
  return turn(run);
}

void breach_run_reject_next(breach_run *run) { run->hook_reject = true; }

int breach_run_inject_nan(breach_run *run, const char *who, const char **field,
                          breach_idx *entity)
{
  breach_ctx *ctx = run->ctx;
  const char *name = NULL;
  for (size_t i = 0; i < run->n_modules && !name; i++)
    if (strcmp(run->modules[i].name, who) == 0) name = run->modules[i].name;
  for (size_t k = 0; k < run->n_transfers && !name; k++)
    if (strcmp(run->transfers[k].name, who) == 0) name = run->transfers[k].name;
  BREACH_CHECK(name, ctx, BREACH_ERR_INPUT, "the run has no module or "
               "transfer '%s'", who);
  for (size_t f = 0; f < breach_fields_count(run->fields); f++) {
    breach_field *fd = breach_fields_at(run->fields, f);
    const char *writer = breach_field_writer(fd);
    if (!writer || strcmp(writer, name) != 0 || breach_field_count(fd) == 0)
      continue;
    run->hook_nan_who = name;
    run->hook_nan_field = fd;
    run->hook_nan_entity = breach_field_count(fd) / 2;
    *field = breach_field_name(fd);
    *entity = run->hook_nan_entity;
    return BREACH_OK;
  }
  return BREACH_ERROR(ctx, BREACH_ERR_INPUT, "'%s' writes no field with "
                      "values", who);
}

int breach_run_snapshot(breach_run *run, breach_checkpoint **snap)
{
  BREACH_CALL(breach_checkpoint_memory_create(
      run->ctx, "snapshot", breach_fields_bytes(run->fields) + MARK_RESERVE_EXTRA,
      snap));
  int rc = save_state(run, *snap, true);
  if (rc) breach_checkpoint_close(snap);
  return rc;
}

void breach_run_snapshot_destroy(breach_checkpoint **snap)
{
  breach_checkpoint_close(snap);
}

bool breach_run_field_restored(const breach_run *run, const char *name)
{
  breach_field *f = breach_fields_find(run->fields, name);
  return f && (breach_field_restored(f) || breach_field_history(f) > 0);
}

const char *breach_run_instance_of(const breach_run *run, int kind,
                                   const char *plugin)
{
  if (kind == BREACH_KIND_MODULE)
    for (size_t i = 0; i < run->n_modules; i++)
      if (strcmp(run->modules[i].inst->plugin->name, plugin) == 0)
        return run->modules[i].name;
  if (kind == BREACH_KIND_TRANSFER)
    for (size_t k = 0; k < run->n_transfers; k++)
      if (strcmp(run->transfers[k].inst->plugin->name, plugin) == 0)
        return run->transfers[k].name;
  return NULL;
}

int breach_run_execute(breach_run *run)
{
  breach_ctx *ctx = run->ctx;
  apply_threads(run);
  run->wall_start = breach_wtime();
  run->wall_last_ckpt = run->wall_start;
  run->wall_last_progress = run->wall_start;
  run->steps_at_start = run->clock.steps;
  int rc = BREACH_OK;
  if (run->clock.steps == 0 && !run->restored)
    rc = write_output_if_due(run, true);
  while (!rc && run->clock.t < run->t_end) {
    if (run->interrupted) {
      end_progress_line(run);
      rc = breach_output_flush(run->out);
      if (!rc) rc = breach_run_checkpoint(run, run->ckpt_path);
      if (!rc)
        rc = BREACH_ERROR(ctx, BREACH_ERR_INTERRUPTED, "interrupted at t = %g "
                          "s; checkpoint written to %s (continue with "
                          "--restart %s)", run->clock.t, run->ckpt_path,
                          run->ckpt_path);
      return rc;
    }
    rc = turn(run);
  }
  end_progress_line(run);
  if (rc) {
    /* keep what was written readable */
    char msg[1024];
    snprintf(msg, sizeof msg, "%s", breach_error_message(ctx));
    int code = breach_error_code(ctx);
    breach_output_flush(run->out);
    breach_error_set(ctx, code ? code : rc, __FILE__, __LINE__, __func__, "%s", msg);
    return rc;
  }
  progress(run, run->clock.dt_prev, true);
  report(run);
  if (!run->on_finish) return BREACH_OK;
  return run->on_finish(run->hook_user, run, run->output_dir,
                        breach_wtime() - run->wall_start);
}

/* ------------------------------------------------------------------------ */
/* Checkpoints */

#define MARK_KEY "scheduler/cycle_snapshot/"
#define MARK_BYTES_KEY "scheduler/cycle_snapshot_bytes/"

/* "module a\nmodule b\ntransfer c\n" into buf; its length. */
static size_t instance_names(const breach_run *run, char *buf, size_t size)
{
  size_t len = 0;
  buf[0] = '\0';
  for (size_t i = 0; i < run->n_modules + run->n_transfers; i++) {
    bool mod = i < run->n_modules;
    const char *name = mod ? run->modules[i].name
                           : run->transfers[i - run->n_modules].name;
    int w = snprintf(buf + len, size - len, "%s %s\n",
                     mod ? "module" : "transfer", name);
    if (w < 0 || len + (size_t)w >= size) break;
    len += (size_t)w;
  }
  return len;
}

/* The checkpoint's instances against the scene's (checkpoints without the
 * list, written before it existed, pass). */
static int check_names(breach_run *run, breach_checkpoint *cp,
                       const char *path)
{
  char have[NAMES_MAX + 1], want[NAMES_MAX];
  size_t bytes = NAMES_MAX;
  if (breach_checkpoint_get(cp, NAMES_KEY, have, &bytes) != 0) {
    breach_error_clear(run->ctx);
    return BREACH_OK;
  }
  have[bytes] = '\0';
  size_t len = instance_names(run, want, sizeof want);
  if (len == bytes && memcmp(have, want, len) == 0) return BREACH_OK;
  /* name the first instance that differs */
  const char *a = have, *b = want;
  while (*a && *b) {
    size_t la = strcspn(a, "\n"), lb = strcspn(b, "\n");
    if (la != lb || memcmp(a, b, la) != 0) break;
    a += la + (a[la] != 0);
    b += lb + (b[lb] != 0);
  }
  int la = (int)strcspn(a, "\n"), lb = (int)strcspn(b, "\n");
  return BREACH_ERROR(run->ctx, BREACH_ERR_INPUT, "checkpoint '%s' does not "
                      "match the scene %s: it holds %.*s where the scene has "
                      "%.*s (renamed, added or removed since?)", path,
                      run->scene_path, la ? la : 7, la ? a : "nothing",
                      lb ? lb : 7, lb ? b : "nothing");
}

int breach_run_checkpoint(breach_run *run, const char *path)
{
  breach_ctx *ctx = run->ctx;
  breach_checkpoint *cp = NULL;
  /* the files a restart continues hold everything up to the checkpoint:
   * the CSV rows still in their buffers go to the system first, so a run
   * killed after the checkpoint is renamed has them (a restart cuts the
   * files back to the checkpoint, it cannot add what never reached them) */
  if (run->out) BREACH_CALL(breach_output_flush(run->out));
  breach_timer *timer = breach_timer_get(ctx, "checkpoint");
  breach_timer_start(timer);
  BREACH_CALL(breach_checkpoint_create(ctx, path, &cp));
  int rc = save_state(run, cp, true);
  if (!rc) rc = breach_checkpoint_put(cp, SCENE_HASH_KEY, &run->scene_hash,
                                      sizeof run->scene_hash);
  char names[NAMES_MAX];
  if (!rc) {
    size_t len = instance_names(run, names, sizeof names);
    rc = breach_checkpoint_put(cp, NAMES_KEY, names, len);
  }
  /* a cycle under way can still be undone after a restart */
  for (size_t i = 0; !rc && i < run->n_modules; i++) {
    struct run_module *mod = &run->modules[i];
    if (!mod->mark) continue;
    char key[192];
    uint64_t bytes = 0;
    const void *image = NULL;
    if (mod->mark_steps >= 0) {
      size_t n = 0;
      image = breach_checkpoint_memory_image(mod->mark, &n);
      bytes = n;
    }
    snprintf(key, sizeof key, MARK_BYTES_KEY "%s", mod->name);
    rc = breach_checkpoint_put(cp, key, &bytes, sizeof bytes);
    snprintf(key, sizeof key, MARK_KEY "%s", mod->name);
    if (!rc) rc = breach_checkpoint_put(cp, key, image, (size_t)bytes);
  }
  int rc_close = breach_checkpoint_close(&cp);
  breach_timer_stop(timer);
  if (!rc) rc = rc_close;
  if (!rc)
    breach_log(ctx, BREACH_LOG_INFO, "run", "checkpoint at t = %g s written to "
               "%s", run->clock.t, path);
  return rc;
}

int breach_run_restore(breach_run *run, const char *path)
{
  breach_ctx *ctx = run->ctx;
  breach_checkpoint *cp = NULL;
  BREACH_CALL(breach_checkpoint_open(ctx, path, &cp));
  int rc = check_names(run, cp, path);
  if (!rc) rc = load_state(run, cp, true, path);
  uint64_t hash = 0;
  size_t bytes = sizeof hash;
  if (!rc) rc = breach_checkpoint_get(cp, SCENE_HASH_KEY, &hash, &bytes);
  if (!rc && hash != run->scene_hash)
    breach_log(ctx, BREACH_LOG_WARN, "run", "the scene %s changed since the "
               "checkpoint %s was written", run->scene_path, path);
  for (size_t i = 0; !rc && i < run->n_modules; i++) {
    struct run_module *mod = &run->modules[i];
    if (!mod->mark) continue;
    char key[192];
    uint64_t n = 0;
    bytes = sizeof n;
    snprintf(key, sizeof key, MARK_BYTES_KEY "%s", mod->name);
    rc = breach_checkpoint_get(cp, key, &n, &bytes);
    void *image = rc ? NULL : breach_scratch(ctx, "kernel/scheduler-checkpoint-image", (size_t)n + 1);
    if (!rc && !image) rc = BREACH_ERR_NOMEM;
    bytes = (size_t)n;
    snprintf(key, sizeof key, MARK_KEY "%s", mod->name);
    if (!rc) rc = breach_checkpoint_get(cp, key, image, &bytes);
    if (!rc) rc = breach_checkpoint_memory_set_image(mod->mark, image, bytes);
  }
  int rc_close = breach_checkpoint_close(&cp);
  if (!rc) rc = rc_close;
  if (!rc) run->restored = true;
  if (!rc)
    breach_log(ctx, BREACH_LOG_INFO, "run", "restarted from %s at t = %g s, "
               "step %ld", path, run->clock.t, run->clock.steps);
  return rc;
}

/* ------------------------------------------------------------------------ */
/* Set-up */


int breach_run_prepare(breach_run *run)
{
  breach_ctx *ctx = run->ctx;
  run->clock.cap_owner = -1;
  run->h_min = INFINITY;
  for (breach_idx e = 0; e < run->mesh->n_elems; e++)
    run->h_min = fmin(run->h_min, run->mesh->elem_hmin[e]);
  const size_t reserve = breach_fields_bytes(run->fields) + MARK_RESERVE_EXTRA;
  for (size_t i = 0; i < run->n_modules; i++) {
    struct run_module *mod = &run->modules[i];
    mod->mark_steps = -1;
    mod->mark_t = run->t_start;
    if (mod->subcycle == 1) continue;
    char name[160];
    snprintf(name, sizeof name, "cycle snapshot of module '%s'", mod->name);
    BREACH_CALL(breach_checkpoint_memory_create(ctx, name, reserve, &mod->mark));
    mod->n_csv_marks = breach_output_csv_count(run->out);
    mod->csv_marks = breach_calloc(ctx, mod->n_csv_marks + 1, sizeof *mod->csv_marks);
    if (!mod->csv_marks) return BREACH_ERR_NOMEM;
    /* sizes the arena: the time loop then only reuses it */
    BREACH_CALL(save_state(run, mod->mark, true));
    breach_checkpoint_memory_clear(mod->mark);
  }
  struct run_coupling *c = &run->coupling;
  if (c->iterations <= 1) return BREACH_OK;
  const breach_snode *where = breach_param_node(c->params, "iterations");
  /* the iterate is what a sweep reads before it writes it: a field read
   * only after its writer ran is recomputed within the sweep, and counting
   * it would blur the residual Aitken's factor is formed from */
  size_t kept = 0;
  for (size_t f = 0; f < c->n_fields; f++)
    if (lagged(run, c->fields[f])) c->fields[kept++] = c->fields[f];
  c->n_fields = kept;
  BREACH_CHECK(c->n_fields > 0, ctx, BREACH_ERR_INPUT, "%s: coupling."
               "iterations = %ld, but no transfer writes a field that a "
               "module or transfer reads before it: there is nothing to "
               "iterate on",
               breach_snode_where(where), c->iterations);
  c->n_values = 0;
  for (size_t f = 0; f < c->n_fields; f++) {
    BREACH_CHECK(breach_field_loc(c->fields[f]) != BREACH_LOC_PARTICLE, ctx,
                 BREACH_ERR_INPUT, "%s: coupling iterations work on node and "
                 "element fields; transfer-written field '%s' is on particles",
                 breach_snode_where(where), breach_field_name(c->fields[f]));
    c->n_values += (size_t)breach_field_count(c->fields[f]) *
                   (size_t)breach_field_ncomp(c->fields[f]);
  }
  c->x = breach_calloc(ctx, 3 * c->n_values + 1, sizeof *c->x);
  if (!c->x) return BREACH_ERR_NOMEM;
  c->r = c->x + c->n_values;
  c->r_prev = c->r + c->n_values;
  BREACH_CALL(breach_checkpoint_memory_create(ctx, "coupling step start",
                                              reserve, &c->start));
  BREACH_CALL(save_state(run, c->start, false));
  breach_checkpoint_memory_clear(c->start);
  return BREACH_OK;
}

void breach_run_release(breach_run *run)
{
  for (size_t i = 0; i < run->n_modules; i++) {
    breach_checkpoint_close(&run->modules[i].mark);
    free(run->modules[i].csv_marks);
    run->modules[i].csv_marks = NULL;
  }
  struct run_coupling *c = &run->coupling;
  breach_checkpoint_close(&c->start);
  free(c->x);
  c->x = c->r = c->r_prev = NULL;
  free(c->fields);
  c->fields = NULL;
  free(c->transfers);
  c->transfers = NULL;
  breach_params_destroy(&c->params, NULL);
}

int breach_run_checkpoint_time(breach_ctx *ctx, const char *path, double *t)
{
  breach_checkpoint *cp = NULL;
  BREACH_CALL(breach_checkpoint_open(ctx, path, &cp));
  struct run_clock clock;
  size_t bytes = sizeof clock;
  int rc = breach_checkpoint_get(cp, CLOCK_KEY, &clock, &bytes);
  int rc_close = breach_checkpoint_close(&cp);
  BREACH_CALL(rc);
  BREACH_CALL(rc_close);
  *t = clock.t;
  return BREACH_OK;
}
