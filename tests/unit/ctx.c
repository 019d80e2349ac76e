/* Context: status codes, errors, log filtering, scratch, timers, paths. */
#include "ctx.h"
#include "test.h"

#include <breach/plugin.h>

#include <stdint.h>
#include <stdlib.h>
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

/* Named scratch buffers: same name, same buffer while it is large enough;
 * different names never share; growth keeps the contents; bad names are
 * refused. */
static void test_scratch(breach_ctx *ctx)
{
  double *a = breach_scratch(ctx, "test/a", 100 * sizeof(double));
  T_CHECK(a != NULL);
  for (int i = 0; i < 100; i++) a[i] = i;
  T_CHECK(breach_scratch(ctx, "test/a", 10 * sizeof(double)) == a);
  double *b = breach_scratch(ctx, "test/b", 100 * sizeof(double));
  T_CHECK(b != NULL && b != a);
  /* many names: the table grows, earlier buffers stay where they are */
  char name[32];
  for (int k = 0; k < 40; k++) {
    snprintf(name, sizeof name, "test/many-%d", k);
    T_CHECK(breach_scratch(ctx, name, 16) != NULL);
  }
  T_CHECK(breach_scratch(ctx, "test/b", 8) == b);
  double *a2 = breach_scratch(ctx, "test/a", 100000 * sizeof(double));
  T_CHECK(a2 != NULL);
  T_CHECK(a2[99] == 99.0);
  T_CHECK(breach_scratch(ctx, "test/a", 8) == a2);
  T_CHECK(breach_scratch(ctx, "test/empty", 0) != NULL);
  T_CHECK(breach_scratch(ctx, NULL, 8) == NULL);
  T_CHECK(breach_error_code(ctx) == BREACH_ERR_ARG);
  T_CHECK(breach_scratch(ctx, "", 8) == NULL);
  breach_error_clear(ctx);
}

/* Allocation helpers: zeroed memory, a valid block for 0 items, failures
 * recorded with what failed. */
static void test_alloc(breach_ctx *ctx)
{
  unsigned char *p = breach_alloc(ctx, 64, 8, "test");
  T_CHECK(p != NULL);
  bool zero = true;
  for (int i = 0; i < 64 * 8; i++) zero = zero && p[i] == 0;
  T_CHECK(zero);
  free(p);
  p = breach_alloc(ctx, 0, 8, "test");
  T_CHECK(p != NULL);
  free(p);
  double *q = breach_realloc(ctx, NULL, 4, sizeof *q);
  T_CHECK(q != NULL);
  T_CHECK(breach_realloc(ctx, q, SIZE_MAX / 2, sizeof *q) == NULL);
  T_CHECK(breach_error_code(ctx) == BREACH_ERR_NOMEM);
  T_CHECK(strstr(breach_error_message(ctx), "overflows") != NULL);
  free(q);
  breach_error_clear(ctx);
  char *d = breach_strdup(ctx, "pfem2");
  T_CHECK(d && strcmp(d, "pfem2") == 0);
  free(d);
  d = breach_strdup(ctx, NULL);
  T_CHECK(d && *d == '\0');
  free(d);
#ifndef __SANITIZE_ADDRESS__ /* the sanitizer aborts on such a request */
  T_CHECK(breach_alloc(ctx, SIZE_MAX / 2, 4, "pfem2 (test)") == NULL);
  T_CHECK(breach_error_code(ctx) == BREACH_ERR_NOMEM);
  T_CHECK(strstr(breach_error_message(ctx), "pfem2 (test): out of memory") != NULL);
  breach_error_clear(ctx);
#endif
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

  test_scratch(ctx);
  test_alloc(ctx);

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
