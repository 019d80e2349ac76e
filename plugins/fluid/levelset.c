/* fluid-levelset: Eulerian free-surface flow in variable porosity.
 *
 * Darcy velocity u, pressure p and a level set phi (< 0 in water) on the
 * fixed simplex mesh, 2D and 3D alike; thesis eq. 2.16 solved by an
 * edge-based fractional step with explicit RK4 momentum, implicit porous
 * drag per stage, OSS stabilisation and a pressure Poisson equation for the
 * increment.  The theory, the parameters and their defaults are in
 * docs/theory-fluid.md. */
#include "fluid.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const struct breach_param fluid_params[] = {
  {"resistance", BREACH_PARAM_PLUGIN, NULL, "ergun", 0, 0, 0, "resistance", 0,
   "porous drag law, evaluated once per step over the porous nodes only"},
  {"density", BREACH_PARAM_DOUBLE, "kg/m^3", "1000", 0, INFINITY,
   BREACH_PARAM_MIN_EXCLUSIVE, NULL, 0,
   "water density; the scene's physics.water_density, which it may only "
   "repeat"},
  {"viscosity", BREACH_PARAM_DOUBLE, "Pa s", "1e-3", 0, INFINITY,
   BREACH_PARAM_MIN_EXCLUSIVE, NULL, 0,
   "dynamic viscosity of water; the scene's physics.water_viscosity, which "
   "it may only repeat"},
  {"gravity", BREACH_PARAM_DOUBLE, "m/s^2", "9.81", 0, 0, 0, NULL, 0,
   "magnitude of gravity along -y (2D) or -z (3D); the scene's "
   "physics.gravity, which it may only repeat"},
  {"porosity_from", BREACH_PARAM_CHOICE, NULL, "materials", 0, 0, 0,
   "materials|fields", 0,
   "materials: this module sets porosity and diameter from `materials` "
   "(regions not listed are clear water); fields: another module writes them"},
  {"materials", BREACH_PARAM_TREE, NULL, "[]", 0, 0, 0, NULL, 0,
   "list of {region, porosity [1], diameter [m]} per mesh region"},
  {"boundaries", BREACH_PARAM_TREE, NULL, "[]", 0, 0, 0, NULL, 0,
   "list of {name: group, type: slip|noslip|wall_law|velocity|discharge|"
   "pressure, value, width, level}; wall_law: slip with the smooth-wall "
   "log-law shear stress; level z [m]: on a pressure face p = value + rho g "
   "(z - y) below z and the reservoir's surface imposed on the level set, "
   "on a velocity or discharge inlet the incoming stream's surface (the "
   "inlet's nodes below z wet); unlisted boundaries are free (zero "
   "traction)"},
  {"initial", BREACH_PARAM_TREE, NULL, "{}", 0, 0, 0, NULL, 0,
   "initial water: {level: z} (water below the height z) and/or {boxes: "
   "[{min, max}, ...]}; empty: the whole mesh is water (no free surface)"},
  {"layers", BREACH_PARAM_INT, NULL, "5", 3, 50, 0, NULL, 0,
   "dry node layers into which velocity and pressure are extrapolated "
   "(reference: 5; the level set moves through them)"},
  {"redistance_every", BREACH_PARAM_INT, NULL, "5", 0, 1000000, 0, NULL, 0,
   "steps between re-distancing of the level set (reference: 5; 0: never)"},
  {"conserve_volume", BREACH_PARAM_BOOL, NULL, "true", 0, 0, 0, NULL, 0,
   "shift the level set near the surface each step, in proportion to the "
   "local water speed, so that the water volume follows the boundary "
   "fluxes and a still surface stays still (the reference solver has no "
   "such correction and gains or loses water)"},
  {"local_volume", BREACH_PARAM_BOOL, NULL, "true", 0, 0, 0, NULL, 0,
   "before the volume correction's shift, take out in every element the "
   "surface crossed the water the level set gained there against what the "
   "velocity carried in through the element's faces (with it a dam whose "
   "flume is meshed keeps its reservoir and a dam-break front keeps its "
   "speed; applies with conserve_volume only; see docs/theory-fluid.md, "
   "Volume correction)"},
  {"thin_film", BREACH_PARAM_BOOL, NULL, "true", 0, 0, 0, NULL, 0,
   "resolve films thinner than an element on walls: a dry node over a "
   "film takes the normal velocity that makes its wet elements "
   "divergence-free (the surface sinks where the film accelerates), and "
   "the wall law acts on the water's share of a wall node's mass and "
   "matches at the film's depth, and the ledger counts the dry node's "
   "share of a face the surface cuts (false: the reference's mean "
   "extrapolation and the whole node layer; the wet part of a face counts "
   "either way; see docs/theory-fluid.md, Thin films)"},
  {"pressure_solver", BREACH_PARAM_CHOICE, NULL, "auto", 0, 0, 0,
   "auto|cholesky|jacobi|amg|dic", 0,
   "preconditioner of the conjugate gradients for the pressure increment: "
   "cholesky, the last CHOLMOD factor (symbolic analysis once, numeric "
   "refactorisation after refactor_iterations); jacobi, the diagonal, "
   "warm-started from the last increment; dic, the diagonal incomplete "
   "Cholesky factor of the wet rows (one forward and one backward sweep), "
   "warm-started; amg, a V-cycle of hypre's "
   "BoomerAMG on the wet rows, warm-started, the hierarchy kept until the "
   "iterations it loses would pay for a new one; auto, one of these per "
   "step from the number of wet rows and how far the wet set moves (the "
   "rule and timings are in docs/theory-fluid.md)"},
  {"refactor_iterations", BREACH_PARAM_INT, NULL, "20", 0, 1000, 0, NULL, 0,
   "the pressure is solved by conjugate gradients preconditioned with the "
   "last Cholesky factor; more iterations than this refactorise (0: factor "
   "every step)"},
  {"pressure_tolerance", BREACH_PARAM_DOUBLE, "1", "1e-6", 0, 1e-3,
   BREACH_PARAM_MIN_EXCLUSIVE, NULL, 0,
   "residual of the wet rows' pressure equations, relative to their "
   "right-hand side, at which the pressure iterations stop (the dam "
   "break's front is the same to 1e-4 from 1e-10 to 1e-4; see "
   "docs/theory-fluid.md, Pressure solvers)"},
  {"cfl", BREACH_PARAM_DOUBLE, "1", "0.5", 0, 1, BREACH_PARAM_MIN_EXCLUSIVE,
   NULL, 0, "safety factor on the convective and viscous step limit "
   "(reference solver: 0.5)"},
  {"cfl_reject", BREACH_PARAM_DOUBLE, "1", "0.95", 0, 2,
   BREACH_PARAM_MIN_EXCLUSIVE, NULL, 0, "a step longer than this factor "
   "times the limit at the new velocity is rejected (reference: 0.95)"},
  {"stab_dt_convection", BREACH_PARAM_DOUBLE, "1", "0.1", 0, INFINITY, 0,
   NULL, 0, "factor of 1/dt in the convective OSS time tau (reference: 0.1; "
   "smaller adds more stabilisation at small steps)"},
  {"stab_dt_pressure", BREACH_PARAM_DOUBLE, "1", "1.0", 0, INFINITY, 0, NULL,
   0, "factor of 1/dt in the pressure stabilisation time tau (reference: "
   "1.0)"},
  {"stab_porous", BREACH_PARAM_DOUBLE, "1", "0.0005", 0, 1,
   BREACH_PARAM_MIN_EXCLUSIVE, NULL, 0, "bound on tau alpha of the pressure "
   "stabilisation at and next to porous nodes: the stabilisation lets mass "
   "through a porosity jump in proportion to tau alpha"},
  BREACH_PARAM_END,
};

