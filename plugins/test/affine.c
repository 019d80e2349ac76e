/* test-affine: a transfer writing to = a from + b, node to node.
 *
 * Two of them chained (y = c x + d, then x = a y + b) make the fixed-point
 * map x <- a (c x + d) + b, a contraction when |a c| < 1 with the fixed
 * point x* = (a d + b) / (1 - a c): the scheduler's coupling iterations
 * must reach it, and Aitken relaxation in fewer sweeps than none.  Built
 * into the build tree only and never installed.
 */
#include <breach/plugin.h>

#include <string.h>

struct affine {
  const struct breach_env *env;
  breach_field *from, *to;
  double a, b;
};

static const struct breach_param affine_params[] = {
  {"from", BREACH_PARAM_STRING, NULL, NULL, 0, 0, 0, NULL, 0,
   "nodal field read"},
  {"to", BREACH_PARAM_STRING, NULL, NULL, 0, 0, 0, NULL, 0,
   "nodal field written"},
  {"a", BREACH_PARAM_DOUBLE, "1", "1.0", 0, 0, 0, NULL, 0, "factor"},
  {"b", BREACH_PARAM_DOUBLE, "1", "0.0", 0, 0, 0, NULL, 0, "offset"},
  BREACH_PARAM_END,
};

static int affine_init(void *state, const struct breach_env *env)
{
  struct affine *t = state;
  t->env = env;
  t->a = breach_param_double(env->params, "a");
  t->b = breach_param_double(env->params, "b");
  struct breach_field_spec spec = {
    .name = breach_param_string(env->params, "from"), .loc = BREACH_LOC_NODE,
    .ncomp = 1, .access = BREACH_FIELD_READ, .unit = "1",
    .doc = "input of a test-affine transfer"};
  BREACH_CALL(breach_fields_declare(env->fields, &spec, env->name));
  spec.name = breach_param_string(env->params, "to");
  spec.access = BREACH_FIELD_WRITE;
  spec.doc = "output of a test-affine transfer";
  return breach_fields_declare(env->fields, &spec, env->name);
}

static int affine_start(void *state, double t0)
{
  struct affine *t = state;
  t->from = breach_fields_find(t->env->fields,
                               breach_param_string(t->env->params, "from"));
  t->to = breach_fields_find(t->env->fields,
                             breach_param_string(t->env->params, "to"));
  (void)t0;
  return BREACH_OK;
}

static int affine_apply(void *state, double t_now, double dt)
{
  struct affine *t = state;
  const double *x = breach_field_data(t->from, 0);
  double *y = breach_field_data(t->to, 0);
  for (breach_idx i = 0; i < breach_field_count(t->to); i++)
    y[i] = t->a * x[i] + t->b;
  (void)t_now;
  (void)dt;
  return BREACH_OK;
}

static const struct breach_transfer_methods affine_methods = {
  .head = BREACH_TRANSFER_HEAD(sizeof(struct affine), affine_init, NULL),
  .start = affine_start,
  .apply = affine_apply,
};

/* The conformance driver's scene (`breach conformance`). */
static const char affine_example[] =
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
    "    params: {slope: 1.0}\n"
    "transfers:\n"
    "  - plugin: test-affine\n"
    "    params: {from: decay_u, to: decay_v, a: 0.5, b: 0.25}\n";

static const struct breach_plugin affine_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "test-affine",
  .kind = BREACH_KIND_TRANSFER,
  .summary = "test transfer: to = a from + b, for coupling iterations with a "
             "known fixed point",
  .params = affine_params,
  .methods = &affine_methods,
  .example = affine_example,
};

BREACH_PLUGIN_DEFINE(affine_plugin)
