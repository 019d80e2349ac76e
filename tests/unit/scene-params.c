/* Parameters: schemas, defaults, units, angles, ranges, choices, nested
 * plugins, accessors and the Markdown reference. */
#include "scene.h"
#include "test.h"

#include <stdlib.h>
#include <string.h>

static const struct breach_param ergun_schema[] = {
  {"diameter", BREACH_PARAM_DOUBLE, "m", NULL, 0, INFINITY,
   BREACH_PARAM_MIN_EXCLUSIVE, NULL, 0, "grain diameter D50"},
  {"porosity", BREACH_PARAM_DOUBLE, "1", "0.4", 0, 1, 0, NULL, 0,
   "void fraction of the rockfill"},
  BREACH_PARAM_END,
};

static const struct breach_plugin ergun = {
  BREACH_ABI, 1, "ergun", BREACH_KIND_RESISTANCE, "Ergun's law",
  ergun_schema, NULL, NULL,
};

static const struct breach_param module_schema[] = {
  {"inflow", BREACH_PARAM_DOUBLE, "m^3/s", "0", 0, INFINITY, 0, NULL, 0,
   "discharge at the inlet"},
  {"friction_deg", BREACH_PARAM_ANGLE, "deg", "37", 0, 90,
   BREACH_PARAM_MAX_EXCLUSIVE, NULL, 0, "internal friction angle"},
  {"steps", BREACH_PARAM_INT, "1", "4", 1, 100, 0, NULL, 0, "sub-steps"},
  {"slip", BREACH_PARAM_BOOL, NULL, "no", 0, 0, 0, NULL, 0, "slip walls"},
  {"label", BREACH_PARAM_STRING, NULL, "dam", 0, 0, 0, NULL, 0, "a name"},
  {"scheme", BREACH_PARAM_CHOICE, NULL, "rk4", 0, 0, 0, "rk4|euler|midpoint",
   0, "time integration"},
  {"gravity", BREACH_PARAM_VECTOR, "m/s^2", "[0, -9.81]", 0, 0, 0, NULL, 2,
   "gravity vector"},
  {"resistance", BREACH_PARAM_PLUGIN, NULL, "{law: ergun, diameter: 0.03}", 0,
   0, 0, "resistance", 0, "porous drag law"},
  {"boundaries", BREACH_PARAM_TREE, NULL, "{}", 0, 0, 0, NULL, 0,
   "boundary conditions"},
  BREACH_PARAM_END,
};

struct maker_log {
  int made, released, unmade;
};

struct maker {
  breach_ctx *ctx;
  struct maker_log log;
};

/* Creates `ergun` instances with their parameters, as the kernel's registry
 * would, and releases them when called without a node. */
static int make_ergun(void *user, enum breach_kind kind,
                      const breach_snode *node, struct breach_instance **inst)
{
  struct maker *m = user;
  if (!node) {
    m->log.released++;
    breach_params *p = (breach_params *)(*inst)->params;
    breach_params_destroy(&p, NULL);
    free(*inst);
    *inst = NULL;
    return BREACH_OK;
  }
  T_CHECK(kind == BREACH_KIND_RESISTANCE);
  const char *name = NULL;
  BREACH_CALL(breach_snode_plugin_name(m->ctx, node, &name));
  BREACH_CHECK(strcmp(name, "ergun") == 0, m->ctx, BREACH_ERR_PLUGIN,
               "%s: no resistance law '%s'", breach_snode_where(node), name);
  breach_params *p = NULL;
  BREACH_CALL(breach_params_create(m->ctx, ergun_schema,
                                   breach_snode_kind(node) == BREACH_SNODE_MAP
                                       ? node
                                       : NULL,
                                   "ergun", NULL, NULL, &p));
  struct breach_instance *i = calloc(1, sizeof *i);
  i->plugin = &ergun;
  i->params = p;
  i->ctx = m->ctx;
  *inst = i;
  m->log.made++;
  return BREACH_OK;
}

static struct maker *unmake_log;