static int declare(struct fluid *f, const char *name, int ncomp,
                   unsigned access, const char *unit, const char *doc)
{
  const struct breach_field_spec spec = {
      .name = name, .loc = BREACH_LOC_NODE, .ncomp = ncomp,
      .history = (access & BREACH_FIELD_STATE) ? 1 : 0, .access = access,
      .unit = unit, .doc = doc};
  return breach_fields_declare(f->env->fields, &spec, f->name);
}

static int fluid_init(void *state, const struct breach_env *env)
{
  struct fluid *f = state;
  f->env = env;
  f->ctx = env->ctx;
  f->mesh = env->mesh;
  f->name = env->name;
  f->dim = env->mesh->dim;
  f->n = env->mesh->n_nodes;
  BREACH_CALL(breach_physics_double(env, "water_density", "density", &f->rho));
  BREACH_CALL(breach_physics_double(env, "water_viscosity", "viscosity", &f->mu));
  f->nu = f->mu / f->rho;
  BREACH_CALL(breach_physics_gravity(env, "gravity", f->g));
  f->cfl = breach_param_double(env->params, "cfl");
  f->cfl_reject = breach_param_double(env->params, "cfl_reject");
  f->stab_conv = breach_param_double(env->params, "stab_dt_convection");
  f->stab_pres = breach_param_double(env->params, "stab_dt_pressure");
  f->stab_porous = breach_param_double(env->params, "stab_porous");
  f->law = breach_param_instance(env->params, "resistance");
  f->n_layers = (int)breach_param_int(env->params, "layers");
  f->redistance_every = (int)breach_param_int(env->params, "redistance_every");
  f->conserve_volume = breach_param_bool(env->params, "conserve_volume");
  f->thin_film = breach_param_bool(env->params, "thin_film");
  f->local_volume = breach_param_bool(env->params, "local_volume");
  f->refactor_iterations = (int)breach_param_int(env->params, "refactor_iterations");
  f->cg_tol = breach_param_double(env->params, "pressure_tolerance");
  const char *solver = breach_param_string(env->params, "pressure_solver");
  f->pressure_choice = strcmp(solver, "cholesky") == 0 ? FLUID_PRESSURE_CHOLESKY
                       : strcmp(solver, "jacobi") == 0 ? FLUID_PRESSURE_JACOBI
                       : strcmp(solver, "amg") == 0    ? FLUID_PRESSURE_AMG
                       : strcmp(solver, "dic") == 0    ? FLUID_PRESSURE_DIC
                                                       : FLUID_PRESSURE_AUTO;
  f->own_materials =
      strcmp(breach_param_string(env->params, "porosity_from"), "materials") == 0;
  /* the local step comes before the correction's closing shift and
   * exists only with it */
  BREACH_CHECK(!breach_param_given(env->params, "local_volume") ||
                   !f->local_volume || f->conserve_volume, f->ctx,
               BREACH_ERR_INPUT, "%s: %s: local_volume needs conserve_volume: "
               "true (it is the first step of the volume correction)",
               breach_snode_where(breach_param_node(env->params, "local_volume")),
               f->name);
  f->local_volume = f->local_volume && f->conserve_volume;
  BREACH_CHECK(f->dim == 2 || f->dim == 3, f->ctx, BREACH_ERR_INPUT,
               "%s: the mesh must be 2D or 3D", f->name);
  BREACH_CHECK(f->law, f->ctx, BREACH_ERR_INPUT, "%s: a resistance law is "
               "required (parameter resistance)", f->name);

  const unsigned sw = BREACH_FIELD_WRITE | BREACH_FIELD_STATE;
  const unsigned mat = f->own_materials ? BREACH_FIELD_WRITE : BREACH_FIELD_READ;
  BREACH_CALL(declare(f, "water_velocity", -1, sw, "m/s",
                      "Darcy (superficial) water velocity"));
  BREACH_CALL(declare(f, "water_pressure", 1, sw, "Pa", "water pressure"));
  BREACH_CALL(declare(f, "water_level_set", 1, sw, "m",
                      "signed distance to the free surface, < 0 in water"));
  BREACH_CALL(declare(f, "porosity", 1, mat, "1", "porosity (1: clear)"));
  BREACH_CALL(declare(f, "diameter", 1, mat, "m", "grain diameter D50"));
  /* an output: recomputed from the level set at every accepted step */
  const struct breach_field_spec frac = {
      .name = "water_fraction", .loc = BREACH_LOC_ELEM, .ncomp = 1,
      .access = BREACH_FIELD_WRITE | BREACH_FIELD_RECOMPUTED, .unit = "1",
      .doc = "wetted fraction of each element's volume, where "
             "water_level_set < 0 (exact for the linear level set; not "
             "weighted by porosity)"};
  BREACH_CALL(breach_fields_declare(env->fields, &frac, f->name));
  /* at rest unless a module (the rockfill) writes it */
  return declare(f, "rock_velocity", -1,
                 BREACH_FIELD_READ | BREACH_FIELD_OPTIONAL, "m/s",
                 "velocity of the porous skeleton u_s");
}

