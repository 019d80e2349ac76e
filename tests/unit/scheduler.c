/* Scheduler end to end with the test-decay module: exactness through
 * rejections and retries, NaN traps, fatal failures, sub-cycling,
 * checkpoint and restart bit for bit, interruption, and scene errors. */
#include "ctx.h"
#include "fields.h"
#include "run.h"
#include "test.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char mesh_section[] =
  "mesh:\n"
  "  geometry:\n"
  "    dim: 2\n"
  "    size: 0.25\n"
  "    polygons:\n"
  "      - region: box\n"
  "        points: [[0, 0], [1, 0], [1, 1], [0, 1]]\n";

static const char *scene_file(const char *name, const char *body)
{
  static char text[8192];
  snprintf(text, sizeof text, "breach: 1\n%s%s", mesh_section, body);
  return t_write_file(t_tmpdir(), name, text);
}

static const char *out_dir(const char *name)
{
  static char buf[8][4096];
  static int k;
  k = (k + 1) % 8;
  snprintf(buf[k], sizeof buf[k], "%s/%s", t_tmpdir(), name);
  return buf[k];
}

static breach_run *open_run(breach_ctx *ctx, const char *scene, const char *out,
                            const char *restart)
{
  struct breach_run_options o = {.version = BREACH_RUN_OPTIONS_VERSION,
                                 .output_dir = out, .restart = restart,
                                 .progress = BREACH_PROGRESS_NONE,
                                 .overwrite = restart != NULL};
  breach_run *run = NULL;
  int rc = breach_run_open(ctx, scene, &o, &run);
  if (rc) t_fail(__FILE__, __LINE__, "open %s: %s", scene, breach_error_message(ctx));
  return run;
}

/* Largest relative deviation of field `name` from u0 (1 + slope x) e^(-rate t). */
static double exact_error(breach_run *run, const char *name, double rate,
                          double slope)
{
  breach_field *f = breach_fields_find(run->fields, name);
  if (!f) return INFINITY;
  const double *u = breach_field_data(f, 0);
  double err = 0;
  for (breach_idx i = 0; i < run->mesh->n_nodes; i++) {
    double x = run->mesh->x[2 * i];
    double exact = (1 + slope * x) * exp(-rate * run->clock.t);
    err = fmax(err, fabs(u[i] - exact) / exact);
  }
  return err;
}

static void test_retry_exact(breach_ctx *ctx)
{
  const char *scene = scene_file("retry.yaml",
    "time: {end: 1.0, dt_max: 0.05}\n"
    "modules:\n"
    "  - name: decay\n"
    "    plugin: test-decay\n"
    "    params: {rate: 2.0, slope: 1.0, reject_above: 0.012, nan_at: 0.5}\n"
    "output: {every: 0.25, fields: [decay_u]}\n");
  breach_run *run = open_run(ctx, scene, out_dir("retry"), NULL);
  if (!run) return;
  T_OK(ctx, breach_run_execute(run));
  T_CLOSE(run->clock.t, 1.0, 0);
  double err = exact_error(run, "decay_u", 2.0, 1.0);
  printf("  retry: %ld steps, %ld rejected, max relative error %.3g\n",
         run->clock.steps, run->clock.rejected, err);
  T_CHECK(err < 1e-13);
  /* every step longer than 0.012 s is rejected, and one NaN retried */
  T_CHECK(run->clock.rejected >= 2);
  T_CHECK(run->clock.dt_prev <= 0.012);
  breach_run_destroy(&run);
}

static void test_failures(breach_ctx *ctx)
{
  const char *nan_scene = scene_file("nan.yaml",
    "time: {end: 1.0, dt_max: 0.05, max_retries: 3}\n"
    "modules:\n"
    "  - {plugin: test-decay, params: {nan_at: 0.3, nan_every_time: true}}\n");
  breach_run *run = open_run(ctx, nan_scene, out_dir("nan"), NULL);
  if (run) {
    T_ERR(ctx, breach_run_execute(run), BREACH_ERR_SOLVER, "is NaN at node 0");
    T_CHECK(run->clock.t < 0.3);
    breach_run_destroy(&run);
  }
  const char *fail_scene = scene_file("fail.yaml",
    "time: {end: 1.0, dt_max: 0.05}\n"
    "modules:\n"
    "  - {plugin: test-decay, params: {fail_at: 0.42}}\n");
  run = open_run(ctx, fail_scene, out_dir("fail"), NULL);
  if (run) {
    T_ERR(ctx, breach_run_execute(run), BREACH_ERR_SOLVER,
          "injected failure at t = 0.42 s");
    breach_run_destroy(&run);
  }
  const char *tiny_scene = scene_file("tiny.yaml",
    "time: {end: 1.0, dt_max: 0.05, dt_min: 0.001, max_retries: 100}\n"
    "modules:\n"
    "  - {plugin: test-decay, params: {reject_above: 0.0001}}\n");
  run = open_run(ctx, tiny_scene, out_dir("tiny"), NULL);
  if (run) {
    T_ERR(ctx, breach_run_execute(run), BREACH_ERR_SOLVER, "below time.dt_min");
    breach_run_destroy(&run);
  }
}

