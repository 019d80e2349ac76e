/* test-decay: a module that exercises the scheduler end to end.
 *
 * It advances du/dt = -rate u on a nodal field with the exact update
 * u <- u exp(-rate dt), so the state at time t is u0 exp(-rate (t - t0))
 * whatever steps were taken, rejected or retried: any state the scheduler
 * fails to restore shows in the result.  On demand it rejects steps, writes a
 * NaN, or fails, to prove the scheduler's retry and error paths, and it
 * reports a motion for the sub-cycling policies that follow one.
 * It is built into the build tree only and never installed.
 */
#include <breach/plugin.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct decay {
  const struct breach_env *env;
  breach_field *u;        /* the decaying field */
  breach_field *rate_out; /* optional: a field other modules may read */
  double rate;            /* [1/s] */
  double u0;              /* [1] initial value at x = 0 */
  double slope;           /* [1/m] initial value grows as u0 (1 + slope x) */
  double max_dt;          /* [s] stable step this module reports */
  double reject_above;    /* [s] steps longer than this are rejected */
  double nan_at;          /* [s] the first step crossing it writes a NaN */
  double fail_at;         /* [s] a step crossing it fails fatally */
  bool nan_every_time;    /* write the NaN on every attempt, not only once */
  double reject_once_at;  /* [s] the first advance crossing it is rejected */
  double motion_speed;    /* [m/s] motion reported from motion_from on */
  double motion_from;     /* [s] */
  double t_accepted;      /* [s] end of the last accepted step */
  const struct breach_instance *law; /* optional resistance law */
  double *law_buf;        /* porosity, diameter, speed, drop per node */
  long accepted;
  bool nan_done;
  /* Attempted advances: a count of work done, outside save/load (as the
   * scheduler's own counters survive a rewind), so that a rejected attempt
   * leaves the saved state as it was. */
  long advances;
  /* Deliberately outside save/load: a snapshot restore must not bring the
   * injected rejection back, or a retried cycle would fail forever. */
  bool reject_done;
};

static const struct breach_param decay_params[] = {
  {"law", BREACH_PARAM_PLUGIN, NULL, "", 0, 0, 0, "resistance", 0,
   "a resistance law evaluated every step at |u| (to test plugin errors "
   "during a run); none by default; first, so that a later bad "
   "parameter tests the release of the instance"},
  {"field", BREACH_PARAM_STRING, NULL, "decay_u", 0, 0, 0, NULL, 0,
   "name of the nodal field that decays"},
  {"rate", BREACH_PARAM_DOUBLE, "1/s", "1.0", 0, INFINITY, 0, NULL, 0,
   "decay rate of du/dt = -rate u"},
  {"initial", BREACH_PARAM_DOUBLE, "1", "1.0", 0, 0, 0, NULL, 0,
   "value at x = 0 at the start time"},
  {"slope", BREACH_PARAM_DOUBLE, "1/m", "0.0", 0, 0, 0, NULL, 0,
   "initial value grows linearly in x: initial (1 + slope x)"},
  {"max_dt", BREACH_PARAM_DOUBLE, "s", "inf", 0, INFINITY,
   BREACH_PARAM_MIN_EXCLUSIVE, NULL, 0, "largest step this module accepts"},
  {"reject_above", BREACH_PARAM_DOUBLE, "s", "inf", 0, INFINITY,
   BREACH_PARAM_MIN_EXCLUSIVE, NULL, 0,
   "reject (retry smaller) any step longer than this"},
  {"nan_at", BREACH_PARAM_DOUBLE, "s", "inf", 0, 0, 0, NULL, 0,
   "the first step that crosses this time writes a NaN at node 0"},
  {"nan_every_time", BREACH_PARAM_BOOL, NULL, "false", 0, 0, 0, NULL, 0,
   "write the NaN on every attempt (so retries cannot help)"},
  {"fail_at", BREACH_PARAM_DOUBLE, "s", "inf", 0, 0, 0, NULL, 0,
   "a step that crosses this time fails with a fatal error"},
  {"reject_once_at", BREACH_PARAM_DOUBLE, "s", "inf", 0, 0, 0, NULL, 0,
   "the first advance that crosses this time is rejected, once per run "
   "(a restored snapshot does not bring it back)"},
  {"motion_speed", BREACH_PARAM_DOUBLE, "m/s", "0", 0, INFINITY, 0, NULL, 0,
   "speed motion() reports once an accepted step ended at motion_from or "
   "later (0 before)"},
  {"motion_from", BREACH_PARAM_DOUBLE, "s", "0", 0, 0, 0, NULL, 0,
   "time from which motion() reports motion_speed"},
  BREACH_PARAM_END,
};