static int alloc_work(struct fluid *f)
{
  const size_t n = (size_t)f->n, d = (size_t)f->dim;
  double **vec[] = {&f->ufix, &f->u0, &f->uk, &f->acc, &f->rhs, &f->pic,
                    &f->pip, &f->res_normal};
  for (size_t k = 0; k < sizeof vec / sizeof *vec; k++) {
    *vec[k] = breach_alloc(f->ctx, n * d, sizeof **vec[k], f->name);
    if (!*vec[k]) return BREACH_ERR_NOMEM;
  }
  double **sc[] = {&f->pfix, &f->por_n, &f->por_d, &f->por_s, &f->por_sec,
                   &f->alpha, &f->tauc, &f->taup, &f->dp, &f->b, &f->p0,
                   &f->phik, &f->phir, &f->lsproj, &f->lstau, &f->dist,
                   &f->ptarget, &f->cg_r, &f->cg_z, &f->cg_p, &f->cg_q,
                   &f->jc_x, &f->jc_b, &f->jc_diag, &f->jc_rd,
                   &f->wall_area, &f->beta, &f->dp_last,
                   &f->res_level, &f->b_full, &f->bface_flux, &f->vc_weight,
                   &f->vc_err, &f->vc_sens};
  for (size_t k = 0; k < sizeof sc / sizeof *sc; k++) {
    *sc[k] = breach_alloc(f->ctx, n, sizeof **sc[k], f->name);
    if (!*sc[k]) return BREACH_ERR_NOMEM;
  }
  f->slip_basis = breach_alloc(f->ctx, n * d * d, sizeof *f->slip_basis, f->name);
  f->slip_k = breach_alloc(f->ctx, n, sizeof *f->slip_k, f->name);
  f->node_bc = breach_alloc(f->ctx, n, 1, f->name);
  f->bface_closed = breach_alloc(f->ctx, (size_t)f->mesh->n_bfaces, 1, f->name);
  f->node_open = breach_alloc(f->ctx, n, 1, f->name);
  f->inlet_of = breach_alloc(f->ctx, n, sizeof *f->inlet_of, f->name);
  f->pfixed = breach_alloc(f->ctx, n, 1, f->name);
  f->dfix = breach_alloc(f->ctx, n, 1, f->name);
  f->dfix_window = breach_alloc(f->ctx, n, 1, f->name);
  f->wet_moved = -1;
  f->active = breach_alloc(f->ctx, n, sizeof *f->active, f->name);
  f->porous = breach_alloc(f->ctx, n, sizeof *f->porous, f->name);
  f->band = breach_alloc(f->ctx, n, sizeof *f->band, f->name);
  f->layer = breach_alloc(f->ctx, n, sizeof *f->layer, f->name);
  f->queue = breach_alloc(f->ctx, n, sizeof *f->queue, f->name);
  f->known = breach_alloc(f->ctx, n, 1, f->name);
  f->mark = breach_alloc(f->ctx, n, 1, f->name);
  f->free_rows = breach_alloc(f->ctx, n, sizeof *f->free_rows, f->name);
  f->all_rows = breach_alloc(f->ctx, n, sizeof *f->all_rows, f->name);
  f->cut_elems = breach_alloc(f->ctx, (size_t)f->mesh->n_elems, sizeof *f->cut_elems,
                              f->name);
  f->vol_el = breach_alloc(f->ctx, (size_t)f->mesh->n_elems, sizeof *f->vol_el,
                           f->name);
  f->vc_nodes = breach_alloc(f->ctx, n, sizeof *f->vc_nodes, f->name);
  f->vc_mark = breach_alloc(f->ctx, n, 1, f->name);
  f->set_time = breach_alloc(f->ctx, n, sizeof *f->set_time, f->name);
  f->eval_time = breach_alloc(f->ctx, n, sizeof *f->eval_time, f->name);
  if (!f->free_rows || !f->all_rows || !f->cut_elems || !f->vol_el ||
      !f->vc_nodes || !f->vc_mark || !f->set_time ||
      !f->eval_time)
    return BREACH_ERR_NOMEM;
  for (size_t i = 0; i < n; i++) f->all_rows[i] = (breach_idx)i;
  if (!f->slip_basis || !f->slip_k || !f->node_bc || !f->pfixed || !f->dfix ||
      !f->active || !f->porous || !f->band || !f->layer || !f->queue ||
      !f->known || !f->mark || !f->bface_closed || !f->node_open || !f->inlet_of ||
      !f->dfix_window)
    return BREACH_ERR_NOMEM;
  return BREACH_OK;
}

