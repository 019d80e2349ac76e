/* test-broken-counter: a module that breaks the rollback contract on
 * purpose, to prove `breach conformance` reports it.
 *
 * It advances u <- u + dt (1 + calls) on a nodal field, where `calls`
 * counts every advance attempted: a rejected attempt leaves the counter
 * one too high (there is no rollback method), so the saved state after a
 * rollback differs and the run no longer continues as one that never
 * attempted the step.  Its name starts with test-broken-, so the driver
 * skips it unless named.  Built into the build tree only, never
 * installed.
 */
#include <breach/plugin.h>

struct broken {
  const struct breach_env *env;
  breach_field *u;
  long calls;             /* advances attempted: the deliberate defect */
};

static int broken_init(void *state, const struct breach_env *env)
{
  struct broken *b = state;
  b->env = env;
  const struct breach_field_spec spec = {
    .name = "broken_u", .loc = BREACH_LOC_NODE, .ncomp = 1,
    .access = BREACH_FIELD_WRITE | BREACH_FIELD_STATE, .unit = "1",
    .doc = "the quantity of the broken test module"};
  return breach_fields_declare(env->fields, &spec, env->name);
}

static int broken_start(void *state, double t0)
{
  struct broken *b = state;
  b->u = breach_fields_find(b->env->fields, "broken_u");
  (void)t0;
  return BREACH_OK;
}

static int broken_advance(void *state, double t, double dt)
{
  struct broken *b = state;
  b->calls++;
  double *u = breach_field_data(b->u, 0);
  for (breach_idx i = 0; i < breach_field_count(b->u); i++)
    u[i] += dt * (double)(1 + b->calls);
  (void)t;
  return BREACH_OK;
}

static int broken_save(void *state, breach_checkpoint *cp)
{
  const struct broken *b = state;
  return breach_checkpoint_put(cp, "calls", &b->calls, sizeof b->calls);
}

static int broken_load(void *state, breach_checkpoint *cp)
{
  struct broken *b = state;
  size_t bytes = sizeof b->calls;
  return breach_checkpoint_get(cp, "calls", &b->calls, &bytes);
}

static const struct breach_module_methods broken_methods = {
  .head = BREACH_MODULE_HEAD(sizeof(struct broken), broken_init, NULL),
  .start = broken_start,
  .advance = broken_advance,
  .save = broken_save,
  .load = broken_load,
};

static const struct breach_plugin broken_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "test-broken-counter",
  .kind = BREACH_KIND_MODULE,
  .summary = "test module: a counter its rollback does not restore (fails "
             "breach conformance on purpose)",
  .params = NULL,
  .methods = &broken_methods,
};

BREACH_PLUGIN_DEFINE(broken_plugin)
