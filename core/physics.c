/* The scene's `physics:` section and the checks of plugin parameters that
 * repeat one of its quantities. */
#include "physics.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ctx.h"
#include "scene.h"

/* [m/s^2] gravity of the laboratory cases the method was validated on
 * (the thesis and its reference solver use 9.81), pointing down the last
 * axis. */
#define DEFAULT_GRAVITY 9.81
/* [kg/m^3] and [Pa s]: fresh water at 20 degC, the laboratory flumes the
 * validation cases come from. */
#define WATER_DENSITY_DEFAULT "1000"
#define WATER_VISCOSITY_DEFAULT "1e-3"
/* Two values of one quantity agree when they differ by less than this
 * fraction: the same number written twice, up to unit conversion. */
#define AGREE_RELATIVE 1e-9

static const struct breach_param physics_schema[] = {
  {"gravity", BREACH_PARAM_VECTOR, "m/s^2", "[]", 0, 0, 0, NULL, 0,
   "gravity vector, one component per mesh axis ([]: 9.81 m/s^2 down the "
   "last axis)"},
  {"water_density", BREACH_PARAM_DOUBLE, "kg/m^3", WATER_DENSITY_DEFAULT, 0,
   INFINITY, BREACH_PARAM_MIN_EXCLUSIVE, NULL, 0,
   "density of the water, for every plugin that needs it"},
  {"water_viscosity", BREACH_PARAM_DOUBLE, "Pa s", WATER_VISCOSITY_DEFAULT, 0,
   INFINITY, BREACH_PARAM_MIN_EXCLUSIVE, NULL, 0,
   "dynamic viscosity of the water, for every plugin that needs it"},
  BREACH_PARAM_END,
};

const struct breach_param *breach_physics_schema(void) { return physics_schema; }

void breach_physics_defaults(int dim, struct breach_physics *out)
{
  memset(out, 0, sizeof *out);
  out->size = sizeof *out;
  out->dim = dim;
  if (dim >= 1 && dim <= 3) out->gravity[dim - 1] = -DEFAULT_GRAVITY;
  out->water_density = strtod(WATER_DENSITY_DEFAULT, NULL);
  out->water_viscosity = strtod(WATER_VISCOSITY_DEFAULT, NULL);
}

int breach_physics_read(breach_ctx *ctx, const breach_snode *node, int dim,
                        struct breach_physics_section *out)
{
  memset(out, 0, sizeof *out);
  breach_physics_defaults(dim, &out->values);
  BREACH_CALL(breach_params_create(ctx, physics_schema, node, "physics", NULL,
                                   NULL, &out->params));
  size_t len = 0;
  const double *g = breach_param_vector(out->params, "gravity", &len);
  if (len) {
    BREACH_CHECK((int)len == dim, ctx, BREACH_ERR_INPUT, "%s: "
                 "physics.gravity needs %d components for this %dD mesh, "
                 "got %zu", breach_snode_where(breach_param_node(out->params,
                                                                 "gravity")),
                 dim, dim, len);
    memcpy(out->values.gravity, g, len * sizeof *g);
  }
  out->values.water_density = breach_param_double(out->params, "water_density");
  out->values.water_viscosity =
      breach_param_double(out->params, "water_viscosity");
  return BREACH_OK;
}

void breach_physics_free(struct breach_physics_section *sec)
{
  breach_params_destroy(&sec->params, NULL);
}

static bool agree(double a, double b)
{
  return fabs(a - b) <= AGREE_RELATIVE * fmax(fabs(a), fabs(b));
}

/* Where the physics value comes from, for messages. */
static void physics_where(const struct breach_env *env, const char *key,
                          char *buf, size_t size)
{
  const struct breach_physics_section *sec = breach_ctx_physics(env->ctx);
  if (sec && sec->params && breach_param_given(sec->params, key))
    snprintf(buf, size, "%s: physics.%s",
             breach_snode_where(breach_param_node(sec->params, key)), key);
  else
    snprintf(buf, size, "physics.%s (the default; set it in the scene's "
             "physics section)", key);
}