/* Porosity in (0, 1] everywhere and a positive diameter where porous;
 * the list of porous nodes. */
static int check_materials(struct fluid *f)
{
  const double *por = breach_field_data(f->f_n, 0);
  const double *dia = breach_field_data(f->f_d, 0);
  const int d = f->dim;
  f->n_porous = 0;
  for (breach_idx i = 0; i < f->n; i++) {
    const double *x = f->mesh->x + (size_t)i * (size_t)d;
    char at[BREACH_POINT_TEXT_BYTES];
    BREACH_CHECK(por[i] > 0 && por[i] <= 1, f->ctx, BREACH_ERR_INPUT,
                 "%s: porosity %g at node %ld %s is outside (0, 1]", f->name,
                 por[i], (long)i, breach_format_point(at, sizeof at, x, d));
    if (por[i] == 1) {
      f->alpha[i] = 0;
      continue;
    }
    BREACH_CHECK(dia[i] > 0, f->ctx, BREACH_ERR_INPUT, "%s: grain diameter %g "
                 "m at porous node %ld %s must be positive", f->name, dia[i],
                 (long)i, breach_format_point(at, sizeof at, x, d));
    f->porous[f->n_porous++] = i;
  }
  return BREACH_OK;
}

/* water_fraction from the current level set: it follows every accepted
 * step and every loaded state, so output reads the step's own. */
