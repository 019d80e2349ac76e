/* Context: status codes, errors, log filtering, scratch, timers, paths. */
#include "ctx.h"
#include "test.h"

#include <breach/plugin.h>

#include <string.h>

struct captured {
  int count;
  char last[256];
};

static void capture(void *user, enum breach_log_level level, const char *topic,
                    const char *message)
{
  struct captured *c = user;
  c->count++;
  snprintf(c->last, sizeof c->last, "%d %s %s", (int)level, topic, message);
}

static int fails_with_check(breach_ctx *ctx, int x)
{
  BREACH_CHECK(x > 0, ctx, BREACH_ERR_INPUT, "scene.yaml:3:7: x must be "
               "positive, got %d", x);
  return BREACH_OK;
}

int main(void)
{
  breach_ctx *ctx = t_ctx();

  T_CHECK(strcmp(breach_status_name(BREACH_ERR_NOMEM), "BREACH_ERR_NOMEM") == 0);
  T_CHECK(strcmp(breach_status_text(BREACH_RETRY), "step rejected; retry with "
                 "a smaller time step") == 0);
  T_CHECK(BREACH_ABI == ((2u << 16) | 0u));
  /* ABI 2.0 layouts: a change here is a change of the plugin ABI */
  T_CHECK(sizeof(struct breach_methods) == 32);
  T_CHECK(offsetof(struct breach_methods, size) == 4);
  T_CHECK(offsetof(struct breach_methods, init) == 16);
  T_CHECK(offsetof(struct breach_resistance_methods, drop) == 32);
  T_CHECK(offsetof(struct breach_constitutive_methods, viscosity) == 32);
  T_CHECK(offsetof(struct breach_module_methods, start) == 32);
  T_CHECK(offsetof(struct breach_transfer_methods, apply) == 40);
  T_CHECK(sizeof(struct breach_module_methods) == 32 + 10 * 8);
  T_CHECK(sizeof(struct breach_transfer_methods) == 32 + 7 * 8);
  T_CHECK(offsetof(struct breach_plugin, example) == 48);
  T_CHECK(offsetof(struct breach_env, physics) == 40);
  T_CHECK(BREACH_RESISTANCE_VERSION == 2 && BREACH_CONSTITUTIVE_VERSION == 2 &&
          BREACH_MODULE_VERSION == 2 && BREACH_TRANSFER_VERSION == 2 &&
          BREACH_ENV_VERSION == 2);

  T_ERR(ctx, fails_with_check(ctx, -1), BREACH_ERR_INPUT, "scene.yaml:3:7");
  T_CHECK(breach_error_code(ctx) == 0);
  fails_with_check(ctx, -2);
  T_CHECK(strstr(breach_error_origin(ctx), "fails_with_check") != NULL);
  breach_error_clear(ctx);

  /* one line only */
  BREACH_ERROR(ctx, BREACH_ERR_IO, "first\nsecond");
  T_CHECK(strchr(breach_error_message(ctx), '\n') == NULL);

  struct captured cap = {0};
  breach_ctx_set_log_sink(ctx, capture, &cap);
  T_OK(ctx, breach_ctx_set_log_spec(ctx, "warn,fluid=debug"));
  breach_log(ctx, BREACH_LOG_INFO, "pfem2", "hidden");
  T_CHECK(cap.count == 0);
  breach_log(ctx, BREACH_LOG_DEBUG, "fluid/pressure", "shown %d", 3);
  T_CHECK(cap.count == 1);
  T_CHECK(strcmp(cap.last, "3 fluid/pressure shown 3") == 0);
  breach_log(ctx, BREACH_LOG_DEBUG, "fluidity", "other topic");
  T_CHECK(cap.count == 1);
  T_ERR(ctx, breach_ctx_set_log_spec(ctx, "verbose"), BREACH_ERR_ARG, "verbose");
  breach_ctx_set_log_sink(ctx, NULL, NULL);

  double *s = breach_ctx_scratch(ctx, 0, 100 * sizeof(double));
  T_CHECK(s != NULL);
  T_CHECK(breach_ctx_scratch(ctx, 0, 10 * sizeof(double)) == s);
  T_CHECK(breach_ctx_scratch(ctx, 9, 8) == NULL);
  breach_error_clear(ctx);

  breach_timer *t = breach_timer_get(ctx, "test/phase");
  T_CHECK(t && breach_timer_get(ctx, "test/phase") == t);
  breach_timer_start(t);
  breach_timer_stop(t);
  T_CHECK(breach_timer_calls(t) == 1 && breach_timer_total(t) >= 0);

  size_t n = breach_ctx_plugin_path_count(ctx);
  T_OK(ctx, breach_ctx_add_plugin_path(ctx, "/tmp/x"));
  T_OK(ctx, breach_ctx_add_plugin_path(ctx, "/tmp/x"));
  T_CHECK(breach_ctx_plugin_path_count(ctx) == n + 1);

  T_CHECK(breach_ctx_sunctx(ctx) != NULL);

  /* two contexts do not interact */
  breach_ctx *other = t_ctx();
  BREACH_ERROR(other, BREACH_ERR_IO, "other");
  T_CHECK(breach_error_code(ctx) == 0);
  breach_ctx_destroy(&other);
  T_CHECK(other == NULL);

  breach_ctx_destroy(&ctx);
  return t_done("ctx");
}