static void test_subcycle(breach_ctx *ctx)
{
  const char *scene = scene_file("subcycle.yaml",
    "time: {end: 1.0, dt_max: 0.01}\n"
    "modules:\n"
    "  - {name: fast, plugin: test-decay, params: {field: fast_u, rate: 1.0}}\n"
    "  - {name: slow, plugin: test-decay, subcycle: 4,\n"
    "     params: {field: slow_u, rate: 3.0, max_dt: 0.1}}\n"
    "  - {name: auto, plugin: test-decay, subcycle: auto,\n"
    "     params: {field: auto_u, rate: 0.5, max_dt: 0.05}}\n");
  breach_run *run = open_run(ctx, scene, out_dir("subcycle"), NULL);
  if (!run) return;
  T_OK(ctx, breach_run_execute(run));
  T_CHECK(exact_error(run, "fast_u", 1.0, 0.0) < 1e-13);
  T_CHECK(exact_error(run, "slow_u", 3.0, 0.0) < 1e-13);
  T_CHECK(exact_error(run, "auto_u", 0.5, 0.0) < 1e-13);
  long fast = breach_timer_calls(breach_timer_get(ctx, "module/fast"));
  long slow = breach_timer_calls(breach_timer_get(ctx, "module/slow"));
  long automatic = breach_timer_calls(breach_timer_get(ctx, "module/auto"));
  printf("  subcycle: fast %ld, slow (k = 4) %ld, auto %ld advances\n", fast,
         slow, automatic);
  T_CHECK(fast == 100);
  T_CHECK(slow == 25);
  T_CHECK(automatic == 20);
  breach_run_destroy(&run);
}

static int same_bits(breach_run *a, breach_run *b, const char *field)
{
  breach_field *fa = breach_fields_find(a->fields, field);
  breach_field *fb = breach_fields_find(b->fields, field);
  if (!fa || !fb) return 0;
  size_t n = (size_t)breach_field_count(fa) * (size_t)breach_field_ncomp(fa);
  return memcmp(breach_field_data(fa, 0), breach_field_data(fb, 0),
                n * sizeof(double)) == 0 &&
         memcmp(breach_field_data(fa, 1), breach_field_data(fb, 1),
                n * sizeof(double)) == 0;
}

static void test_restart(breach_ctx *ctx)
{
  static const char body[] =
    "time: {end: 1.0, dt_max: 0.03}\n"
    "modules:\n"
    "  - {plugin: test-decay, params: {rate: 1.7, slope: 0.5,\n"
    "                                  reject_above: 0.021}}\n"
    "checkpoint: {every: 0.4}\n"
    "output: {every: 0.2}\n";
  const char *scene = scene_file("restart.yaml", body);
  breach_run *full = open_run(ctx, scene, out_dir("full"), NULL);
  if (!full) return;
  T_OK(ctx, breach_run_execute(full));
  char ckpt[4200];
  snprintf(ckpt, sizeof ckpt, "%s/checkpoint.h5", out_dir("full"));
  /* the checkpoint of t = 0.8 s was overwritten by none later: restart it */
  breach_run *again = open_run(ctx, scene, out_dir("full"), ckpt);
  if (again) {
    T_CLOSE(again->clock.t, 0.8, 1e-12);
    T_OK(ctx, breach_run_execute(again));
    T_CHECK(again->clock.steps == full->clock.steps);
    T_CHECK_MSG(same_bits(full, again, "decay_u"), "restart from t = 0.8 s "
                "does not reproduce the uninterrupted run bit for bit");
    breach_run_destroy(&again);
  }

  /* interruption before the first step writes a checkpoint to restart */
  breach_run *stopped = open_run(ctx, scene, out_dir("stopped"), NULL);
  if (stopped) {
    breach_run_interrupt(stopped);
    T_ERR(ctx, breach_run_execute(stopped), BREACH_ERR_INTERRUPTED,
          "continue with --restart");
    breach_run_destroy(&stopped);
    snprintf(ckpt, sizeof ckpt, "%s/checkpoint.h5", out_dir("stopped"));
    breach_run *resumed = open_run(ctx, scene, out_dir("stopped"), ckpt);
    if (resumed) {
      T_OK(ctx, breach_run_execute(resumed));
      T_CHECK_MSG(same_bits(full, resumed, "decay_u"), "interrupted and "
                  "resumed run differs from the uninterrupted one");
      breach_run_destroy(&resumed);
    }
  }
  breach_run_destroy(&full);
}