static void water_fraction(struct fluid *f)
{
  const struct breach_mesh *m = f->mesh;
  const int nv = f->dim + 1;
  const double *phi = breach_field_data(f->f_phi, 0);
  double *frac = breach_field_data(f->f_frac, 0);
  breach_timer_start(f->t_frac);
#pragma omp parallel for schedule(static)
  for (breach_idx el = 0; el < m->n_elems; el++) {
    const breach_idx *v = m->elem + (size_t)el * (size_t)nv;
    double val[FLUID_MAX_DIM + 1];
    int neg = 0;
    for (int k = 0; k < nv; k++) {
      val[k] = phi[v[k]];
      neg += val[k] < 0;
    }
    /* the fraction's own answer without a sign change */
    frac[el] = neg == 0 ? 0.0 : neg == nv ? 1.0 : fluid_negative_fraction(val, nv);
  }
  breach_timer_stop(f->t_frac);
}

static int fluid_start(void *state, double t0)
{
  struct fluid *f = state;
  const breach_params *prm = f->env->params;
  (void)t0;
  breach_fields *fl = f->env->fields;
  f->f_u = breach_fields_find(fl, "water_velocity");
  f->f_p = breach_fields_find(fl, "water_pressure");
  f->f_phi = breach_fields_find(fl, "water_level_set");
  f->f_n = breach_fields_find(fl, "porosity");
  f->f_d = breach_fields_find(fl, "diameter");
  f->f_us = breach_fields_find(fl, "rock_velocity");
  f->f_frac = breach_fields_find(fl, "water_fraction");
  f->t_frac = breach_timer_get(f->ctx, "fluid/fraction");
  BREACH_CALL(alloc_work(f));
  BREACH_CALL(fluid_edges_build(f));
  if (f->own_materials)
    BREACH_CALL(fluid_materials_read(f, breach_param_node(prm, "materials")));
  BREACH_CALL(check_materials(f));
  BREACH_CALL(fluid_bc_read(f, breach_param_node(prm, "boundaries")));
  for (breach_idx i = 0; i < f->n; i++)
    if (f->pfixed[i]) f->has_pfix = true;

  BREACH_CALL(fluid_initial_read(f, breach_param_node(prm, "initial")));
  fluid_layers(f, breach_field_data(f->f_phi, 0));
  /* the first dry layer continues the hydrostatic pressure linearly, as
   * the free-surface condition of every later step does, so that the
   * first pressure gradients at the surface do not kick the water */
  double *p = breach_field_data(f->f_p, 0);
  const double *phi = breach_field_data(f->f_phi, 0);
  for (breach_idx i = 0; i < f->n; i++)
    if (f->layer[i] == 1) p[i] = -f->rho * fabs(f->g[f->dim - 1]) * phi[i];
  fluid_bc_apply(f, breach_field_data(f->f_u, 0));

  BREACH_CALL(breach_csr_create_from_graph(f->ctx, f->n, f->mesh->n2n_ptr,
                                           f->mesh->n2n, 1, &f->A));
  BREACH_CALL(breach_solver_create(f->ctx, BREACH_SOLVER_CHOLMOD, f->A,
                                   &f->solver));
  f->a_full = breach_alloc(f->ctx, (size_t)f->A->row_ptr[f->n], sizeof *f->a_full,
                           f->name);
  f->a_factored = breach_alloc(f->ctx, (size_t)f->A->row_ptr[f->n],
                               sizeof *f->a_factored, f->name);
  f->a_accepted = breach_alloc(f->ctx, (size_t)f->A->row_ptr[f->n],
                               sizeof *f->a_accepted, f->name);
  f->dp_accepted = breach_alloc(f->ctx, (size_t)f->n, sizeof *f->dp_accepted,
                                f->name);
  const size_t nnz = (size_t)f->A->row_ptr[f->n];
  f->ls_edge = breach_alloc(f->ctx, 3 * (size_t)f->e.nnz, sizeof *f->ls_edge,
                            f->name);
  f->jc_ptr = breach_alloc(f->ctx, (size_t)f->n + 1, sizeof *f->jc_ptr, f->name);
  f->jc_col = breach_alloc(f->ctx, nnz, sizeof *f->jc_col, f->name);
  f->jc_val = breach_alloc(f->ctx, nnz, sizeof *f->jc_val, f->name);
  f->jc_pos = breach_alloc(f->ctx, (size_t)f->n, sizeof *f->jc_pos, f->name);
  f->jc_dpos = breach_alloc(f->ctx, (size_t)f->n, sizeof *f->jc_dpos, f->name);
  if (!f->a_full || !f->a_factored || !f->a_accepted || !f->dp_accepted ||
      !f->jc_ptr || !f->jc_col || !f->jc_val || !f->jc_pos || !f->jc_dpos ||
      !f->ls_edge)
    return BREACH_ERR_NOMEM;
  f->stored0 = fluid_water_volume(f, breach_field_data(f->f_phi, 0));
  water_fraction(f);
  char series[256];
  snprintf(series, sizeof series, "%s-volume", f->name);
  if (f->env->output)
    BREACH_CALL(breach_series_open(f->env->output, series,
                                   "t,inflow,outflow,stored", &f->ledger));
  f->t_mom = breach_timer_get(f->ctx, "fluid/momentum");
  f->t_pres = breach_timer_get(f->ctx, "fluid/pressure");
  f->t_ls = breach_timer_get(f->ctx, "fluid/levelset");
  f->t_redist = breach_timer_get(f->ctx, "fluid/redistance");
  f->t_extra = breach_timer_get(f->ctx, "fluid/extrapolate");
  f->t_vol = breach_timer_get(f->ctx, "fluid/volume");
  return BREACH_OK;
}