static void unmake(struct breach_instance **inst)
{
  unmake_log->log.unmade++;
  breach_params *p = (breach_params *)(*inst)->params;
  breach_params_destroy(&p, NULL);
  free(*inst);
  *inst = NULL;
}

static void count_errors(void *user, enum breach_log_level level,
                         const char *topic, const char *message)
{
  if (level == BREACH_LOG_ERROR && strcmp(topic, "params") == 0 &&
      strstr(message, "fluid: ") && strstr(message, "(programming error)"))
    ++*(int *)user;
}

static breach_scene *parse(breach_ctx *ctx, const char *text)
{
  breach_scene *s = NULL;
  T_OK(ctx, breach_scene_parse(ctx, "scene.yaml", text, strlen(text), &s));
  return s;
}

/* Validate `text` (its root is the map) against the module schema. */
static int create(breach_ctx *ctx, struct maker *m, const char *text,
                  breach_scene **s, breach_params **p)
{
  *s = parse(ctx, text);
  return breach_params_create(ctx, module_schema, breach_scene_root(*s),
                              "fluid", make_ergun, m, p);
}

static void expect_error(breach_ctx *ctx, struct maker *m, const char *text,
                         int code, const char *needle)
{
  breach_scene *s;
  breach_params *p = NULL;
  int made = m->log.made, released = m->log.released;
  T_ERR(ctx, create(ctx, m, text, &s, &p), code, needle);
  T_CHECK(p == NULL);
  T_CHECK(m->log.made - made == m->log.released - released);
  breach_scene_destroy(&s);
}

static void test_defaults(breach_ctx *ctx, struct maker *m)
{
  breach_params *p = NULL;
  T_OK(ctx, breach_params_create(ctx, module_schema, NULL, "fluid", make_ergun,
                                 m, &p));
  T_CLOSE(breach_param_double(p, "inflow"), 0.0, 0.0);
  T_CLOSE(breach_param_angle(p, "friction_deg"), 37.0 * M_PI / 180.0, 1e-15);
  T_CHECK(breach_param_int(p, "steps") == 4);
  T_CHECK(!breach_param_bool(p, "slip"));
  T_CHECK(strcmp(breach_param_string(p, "label"), "dam") == 0);
  T_CHECK(strcmp(breach_param_string(p, "scheme"), "rk4") == 0);
  size_t len = 0;
  const double *g = breach_param_vector(p, "gravity", &len);
  T_CHECK(g && len == 2);
  if (g) T_CLOSE(g[1], -9.81, 0.0);
  T_CHECK(!breach_param_given(p, "inflow"));
  const struct breach_instance *law = breach_param_instance(p, "resistance");
  T_CHECK(law && m->log.made == 1);
  if (law) T_CLOSE(breach_param_double(law->params, "diameter"), 0.03, 0.0);
  breach_params_destroy(&p, unmake);
  T_CHECK(m->log.unmade == 1);
}

