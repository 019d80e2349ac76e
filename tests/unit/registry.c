/* Registry: loading by kind and name, ABI refusal, missing plugins with
 * suggestions, instances from scene nodes, a plugin that fails. */
#include "registry.h"
#include "scene.h"
#include "test.h"

#include <string.h>

struct listing {
  int usable, unusable, test_abi_refused, test_future_refused;
  int unresolved_refused;
};

static void count_entry(void *user, const struct breach_plugin_entry *e)
{
  struct listing *l = user;
  if (e->plugin) {
    l->usable++;
  } else {
    l->unusable++;
    if (strstr(e->path, "resistance-test-abi") && strstr(e->error, "ABI 3.0"))
      l->test_abi_refused++;
    if (strstr(e->path, "resistance-test-future") &&
        strstr(e->error, "method table version 3"))
      l->test_future_refused++;
    if (strstr(e->path, "resistance-test-unresolved") &&
        strstr(e->error, "undefined symbol"))
      l->unresolved_refused++;
  }
}

static const breach_snode *parse(breach_ctx *ctx, breach_scene **scene,
                                 const char *text)
{
  if (breach_scene_parse(ctx, "test.yaml", text, strlen(text), scene)) {
    t_fail(__FILE__, __LINE__, "parse failed: %s", breach_error_message(ctx));
    return NULL;
  }
  return breach_scene_root(*scene);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  const struct breach_plugin *p = NULL;

  T_OK(ctx, breach_registry_load(ctx, BREACH_KIND_RESISTANCE, "ergun", &p));
  T_CHECK(p && p->kind == BREACH_KIND_RESISTANCE && strcmp(p->name, "ergun") == 0);
  const struct breach_plugin *again = NULL;
  T_OK(ctx, breach_registry_load(ctx, BREACH_KIND_RESISTANCE, "ergun", &again));
  T_CHECK(again == p);
  T_CHECK(breach_registry_path(ctx, p) && strstr(breach_registry_path(ctx, p),
                                                 "resistance-ergun"));

  T_ERR(ctx, breach_registry_load(ctx, BREACH_KIND_RESISTANCE, "ergn", &p),
        BREACH_ERR_PLUGIN, "did you mean 'ergun'?");
  T_ERR(ctx, breach_registry_load(ctx, BREACH_KIND_MODULE, "nonexistent-solver", &p),
        BREACH_ERR_PLUGIN, "BREACH_PLUGIN_PATH");
  T_ERR(ctx, breach_registry_load(ctx, BREACH_KIND_RESISTANCE, "test-abi", &p),
        BREACH_ERR_ABI, "built for breach ABI 3.0; this kernel has ABI 2.0");
  T_ERR(ctx, breach_registry_load(ctx, BREACH_KIND_RESISTANCE, "test-future", &p),
        BREACH_ERR_ABI, "has method table version 3; this kernel knows "
        "versions 2 to 2: update breach");
  /* refused at load: an unresolved symbol (immediate binding), a broken
   * schema, a state too large */
  T_ERR(ctx, breach_registry_load(ctx, BREACH_KIND_RESISTANCE, "test-unresolved",
                                  &p),
        BREACH_ERR_PLUGIN, "undefined symbol: breach_test_undefined_function");
  T_ERR(ctx, breach_registry_load(ctx, BREACH_KIND_RESISTANCE,
                                  "test-bad-default", &p),
        BREACH_ERR_ABI, "parameter 'coefficient': invalid default 'fast' in "
        "the plugin's schema: expected a number, got 'fast'");
  T_ERR(ctx, breach_registry_load(ctx, BREACH_KIND_RESISTANCE, "test-bad-twice",
                                  &p),
        BREACH_ERR_ABI, "schema lists parameter 'coefficient' twice");
  T_ERR(ctx, breach_registry_load(ctx, BREACH_KIND_RESISTANCE, "test-bad-unit",
                                  &p),
        BREACH_ERR_ABI, "unknown unit 'furlong'");
  T_ERR(ctx, breach_registry_load(ctx, BREACH_KIND_RESISTANCE,
                                  "test-huge-state", &p),
        BREACH_ERR_ABI, "bytes of state, more than the 1073741824");
  T_ERR(ctx, breach_registry_load(ctx, BREACH_KIND_RESISTANCE, "../x", &p),
        BREACH_ERR_INPUT, "bad resistance plugin name");

  struct listing l = {0};
  T_OK(ctx, breach_registry_scan(ctx, count_entry, &l));
  T_CHECK(l.usable >= 7);
  T_CHECK(l.test_abi_refused == 1);
  T_CHECK(l.test_future_refused == 1);
  T_CHECK(l.unresolved_refused == 1);

  T_CHECK(breach_kind_from_name("module") == BREACH_KIND_MODULE);
  T_CHECK(breach_kind_from_name("nope") == 0);
  T_CHECK(strcmp(breach_kind_name(BREACH_KIND_TRANSFER), "transfer") == 0);

  /* instances from scene nodes: a name, or a map with law and parameters */
  breach_scene *scene = NULL;
  const breach_snode *root = parse(ctx, &scene,
    "a: ergun\n"
    "b: {law: test-faulty, fault: nan}\n"
    "c: {law: test-faulty, fail_init: true}\n"
    "d: {law: test-faulty, fault: eror}\n"
    "e: {fault: nan}\n"
    "f: {law: ergun, viscous: 180}\n");
  if (root) {
    struct breach_instance *inst = NULL;
    T_OK(ctx, breach_instance_create(ctx, BREACH_KIND_RESISTANCE,
                                     breach_snode_get(root, "a"), &inst));
    T_CHECK(inst && inst->plugin->kind == BREACH_KIND_RESISTANCE);
    breach_instance_destroy(&inst);
    T_CHECK(inst == NULL);

    T_OK(ctx, breach_instance_create(ctx, BREACH_KIND_RESISTANCE,
                                     breach_snode_get(root, "b"), &inst));
    if (inst) {
      enum { N = 9 };
      double n[N], d[N], u[N], drop[N];
      for (int i = 0; i < N; i++) {
        n[i] = 0.4;
        d[i] = 0.035;
        u[i] = 0.1 * i;
      }
      struct breach_resistance_batch in = {N, n, d, u, 1000.0, 1e-3};
      struct breach_resistance_result out = {.drop = drop};
      T_ERR(ctx, breach_resistance_eval(inst, &in, &out), BREACH_ERR_NONFINITE,
            "point 4");
    }
    breach_instance_destroy(&inst);

    T_ERR(ctx, breach_instance_create(ctx, BREACH_KIND_RESISTANCE,
                                      breach_snode_get(root, "c"), &inst),
          BREACH_ERR_PLUGIN, "injected failure in init");
    T_CHECK(inst == NULL);
    T_ERR(ctx, breach_instance_create(ctx, BREACH_KIND_RESISTANCE,
                                      breach_snode_get(root, "d"), &inst),
          BREACH_ERR_INPUT, "test.yaml:4:");
    T_ERR(ctx, breach_instance_create(ctx, BREACH_KIND_RESISTANCE,
                                      breach_snode_get(root, "e"), &inst),
          BREACH_ERR_INPUT, "add 'law: <name>'");
    T_OK(ctx, breach_instance_create(ctx, BREACH_KIND_RESISTANCE,
                                     breach_snode_get(root, "f"), &inst));
    breach_instance_destroy(&inst);
  }
  breach_scene_destroy(&scene);
  breach_ctx_destroy(&ctx);
  return t_done("registry");
}