static int fluid_stable_dt(void *state, double t, double *dt)
{
  struct fluid *f = state;
  (void)t;
  *dt = fluid_dt_limit(f, breach_field_data(f->f_u, 0), f->cfl);
  return BREACH_OK;
}

static int fluid_advance(void *state, double t, double dt)
{
  struct fluid *f = state;
  if (!f->own_materials) BREACH_CALL(check_materials(f));
  BREACH_CALL(fluid_step(f, t, dt));
  f->dt_last = dt;
  double limit = fluid_dt_limit(f, breach_field_data(f->f_u, 0), f->cfl_reject);
  if (dt > limit) {
    f->rejected++;
    breach_log(f->ctx, BREACH_LOG_DEBUG, f->name, "t = %g s: step %g s above "
               "the limit %g s at the new velocity; retrying", t, dt, limit);
    return BREACH_RETRY;
  }
  return BREACH_OK;
}

static int fluid_accept(void *state, double t)
{
  struct fluid *f = state;
  fluid_solver_record(f);
  fluid_solver_accept(f);
  if (f->ledger && f->steps == 0) {
    /* the start, so that the series alone closes the balance */
    double row0[4] = {t - f->dt_last, 0, 0, f->stored0};
    BREACH_CALL(breach_series_row(f->ledger, row0));
  }
  water_fraction(f);
  f->steps++;
  f->rate_in = f->flux_in;
  f->rate_out = f->flux_out;
  f->inflow += f->flux_in * f->dt_last;
  f->outflow += f->flux_out * f->dt_last;
  if (!f->ledger) return BREACH_OK;
  double row[4] = {t, f->inflow, f->outflow,
                   fluid_water_volume(f, breach_field_data(f->f_phi, 0))};
  return breach_series_row(f->ledger, row);
}

