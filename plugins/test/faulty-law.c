/* test-faulty: a resistance law that misbehaves on demand, to prove that the
 * kernel reports a plugin's error, a NaN or a negative drop in one line.
 * Built into the build tree only and never installed. */
#include <breach/plugin.h>

#include <math.h>
#include <string.h>

struct faulty {
  int mode; /* index into faulty_modes */
};

static const char *const faulty_modes[] = {"none", "error", "nan", "negative"};

static const struct breach_param faulty_params[] = {
  {"fault", BREACH_PARAM_CHOICE, NULL, "none", 0, 0, 0,
   "none|error|nan|negative", 0, "how the law misbehaves"},
  {"fail_init", BREACH_PARAM_BOOL, NULL, "false", 0, 0, 0, NULL, 0,
   "fail in init instead of in drop"},
  BREACH_PARAM_END,
};

static int faulty_init(void *state, const struct breach_env *env)
{
  const breach_params *params = env->params;
  breach_ctx *ctx = env->ctx;
  struct faulty *f = state;
  const char *mode = breach_param_string(params, "fault");
  for (int k = 0; k < 4; k++)
    if (mode && strcmp(mode, faulty_modes[k]) == 0) f->mode = k;
  if (breach_param_bool(params, "fail_init"))
    return BREACH_ERROR(ctx, BREACH_ERR_PLUGIN, "test-faulty: injected "
                        "failure in init");
  return BREACH_OK;
}

static int faulty_drop(const void *state, const struct breach_resistance_batch *in,
                       double *drop, breach_ctx *ctx)
{
  const struct faulty *f = state;
  if (f->mode == 1)
    return BREACH_ERROR(ctx, BREACH_ERR_PLUGIN, "test-faulty: injected error "
                        "in drop");
  for (size_t i = 0; i < in->n; i++) {
    double u = in->speed[i], closed = 1.0 - in->porosity[i];
    drop[i] = 100.0 * closed * u;
    if (i == in->n / 2 && f->mode == 2) drop[i] = NAN;
    if (i == in->n / 2 && f->mode == 3) drop[i] = -1.0;
  }
  return BREACH_OK;
}

static const struct breach_resistance_methods faulty_methods = {
  .head = BREACH_RESISTANCE_HEAD(sizeof(struct faulty), faulty_init, NULL),
  .drop = faulty_drop,
};

static const struct breach_plugin faulty_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "test-faulty",
  .kind = BREACH_KIND_RESISTANCE,
  .summary = "test law that returns an error, a NaN or a negative drop",
  .params = faulty_params,
  .methods = &faulty_methods,
};

BREACH_PLUGIN_DEFINE(faulty_plugin)
