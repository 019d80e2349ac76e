/* Fuzz target for the scene reader: parse arbitrary bytes as a scene, walk
 * the tree converting every scalar, validate a sample schema against the
 * root map, check unused keys, and free everything.  Any input must end in
 * a clean error or success, never a crash, a leak or a hang. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Values of a fuzzed sequence kept by breach_snode_doubles; longer ones
 * are refused, which is a path worth exercising too. */
#define FUZZ_MAX_VALUES 8
/* Keys of one map looked up by name; more would only make the walk
 * quadratic on inputs with many keys. */
#define FUZZ_MAX_LOOKUPS 64

static const struct breach_param sample_schema[] = {
  {"diameter", BREACH_PARAM_DOUBLE, "m", "0.03", 0, INFINITY,
   BREACH_PARAM_MIN_EXCLUSIVE, NULL, 0, "grain diameter"},
  {"porosity", BREACH_PARAM_DOUBLE, "1", "0.4", 0, 1, 0, NULL, 0, "porosity"},
  {"inflow", BREACH_PARAM_DOUBLE, "m^3/s", "0", 0, 0, 0, NULL, 0, "discharge"},
  {"friction_deg", BREACH_PARAM_ANGLE, "deg", "37", 0, 90, 0, NULL, 0,
   "friction angle"},
  {"steps", BREACH_PARAM_INT, NULL, "1", 1, 1000, 0, NULL, 0, "sub-steps"},
  {"slip", BREACH_PARAM_BOOL, NULL, "false", 0, 0, 0, NULL, 0, "slip walls"},
  {"label", BREACH_PARAM_STRING, NULL, "x", 0, 0, 0, NULL, 0, "a name"},
  {"scheme", BREACH_PARAM_CHOICE, NULL, "rk4", 0, 0, 0, "rk4|euler", 0,
   "integrator"},
  {"gravity", BREACH_PARAM_VECTOR, "m/s^2", "[0, -9.81]", 0, 0, 0, NULL, 2,
   "gravity"},
  {"points", BREACH_PARAM_VECTOR, "m", "[]", -10, 10, 0, NULL, 0, "points"},
  {"law", BREACH_PARAM_PLUGIN, NULL, "ergun", 0, 0, 0, "resistance", 0,
   "drag law"},
  {"extra", BREACH_PARAM_TREE, NULL, "{}", 0, 0, 0, NULL, 0, "anything"},
  BREACH_PARAM_END,
};

static const struct breach_param law_schema[] = {
  {"diameter", BREACH_PARAM_DOUBLE, "m", "0.03", 0, 1, 0, NULL, 0, "D50"},
  BREACH_PARAM_END,
};

/* A maker that validates the nested law's map and keeps its parameters as
 * the instance, so that nested creation and release are exercised. */
static int fuzz_make(void *user, enum breach_kind kind,
                     const breach_snode *node, struct breach_instance **inst)
{
  breach_ctx *ctx = user;
  (void)kind;
  if (!node) {
    breach_params *p = (breach_params *)(*inst)->params;
    breach_params_destroy(&p, NULL);
    free(*inst);
    *inst = NULL;
    return BREACH_OK;
  }
  const char *name;
  BREACH_CALL(breach_snode_plugin_name(ctx, node, &name));
  breach_params *p = NULL;
  BREACH_CALL(breach_params_create(ctx, law_schema,
                                   breach_snode_kind(node) == BREACH_SNODE_MAP
                                       ? node
                                       : NULL,
                                   name, NULL, NULL, &p));
  struct breach_instance *i = calloc(1, sizeof *i);
  if (!i) {
    breach_params_destroy(&p, NULL);
    return BREACH_ERR_NOMEM;
  }
  i->params = p;
  i->ctx = ctx;
  *inst = i;
  return BREACH_OK;
}

static void fuzz_unmake(struct breach_instance **inst)
{
  breach_params *p = (breach_params *)(*inst)->params;
  breach_params_destroy(&p, NULL);
  free(*inst);
  *inst = NULL;
}

static void walk(breach_ctx *ctx, const breach_snode *n)
{
  double d, values[FUZZ_MAX_VALUES];
  long l;
  bool b;
  size_t len;
  switch (breach_snode_kind(n)) {
  case BREACH_SNODE_SCALAR:
    breach_snode_double(ctx, n, NULL, &d);
    breach_snode_double(ctx, n, "m", &d);
    breach_snode_double(ctx, n, "kg/(m s^2)", &d);
    breach_snode_int(ctx, n, &l);
    breach_snode_bool(ctx, n, &b);
    breach_unit_factor(ctx, breach_snode_text(n), "m/s", &d);
    break;
  case BREACH_SNODE_SEQ:
    breach_snode_doubles(ctx, n, "1", values, FUZZ_MAX_VALUES, &len);
    for (size_t i = 0; i < breach_snode_size(n); i++)
      walk(ctx, breach_snode_at(n, i));
    break;
  case BREACH_SNODE_MAP: {
    static const char *const keys[] = {"time", "fluid", "law", NULL};
    breach_snode_check_keys(ctx, n, keys, "fuzz");
    for (size_t i = 0; i < breach_snode_size(n); i++) {
      const char *key = breach_snode_key(n, i);
      breach_suggest(key, keys, 3);
      /* lookups are linear in the map's size: a few suffice */
      if (i % 2 && i < FUZZ_MAX_LOOKUPS) breach_snode_get(n, key);
      walk(ctx, breach_snode_at(n, i));
    }
    break;
  }
  case BREACH_SNODE_NULL:
    break;
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  breach_ctx *ctx = NULL;
  if (breach_ctx_create(&ctx) != 0) return 0;
  breach_ctx_set_log_level(ctx, BREACH_LOG_ERROR);
  breach_scene *scene = NULL;
  if (breach_scene_parse(ctx, "fuzz.yaml", (const char *)data, size, &scene) ==
      0) {
    const breach_snode *root = breach_scene_root(scene);
    breach_scene_check_unused(ctx, scene);
    breach_params *p = NULL;
    if (breach_params_create(ctx, sample_schema, root, "fuzz", fuzz_make, ctx,
                             &p) == 0) {
      size_t len;
      breach_param_double(p, "diameter");
      breach_param_angle(p, "friction_deg");
      breach_param_vector(p, "points", &len);
      breach_param_instance(p, "law");
      breach_params_destroy(&p, fuzz_unmake);
    }
    walk(ctx, root);
    breach_scene_check_unused(ctx, scene);
    breach_scene_destroy(&scene);
  }
  breach_ctx_destroy(&ctx);
  return 0;
}