/* The ledger's totals live outside fields: kept in checkpoints. */
static int fluid_save(void *state, breach_checkpoint *cp)
{
  const struct fluid *f = state;
  double v[5] = {f->inflow, f->outflow, f->stored0, f->rate_in, f->rate_out};
  long counters[2] = {f->steps, f->rejected};
  BREACH_CALL(breach_checkpoint_put(cp, "ledger", v, sizeof v));
  BREACH_CALL(breach_checkpoint_put(cp, "counters", counters, sizeof counters));
  /* the pressure solver's state: the matrix of the kept factor, and the
   * last increment (the Jacobi iteration's warm start) */
  const size_t nnz = (size_t)f->A->row_ptr[f->n];
  if (f->factored)
    BREACH_CALL(breach_checkpoint_put(cp, "factored_matrix", f->a_factored,
                                      nnz * sizeof *f->a_factored));
  BREACH_CALL(breach_checkpoint_put(cp, "pressure_increment", f->dp_last,
                                    (size_t)f->n * sizeof *f->dp_last));
  return fluid_solver_save(f, cp);
}

static int fluid_load(void *state, breach_checkpoint *cp)
{
  struct fluid *f = state;
  double v[5];
  long counters[2];
  size_t bytes = sizeof v;
  BREACH_CALL(breach_checkpoint_get(cp, "ledger", v, &bytes));
  bytes = sizeof counters;
  BREACH_CALL(breach_checkpoint_get(cp, "counters", counters, &bytes));
  f->inflow = v[0];
  f->outflow = v[1];
  f->stored0 = v[2];
  f->rate_in = v[3];
  f->rate_out = v[4];
  f->steps = counters[0];
  f->rejected = counters[1];
  bytes = (size_t)f->n * sizeof *f->dp_last;
  BREACH_CALL(breach_checkpoint_get(cp, "pressure_increment", f->dp_last, &bytes));
  BREACH_CALL(fluid_solver_load(f, cp));
  const size_t nnz = (size_t)f->A->row_ptr[f->n];
  bytes = nnz * sizeof *f->a_factored;
  f->factored = false;
  if (breach_checkpoint_get(cp, "factored_matrix", f->a_factored, &bytes) == 0) {
    BREACH_CHECK(bytes == nnz * sizeof *f->a_factored, f->ctx, BREACH_ERR_INPUT,
                 "%s: checkpoint: the factored pressure matrix has %zu bytes, "
                 "the mesh needs %zu", f->name, bytes,
                 nnz * sizeof *f->a_factored);
    BREACH_CALL(fluid_factor_restore(f));
  } else {
    breach_error_clear(f->ctx); /* none kept: the first step factorises */
  }
  /* what a rejected first step after the restart goes back to */
  f->factor_epoch_accepted = f->factor_epoch - 1;
  fluid_solver_accept(f);
  /* the wet set and its band (the stable step reads them) belong to the
   * loaded level set, not to the initial one start() saw */
  if (f->free_surface) fluid_layers(f, breach_field_data(f->f_phi, 0));
  water_fraction(f);
  return BREACH_OK;
}

/* A rejected attempt: the kernel restored the fields; the wet set goes
 * back with the level set. */
static int fluid_rollback(void *state, double t)
{
  struct fluid *f = state;
  (void)t;
  if (f->free_surface) fluid_layers(f, breach_field_data(f->f_phi, 0));
  return fluid_solver_rollback(f);
}

static void fluid_report(void *state)
{
  const struct fluid *f = state;
  breach_log(f->ctx, BREACH_LOG_INFO, f->name, "%ld steps, %ld rejected, "
             "%ld nodes, %ld node pairs, %ld porous nodes", f->steps,
             f->rejected, (long)f->n, (long)f->e.nnz, (long)f->n_porous);
  fluid_solver_report(f);
  double stored = fluid_water_volume(f, breach_field_data(f->f_phi, 0));
  double err = stored - f->stored0 - f->inflow + f->outflow;
  breach_log(f->ctx, BREACH_LOG_INFO, f->name, "water volume [m^%d]: start "
             "%.6g, in %.6g, out %.6g, now %.6g; imbalance %.3g (%.3g %% of "
             "the start)", f->dim, f->stored0, f->inflow, f->outflow, stored,
             err, f->stored0 > 0 ? 100 * err / f->stored0 : 0.0);
}