/* Porosity and grain diameter at which the optional law is evaluated: the
 * thesis' rockfill (n = 0.4052, D50 = 35.04 mm). */
#define DECAY_LAW_POROSITY 0.4052
#define DECAY_LAW_DIAMETER 0.03504
/* Water density [kg/m^3] and dynamic viscosity [Pa s] for the law. */
#define DECAY_LAW_DENSITY 1000.0
#define DECAY_LAW_VISCOSITY 1.0e-3

static int decay_init(void *state, const struct breach_env *env)
{
  struct decay *d = state;
  d->env = env;
  d->rate = breach_param_double(env->params, "rate");
  d->u0 = breach_param_double(env->params, "initial");
  d->slope = breach_param_double(env->params, "slope");
  d->max_dt = breach_param_double(env->params, "max_dt");
  d->reject_above = breach_param_double(env->params, "reject_above");
  d->nan_at = breach_param_double(env->params, "nan_at");
  d->nan_every_time = breach_param_bool(env->params, "nan_every_time");
  d->fail_at = breach_param_double(env->params, "fail_at");
  d->reject_once_at = breach_param_double(env->params, "reject_once_at");
  d->motion_speed = breach_param_double(env->params, "motion_speed");
  d->motion_from = breach_param_double(env->params, "motion_from");
  d->law = breach_param_instance(env->params, "law");
  const struct breach_field_spec spec = {
    .name = breach_param_string(env->params, "field"), .loc = BREACH_LOC_NODE, .ncomp = 1, .history = 1,
    .access = BREACH_FIELD_WRITE | BREACH_FIELD_STATE, .unit = "1",
    .doc = "the decaying quantity of the test module"};
  return breach_fields_declare(env->fields, &spec, env->name);
}

static int decay_start(void *state, double t0)
{
  struct decay *d = state;
  d->u = breach_fields_find(d->env->fields,
                            breach_param_string(d->env->params, "field"));
  double *u = breach_field_data(d->u, 0);
  const struct breach_mesh *m = d->env->mesh;
  for (breach_idx i = 0; i < m->n_nodes; i++)
    u[i] = d->u0 * (1.0 + d->slope * m->x[(size_t)i * (size_t)m->dim]);
  d->t_accepted = t0;
  if (d->law) {
    const size_t n = (size_t)m->n_nodes;
    d->law_buf = breach_alloc(d->env->ctx, 4 * n, sizeof *d->law_buf, d->env->name);
    if (!d->law_buf) return BREACH_ERR_NOMEM;
    for (size_t i = 0; i < n; i++) {
      d->law_buf[i] = DECAY_LAW_POROSITY;
      d->law_buf[n + i] = DECAY_LAW_DIAMETER;
    }
  }
  return BREACH_OK;
}

/* Evaluate the optional law at speed |u| over every node. */
static int decay_eval_law(struct decay *d, const double *u)
{
  const size_t n = (size_t)breach_field_count(d->u);
  double *speed = d->law_buf + 2 * n, *drop = d->law_buf + 3 * n;
  for (size_t i = 0; i < n; i++) speed[i] = fabs(u[i]);
  const struct breach_resistance_batch in = {
    .n = n, .porosity = d->law_buf, .diameter = d->law_buf + n, .speed = speed,
    .density = DECAY_LAW_DENSITY, .viscosity = DECAY_LAW_VISCOSITY};
  const struct breach_resistance_result out = {.drop = drop};
  return breach_resistance_eval(d->law, &in, &out);
}

static int decay_stable_dt(void *state, double t, double *dt)
{
  const struct decay *d = state;
  *dt = d->max_dt;
  (void)t;
  return BREACH_OK;
}