static void test_given(breach_ctx *ctx, struct maker *m)
{
  breach_scene *s;
  breach_params *p = NULL;
  T_OK(ctx, create(ctx, m,
                   "inflow: 25.46 l/s\n"
                   "friction_deg: 0.5 rad\n"
                   "steps: 100\n"
                   "slip: on\n"
                   "label: flume\n"
                   "scheme: euler\n"
                   "gravity: [0 m/s^2, -981 cm/s^2]\n"
                   "resistance: {law: ergun, diameter: 35.04 mm}\n"
                   "boundaries:\n"
                   "  inlet: {discharge: 1}\n",
                   &s, &p));
  T_CLOSE(breach_param_double(p, "inflow"), 25.46e-3, 1e-15);
  T_CLOSE(breach_param_angle(p, "friction_deg"), 0.5, 1e-15);
  T_CHECK(breach_param_int(p, "steps") == 100);
  T_CHECK(breach_param_bool(p, "slip"));
  T_CHECK(strcmp(breach_param_string(p, "label"), "flume") == 0);
  T_CHECK(strcmp(breach_param_string(p, "scheme"), "euler") == 0);
  size_t len;
  const double *g = breach_param_vector(p, "gravity", &len);
  T_CHECK(len == 2);
  T_CLOSE(g[1], -9.81, 1e-15);
  T_CHECK(breach_param_given(p, "gravity"));
  const struct breach_instance *law = breach_param_instance(p, "resistance");
  T_CHECK(law && law->plugin == &ergun);
  if (law) {
    T_CLOSE(breach_param_double(law->params, "diameter"), 0.03504, 1e-16);
    T_CLOSE(breach_param_double(law->params, "porosity"), 0.4, 0.0);
    T_CHECK(!breach_param_given(law->params, "porosity"));
  }
  T_CHECK(strcmp(breach_param_string(p, "resistance"), "ergun") == 0);
  const breach_snode *b = breach_param_node(p, "boundaries");
  T_CHECK(strcmp(breach_snode_where(b), "scene.yaml:10:3") == 0);
  T_CHECK(strcmp(breach_snode_where(breach_param_node(p, "steps")),
                 "scene.yaml:3:8") == 0);

  /* the plugin key counts as read; the tree's content is the plugin's */
  T_ERR(ctx, breach_scene_check_unused(ctx, s), BREACH_ERR_INPUT,
        "scene.yaml:10:3: unknown key 'inlet' in boundaries");
  breach_snode_get(b, "inlet");
  T_ERR(ctx, breach_scene_check_unused(ctx, s), BREACH_ERR_INPUT,
        "scene.yaml:10:11: unknown key 'discharge' in boundaries.inlet");

  /* programming errors: logged, and a value that cannot pass for real */
  int logged = 0;
  breach_ctx_set_log_sink(ctx, count_errors, &logged);
  T_CHECK(isnan(breach_param_double(p, "steps")));
  T_CHECK(isnan(breach_param_double(p, "friction_deg")));
  T_CHECK(isnan(breach_param_double(p, "nope")));
  T_CHECK(breach_param_int(p, "inflow") == 0);
  T_CHECK(breach_param_string(p, "steps") == NULL);
  T_CHECK(breach_param_vector(p, "label", &len) == NULL && len == 0);
  T_CHECK(breach_param_instance(p, "label") == NULL);
  T_CHECK(!breach_param_given(p, "nope"));
  T_CHECK(isnan(breach_param_double(NULL, "inflow")));
  T_CHECK(logged == 8);
  breach_ctx_set_log_sink(ctx, NULL, NULL);

  int unmade = m->log.unmade;
  breach_params_destroy(&p, unmake);
  T_CHECK(p == NULL);
  T_CHECK(m->log.unmade == unmade + 1);
  breach_scene_destroy(&s);

  /* a plugin written as a bare name gets its defaults only */
  T_ERR(ctx, create(ctx, m, "resistance: ergun\n", &s, &p), BREACH_ERR_INPUT,
        "ergun: missing required parameter 'diameter'");
  breach_scene_destroy(&s);
}