static void fluid_destroy(void *state)
{
  struct fluid *f = state;
  fluid_edges_free(&f->e);
  double *bufs[] = {f->ufix, f->u0, f->uk, f->acc, f->rhs, f->pic, f->pip,
                    f->pfix, f->por_n, f->por_d, f->por_s, f->por_sec,
                    f->alpha, f->tauc, f->taup, f->dp, f->b, f->slip_basis,
                    f->p0, f->phik, f->phir, f->lsproj, f->lstau, f->dist,
                    f->ptarget, f->cg_r, f->cg_z, f->cg_p, f->cg_q,
                    f->jc_x, f->jc_b, f->jc_diag, f->jc_rd, f->jc_val,
                    f->ls_edge,
                    f->wall_area, f->beta, f->dp_last,
                    f->res_level, f->res_normal, f->a_full, f->b_full,
                    f->bface_flux, f->a_factored, f->a_accepted,
                    f->dp_accepted, f->vc_weight, f->vc_err, f->vc_sens};
  for (size_t k = 0; k < sizeof bufs / sizeof *bufs; k++) free(bufs[k]);
  free(f->slip_k);
  free(f->node_bc);
  free(f->bface_closed);
  free(f->node_open);
  free(f->inlet_of);
  free(f->inlet_faces);
  free(f->inlet_nodes);
  free(f->pfixed);
  free(f->dfix);
  free(f->dfix_window);
  fluid_amg_destroy(&f->amg);
  free(f->active);
  free(f->porous);
  free(f->band);
  free(f->layer);
  free(f->queue);
  free(f->known);
  free(f->mark);
  free(f->free_rows);
  free(f->all_rows);
  free(f->jc_ptr);
  free(f->jc_col);
  free(f->jc_pos);
  free(f->jc_dpos);
  free(f->cut_elems);
  free(f->vol_el);
  free(f->vc_nodes);
  free(f->vc_mark);
  free(f->set_time);
  free(f->eval_time);
  breach_solver_destroy(&f->solver);
  breach_csr_destroy(&f->A);
}

static const struct breach_module_methods fluid_methods = {
  .head = BREACH_MODULE_HEAD(sizeof(struct fluid), fluid_init, fluid_destroy),
  .start = fluid_start,
  .stable_dt = fluid_stable_dt,
  .advance = fluid_advance,
  .accept = fluid_accept,
  .save = fluid_save,
  .load = fluid_load,
  .rollback = fluid_rollback,
  .report = fluid_report,
};

/* The conformance driver's scene (`breach conformance`). */
static const char fluid_example[] =
    "# water falling from a box in a tank: every part of the step (free\n"
    "# surface, dry layers, re-distancing, the kept multigrid hierarchy)\n"
    "# runs within a few steps\n"
    "breach: 1\n"
    "mesh:\n"
    "  geometry:\n"
    "    dim: 2\n"
    "    size: 0.2\n"
    "    polygons:\n"
    "      - {region: box, points: [[0, 0], [1, 0], [1, 1], [0, 1]]}\n"
    "    boundaries:\n"
    "      - {name: walls, from: [0, 0], to: [1, 0]}\n"
    "time: {end: 1, dt_max: 0.01}\n"
    "modules:\n"
    "  - plugin: fluid-levelset\n"
    "    params:\n"
    "      initial: {boxes: [{min: [0, 0], max: [0.5, 0.6]}]}\n"
    "      boundaries: [{name: walls, type: slip}]\n"
    "      redistance_every: 2\n"
    "      pressure_solver: amg\n";

static const struct breach_plugin fluid_plugin = {
  .abi = BREACH_ABI,
  .version = 1u << 16,
  .name = "fluid-levelset",
  .kind = BREACH_KIND_MODULE,
  .summary = "free-surface water flow in variable porosity: edge-based "
             "fractional step with a level set (thesis eq. 2.16)",
  .params = fluid_params,
  .methods = &fluid_methods,
  .example = fluid_example,
};

BREACH_PLUGIN_DEFINE(fluid_plugin)
