/* relax: an out-of-tree module, the smallest one that passes
 * `breach conformance`.  A copy to start a module from.
 *
 * Every node's value relaxes towards a target, du/dt = (target - u) / tau,
 * advanced with the exact update u <- target + (u - target) exp(-dt / tau),
 * so that any step size gives the same answer.  What it shows:
 * - fields declared at init, found at start, written in advance;
 * - STATE: the kernel restores the field on a rejected step and keeps it in
 *   checkpoints, so the module needs no rollback, save or load of its own;
 * - an OpenMP loop in which each node is computed alone: the result does
 *   not depend on the thread count;
 * - `example`: the scene the conformance driver runs it on.
 *
 *   BREACH_PLUGIN_PATH=build breach conformance relax
 */
#include <breach/plugin.h>

#include <math.h>

struct relax {
  const struct breach_env *env;
  breach_field *u;
  double target;          /* [1] */
  double tau;             /* [s] relaxation time */
};

static const struct breach_param relax_params[] = {
  {"target", BREACH_PARAM_DOUBLE, "1", "1.0", 0, 0, 0, NULL, 0,
   "value every node relaxes towards"},
  {"tau", BREACH_PARAM_DOUBLE, "s", "0.1", 0, INFINITY,
   BREACH_PARAM_MIN_EXCLUSIVE, NULL, 0, "relaxation time"},
  BREACH_PARAM_END,
};

static int relax_init(void *state, const struct breach_env *env)
{
  struct relax *r = state;
  r->env = env;
  r->target = breach_param_double(env->params, "target");
  r->tau = breach_param_double(env->params, "tau");
  const struct breach_field_spec spec = {
    .name = "relax_u", .loc = BREACH_LOC_NODE, .ncomp = 1,
    .access = BREACH_FIELD_WRITE | BREACH_FIELD_STATE, .unit = "1",
    .doc = "the relaxing quantity"};
  return breach_fields_declare(env->fields, &spec, env->name);
}

/* Initial value: the node's first coordinate, so that nodes differ. */
static int relax_start(void *state, double t0)
{
  struct relax *r = state;
  r->u = breach_fields_find(r->env->fields, "relax_u");
  double *u = breach_field_data(r->u, 0);
  const struct breach_mesh *m = r->env->mesh;
  for (breach_idx i = 0; i < m->n_nodes; i++) u[i] = m->x[(size_t)i * (size_t)m->dim];
  return BREACH_OK;
}

static int relax_advance(void *state, double t, double dt)
{
  struct relax *r = state;
  double *u = breach_field_data(r->u, 0);
  const double decay = exp(-dt / r->tau);
  const breach_idx n = breach_field_count(r->u);
#pragma omp parallel for schedule(static)
  for (breach_idx i = 0; i < n; i++) u[i] = r->target + (u[i] - r->target) * decay;
  return BREACH_OK;
}

static const struct breach_module_methods relax_methods = {
  .head = BREACH_MODULE_HEAD(sizeof(struct relax), relax_init, NULL),
  .start = relax_start,
  .advance = relax_advance,
};

/* The conformance driver's scene: a meshed unit square, this module alone. */
static const char relax_example[] =
  "breach: 1\n"
  "mesh:\n"
  "  geometry:\n"
  "    dim: 2\n"
  "    size: 0.25\n"
  "    polygons:\n"
  "      - {region: box, points: [[0, 0], [1, 0], [1, 1], [0, 1]]}\n"
  "time: {end: 1, dt_max: 0.01}\n"
  "modules:\n"
  "  - plugin: relax\n"
  "    params: {target: 2.0, tau: 0.05}\n";

static const struct breach_plugin relax_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "relax",
  .kind = BREACH_KIND_MODULE,
  .summary = "example module: every node relaxes towards a target value",
  .params = relax_params,
  .methods = &relax_methods,
  .example = relax_example,
};

BREACH_PLUGIN_DEFINE(relax_plugin)
