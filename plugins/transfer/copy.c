/* copy: node-to-node transfer between two fields on the same mesh, with an
 * optional scale factor and offset (to = scale from + offset; two of them
 * chained make the affine fixed-point map the scheduler's coupling tests
 * iterate).  The simplest transfer, and the one PFEM-2 coupling
 * uses (water and rockfill share one mesh). */
#include <breach/plugin.h>

#include <string.h>

struct copy {
  const struct breach_env *env;
  const char *from_name, *to_name;
  breach_field *from, *to;
  double scale;
  double offset;           /* in the fields' unit */
};

static const struct breach_param copy_params[] = {
  {"from", BREACH_PARAM_STRING, NULL, NULL, 0, 0, 0, NULL, 0,
   "field to read (node or element)"},
  {"to", BREACH_PARAM_STRING, NULL, NULL, 0, 0, 0, NULL, 0,
   "field to write: same location and components"},
  {"scale", BREACH_PARAM_DOUBLE, "1", "1.0", 0, 0, 0, NULL, 0,
   "factor applied to every value"},
  {"offset", BREACH_PARAM_DOUBLE, NULL, "0.0", 0, 0, 0, NULL, 0,
   "added to every scaled value (in the fields' unit)"},
  {"location", BREACH_PARAM_CHOICE, NULL, "node", 0, 0, 0, "node|element", 0,
   "where both fields live"},
  {"components", BREACH_PARAM_INT, NULL, "1", -1, 64, 0, NULL, 0,
   "components of both fields (-1: the mesh dimension)"},
  BREACH_PARAM_END,
};

static int copy_init(void *state, const struct breach_env *env)
{
  struct copy *c = state;
  c->env = env;
  c->from_name = breach_param_string(env->params, "from");
  c->to_name = breach_param_string(env->params, "to");
  c->scale = breach_param_double(env->params, "scale");
  c->offset = breach_param_double(env->params, "offset");
  BREACH_CHECK(strcmp(c->from_name, c->to_name) != 0, env->ctx, BREACH_ERR_INPUT,
               "%s: copy: 'from' and 'to' are the same field '%s'",
               breach_snode_where(env->node), c->from_name);
  /* Declaring both ends lets a scene copy into a field no module declares;
   * a module that declares either with another shape is refused here. */
  const char *loc = breach_param_string(env->params, "location");
  struct breach_field_spec spec = {
    .name = c->from_name,
    .loc = strcmp(loc, "element") == 0 ? BREACH_LOC_ELEM : BREACH_LOC_NODE,
    .ncomp = (int)breach_param_int(env->params, "components"),
    .access = BREACH_FIELD_READ,
    .doc = "source of a copy transfer"};
  BREACH_CALL(breach_fields_declare(env->fields, &spec, env->name));
  spec.name = c->to_name;
  spec.access = BREACH_FIELD_WRITE;
  spec.doc = "target of a copy transfer";
  return breach_fields_declare(env->fields, &spec, env->name);
}

/* Fields exist once every module was created. */
static int copy_start(void *state, double t0)
{
  struct copy *c = state;
  c->from = breach_fields_find(c->env->fields, c->from_name);
  c->to = breach_fields_find(c->env->fields, c->to_name);
  BREACH_CHECK(c->from && c->to, c->env->ctx, BREACH_ERR_INTERNAL,
               "copy: declared fields '%s', '%s' are missing", c->from_name,
               c->to_name);
  return BREACH_OK;
}

static int copy_apply(void *state, double t, double dt)
{
  struct copy *c = state;
  const double *src = breach_field_data(c->from, 0);
  double *dst = breach_field_data(c->to, 0);
  const size_t n = (size_t)breach_field_count(c->from) *
                   (size_t)breach_field_ncomp(c->from);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; i++) dst[i] = c->scale * src[i] + c->offset;
  (void)t;
  (void)dt;
  return BREACH_OK;
}

static const struct breach_transfer_methods copy_methods = {
  .head = BREACH_TRANSFER_HEAD(sizeof(struct copy), copy_init, NULL),
  .start = copy_start,
  .apply = copy_apply,
};

/* The conformance driver's scene (`breach conformance`). */
static const char copy_example[] =
    "# the water's pressure copied, scaled, into a field of its own\n"
    "breach: 1\n"
    "mesh:\n"
    "  geometry:\n"
    "    dim: 2\n"
    "    size: 0.25\n"
    "    polygons:\n"
    "      - {region: box, points: [[0, 0], [1, 0], [1, 1], [0, 1]]}\n"
    "    boundaries:\n"
    "      - {name: walls, from: [0, 0], to: [1, 0]}\n"
    "time: {end: 1, dt_max: 0.01}\n"
    "modules:\n"
    "  - plugin: fluid-levelset\n"
    "    params:\n"
    "      initial: {level: 0.5}\n"
    "      boundaries: [{name: walls, type: slip}]\n"
    "      refactor_iterations: 0\n"
    "transfers:\n"
    "  - plugin: copy\n"
    "    params: {from: water_pressure, to: pressure_copy, scale: 2.0}\n";

static const struct breach_plugin copy_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "copy",
  .kind = BREACH_KIND_TRANSFER,
  .summary = "copy one field into another on the same mesh, node to node",
  .params = copy_params,
  .methods = &copy_methods,
  .example = copy_example,
};

BREACH_PLUGIN_DEFINE(copy_plugin)