static void expect_open_error(breach_ctx *ctx, const char *name,
                              const char *body, const char *needle)
{
  const char *scene = scene_file(name, body);
  struct breach_run_options o = {.version = BREACH_RUN_OPTIONS_VERSION,
                                 .output_dir = out_dir(name),
                                 .progress = BREACH_PROGRESS_NONE};
  breach_run *run = NULL;
  int rc = breach_run_open(ctx, scene, &o, &run);
  T_CHECK_MSG(rc < 0 && run == NULL, "%s: expected an error", name);
  const char *msg = breach_error_message(ctx);
  T_CHECK_MSG(strstr(msg, needle) != NULL, "%s: message \"%s\" does not "
              "contain \"%s\"", name, msg, needle);
  printf("  expected error: %s\n", msg);
  breach_error_clear(ctx);
  breach_run_destroy(&run);
}

static void test_scene_errors(breach_ctx *ctx)
{
  expect_open_error(ctx, "typo.yaml",
    "tme: {end: 1, dt_max: 0.1}\nmodules: [{plugin: test-decay}]\n",
    "did you mean 'time'?");
  expect_open_error(ctx, "nomodules.yaml", "time: {end: 1, dt_max: 0.1}\n",
    "needs a 'modules' list");
  expect_open_error(ctx, "noplugin.yaml",
    "time: {end: 1, dt_max: 0.1}\nmodules: [{plugin: test-decy}]\n",
    "did you mean 'test-decay'?");
  expect_open_error(ctx, "badsub.yaml",
    "time: {end: 1, dt_max: 0.1}\nmodules: [{plugin: test-decay, subcycle: 0}]\n",
    "subcycle");
  expect_open_error(ctx, "badparam.yaml",
    "time: {end: 1, dt_max: 0.1}\nmodules: [{plugin: test-decay, params: {rat: 1}}]\n",
    "did you mean 'rate'?");
  /* the law is made first; the bad rate must release it (ASan checks) */
  expect_open_error(ctx, "release.yaml",
    "time: {end: 1, dt_max: 0.1}\nmodules: [{plugin: test-decay, params: {law: ergun, rate: -1}}]\n",
    "rate");
  expect_open_error(ctx, "badtime.yaml",
    "time: {end: 0, dt_max: 0.1}\nmodules: [{plugin: test-decay}]\n",
    "must be after time.start");
  expect_open_error(ctx, "unit.yaml",
    "time: {end: 1 kg, dt_max: 0.1}\nmodules: [{plugin: test-decay}]\n",
    "kg");
  expect_open_error(ctx, "after.yaml",
    "time: {end: 1, dt_max: 0.1}\nmodules: [{name: a, plugin: test-decay}]\n"
    "transfers: [{plugin: copy, after: b, params: {from: decay_u, to: x}}]\n",
    "runs after module 'b'");
  expect_open_error(ctx, "dup.yaml",
    "time: {end: 1, dt_max: 0.1}\nmodules: [{plugin: test-decay}, {plugin: test-decay}]\n",
    "already exists");
  /* a scene of another format version */
  const char *future = t_write_file(t_tmpdir(), "future.yaml",
    "breach: 2\ntime: {end: 1, dt_max: 0.1}\n");
  breach_run *run = NULL;
  struct breach_run_options o = {.version = BREACH_RUN_OPTIONS_VERSION,
                                 .progress = BREACH_PROGRESS_NONE};
  T_ERR(ctx, breach_run_open(ctx, future, &o, &run), BREACH_ERR_INPUT,
        "scene format 2 is not supported");
  T_ERR(ctx, breach_run_open(ctx, "/nonexistent/scene.yaml", &o, &run),
        BREACH_ERR_IO, "/nonexistent/scene.yaml");
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  test_retry_exact(ctx);
  test_failures(ctx);
  test_subcycle(ctx);
  test_restart(ctx);
  test_scene_errors(ctx);
  breach_ctx_destroy(&ctx);
  return t_done("scheduler");
}
