/* The scheduler: advances the modules of a run in time.
 *
 * Each step: the step size is the smallest of dt_max, growth x the last
 * step, every module's stable step (divided by its sub-cycle count), and
 * the time left to the next output, checkpoint or end time.  The modules
 * advance in the scene's order, each followed by its transfers.  A module
 * that rejects the step (BREACH_RETRY), or a non-finite value in a field
 * it writes, rolls every module and field back to the step's start and
 * the step is retried `reduction` times smaller, up to max_retries times.
 */
#include "run.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ctx.h"
#include "fields.h"
#include "output.h"
#include "plot.h"

/* Times closer than this fraction of the current step are the same time:
 * a step that would stop this close short of an output time goes to it. */
#define TIME_SNAP_FRACTION 1e-9
/* Wall time between progress updates on a terminal / in a log [s]. */
#define PROGRESS_LINE_PERIOD 0.25
#define PROGRESS_LOG_PERIOD 10.0

#define CLOCK_KEY "scheduler/clock"
#define MODULES_KEY "scheduler/modules"
#define SCENE_HASH_KEY "scheduler/scene_hash"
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
  for (size_t i = 0; i < run->n_modules; i++) {
    struct run_module *mod = &run->modules[i];
    if (mod->subcycle == 1 || !BREACH_HAS(mod->m, stable_dt)) continue;
    double d = INFINITY;
    BREACH_CALL(mod->m->stable_dt(mod->inst->state, run->clock.t, &d));
    if (mod->subcycle == 0 && mod->since == 0) {
      /* automatic sub-cycling: as many fast steps as the module's own
       * stable step holds, chosen at the start of each of its cycles */
      double k = isfinite(d) ? floor(d / dt_fast) : run->max_subcycle;
      mod->k = (int)fmax(1.0, fmin(k, (double)run->max_subcycle));
    }
    double left = (double)(mod->k - mod->since);
    fast = fmin(fast, d / left);
  }
  *dt = fmin(*dt, fast);
  return BREACH_OK;
}

/* A fatal status from a module or transfer: keep its message and say who
 * failed and when. */
static int report_failure(breach_run *run, int rc, const char *who, double t)
{
  breach_ctx *ctx = run->ctx;
  char msg[1024];
  snprintf(msg, sizeof msg, "%s", breach_error_code(ctx)
                                      ? breach_error_message(ctx)
                                      : breach_status_text(rc));
  int code = breach_error_code(ctx) ? breach_error_code(ctx) : rc;
  breach_error_set(ctx, code < 0 ? code : BREACH_ERR_SOLVER, __FILE__,
                   __LINE__, __func__, "%s failed in the step from t = %g s: "
                   "%s", who, t, msg);
  return rc < 0 ? rc : BREACH_ERR_SOLVER;
}

/* One attempt at the step [t, t + dt].  Returns 0, BREACH_RETRY (with the
 * reason in `why`) or a fatal code. */
static int attempt(breach_run *run, double dt, char *why, size_t why_size)
{
  breach_ctx *ctx = run->ctx;
  const double t_new = run->clock.t + dt;
  for (size_t i = 0; i < run->n_modules; i++) run->modules[i].advanced = false;
  for (size_t k = 0; k < run->n_transfers; k++) run->transfers[k].applied = false;
  for (size_t i = 0; i < run->n_modules; i++) {
    struct run_module *mod = &run->modules[i];
    if (mod->since + 1 >= mod->k || t_new >= run->t_end) {
      breach_timer_start(mod->timer);
      int rc = mod->m->advance(mod->inst->state, mod->t_last, t_new - mod->t_last);
      breach_timer_stop(mod->timer);
      mod->advanced = true;
      if (rc > 0) {
        snprintf(why, why_size, "module '%s' rejected the step", mod->name);
        return BREACH_RETRY;
      }
      if (rc < 0) return report_failure(run, rc, mod->name, mod->t_last);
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
      if (rc < 0) return report_failure(run, rc, tr->name, run->clock.t);
    }
  }
  return BREACH_OK;
}