static void test_errors(breach_ctx *ctx, struct maker *m)
{
  expect_error(ctx, m, "inflow: 1\nporosty: 2\n", BREACH_ERR_INPUT,
               "scene.yaml:2:1: fluid: unknown parameter 'porosty'");
  expect_error(ctx, m, "inflow: 1\nshceme: rk4\n", BREACH_ERR_INPUT,
               "scene.yaml:2:1: fluid: unknown parameter 'shceme' (did you "
               "mean 'scheme'?)");
  expect_error(ctx, m, "inflow: lots\n", BREACH_ERR_INPUT,
               "scene.yaml:1:9: fluid: inflow: expected a number, got 'lots'");
  expect_error(ctx, m, "inflow: 2 kg\n", BREACH_ERR_INPUT,
               "scene.yaml:1:9: fluid: inflow: unit 'kg' is not a discharge "
               "(expected m^3/s)");
  expect_error(ctx, m, "inflow: -1 l/s\n", BREACH_ERR_INPUT,
               "scene.yaml:1:9: fluid: inflow = -0.001 must be >= 0 m^3/s");
  expect_error(ctx, m, "friction_deg: 90\n", BREACH_ERR_INPUT,
               "scene.yaml:1:15: fluid: friction_deg = 90 is outside [0, 90)");
  expect_error(ctx, m, "friction_deg: 1 m\n", BREACH_ERR_INPUT,
               "scene.yaml:1:15: fluid: friction_deg: unit 'm' is not an angle "
               "(expected deg)");
  expect_error(ctx, m, "steps: 0\n", BREACH_ERR_INPUT,
               "scene.yaml:1:8: fluid: steps = 0 is outside [1, 100]");
  expect_error(ctx, m, "steps: 2.5\n", BREACH_ERR_INPUT,
               "scene.yaml:1:8: fluid: steps: expected an integer, got '2.5'");
  expect_error(ctx, m, "slip: maybe\n", BREACH_ERR_INPUT,
               "scene.yaml:1:7: fluid: slip: expected true or false, got "
               "'maybe'");
  expect_error(ctx, m, "label: [a]\n", BREACH_ERR_INPUT,
               "scene.yaml:1:8: fluid: label must be a text");
  expect_error(ctx, m, "scheme: rk5\n", BREACH_ERR_INPUT,
               "scene.yaml:1:9: fluid: scheme 'rk5' is not one of "
               "rk4|euler|midpoint (did you mean 'rk4'?)");
  expect_error(ctx, m, "scheme: leapfrog\n", BREACH_ERR_INPUT,
               "scene.yaml:1:9: fluid: scheme must be one of rk4|euler|midpoint");
  expect_error(ctx, m, "gravity: [0, 0, -9.81]\n", BREACH_ERR_INPUT,
               "scene.yaml:1:10: fluid: gravity needs 2 numbers, got 3");
  expect_error(ctx, m, "gravity: 9.81\n", BREACH_ERR_INPUT,
               "scene.yaml:1:10: expected a list of numbers");
  expect_error(ctx, m, "resistance: darcy\n", BREACH_ERR_PLUGIN,
               "scene.yaml:1:13: no resistance law 'darcy'");
  expect_error(ctx, m, "resistance: {diameter: 1}\n", BREACH_ERR_INPUT,
               "scene.yaml:1:13: this map does not say which plugin it is");
  expect_error(ctx, m, "resistance: {law: ergun, porosity: 1.5, diameter: 1}\n",
               BREACH_ERR_INPUT,
               "scene.yaml:1:36: ergun: porosity = 1.5 is outside [0, 1]");
  expect_error(ctx, m, "resistance: {law: ergun, diameter: 0}\n",
               BREACH_ERR_INPUT,
               "scene.yaml:1:36: ergun: diameter = 0 must be > 0 m");
  expect_error(ctx, m, "resistance:\n  law: ergun\n  porosity: 0.3\n",
               BREACH_ERR_INPUT,
               "scene.yaml:2:3: ergun: missing required parameter 'diameter' "
               "(grain diameter D50 [m])");
  /* a default law without its required parameter names the owner */
  breach_params *p = NULL;
  T_ERR(ctx, breach_params_create(ctx, ergun_schema, NULL, "ergun", NULL, NULL,
                                  &p),
        BREACH_ERR_INPUT, "ergun: missing required parameter 'diameter' (grain "
        "diameter D50 [m])");
  expect_error(ctx, m, "- 1\n", BREACH_ERR_INPUT,
               "scene.yaml:1:1: fluid: expected a map of parameters");

  /* a plugin made for an earlier parameter is released when a later fails */
  static const struct breach_param two[] = {
    {"resistance", BREACH_PARAM_PLUGIN, NULL, NULL, 0, 0, 0, "resistance", 0,
     "first law"},
    {"n", BREACH_PARAM_INT, NULL, NULL, 0, 0, 0, NULL, 0, "a count"},
    BREACH_PARAM_END,
  };
  breach_scene *s = parse(ctx, "resistance: {law: ergun, diameter: 1}\nn: x\n");
  int released = m->log.released;
  T_ERR(ctx, breach_params_create(ctx, two, breach_scene_root(s), "two",
                                  make_ergun, m, &p),
        BREACH_ERR_INPUT, "scene.yaml:2:4: two: n: expected an integer, got 'x'");
  T_CHECK(m->log.released == released + 1);
  breach_scene_destroy(&s);
}