int breach_physics_double(const struct breach_env *env, const char *key,
                          const char *param, double *value)
{
  breach_ctx *ctx = env->ctx;
  const struct breach_physics *ph = env->physics;
  BREACH_CHECK(ph, ctx, BREACH_ERR_ARG, "%s: no physics in the environment",
               env->name);
  double v;
  if (strcmp(key, "water_density") == 0)
    v = ph->water_density;
  else if (strcmp(key, "water_viscosity") == 0)
    v = ph->water_viscosity;
  else
    return BREACH_ERROR(ctx, BREACH_ERR_ARG, "%s: no physics quantity '%s' "
                        "(water_density, water_viscosity; gravity through "
                        "breach_physics_gravity)", env->name, key);
  if (param && env->params && breach_param_given(env->params, param)) {
    double mine = breach_param_double(env->params, param);
    if (!agree(mine, v)) {
      char where[512];
      physics_where(env, key, where, sizeof where);
      const struct breach_param *e = breach_params_entry(env->params, param);
      return BREACH_ERROR(ctx, BREACH_ERR_INPUT, "%s: %s: %s = %g %s "
                          "disagrees with %s = %g %s (give it once, in the "
                          "physics section)",
                          breach_snode_where(breach_param_node(env->params,
                                                               param)),
                          env->name, param, mine, e && e->unit ? e->unit : "",
                          where, v, e && e->unit ? e->unit : "");
    }
  }
  *value = v;
  return BREACH_OK;
}

/* "(0, -9.81)" */
static void format_vector(char *buf, size_t size, const double *v, int dim)
{
  int used = snprintf(buf, size, "(");
  for (int d = 0; d < dim && used > 0 && (size_t)used < size; d++)
    used += snprintf(buf + used, size - (size_t)used, "%s%g", d ? ", " : "",
                     v[d]);
  if (used > 0 && (size_t)used < size) snprintf(buf + used, size - (size_t)used, ")");
}

int breach_physics_gravity(const struct breach_env *env, const char *param,
                           double *g)
{
  breach_ctx *ctx = env->ctx;
  const struct breach_physics *ph = env->physics;
  BREACH_CHECK(ph && ph->dim >= 1 && ph->dim <= 3, ctx, BREACH_ERR_ARG,
               "%s: no physics with a mesh dimension in the environment",
               env->name);
  const int dim = ph->dim;
  for (int d = 0; d < dim; d++) g[d] = ph->gravity[d];
  if (!param || !env->params || !breach_param_given(env->params, param))
    return BREACH_OK;
  const struct breach_param *e = breach_params_entry(env->params, param);
  double mine[3] = {0, 0, 0};
  const char *where_mine =
      breach_snode_where(breach_param_node(env->params, param));
  if (e && e->type == BREACH_PARAM_DOUBLE) {
    mine[dim - 1] = -breach_param_double(env->params, param);
  } else {
    size_t len = 0;
    const double *v = breach_param_vector(env->params, param, &len);
    BREACH_CHECK((int)len == dim, ctx, BREACH_ERR_INPUT, "%s: %s: %s needs "
                 "%d components for this %dD mesh, got %zu", where_mine,
                 env->name, param, dim, dim, len);
    memcpy(mine, v, len * sizeof *v);
  }
  double norm = 0;
  for (int d = 0; d < dim; d++) norm = fmax(norm, fabs(g[d]));
  bool same = true;
  for (int d = 0; d < dim; d++)
    same = same && fabs(mine[d] - g[d]) <= AGREE_RELATIVE * norm;
  if (!same) {
    char where[512], a[96], b[96];
    physics_where(env, "gravity", where, sizeof where);
    format_vector(a, sizeof a, mine, dim);
    format_vector(b, sizeof b, g, dim);
    return BREACH_ERROR(ctx, BREACH_ERR_INPUT, "%s: %s: %s = %s m/s^2 "
                        "disagrees with %s = %s m/s^2 (give it once, in the "
                        "physics section)", where_mine, env->name, param, a,
                        where, b);
  }
  return BREACH_OK;
}