static int rollback(breach_run *run)
{
  BREACH_CALL(breach_fields_rollback(run->fields));
  for (size_t i = 0; i < run->n_modules; i++) {
    struct run_module *mod = &run->modules[i];
    if (!mod->advanced || !BREACH_HAS(mod->m, rollback)) continue;
    int rc = mod->m->rollback(mod->inst->state, mod->t_last);
    if (rc) return report_failure(run, rc, mod->name, mod->t_last);
  }
  for (size_t k = 0; k < run->n_transfers; k++) {
    struct run_transfer *tr = &run->transfers[k];
    if (!tr->applied || !BREACH_HAS(tr->m, rollback)) continue;
    int rc = tr->m->rollback(tr->inst->state, run->clock.t);
    if (rc) return report_failure(run, rc, tr->name, run->clock.t);
  }
  return BREACH_OK;
}

static int accept(breach_run *run, double t_new)
{
  run->clock.t = t_new;
  run->clock.steps++;
  for (size_t i = 0; i < run->n_modules; i++) {
    struct run_module *mod = &run->modules[i];
    if (mod->advanced) {
      mod->t_last = t_new;
      mod->since = 0;
      if (BREACH_HAS(mod->m, accept)) {
        int rc = mod->m->accept(mod->inst->state, t_new);
        if (rc) return report_failure(run, rc, mod->name, run->clock.t);
      }
    } else {
      mod->since++;
    }
  }
  for (size_t k = 0; k < run->n_transfers; k++) {
    struct run_transfer *tr = &run->transfers[k];
    if (!tr->applied || !BREACH_HAS(tr->m, accept)) continue;
    int rc = tr->m->accept(tr->inst->state, t_new);
    if (rc) return report_failure(run, rc, tr->name, run->clock.t);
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

static void report(breach_run *run)
{
  breach_ctx *ctx = run->ctx;
  double wall = breach_wtime() - run->wall_start;
  breach_log(ctx, BREACH_LOG_INFO, "run", "t = %g s after %ld steps (%ld "
             "rejected) in %.3f s wall time", run->clock.t, run->clock.steps,
             run->clock.rejected, wall);
  for (size_t i = 0; i < run->n_modules; i++)
    if (BREACH_HAS(run->modules[i].m, report))
      run->modules[i].m->report(run->modules[i].inst->state);
  for (size_t k = 0; k < run->n_transfers; k++)
    if (BREACH_HAS(run->transfers[k].m, report))
      run->transfers[k].m->report(run->transfers[k].inst->state);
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
  return breach_run_checkpoint(run, run->ckpt_path);
}

/* One scheduler step with its retries. */
static int step(breach_run *run)
{
  breach_ctx *ctx = run->ctx;
  double dt = run->clock.dt_prev > 0 ? fmin(run->dt_max, run->growth * run->clock.dt_prev)
                                     : run->dt_initial;
  BREACH_CALL(stable_dt(run, &dt));
  const double t = run->clock.t;
  double t_stop = fmin(run->t_end, fmin(next_output_time(run), next_checkpoint_time(run)));
  char why[1024] = "";
  for (long tries = 0;; tries++) {
    BREACH_CHECK(dt >= run->dt_min, ctx, BREACH_ERR_SOLVER,
                 "step from t = %g s rejected %ld times: dt = %g s fell below "
                 "time.dt_min = %g s (last reason: %s)", t, tries, dt,
                 run->dt_min, why[0] ? why : "stable step too small");
    double t_new = t + dt;
    if (t_new >= t_stop - TIME_SNAP_FRACTION * dt) t_new = t_stop;
    double dt_try = t_new - t;
    BREACH_CALL(breach_fields_begin_step(run->fields));
    int rc = attempt(run, dt_try, why, sizeof why);
    if (rc == 0) {
      BREACH_CALL(accept(run, t_new));
      /* a step cut short by an output time does not limit the next one */
      run->clock.dt_prev = t_new == t_stop && dt_try < dt ? dt : dt_try;
      progress(run, dt_try, false);
      return BREACH_OK;
    }
    if (rc < 0) return rc;
    breach_error_clear(ctx);
    run->clock.rejected++;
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

int breach_run_execute(breach_run *run)
{
  breach_ctx *ctx = run->ctx;
  run->wall_start = breach_wtime();
  run->wall_last_ckpt = run->wall_start;
  run->wall_last_progress = run->wall_start;
  run->steps_at_start = run->clock.steps;
  int rc = BREACH_OK;
  if (run->clock.steps == 0) rc = write_output_if_due(run, true);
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
    rc = step(run);
    if (!rc) rc = write_output_if_due(run, run->clock.t >= run->t_end);
    if (!rc) rc = checkpoint_if_due(run);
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
  return breach_report_write_timers(ctx, run->output_dir,
                                    breach_wtime() - run->wall_start);
}

/* ------------------------------------------------------------------------ */
/* Checkpoints */

struct module_clock {
  double t_last;
  long since;
  int k;
};

int breach_run_checkpoint(breach_run *run, const char *path)
{
  breach_ctx *ctx = run->ctx;
  breach_checkpoint *cp = NULL;
  breach_timer *timer = breach_timer_get(ctx, "checkpoint");
  breach_timer_start(timer);
  BREACH_CALL(breach_checkpoint_create(ctx, path, &cp));
  int rc = breach_checkpoint_save_fields(cp, run->fields);
  if (!rc) rc = breach_checkpoint_put(cp, CLOCK_KEY, &run->clock, sizeof run->clock);
  if (!rc) rc = breach_checkpoint_put(cp, SCENE_HASH_KEY, &run->scene_hash,
                                      sizeof run->scene_hash);
  struct module_clock *mc = breach_scratch(ctx, SCHEDULER_SCRATCH_CLOCKS,
                                           (run->n_modules + 1) * sizeof *mc);
  if (!mc) rc = BREACH_ERR_NOMEM;
  for (size_t i = 0; !rc && i < run->n_modules; i++) {
    memset(&mc[i], 0, sizeof mc[i]);
    mc[i].t_last = run->modules[i].t_last;
    mc[i].since = run->modules[i].since;
    mc[i].k = run->modules[i].k;
  }
  if (!rc) rc = breach_checkpoint_put(cp, MODULES_KEY, mc, run->n_modules * sizeof *mc);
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
  int rc = breach_checkpoint_load_fields(cp, run->fields);
  size_t bytes = sizeof run->clock;
  if (!rc) rc = breach_checkpoint_get(cp, CLOCK_KEY, &run->clock, &bytes);
  uint64_t hash = 0;
  bytes = sizeof hash;
  if (!rc) rc = breach_checkpoint_get(cp, SCENE_HASH_KEY, &hash, &bytes);
  if (!rc && hash != run->scene_hash)
    breach_log(ctx, BREACH_LOG_WARN, "run", "the scene %s changed since the "
               "checkpoint %s was written", run->scene_path, path);
  struct module_clock *mc = breach_scratch(ctx, SCHEDULER_SCRATCH_CLOCKS,
                                           (run->n_modules + 1) * sizeof *mc);
  if (!mc) rc = rc ? rc : BREACH_ERR_NOMEM;
  bytes = run->n_modules * sizeof *mc;
  if (!rc) rc = breach_checkpoint_get(cp, MODULES_KEY, mc, &bytes);
  if (!rc && bytes != run->n_modules * sizeof *mc)
    rc = BREACH_ERROR(ctx, BREACH_ERR_INPUT, "checkpoint '%s' holds %zu "
                      "modules; the scene has %zu", path, bytes / sizeof *mc,
                      run->n_modules);
  for (size_t i = 0; !rc && i < run->n_modules; i++) {
    struct run_module *mod = &run->modules[i];
    mod->t_last = mc[i].t_last;
    mod->since = mc[i].since;
    mod->k = mc[i].k;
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
  int rc_close = breach_checkpoint_close(&cp);
  if (!rc) rc = rc_close;
  if (!rc)
    breach_log(ctx, BREACH_LOG_INFO, "run", "restarted from %s at t = %g s, "
               "step %ld", path, run->clock.t, run->clock.steps);
  return rc;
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