static void test_schema_errors(breach_ctx *ctx)
{
  breach_params *p = NULL;
  static const struct breach_param bad_default[] = {
    {"porosity", BREACH_PARAM_DOUBLE, "1", "abc", 0, 1, 0, NULL, 0, "n"},
    BREACH_PARAM_END,
  };
  T_ERR(ctx, breach_params_create(ctx, bad_default, NULL, "ergun", NULL, NULL,
                                  &p),
        BREACH_ERR_INTERNAL, "ergun: invalid default 'abc' of parameter "
        "'porosity' in the plugin's schema: expected a number, got 'abc'");
  static const struct breach_param out_of_range[] = {
    {"porosity", BREACH_PARAM_DOUBLE, "1", "2", 0, 1, 0, NULL, 0, "n"},
    BREACH_PARAM_END,
  };
  T_ERR(ctx, breach_params_create(ctx, out_of_range, NULL, "ergun", NULL, NULL,
                                  &p),
        BREACH_ERR_INTERNAL, "ergun: invalid default '2' of parameter "
        "'porosity' in the plugin's schema: porosity = 2 is outside [0, 1]");
  static const struct breach_param angle[] = {
    {"friction", BREACH_PARAM_ANGLE, "deg", "30", 0, 0, 0, NULL, 0, "phi"},
    BREACH_PARAM_END,
  };
  T_ERR(ctx, breach_params_create(ctx, angle, NULL, "soil", NULL, NULL, &p),
        BREACH_ERR_INTERNAL, "soil: angle parameter 'friction' must be named "
        "'..._deg'");
  static const struct breach_param twice[] = {
    {"a", BREACH_PARAM_INT, NULL, "1", 0, 0, 0, NULL, 0, "a"},
    {"a", BREACH_PARAM_INT, NULL, "1", 0, 0, 0, NULL, 0, "a"},
    BREACH_PARAM_END,
  };
  T_ERR(ctx, breach_params_create(ctx, twice, NULL, "x", NULL, NULL, &p),
        BREACH_ERR_INTERNAL, "x: schema lists parameter 'a' twice");
  static const struct breach_param kind[] = {
    {"law", BREACH_PARAM_PLUGIN, NULL, "ergun", 0, 0, 0, "resistor", 0, "a"},
    BREACH_PARAM_END,
  };
  T_ERR(ctx, breach_params_create(ctx, kind, NULL, "x", NULL, NULL, &p),
        BREACH_ERR_INTERNAL, "names no plugin kind ('resistor')");
  static const struct breach_param no_maker[] = {
    {"law", BREACH_PARAM_PLUGIN, NULL, "ergun", 0, 0, 0, "resistance", 0, "a"},
    BREACH_PARAM_END,
  };
  T_ERR(ctx, breach_params_create(ctx, no_maker, NULL, "x", NULL, NULL, &p),
        BREACH_ERR_INTERNAL, "x: invalid default 'ergun'");
  T_CHECK(p == NULL);
}

