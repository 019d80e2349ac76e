/* A resistance law written in the scene as an expression of
 *     n (porosity), D [m], u = |u| [m/s], rho [kg/m^3], mu [Pa s],
 * for example Ergun's
 *     drop: "150*mu*(1-n)^2/(n^3*D^2)*u + 1.75*rho*(1-n)/(n^3*D)*u^2"
 * parsed with libmatheval and differentiated symbolically in u for the
 * slope.  init refuses unknown variables and expressions that do not vanish
 * in clear water (n = 1), checked at a few sample points.
 *
 * libmatheval's parser and evaluator keep state (a global parser; variable
 * values stored in the expression tree), so one instance must not be
 * evaluated from several threads at once, nor two laws parsed concurrently. */
#include <breach/plugin.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <matheval.h>

/* [Pa/m] largest |drop| accepted at n = 1: zero up to round-off of terms
 * that cancel; physical drops in rockfill are many orders larger */
#define CLEAR_WATER_TOL 1e-9

enum { VAR_N, VAR_D, VAR_U, VAR_RHO, VAR_MU, VAR_COUNT };
static const char *const var_names[VAR_COUNT] = {"n", "D", "u", "rho", "mu"};

struct custom {
  void *drop;  /* libmatheval evaluators, owned */
  void *slope;
};

static const struct breach_param custom_params[] = {
  {.name = "drop", .type = BREACH_PARAM_STRING,
   .doc = "|i| [Pa/m] as an expression of n, D [m], u = |u| [m/s], "
          "rho [kg/m^3], mu [Pa s]"},
  BREACH_PARAM_END,
};

static void custom_destroy(void *state)
{
  struct custom *s = state;
  if (s->drop) evaluator_destroy(s->drop);
  if (s->slope) evaluator_destroy(s->slope);
  s->drop = s->slope = NULL;
}

static double eval_at(void *e, const double v[VAR_COUNT])
{
  double values[VAR_COUNT];
  memcpy(values, v, sizeof values);
  return evaluator_evaluate(e, VAR_COUNT, (char **)var_names, values);
}

static int custom_check_vars(void *e, const char *where, breach_ctx *ctx)
{
  char **names;
  int count;
  evaluator_get_variables(e, &names, &count);
  for (int k = 0; k < count; k++) {
    bool known = false;
    for (int v = 0; v < VAR_COUNT; v++) known |= !strcmp(names[k], var_names[v]);
    BREACH_CHECK(known, ctx, BREACH_ERR_INPUT, "%s: custom: unknown variable "
                 "'%s' in drop (allowed: n, D, u, rho, mu)", where, names[k]);
  }
  return BREACH_OK;
}

/* Sample points for the clear-water check: water at 20 C, grain sizes and
 * speeds spanning rockfill. */
static int custom_check_clear_water(const struct custom *s, const char *where,
                                    breach_ctx *ctx)
{
  static const double Ds[] = {0.005, 0.035, 0.3};  /* [m] */
  static const double us[] = {0.0, 0.1, 2.0};     /* [m/s] */
  for (size_t i = 0; i < sizeof Ds / sizeof *Ds; i++)
    for (size_t j = 0; j < sizeof us / sizeof *us; j++) {
      double v[VAR_COUNT] = {[VAR_N] = 1.0, [VAR_D] = Ds[i], [VAR_U] = us[j],
                             [VAR_RHO] = 1000.0, [VAR_MU] = 1.0e-3};
      double d = eval_at(s->drop, v);
      BREACH_CHECK(fabs(d) <= CLEAR_WATER_TOL, ctx, BREACH_ERR_INPUT,
                   "%s: custom: drop must vanish at n = 1 (clear water); got "
                   "%g Pa/m at n = 1, D = %g, u = %g", where, d, Ds[i], us[j]);
    }
  return BREACH_OK;
}

static int custom_init(void *state, const struct breach_env *env)
{
  const breach_params *params = env->params;
  breach_ctx *ctx = env->ctx;
  struct custom *s = state;
  const char *text = breach_param_string(params, "drop");
  const char *where = breach_snode_where(breach_param_node(params, "drop"));
  BREACH_CHECK(text && *text, ctx, BREACH_ERR_INPUT, "%s: custom: drop is "
               "empty", where);
  size_t len = strlen(text);
  /* libmatheval takes a mutable string */
  char *copy = breach_alloc(ctx, len + 1, 1, "custom");
  if (!copy) return BREACH_ERR_NOMEM;
  memcpy(copy, text, len + 1);
  s->drop = evaluator_create(copy);
  free(copy);
  BREACH_CHECK(s->drop, ctx, BREACH_ERR_INPUT, "%s: custom: cannot parse "
               "drop expression '%s'", where, text);
  int rc = custom_check_vars(s->drop, where, ctx);
  if (rc == BREACH_OK) {
    s->slope = evaluator_derivative(s->drop, (char *)var_names[VAR_U]);
    if (!s->slope)
      rc = BREACH_ERROR(ctx, BREACH_ERR_INPUT, "%s: custom: cannot "
                        "differentiate drop '%s' in u", where, text);
  }
  if (rc == BREACH_OK) rc = custom_check_clear_water(s, where, ctx);
  if (rc != BREACH_OK) custom_destroy(s);
  return rc;
}

static int custom_eval(void *e, const struct breach_resistance_batch *in,
                       double *out)
{
  double v[VAR_COUNT] = {[VAR_RHO] = in->density, [VAR_MU] = in->viscosity};
  for (size_t i = 0; i < in->n; i++) {
    v[VAR_N] = in->porosity[i];
    v[VAR_D] = in->diameter[i];
    v[VAR_U] = in->speed[i];
    out[i] = eval_at(e, v);
  }
  return BREACH_OK;
}

static int custom_drop(const void *state,
                       const struct breach_resistance_batch *in, double *drop,
                       breach_ctx *ctx)
{
  const struct custom *s = state;
  return custom_eval(s->drop, in, drop);
}

static int custom_slope(const void *state,
                        const struct breach_resistance_batch *in,
                        double *slope, breach_ctx *ctx)
{
  const struct custom *s = state;
  return custom_eval(s->slope, in, slope);
}

static const struct breach_resistance_methods custom_methods = {
  .head = BREACH_RESISTANCE_HEAD(sizeof(struct custom), custom_init, custom_destroy),
  .drop = custom_drop,
  .slope = custom_slope,
};

static const struct breach_plugin custom_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "custom",
  .kind = BREACH_KIND_RESISTANCE,
  .summary = "A law given as an expression of n, D, u, rho, mu in the scene",
  .params = custom_params,
  .methods = &custom_methods,
  .example = "{drop: \"150*mu*(1-n)^2/(n^3*D^2)*u + 1.75*rho*(1-n)/(n^3*D)*u^2\"}",
};

BREACH_PLUGIN_DEFINE(custom_plugin)
