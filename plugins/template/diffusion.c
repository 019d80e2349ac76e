/* diffusion: the template for a new module.
 *
 * Copy this file to start a solver module.  It advances the diffusion of a
 * nodal scalar u,
 *
 *     du/dt = kappa laplacian(u) + s,
 *
 * with linear finite elements, a lumped mass matrix and explicit Euler
 * steps, insulated (zero-flux) boundaries, and an optional source s that
 * another module or transfer may write.  Small as it is, it shows every
 * part of the module contract:
 *
 * - init: read parameters, declare the fields read and written (no field
 *   data exist yet); the kernel has allocated the zeroed state;
 * - start: fields are allocated; set initial conditions and allocate what
 *   the time loop needs, once;
 * - stable_dt: the largest stable step, so the scheduler never has to
 *   guess;
 * - advance: one step, batched over arrays, no allocation, OpenMP over
 *   nodes by gathering from the node's elements (no atomics: the result
 *   does not depend on the thread count);
 * - rollback needs nothing here: the kernel restores every field the
 *   module writes; a module with state outside fields restores it in
 *   rollback and saves it in save/load;
 * - report: end-of-run figures through the logger.
 *
 * The kernel checks the written fields for NaN after every advance and
 * retries the step smaller; a module returns BREACH_RETRY itself when it
 * can tell a step is bad (here: a step above the stable one).
 * Built into the build tree and installed, like the other plugins, so that
 * its test and the conformance driver run it. */
#include <breach/plugin.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* [1] explicit Euler with a lumped P1 mass is stable for
 * dt <= h_min^2 / (2 dim kappa) on acute meshes; the margin covers the
 * obtuse elements of an unstructured mesh. */
#define DIFFUSION_SAFETY 0.5
/* [1] a step this much longer than the stable one is the scheduler's
 * rounding of an output time, not an unstable step */
#define DIFFUSION_DT_ROUNDING 1e-12

struct diffusion {
  const struct breach_env *env;
  const char *name;        /* the field's name, as the plugin declares it */
  double kappa;            /* [m^2/s] diffusivity */
  double centre[3], radius, value; /* initial disc of u = value */
  breach_field *u, *source;
  double *mass;            /* [m^dim] lumped mass per node */
  double *grad;            /* per element: (dim + 1) x dim shape gradients */
  double *measure;         /* [m^dim] per element */
  double *rate;            /* du/dt per node, for one step */
  double dt_stable;        /* [s] */
  long steps;
};

static const struct breach_param diffusion_params[] = {
  {.name = "diffusivity", .type = BREACH_PARAM_DOUBLE, .unit = "m^2/s",
   .def = "1e-3", .min = 0, .max = INFINITY,
   .flags = BREACH_PARAM_MIN_EXCLUSIVE, .doc = "diffusivity kappa"},
  {.name = "field", .type = BREACH_PARAM_STRING, .def = "diffused",
   .doc = "name of the nodal field that diffuses"},
  {.name = "centre", .type = BREACH_PARAM_VECTOR, .unit = "m", .def = "[]",
   .doc = "centre of the initial disc (ball in 3D); []: the origin"},
  {.name = "radius", .type = BREACH_PARAM_DOUBLE, .unit = "m", .def = "0.25",
   .min = 0, .max = INFINITY, .doc = "radius of the initial disc"},
  {.name = "value", .type = BREACH_PARAM_DOUBLE, .unit = "1", .def = "1",
   .doc = "u inside the initial disc (0 outside)"},
  BREACH_PARAM_END,
};

static int diffusion_init(void *state, const struct breach_env *env)
{
  struct diffusion *s = state;
  s->env = env;
  s->kappa = breach_param_double(env->params, "diffusivity");
  s->name = breach_param_string(env->params, "field");
  s->radius = breach_param_double(env->params, "radius");
  s->value = breach_param_double(env->params, "value");
  size_t len = 0;
  const double *c = breach_param_vector(env->params, "centre", &len);
  const int dim = env->mesh->dim;
  BREACH_CHECK(len == 0 || (int)len == dim, env->ctx, BREACH_ERR_INPUT,
               "%s: %s: centre needs %d coordinates, got %zu",
               breach_snode_where(breach_param_node(env->params, "centre")),
               env->name, dim, len);
  if (len) memcpy(s->centre, c, len * sizeof *c);

  /* what the module writes: its solution, restored on rollback and saved
   * in checkpoints */
  const struct breach_field_spec u = {
    .name = s->name, .loc = BREACH_LOC_NODE, .ncomp = 1,
    .access = BREACH_FIELD_WRITE | BREACH_FIELD_STATE, .unit = "1",
    .doc = "the diffusing quantity"};
  BREACH_CALL(breach_fields_declare(env->fields, &u, env->name));
  /* what it reads if someone writes it: zero otherwise */
  const struct breach_field_spec source = {
    .name = "diffusion_source", .loc = BREACH_LOC_NODE, .ncomp = 1,
    .access = BREACH_FIELD_READ | BREACH_FIELD_OPTIONAL, .unit = "1/s",
    .doc = "source s of du/dt"};
  return breach_fields_declare(env->fields, &source, env->name);
}