/* Schema defaults that a scene cannot write: no limit, no plugin. */
static void test_special_defaults(breach_ctx *ctx, struct maker *m)
{
  static const struct breach_param schema[] = {
    {"max_dt", BREACH_PARAM_DOUBLE, "s", "inf", 0, INFINITY,
     BREACH_PARAM_MIN_EXCLUSIVE, NULL, 0, "largest step"},
    {"floor", BREACH_PARAM_DOUBLE, "m", "-inf", 0, 0, 0, NULL, 0, "lowest"},
    {"law", BREACH_PARAM_PLUGIN, NULL, "", 0, 0, 0, "resistance", 0,
     "an optional law"},
    BREACH_PARAM_END,
  };
  breach_params *p = NULL;
  T_OK(ctx, breach_params_create(ctx, schema, NULL, "decay", make_ergun, m, &p));
  T_CHECK(isinf(breach_param_double(p, "max_dt")) &&
          breach_param_double(p, "max_dt") > 0);
  T_CHECK(isinf(breach_param_double(p, "floor")) &&
          breach_param_double(p, "floor") < 0);
  T_CHECK(breach_param_instance(p, "law") == NULL);
  breach_params_destroy(&p, unmake);

  breach_scene *s = parse(ctx, "max_dt: 2 ms\nlaw:\n");
  T_OK(ctx, breach_params_create(ctx, schema, breach_scene_root(s), "decay",
                                 make_ergun, m, &p));
  T_CLOSE(breach_param_double(p, "max_dt"), 2e-3, 0.0);
  T_CHECK(breach_param_instance(p, "law") == NULL);
  breach_params_destroy(&p, unmake);
  breach_scene_destroy(&s);

  s = parse(ctx, "max_dt: inf\n");
  T_ERR(ctx, breach_params_create(ctx, schema, breach_scene_root(s), "decay",
                                  make_ergun, m, &p),
        BREACH_ERR_INPUT, "scene.yaml:1:9: decay: max_dt: 'inf' is not a "
        "finite number");
  breach_scene_destroy(&s);

  /* a map that names its own plugin, read without breach_snode_plugin_name */
  s = parse(ctx, "law: ergun\ndiameter: 1 cm\n");
  T_OK(ctx, breach_params_create(ctx, ergun_schema, breach_scene_root(s),
                                 "ergun", NULL, NULL, &p));
  T_CLOSE(breach_param_double(p, "diameter"), 0.01, 1e-17);
  breach_params_destroy(&p, NULL);
  T_ERR(ctx, breach_params_create(ctx, ergun_schema, breach_scene_root(s),
                                  "darcy", NULL, NULL, &p),
        BREACH_ERR_INPUT, "scene.yaml:1:1: darcy: unknown parameter 'law'");
  breach_scene_destroy(&s);
}

static void test_markdown(void)
{
  char *buf = NULL;
  size_t size = 0;
  FILE *f = open_memstream(&buf, &size);
  breach_schema_write_markdown(f, module_schema);
  fclose(f);
  T_CHECK(strstr(buf, "| key | type | unit | default | range | description |\n"));
  T_CHECK(strstr(buf, "| `inflow` | number | m^3/s | `0` | >= 0 | discharge at "
                      "the inlet |\n"));
  T_CHECK(strstr(buf, "| `friction_deg` | angle | deg | `37` | [0, 90) |"));
  T_CHECK(strstr(buf, "| `scheme` | one of rk4\\|euler\\|midpoint |"));
  T_CHECK(strstr(buf, "| `resistance` | resistance plugin |  | `{law: ergun, "
                      "diameter: 0.03}` |  | porous drag law |"));
  T_CHECK(strstr(buf, "| `gravity` | 2 numbers | m/s^2 |"));
  size_t rows = 0;
  for (char *c = buf; *c; c++) rows += *c == '\n';
  T_CHECK(rows == 2 + 9);
  free(buf);

  f = open_memstream(&buf, &size);
  breach_schema_write_markdown(f, ergun_schema);
  fclose(f);
  T_CHECK(strstr(buf, "| `diameter` | number | m | required | > 0 | grain "
                      "diameter D50 |"));
  free(buf);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  struct maker m = {ctx, {0}};
  unmake_log = &m;
  test_defaults(ctx, &m);
  test_given(ctx, &m);
  test_errors(ctx, &m);
  test_schema_errors(ctx);
  test_special_defaults(ctx, &m);
  test_markdown();
  breach_ctx_destroy(&ctx);
  return t_done("scene-params");
}