static int decay_advance(void *state, double t, double dt)
{
  struct decay *d = state;
  d->advances++;
  if (t < d->fail_at && t + dt >= d->fail_at)
    return BREACH_ERROR(d->env->ctx, BREACH_ERR_SOLVER, "%s: injected failure "
                        "at t = %g s (fail_at)", d->env->name, d->fail_at);
  if (!d->reject_done && t < d->reject_once_at && t + dt >= d->reject_once_at) {
    d->reject_done = true;
    return BREACH_RETRY;
  }
  if (dt > d->reject_above) {
    breach_log(d->env->ctx, BREACH_LOG_DEBUG, d->env->name, "rejecting dt = "
               "%g s > %g s", dt, d->reject_above);
    return BREACH_RETRY;
  }
  double *u = breach_field_data(d->u, 0);
  const double factor = exp(-d->rate * dt);
  for (breach_idx i = 0; i < breach_field_count(d->u); i++) u[i] *= factor;
  if (d->law) BREACH_CALL(decay_eval_law(d, u));
  if (t < d->nan_at && t + dt >= d->nan_at && (!d->nan_done || d->nan_every_time)) {
    u[0] = NAN;
    d->nan_done = true;
  }
  return BREACH_OK;
}

static int decay_accept(void *state, double t)
{
  struct decay *d = state;
  d->accepted++;
  d->t_accepted = t;
  return BREACH_OK;
}

static int decay_motion(void *state, double *speed)
{
  const struct decay *d = state;
  *speed = d->t_accepted >= d->motion_from ? d->motion_speed : 0.0;
  return BREACH_OK;
}

static int decay_save(void *state, breach_checkpoint *cp)
{
  const struct decay *d = state;
  BREACH_CALL(breach_checkpoint_put(cp, "accepted", &d->accepted,
                                    sizeof d->accepted));
  BREACH_CALL(breach_checkpoint_put(cp, "t_accepted", &d->t_accepted,
                                    sizeof d->t_accepted));
  return breach_checkpoint_put(cp, "nan_done", &d->nan_done, sizeof d->nan_done);
}

static int decay_load(void *state, breach_checkpoint *cp)
{
  struct decay *d = state;
  size_t bytes = sizeof d->accepted;
  BREACH_CALL(breach_checkpoint_get(cp, "accepted", &d->accepted, &bytes));
  bytes = sizeof d->t_accepted;
  BREACH_CALL(breach_checkpoint_get(cp, "t_accepted", &d->t_accepted, &bytes));
  bytes = sizeof d->nan_done;
  return breach_checkpoint_get(cp, "nan_done", &d->nan_done, &bytes);
}

static void decay_report(void *state)
{
  const struct decay *d = state;
  breach_log(d->env->ctx, BREACH_LOG_INFO, d->env->name, "%ld advances, %ld "
             "accepted", d->advances, d->accepted);
}

static void decay_destroy(void *state)
{
  struct decay *d = state;
  free(d->law_buf);
  d->law_buf = NULL;
}

static const struct breach_module_methods decay_methods = {
  .head = BREACH_MODULE_HEAD(sizeof(struct decay), decay_init, decay_destroy),
  .start = decay_start,
  .stable_dt = decay_stable_dt,
  .advance = decay_advance,
  .accept = decay_accept,
  .save = decay_save,
  .load = decay_load,
  .report = decay_report,
  .motion = decay_motion,
};

/* The conformance driver's scene (`breach conformance`). */
static const char decay_example[] =
    "breach: 1\n"
    "mesh:\n"
    "  geometry:\n"
    "    dim: 2\n"
    "    size: 0.25\n"
    "    polygons:\n"
    "      - {region: box, points: [[0, 0], [1, 0], [1, 1], [0, 1]]}\n"
    "time: {end: 1, dt_max: 0.01}\n"
    "modules:\n"
    "  - plugin: test-decay\n"
    "    params: {rate: 1.5, slope: 1.0}\n";

static const struct breach_plugin decay_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "test-decay",
  .kind = BREACH_KIND_MODULE,
  .summary = "test module: exact exponential decay, with injected rejections, "
             "NaNs and failures",
  .params = decay_params,
  .methods = &decay_methods,
  .example = decay_example,
};

BREACH_PLUGIN_DEFINE(decay_plugin)
