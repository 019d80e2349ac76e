/* Scene trees: YAML with locations, scalar conversions, key checks, unused
 * keys and every refusal of the reader. */
#include "scene.h"
#include "test.h"

#include <string.h>

static breach_scene *parse(breach_ctx *ctx, const char *text)
{
  breach_scene *s = NULL;
  T_OK(ctx, breach_scene_parse(ctx, "scene.yaml", text, strlen(text), &s));
  return s;
}

static int parse_fails(breach_ctx *ctx, const char *text)
{
  breach_scene *s = NULL;
  int rc = breach_scene_parse(ctx, "scene.yaml", text, strlen(text), &s);
  T_CHECK(s == NULL);
  breach_scene_destroy(&s);
  return rc;
}

static const char *const good =
    "# a small scene\n"
    "time:\n"
    "  end: 40 s\n"
    "  dt_max: 0.01\n"
    "fluid:\n"
    "  gravity: [0, -9.81 m/s^2]\n"
    "  inflow: 25.46 l/s\n"
    "  steps: 12\n"
    "  slip: yes\n"
    "  name: \"null\"\n"
    "  empty:\n"
    "material:\n"
    "  - {region: dam, diameter: 35.04 mm}\n"
    "  - region: foundation\n"
    "    friction_deg: 37 deg\n";

static void test_tree(breach_ctx *ctx)
{
  breach_scene *s = parse(ctx, good);
  const breach_snode *root = breach_scene_root(s);
  T_CHECK(breach_snode_kind(root) == BREACH_SNODE_MAP);
  T_CHECK(breach_snode_size(root) == 3);
  T_CHECK(strcmp(breach_snode_key(root, 0), "time") == 0);
  T_CHECK(strcmp(breach_snode_key(root, 1), "fluid") == 0);
  T_CHECK(strcmp(breach_snode_key(root, 2), "material") == 0);
  T_CHECK(breach_snode_key(root, 3) == NULL);
  T_CHECK(strcmp(breach_scene_dir(s), ".") == 0);

  const breach_snode *time = breach_snode_get(root, "time");
  const breach_snode *end = breach_snode_get(time, "end");
  T_CHECK(strcmp(breach_snode_where(end), "scene.yaml:3:8") == 0);
  T_CHECK(strcmp(breach_snode_text(end), "40 s") == 0);
  double v;
  T_OK(ctx, breach_snode_double(ctx, end, "s", &v));
  T_CLOSE(v, 40.0, 0.0);
  T_OK(ctx, breach_snode_double(ctx, breach_snode_get(time, "dt_max"), "s", &v));
  T_CLOSE(v, 0.01, 0.0);

  const breach_snode *fluid = breach_snode_get(root, "fluid");
  double g[3];
  size_t len;
  const breach_snode *gravity = breach_snode_get(fluid, "gravity");
  T_OK(ctx, breach_snode_doubles(ctx, gravity, "m/s^2", g, 3, &len));
  T_CHECK(len == 2);
  T_CLOSE(g[1], -9.81, 0.0);
  T_CHECK(strcmp(breach_snode_where(breach_snode_at(gravity, 1)),
                 "scene.yaml:6:16") == 0);
  T_OK(ctx, breach_snode_double(ctx, breach_snode_get(fluid, "inflow"),
                                "m^3/s", &v));
  T_CLOSE(v, 25.46e-3, 1e-15);
  long steps;
  T_OK(ctx, breach_snode_int(ctx, breach_snode_get(fluid, "steps"), &steps));
  T_CHECK(steps == 12);
  bool slip = false;
  T_OK(ctx, breach_snode_bool(ctx, breach_snode_get(fluid, "slip"), &slip));
  T_CHECK(slip);
  const breach_snode *name = breach_snode_get(fluid, "name");
  T_CHECK(breach_snode_kind(name) == BREACH_SNODE_SCALAR);
  T_CHECK(strcmp(breach_snode_text(name), "null") == 0);
  const breach_snode *empty = breach_snode_get(fluid, "empty");
  T_CHECK(empty && breach_snode_kind(empty) == BREACH_SNODE_NULL);
  T_CHECK(breach_snode_text(empty) == NULL);
  T_CHECK(breach_snode_get(fluid, "missing") == NULL);

  const breach_snode *mat = breach_snode_get(root, "material");
  T_CHECK(breach_snode_kind(mat) == BREACH_SNODE_SEQ);
  T_CHECK(breach_snode_size(mat) == 2);
  const breach_snode *dam = breach_snode_at(mat, 0);
  const breach_snode *d = breach_snode_get(dam, "diameter");
  T_CHECK(strcmp(breach_snode_where(d), "scene.yaml:13:29") == 0);
  T_OK(ctx, breach_snode_double(ctx, d, "m", &v));
  T_CLOSE(v, 0.03504, 1e-16);
  const breach_snode *found = breach_snode_at(mat, 1);
  T_CHECK(strcmp(breach_snode_where(found), "scene.yaml:14:5") == 0);
  const breach_snode *phi = breach_snode_get(found, "friction_deg");
  T_CHECK(strcmp(breach_snode_where(phi), "scene.yaml:15:19") == 0);
  T_OK(ctx, breach_snode_double(ctx, phi, "rad", &v));
  T_CLOSE(v, 37.0 * M_PI / 180.0, 1e-15);
  T_CHECK(breach_snode_at(mat, 2) == NULL);

  /* conversion failures name the value's location */
  T_ERR(ctx, breach_snode_double(ctx, breach_snode_get(dam, "region"), "m", &v),
        BREACH_ERR_INPUT, "scene.yaml:13:14: expected a number, got 'dam'");
  T_ERR(ctx, breach_snode_double(ctx, d, "kg", &v), BREACH_ERR_INPUT,
        "scene.yaml:13:29: unit 'mm' is not a mass (expected kg)");
  T_ERR(ctx, breach_snode_double(ctx, d, NULL, &v), BREACH_ERR_INPUT,
        "scene.yaml:13:29: expected a plain number, got '35.04 mm'");
  T_ERR(ctx, breach_snode_double(ctx, fluid, "m", &v), BREACH_ERR_INPUT,
        "scene.yaml:6:3: expected a number, got a map");
  T_ERR(ctx, breach_snode_double(ctx, empty, "m", &v), BREACH_ERR_INPUT,
        "expected a number, got nothing");
  T_ERR(ctx, breach_snode_int(ctx, end, &steps), BREACH_ERR_INPUT,
        "scene.yaml:3:8: expected an integer, got '40 s'");
  T_ERR(ctx, breach_snode_bool(ctx, end, &slip), BREACH_ERR_INPUT,
        "scene.yaml:3:8: expected true or false, got '40 s'");
  T_ERR(ctx, breach_snode_doubles(ctx, gravity, "m/s^2", g, 1, &len),
        BREACH_ERR_INPUT, "scene.yaml:6:12: expected at most 1 numbers, got 2");
  T_ERR(ctx, breach_snode_doubles(ctx, end, "s", g, 3, &len), BREACH_ERR_INPUT,
        "expected a list of numbers");

  /* every key was read except material[1].region */
  T_ERR(ctx, breach_scene_check_unused(ctx, s), BREACH_ERR_INPUT,
        "scene.yaml:14:5: unknown key 'region' in material[1]");
  breach_snode_get(found, "region");
  T_OK(ctx, breach_scene_check_unused(ctx, s));
  breach_scene_destroy(&s);
  T_CHECK(s == NULL);
}

