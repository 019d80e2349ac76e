/* Scheduler end to end with the test-decay module: exactness through
 * rejections and retries, NaN traps, fatal failures, sub-cycling and its
 * policies, undoing a rejected cycle, coupling iterations (with the
 * copy transfer with scale and offset), checkpoint and restart bit for bit, interruption,
 * and scene errors. */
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

/* No sliver before a stop time: with dt_max 0.3 s and the end at 0.605 s
 * the third step would leave 0.005 s; the second and third go half way
 * each (0.1525 s) instead, and no step is shorter than a tenth of dt_max. */
static void test_no_sliver(breach_ctx *ctx)
{
  const char *scene = scene_file("sliver.yaml",
    "time: {end: 0.605, dt_max: 0.3}\n"
    "modules:\n"
    "  - {name: decay, plugin: test-decay, params: {rate: 1.0}}\n");
  breach_run *run = open_run(ctx, scene, out_dir("sliver"), NULL);
  if (!run) return;
  double t = 0, shortest = INFINITY;
  while (run->clock.t < 0.605 && !t_failures) {
    T_OK(ctx, breach_run_step(run));
    shortest = fmin(shortest, run->clock.t - t);
    t = run->clock.t;
  }
  printf("  no sliver: %ld steps to t = %g s, shortest %g s\n",
         run->clock.steps, run->clock.t, shortest);
  T_CLOSE(run->clock.t, 0.605, 0);
  T_CHECK(run->clock.steps == 3);
  T_CLOSE(shortest, 0.1525, 1e-12);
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


/* Whether two files hold the same bytes (and both exist). */
static bool same_file(const char *a, const char *b)
{
  FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
  bool same = fa && fb;
  while (same) {
    int ca = getc(fa), cb = getc(fb);
    same = ca == cb;
    if (ca == EOF || cb == EOF) break;
  }
  if (fa) fclose(fa);
  if (fb) fclose(fb);
  return same;
}

/* A rejected cycle of a sub-cycled module goes back to the cycle's start
 * and is redone with smaller steps.  Steps are powers of two, growth 1:
 * the redone run takes exactly the steps of a run started with the capped
 * step (dt_initial), so the two agree bit for bit. */
static void test_cycle_undo(breach_ctx *ctx)
{
  static const char fmt[] =
    "time: {end: 2.0, dt_max: 0.0625, growth: 1, reduction: 0.25%s}\n"
    "modules:\n"
    "  - {name: fast, plugin: test-decay, params: {field: fast_u, rate: 1.0}}\n"
    "  - {name: slow, plugin: test-decay, subcycle: 4,\n"
    "     params: {field: slow_u, rate: 3.0, slope: 0.5%s}}\n"
    "output:\n"
    "  probes: [{name: fast, points: [[0.5, 0.5]], fields: [fast_u]}]\n";
  char body[1024];
  snprintf(body, sizeof body, fmt, "", ", reject_once_at: 0.125");
  breach_run *a = open_run(ctx, scene_file("undo.yaml", body), out_dir("undo"), NULL);
  /* the cap: reduction x the failed cycle's mean step = 0.25 x 0.0625 */
  snprintf(body, sizeof body, fmt, ", dt_initial: 0.015625", "");
  breach_run *b = open_run(ctx, scene_file("undo-ref.yaml", body),
                           out_dir("undo-ref"), NULL);
  if (!a || !b) return;
  long fast0 = breach_timer_calls(breach_timer_get(ctx, "module/fast"));
  T_OK(ctx, breach_run_execute(a));
  long fast_a = breach_timer_calls(breach_timer_get(ctx, "module/fast")) - fast0;
  T_OK(ctx, breach_run_execute(b));
  double err_fast = exact_error(a, "fast_u", 1.0, 0.0);
  double err_slow = exact_error(a, "slow_u", 3.0, 0.5);
  printf("  cycle undo: %ld steps, %ld cycles undone, fast advances %ld "
         "(%ld redone), errors %.3g %.3g\n", a->clock.steps,
         a->clock.cycles_undone, fast_a, fast_a - a->clock.steps, err_fast,
         err_slow);
  T_CHECK(a->clock.cycles_undone == 1);
  /* the four fast steps of the undone cycle were redone */
  T_CHECK(fast_a == a->clock.steps + 4);
  T_CHECK(a->clock.steps == b->clock.steps);
  T_CHECK(err_fast < 1e-13 && err_slow < 1e-13);
  T_CHECK_MSG(same_bits(a, b, "fast_u") && same_bits(a, b, "slow_u"),
              "the redone cycle differs from a run that took its steps");
  breach_run_destroy(&a);
  breach_run_destroy(&b);
  /* the probe rows of the undone steps are gone: both files alike */
  char pa[4200], pb[4200];
  snprintf(pa, sizeof pa, "%s/probe-fast.csv", out_dir("undo"));
  snprintf(pb, sizeof pb, "%s/probe-fast.csv", out_dir("undo-ref"));
  T_CHECK_MSG(same_file(pa, pb), "%s and %s differ: rows of the undone "
              "steps were kept", pa, pb);

  /* a cycle that keeps failing stops the run with one line */
  const char *scene = scene_file("undo-fail.yaml",
    "time: {end: 1.0, dt_max: 0.01, max_retries: 3}\n"
    "modules:\n"
    "  - {name: fast, plugin: test-decay, params: {field: fast_u}}\n"
    "  - {name: slow, plugin: test-decay, subcycle: 4,\n"
    "     params: {field: slow_u, reject_above: 1e-6}}\n");
  breach_run *run = open_run(ctx, scene, out_dir("undo-fail"), NULL);
  if (run) {
    T_ERR(ctx, breach_run_execute(run), BREACH_ERR_SOLVER,
          "cycle of module 'slow' from t = 0 s rejected");
    breach_run_destroy(&run);
  }
}

static void test_policies(breach_ctx *ctx)
{
  const char *scene = scene_file("motion.yaml",
    "time: {end: 1.0, dt_max: 0.01}\n"
    "modules:\n"
    "  - {name: fast, plugin: test-decay, params: {field: fast_u}}\n"
    "  - {name: rock, plugin: test-decay,\n"
    "     subcycle: {policy: motion, rest: 8, moving: 2, speed: 1 mm/s},\n"
    "     params: {field: rock_u, rate: 2.0, motion_speed: 0.01,\n"
    "              motion_from: 0.5}}\n");
  breach_run *run = open_run(ctx, scene, out_dir("motion"), NULL);
  if (run) {
    T_OK(ctx, breach_run_execute(run));
    long rock = breach_timer_calls(breach_timer_get(ctx, "module/rock"));
    /* cycles of 8 up to 0.56 s (the cycle chosen at 0.48 s still sees rest),
     * then of 2 up to 1 s */
    printf("  motion policy: %ld advances (7 at rest + 22 moving expected)\n",
           rock);
    T_CHECK(rock == 29);
    T_CHECK(exact_error(run, "rock_u", 2.0, 0.0) < 1e-13);
    breach_run_destroy(&run);
  }
  scene = scene_file("adaptive.yaml",
    "time: {end: 1.0, dt_max: 0.01}\n"
    "modules:\n"
    "  - {name: fast, plugin: test-decay, params: {field: fast_u}}\n"
    "  - {name: soil, plugin: test-decay,\n"
    "     subcycle: {policy: adaptive, fraction: 0.5, max: 50},\n"
    "     params: {field: soil_u, rate: 2.0, max_dt: 0.05, motion_speed: 4,\n"
    "              motion_from: 0.5}}\n");
  run = open_run(ctx, scene, out_dir("adaptive"), NULL);
  if (run) {
    T_OK(ctx, breach_run_execute(run));
    long soil = breach_timer_calls(breach_timer_get(ctx, "module/soil"));
    /* at rest: k = stable step / fast step = 5; moving at 4 m/s: k dt
     * speed <= fraction h_min */
    int k_moving = (int)floor(0.5 * run->h_min / (4 * 0.01));
    printf("  adaptive policy: %ld advances, k = %d at the end (h_min = %.4g "
           "m)\n", soil, run->modules[1].k, run->h_min);
    T_CHECK(k_moving >= 1 && k_moving < 5);
    T_CHECK(run->modules[1].k == k_moving);
    T_CHECK(soil > 20);
    T_CHECK(exact_error(run, "soil_u", 2.0, 0.0) < 1e-13);
    breach_run_destroy(&run);
  }
}

/* x <- a y + b, y <- c x + d: fixed point x* = (a d + b) / (1 - a c). */
#define AFF_A 0.9
#define AFF_B 1.0
#define AFF_C 0.9
#define AFF_D 0.5

static long coupled_run(breach_ctx *ctx, const char *name, const char *coupling,
                        double *x)
{
  char body[2048];
  snprintf(body, sizeof body,
    "time: {end: 0.1, dt_max: 0.05}\n"
    "coupling: %s\n"
    "modules:\n"
    "  - {plugin: test-decay, params: {rate: 0}}\n"
    "transfers:\n"
    "  - {name: y_from_x, plugin: copy,\n"
    "     params: {from: aff_x, to: aff_y, scale: %g, offset: %g}}\n"
    "  - {name: x_from_y, plugin: copy,\n"
    "     params: {from: aff_y, to: aff_x, scale: %g, offset: %g}}\n",
    coupling, AFF_C, AFF_D, AFF_A, AFF_B);
  char dir[256];
  snprintf(dir, sizeof dir, "%s.out", name);
  breach_run *run = open_run(ctx, scene_file(name, body), out_dir(dir), NULL);
  if (!run) return -1;
  T_OK(ctx, breach_run_execute(run));
  *x = breach_field_data(breach_fields_find(run->fields, "aff_x"), 0)[0];
  long sweeps = run->clock.iterations_max;
  breach_run_destroy(&run);
  return sweeps;
}

static void test_coupling(breach_ctx *ctx)
{
  const double x_star = (AFF_A * AFF_D + AFF_B) / (1 - AFF_A * AFF_C);
  double x_none = 0, x_aitken = 0, x_const = 0;
  long none = coupled_run(ctx, "couple-none.yaml",
    "{iterations: 500, tolerance: 1e-12, relaxation: none}", &x_none);
  long aitken = coupled_run(ctx, "couple-aitken.yaml",
    "{iterations: 500, tolerance: 1e-12, relaxation: aitken}", &x_aitken);
  long constant = coupled_run(ctx, "couple-constant.yaml",
    "{iterations: 500, tolerance: 1e-12, relaxation: constant, omega: 0.7}",
    &x_const);
  printf("  coupling: x* = %.15g; sweeps in the first step: none %ld, "
         "constant 0.7 %ld, aitken %ld\n", x_star, none, constant, aitken);
  T_CLOSE(x_none, x_star, 1e-10);
  T_CLOSE(x_aitken, x_star, 1e-10);
  T_CLOSE(x_const, x_star, 1e-10);
  T_CHECK(aitken > 1 && aitken < none);

  const char *scene = scene_file("couple-fail.yaml",
    "time: {end: 0.1, dt_max: 0.05, max_retries: 1}\n"
    "coupling: {iterations: 5, tolerance: 1e-12, relaxation: none}\n"
    "modules:\n"
    "  - {plugin: test-decay, params: {rate: 0}}\n"
    "transfers:\n"
    "  - {name: y_from_x, plugin: copy, params: {from: aff_x, to: aff_y, scale: 0.9}}\n"
    "  - {name: x_from_y, plugin: copy, params: {from: aff_y, to: aff_x, scale: 0.9, offset: 1}}\n");
  breach_run *run = open_run(ctx, scene, out_dir("couple-fail"), NULL);
  if (run) {
    T_ERR(ctx, breach_run_execute(run), BREACH_ERR_SOLVER,
          "> tolerance 1e-12 (transfers: y_from_x, x_from_y)");
    breach_run_destroy(&run);
  }
}

/* Restart of a run with a sub-cycled module whose cycle is undone after
 * the restart time: the new scheduler state (cycle cap, snapshots, chosen
 * cycle lengths) is in the checkpoint, so the restart is bit for bit. */
static void test_cycle_restart(breach_ctx *ctx)
{
  const char *scene = scene_file("undo-restart.yaml",
    "time: {end: 1.0, dt_max: 0.03}\n"
    "modules:\n"
    "  - {name: fast, plugin: test-decay, params: {field: fast_u, rate: 1.3}}\n"
    "  - {name: slow, plugin: test-decay,\n"
    "     subcycle: {policy: motion, rest: 5, moving: 3},\n"
    "     params: {field: slow_u, rate: 2.0, reject_once_at: 0.9,\n"
    "              motion_speed: 1, motion_from: 0.3}}\n"
    "checkpoint: {every: 0.4}\n");
  breach_run *full = open_run(ctx, scene, out_dir("undo-full"), NULL);
  if (!full) return;
  T_OK(ctx, breach_run_execute(full));
  T_CHECK(full->clock.cycles_undone == 1);
  char ckpt[4200];
  snprintf(ckpt, sizeof ckpt, "%s/checkpoint.h5", out_dir("undo-full"));
  breach_run *again = open_run(ctx, scene, out_dir("undo-full"), ckpt);
  if (again) {
    T_CLOSE(again->clock.t, 0.8, 1e-12);
    T_OK(ctx, breach_run_execute(again));
    T_CHECK(again->clock.steps == full->clock.steps);
    T_CHECK(again->clock.cycles_undone == 1);
    T_CHECK_MSG(same_bits(full, again, "fast_u") &&
                same_bits(full, again, "slow_u"), "restart of a run with an "
                "undone cycle is not bit for bit");
    breach_run_destroy(&again);
  }
  breach_run_destroy(&full);
}

static void expect_open_error(breach_ctx *ctx, const char *name,
                              const char *body, const char *needle)
{
  const char *scene = scene_file(name, body);
  char dir[256];
  snprintf(dir, sizeof dir, "%s.out", name);
  struct breach_run_options o = {.version = BREACH_RUN_OPTIONS_VERSION,
                                 .output_dir = out_dir(dir),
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
  expect_open_error(ctx, "badpolicy.yaml",
    "time: {end: 1, dt_max: 0.1}\nmodules: [{plugin: test-decay, subcycle: {policy: moton}}]\n",
    "motion|adaptive");
  expect_open_error(ctx, "badrest.yaml",
    "time: {end: 1, dt_max: 0.1}\nmodules: [{plugin: test-decay, subcycle: {policy: motion, rest: -3}}]\n",
    "rest");
  expect_open_error(ctx, "badspeed.yaml",
    "time: {end: 1, dt_max: 0.1}\nmodules: [{plugin: test-decay, subcycle: {policy: motion, speed: 2 kg}}]\n",
    "kg");
  expect_open_error(ctx, "badfraction.yaml",
    "time: {end: 1, dt_max: 0.1}\nmodules: [{plugin: test-decay, subcycle: {policy: adaptive, fraction: 0}}]\n",
    "fraction");
  expect_open_error(ctx, "nomotion.yaml",
    "time: {end: 1, dt_max: 0.1}\nmodules: [{plugin: fluid-levelset, subcycle: {policy: motion}}]\n",
    "does not report one");
  expect_open_error(ctx, "badtol.yaml",
    "time: {end: 1, dt_max: 0.1}\ncoupling: {iterations: 3, tolerance: 0}\nmodules: [{plugin: test-decay}]\n",
    "tolerance");
  expect_open_error(ctx, "baditer.yaml",
    "time: {end: 1, dt_max: 0.1}\ncoupling: {iterations: -2}\nmodules: [{plugin: test-decay}]\n",
    "iterations");
  expect_open_error(ctx, "badrelax.yaml",
    "time: {end: 1, dt_max: 0.1}\ncoupling: {relaxation: aitkin}\nmodules: [{plugin: test-decay}]\n",
    "aitken");
  expect_open_error(ctx, "nocoupled.yaml",
    "time: {end: 1, dt_max: 0.1}\ncoupling: {iterations: 3}\nmodules: [{plugin: test-decay}]\n",
    "nothing to iterate on");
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
  test_no_sliver(ctx);
  test_failures(ctx);
  test_subcycle(ctx);
  test_cycle_undo(ctx);
  test_policies(ctx);
  test_coupling(ctx);
  test_restart(ctx);
  test_cycle_restart(ctx);
  test_scene_errors(ctx);
  breach_ctx_destroy(&ctx);
  return t_done("scheduler");
}