static int diffusion_start(void *state, double t0)
{
  struct diffusion *s = state;
  const struct breach_mesh *m = s->env->mesh;
  breach_ctx *ctx = s->env->ctx;
  const int dim = m->dim, nv = dim + 1;
  s->u = breach_fields_find(s->env->fields, s->name);
  s->source = breach_fields_find(s->env->fields, "diffusion_source");
  if (!breach_field_has_writer(s->source)) s->source = NULL;

  /* everything the time loop needs, once */
  s->mass = breach_alloc(ctx, (size_t)m->n_nodes, sizeof *s->mass,
                         "diffusion: lumped mass");
  s->rate = breach_alloc(ctx, (size_t)m->n_nodes, sizeof *s->rate,
                         "diffusion: rates");
  s->measure = breach_alloc(ctx, (size_t)m->n_elems, sizeof *s->measure,
                            "diffusion: element measures");
  s->grad = breach_alloc(ctx, (size_t)m->n_elems * (size_t)(nv * dim),
                         sizeof *s->grad, "diffusion: shape gradients");
  if (!s->mass || !s->rate || !s->measure || !s->grad) return BREACH_ERR_NOMEM;
  double hmin = INFINITY;
  for (breach_idx e = 0; e < m->n_elems; e++) {
    s->measure[e] =
        breach_mesh_gradients(m, e, s->grad + (size_t)e * (size_t)(nv * dim));
    for (int k = 0; k < nv; k++)
      s->mass[m->elem[(size_t)e * (size_t)nv + (size_t)k]] += s->measure[e] / nv;
    hmin = fmin(hmin, m->elem_hmin[e]);
  }
  s->dt_stable = DIFFUSION_SAFETY * hmin * hmin / (2.0 * dim * s->kappa);

  double *u = breach_field_data(s->u, 0);
  for (breach_idx i = 0; i < m->n_nodes; i++) {
    double r2 = 0;
    for (int d = 0; d < dim; d++) {
      double dx = m->x[(size_t)i * (size_t)dim + (size_t)d] - s->centre[d];
      r2 += dx * dx;
    }
    u[i] = r2 <= s->radius * s->radius ? s->value : 0.0;
  }
  (void)t0;
  return BREACH_OK;
}

static int diffusion_stable_dt(void *state, double t, double *dt)
{
  const struct diffusion *s = state;
  *dt = s->dt_stable;
  (void)t;
  return BREACH_OK;
}

/* du/dt at node i: minus the stiffness row times u, gathered from the
 * elements around i, over the lumped mass, plus the source. */
static double node_rate(const struct diffusion *s, breach_idx i,
                        const double *u, const double *src)
{
  const struct breach_mesh *m = s->env->mesh;
  const int dim = m->dim, nv = dim + 1;
  double r = 0;
  for (breach_idx q = m->n2e_ptr[i]; q < m->n2e_ptr[i + 1]; q++) {
    breach_idx e = m->n2e[q];
    const breach_idx *c = m->elem + (size_t)e * (size_t)nv;
    const double *g = s->grad + (size_t)e * (size_t)(nv * dim);
    int a = 0;
    while (c[a] != i) a++;
    for (int b = 0; b < nv; b++) {
      double gg = 0;
      for (int d = 0; d < dim; d++) gg += g[a * dim + d] * g[b * dim + d];
      r -= s->kappa * s->measure[e] * gg * u[c[b]];
    }
  }
  return r / s->mass[i] + (src ? src[i] : 0.0);
}

static int diffusion_advance(void *state, double t, double dt)
{
  struct diffusion *s = state;
  const struct breach_mesh *m = s->env->mesh;
  if (dt > s->dt_stable * (1 + DIFFUSION_DT_ROUNDING)) return BREACH_RETRY;
  double *u = breach_field_data(s->u, 0);
  const double *src = s->source ? breach_field_data(s->source, 0) : NULL;
  double *rate = s->rate;
#pragma omp parallel for schedule(static)
  for (breach_idx i = 0; i < m->n_nodes; i++) rate[i] = node_rate(s, i, u, src);
#pragma omp parallel for schedule(static)
  for (breach_idx i = 0; i < m->n_nodes; i++) u[i] += dt * rate[i];
  s->steps++;
  (void)t;
  return BREACH_OK;
}

static void diffusion_report(void *state)
{
  const struct diffusion *s = state;
  const struct breach_mesh *m = s->env->mesh;
  const double *u = breach_field_data(s->u, 0);
  double total = 0;
  for (breach_idx i = 0; i < m->n_nodes; i++) total += s->mass[i] * u[i];
  breach_log(s->env->ctx, BREACH_LOG_INFO, s->env->name, "%ld steps of at "
             "most %.3g s; integral of %s %.12g", s->steps, s->dt_stable,
             s->name, total);
}

static void diffusion_destroy(void *state)
{
  struct diffusion *s = state;
  free(s->mass);
  free(s->rate);
  free(s->measure);
  free(s->grad);
}

static const struct breach_module_methods diffusion_methods = {
  .head = BREACH_MODULE_HEAD(sizeof(struct diffusion), diffusion_init,
                             diffusion_destroy),
  .start = diffusion_start,
  .stable_dt = diffusion_stable_dt,
  .advance = diffusion_advance,
  .report = diffusion_report,
};

static const struct breach_plugin diffusion_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "diffusion",
  .kind = BREACH_KIND_MODULE,
  .summary = "the template module: explicit P1 diffusion of a nodal scalar "
             "with insulated boundaries",
  .params = diffusion_params,
  .methods = &diffusion_methods,
};

BREACH_PLUGIN_DEFINE(diffusion_plugin)