static void test_numbers(breach_ctx *ctx)
{
  breach_scene *s = parse(ctx, "[nan, inf, .inf, -.NaN, 1e999, 0x10, 1.5e, "
                               "' 3', 7kg, 99999999999999999999, 10 min, "
                               "OFF, 2]");
  const breach_snode *r = breach_scene_root(s);
  double v;
  long i;
  bool b = true;
  T_ERR(ctx, breach_snode_double(ctx, breach_snode_at(r, 0), NULL, &v),
        BREACH_ERR_INPUT, "'nan' is not a finite number");
  T_ERR(ctx, breach_snode_double(ctx, breach_snode_at(r, 1), NULL, &v),
        BREACH_ERR_INPUT, "'inf' is not a finite number");
  T_ERR(ctx, breach_snode_double(ctx, breach_snode_at(r, 2), NULL, &v),
        BREACH_ERR_INPUT, "'.inf' is not a finite number");
  T_ERR(ctx, breach_snode_double(ctx, breach_snode_at(r, 3), NULL, &v),
        BREACH_ERR_INPUT, "'-.NaN' is not a finite number");
  T_ERR(ctx, breach_snode_double(ctx, breach_snode_at(r, 4), NULL, &v),
        BREACH_ERR_INPUT, "'1e999' is not a finite number");
  T_OK(ctx, breach_snode_double(ctx, breach_snode_at(r, 5), NULL, &v));
  T_CLOSE(v, 16.0, 0.0);
  T_ERR(ctx, breach_snode_double(ctx, breach_snode_at(r, 6), "m", &v),
        BREACH_ERR_INPUT, "unknown unit 'e'");
  T_ERR(ctx, breach_snode_double(ctx, breach_snode_at(r, 7), NULL, &v),
        BREACH_ERR_INPUT, "expected a number, got ' 3'");
  T_OK(ctx, breach_snode_double(ctx, breach_snode_at(r, 8), "g", &v));
  T_CLOSE(v, 7000.0, 1e-9);
  T_ERR(ctx, breach_snode_int(ctx, breach_snode_at(r, 9), &i),
        BREACH_ERR_INPUT, "is too large");
  T_OK(ctx, breach_snode_double(ctx, breach_snode_at(r, 10), "s", &v));
  T_CLOSE(v, 600.0, 0.0);
  T_OK(ctx, breach_snode_bool(ctx, breach_snode_at(r, 11), &b));
  T_CHECK(!b);
  T_OK(ctx, breach_snode_int(ctx, breach_snode_at(r, 12), &i));
  T_CHECK(i == 2);
  breach_scene_destroy(&s);
}

static void test_refusals(breach_ctx *ctx)
{
  T_ERR(ctx, parse_fails(ctx, "time:\n  end: 1\n  dt: [1, 2\n"),
        BREACH_ERR_INPUT, "scene.yaml:4:1: YAML syntax error: did not find "
        "expected ',' or ']' (while parsing a flow sequence at 3:7)");
  T_ERR(ctx, parse_fails(ctx, "a: b: c\n"), BREACH_ERR_INPUT,
        "scene.yaml:1:5: YAML syntax error: mapping values are not allowed");
  T_ERR(ctx, parse_fails(ctx, "a: \"x\xff\"\n"), BREACH_ERR_INPUT,
        "scene.yaml:1:6: YAML syntax error: invalid leading UTF-8 octet "
        "(byte 0xff)");
  T_ERR(ctx, parse_fails(ctx, "time: 1\nfluid: 2\ntime: 3\n"),
        BREACH_ERR_INPUT, "scene.yaml:3:1: duplicate key 'time' (first at 1:1)");
  T_ERR(ctx, parse_fails(ctx, "x:\n  a: 1\n  b: 2\n  a: 3\n  b: 4\n"),
        BREACH_ERR_INPUT, "scene.yaml:4:3: duplicate key 'a' (first at 2:3)");
  T_ERR(ctx, parse_fails(ctx, "a: &base {x: 1}\nb: *base\n"),
        BREACH_ERR_INPUT, "scene.yaml:1:4: YAML anchors and aliases are not "
        "supported");
  T_ERR(ctx, parse_fails(ctx, "a: 1\n---\nb: 2\n"), BREACH_ERR_INPUT,
        "scene.yaml:2:1: a scene holds one YAML document");
  T_ERR(ctx, parse_fails(ctx, "? [a, b]\n: 1\n"), BREACH_ERR_INPUT,
        "scene.yaml:1:3: a key must be a plain name");
  T_ERR(ctx, parse_fails(ctx, "'': 1\n"), BREACH_ERR_INPUT,
        "scene.yaml:1:1: empty key");
  T_ERR(ctx, parse_fails(ctx, "a: \"x\\0y\"\n"), BREACH_ERR_INPUT,
        "scene.yaml:1:4: value contains a NUL character");

  /* depth: 64 levels are fine, 65 are not */
  char deep[200];
  for (int levels = 64; levels <= 65; levels++) {
    memset(deep, '[', (size_t)levels);
    memset(deep + levels, ']', (size_t)levels);
    deep[2 * levels] = '\0';
    breach_scene *s = NULL;
    int rc = breach_scene_parse(ctx, "scene.yaml", deep, strlen(deep), &s);
    if (levels == 64) {
      T_CHECK(rc == 0);
    } else {
      T_ERR(ctx, rc, BREACH_ERR_INPUT,
            "scene.yaml:1:65: nesting deeper than 64 levels");
    }
    breach_scene_destroy(&s);
  }

  /* an empty file is an empty scene */
  breach_scene *s = parse(ctx, "");
  T_CHECK(breach_snode_kind(breach_scene_root(s)) == BREACH_SNODE_NULL);
  T_OK(ctx, breach_scene_check_unused(ctx, s));
  breach_scene_destroy(&s);
}

static void test_files(breach_ctx *ctx)
{
  breach_scene *s = NULL;
  T_ERR(ctx, breach_scene_load(ctx, "x.yaml", &s), BREACH_ERR_IO,
        "cannot read scene 'x.yaml': No such file or directory");
  T_CHECK(s == NULL);
  const char *dir = t_tmpdir();
  T_ERR(ctx, breach_scene_load(ctx, dir, &s), BREACH_ERR_IO,
        "Is a directory");
  const char *path = t_write_file(dir, "scene.yaml", "time:\n  end: 5\n");
  T_OK(ctx, breach_scene_load(ctx, path, &s));
  T_CHECK(strcmp(breach_scene_dir(s), dir) == 0);
  const breach_snode *end = breach_snode_get(breach_snode_get(
      breach_scene_root(s), "time"), "end");
  char want[4200];
  snprintf(want, sizeof want, "%s:2:8", path);
  T_CHECK(strcmp(breach_snode_where(end), want) == 0);
  breach_scene_destroy(&s);
  const char *bad = t_write_file(dir, "bad.yaml", "a: [\n");
  T_ERR(ctx, breach_scene_load(ctx, bad, &s), BREACH_ERR_INPUT,
        "bad.yaml:2:1: YAML syntax error");
}

static void test_keys(breach_ctx *ctx)
{
  breach_scene *s = parse(ctx, "time:\n  end: 4\n  dt_mx: 1\n"
                               "fluid: {law: ergun, Porosity: 0.4}\n"
                               "output: 3\n");
  const breach_snode *root = breach_scene_root(s);
  static const char *const time_keys[] = {"end", "dt_max", "dt_min", NULL};
  T_ERR(ctx, breach_snode_check_keys(ctx, breach_snode_get(root, "time"),
                                     time_keys, "time"),
        BREACH_ERR_INPUT,
        "scene.yaml:3:3: unknown key 'dt_mx' in time (did you mean 'dt_max'?)");
  static const char *const far_keys[] = {"start", "stop", NULL};
  T_ERR(ctx, breach_snode_check_keys(ctx, breach_snode_get(root, "time"),
                                     far_keys, NULL),
        BREACH_ERR_INPUT, "scene.yaml:2:3: unknown key 'end'");
  T_CHECK(!strstr(breach_error_message(ctx), "did you mean"));
  T_ERR(ctx, breach_snode_check_keys(ctx, breach_snode_get(root, "output"),
                                     far_keys, "output"),
        BREACH_ERR_INPUT, "scene.yaml:5:9: expected a map for output");
  T_OK(ctx, breach_snode_check_keys(ctx, NULL, far_keys, "nothing"));

  /* the key that names a plugin is not one of its parameters */
  const breach_snode *fluid = breach_snode_get(root, "fluid");
  const char *name = NULL;
  T_OK(ctx, breach_snode_plugin_name(ctx, fluid, &name));
  T_CHECK(name && strcmp(name, "ergun") == 0);
  static const char *const ergun_keys[] = {"porosity", NULL};
  T_ERR(ctx, breach_snode_check_keys(ctx, fluid, ergun_keys, "fluid"),
        BREACH_ERR_INPUT, "unknown key 'Porosity' in fluid (did you mean "
        "'porosity'?)");
  T_ERR(ctx, breach_snode_plugin_name(ctx, breach_snode_get(root, "time"), &name),
        BREACH_ERR_INPUT, "scene.yaml:2:3: this map does not say which plugin");

  /* unused keys: the suggestion comes from the keys that were read */
  breach_snode_get(breach_snode_get(root, "time"), "end");
  breach_snode_get(root, "output");
  T_ERR(ctx, breach_scene_check_unused(ctx, s), BREACH_ERR_INPUT,
        "scene.yaml:3:3: unknown key 'dt_mx' in time");
  breach_snode_get(breach_snode_get(root, "time"), "dt_mx");
  breach_snode_get(fluid, "porosity");
  T_ERR(ctx, breach_scene_check_unused(ctx, s), BREACH_ERR_INPUT,
        "scene.yaml:4:21: unknown key 'Porosity' in fluid");
  breach_scene_destroy(&s);

  s = parse(ctx, "modules: 1\nmodulse: 2\n");
  breach_snode_get(breach_scene_root(s), "modules");
  T_ERR(ctx, breach_scene_check_unused(ctx, s), BREACH_ERR_INPUT,
        "scene.yaml:2:1: unknown key 'modulse' (did you mean 'modules'?)");
  breach_scene_destroy(&s);

  /* suggestions: close words only */
  static const char *const words[] = {"diameter", "porosity", "viscosity",
                                      "dt_max", "end"};
  T_CHECK(strcmp(breach_suggest("diamter", words, 5), "diameter") == 0);
  T_CHECK(strcmp(breach_suggest("viscocity", words, 5), "viscosity") == 0);
  T_CHECK(strcmp(breach_suggest("porostiy", words, 5), "porosity") == 0);
  T_CHECK(strcmp(breach_suggest("dt_mx", words, 5), "dt_max") == 0);
  T_CHECK(breach_suggest("gravity", words, 5) == NULL);
  T_CHECK(breach_suggest("x", words, 5) == NULL);
  T_CHECK(breach_suggest("", words, 5) == NULL);
  T_CHECK(breach_suggest("end", NULL, 0) == NULL);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  test_tree(ctx);
  test_numbers(ctx);
  test_refusals(ctx);
  test_files(ctx);
  test_keys(ctx);
  breach_ctx_destroy(&ctx);
  return t_done("scene-yaml");
}
