/* fluid-levelset: one fractional step (momentum, pressure, correction).
 *
 * Every loop runs over the active nodes and gathers over the node's CSR
 * row, in row order: a node's result depends on its row only, so it is the
 * same whatever the number of threads. */
#include "fluid.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* RK4 stage fractions of dt after stages 1-3, and the stage weights. */
static const double RK_C[3] = {0.5, 0.5, 1.0};
static const double RK_W[4] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};

/* The stable step over the band: dt = cfl / rate_i at every node, with
 *     rate_i = 2 sum_j |a_i . g_ij| / m_i + 4 nu / h_min,i^2,
 * a_i = u_i / n_i the convecting velocity and g_ij the edge coefficients
 * of the convection operator sum_j (a_i . g_ij)(u_j - u_i) / m_i.  The
 * first term is the Gershgorin bound of that operator's row (diagonal
 * -sum_j C_ij, off-diagonal C_ij), so it measures the spacing along the
 * flow: 2|a|/h on a uniform 1D mesh, 2.31 |a|/h on equilateral triangles
 * (h their height); an element whose short height lies across the flow
 * (a flat element on the floor under a horizontal stream) does not shorten
 * the step as a bound on 2|a|/h_min would. */
double fluid_dt_limit(const struct fluid *f, const double *u, double cfl)
{
  const int d = f->dim;
  const struct breach_mesh *m = f->mesh;
  const double *por = breach_field_data(f->f_n, 0);
  double dt = INFINITY;
  for (breach_idx q = 0; q < f->n_band; q++) {
    breach_idx i = f->band[q];
    const double *ui = u + (size_t)i * (size_t)d;
    double conv = 0;
    for (breach_idx k = m->n2n_ptr[i]; k < m->n2n_ptr[i + 1]; k++) {
      const double *g = f->e.gij + (size_t)k * (size_t)d;
      double ag = 0;
      for (int a = 0; a < d; a++) ag += ui[a] * g[a];
      conv += fabs(ag);
    }
    double h = f->e.hmin[i];
    double rate = 2.0 * conv / (por[i] * f->e.mass[i]) + 4.0 * f->nu / (h * h);
    if (rate > 0) dt = fmin(dt, cfl / rate);
  }
  return dt;
}

/* Porous coefficient alpha = n |i| / (rho |u - u_s|) [1/s] at the porous
 * nodes, from one batched evaluation of the law at u. */
static int porous_update(struct fluid *f, const double *u, const double *us)
{
  const int d = f->dim;
  if (f->n_porous == 0) return BREACH_OK;
  const double *por = breach_field_data(f->f_n, 0);
  const double *dia = breach_field_data(f->f_d, 0);
  for (breach_idx q = 0; q < f->n_porous; q++) {
    breach_idx i = f->porous[q];
    double s = 0;
    for (int a = 0; a < d; a++) {
      double r = u[(size_t)i * (size_t)d + (size_t)a] - us[(size_t)i * (size_t)d + (size_t)a];
      s += r * r;
    }
    f->por_n[q] = por[i];
    f->por_d[q] = dia[i];
    f->por_s[q] = sqrt(s);
  }
  const struct breach_resistance_batch in = {
      .n = (size_t)f->n_porous, .porosity = f->por_n, .diameter = f->por_d,
      .speed = f->por_s, .density = f->rho, .viscosity = f->mu};
  const struct breach_resistance_result out = {.secant = f->por_sec};
  int rc = breach_resistance_eval(f->law, &in, &out);
  if (rc) {
    /* the law names its batch point; say which node that is */
    char why[FLUID_MESSAGE_BYTES];
    snprintf(why, sizeof why, "%s", breach_error_message(f->ctx));
    const char *at = strstr(why, "at point ");
    unsigned long k;
    if (at && sscanf(at, "at point %lu", &k) == 1 && k < (unsigned long)f->n_porous) {
      const breach_idx i = f->porous[k];
      char pt[BREACH_POINT_TEXT_BYTES];
      return BREACH_ERROR(f->ctx, rc, "%s: %s; the point is node %ld at %s",
                          f->name, why, (long)i,
                          breach_format_point(pt, sizeof pt,
                                              f->mesh->x + (size_t)i * (size_t)d, d));
    }
    return BREACH_ERROR(f->ctx, rc, "%s: %s", f->name, why);
  }
  for (breach_idx q = 0; q < f->n_porous; q++)
    f->alpha[f->porous[q]] = f->por_n[q] * f->por_sec[q] / f->rho;
  return BREACH_OK;
}

/* [1] von Karman constant and the smooth-wall constant E of the log law
 * u+ = ln(E y+) / kappa (the standard values for hydraulically smooth
 * walls, e.g. glass or perspex flumes). */
#define WALL_KAPPA 0.41
#define WALL_E 9.8
/* [1] y+ where the viscous sublayer u+ = y+ meets the log law: below it
 * the wall shear is the laminar nu U / y. */
#define WALL_YPLUS_LAM 11.06
/* Fixed-point iterations for u_tau: the map contracts by 1/ln(E y+) < 0.25
 * on the log branch, so 30 iterations reach round-off. */
#define WALL_ITERATIONS 30
/* [1] matching height of the log law as a fraction of h_min: the mean of
 * the log profile over the node's layer (0, h_min / 2) is its value at
 * h_min / (2 e) (see wall_friction). */
#define WALL_MATCH (0.5 / M_E)

/* [1] water share w of a wall node's lumped mass m_i (wall_friction): the
 * water of each of its elements belongs to the element's wet nodes, in
 * proportion to their shares int N_k chi(phi < 0) (a dry node carries no
 * momentum: its velocity is the wet nodes' extrapolated, so the water in
 * its part of the element moves with them), and w is node i's part over
 * m_i.  A wet element gives every node |e| / (d + 1), so w = 1 under
 * deep water; in a film of depth d over elements of height h the wall
 * nodes hold all of it, w = 2 d / h; at a film's tip, where one wet node
 * holds the water of elements whose other nodes are dry, w may exceed 1
 * (up to d + 1): that node moves more water than its own layer. */
static double wet_share(const struct fluid *f, const double *phi, breach_idx i)
{
  const struct breach_mesh *m = f->mesh;
  const int nv = f->dim + 1;
  double wet = 0;
  for (breach_idx e = m->n2e_ptr[i]; e < m->n2e_ptr[i + 1]; e++) {
    const breach_idx el = m->n2e[e];
    const breach_idx *v = m->elem + (size_t)el * (size_t)nv;
    double val[FLUID_MAX_DIM + 1], mom[FLUID_MAX_DIM + 1];
    for (int k = 0; k < nv; k++) val[k] = phi[v[k]];
    double all = 0, wetk = 0, self = 0;
    for (int k = 0; k < nv; k++) {
      mom[k] = fluid_negative_moment(val, nv, k);
      all += mom[k];
      if (val[k] < 0) wetk += mom[k];
      if (v[k] == i) self = mom[k];
    }
    if (wetk > 0) wet += m->elem_volume[el] * all * self / wetk;
  }
  return wet / f->e.mass[i];
}

/* Wall friction per unit mass beta = u_tau^2 A / (|u| w m) [1/s] at the
 * wet wall-law nodes, from the velocity u of the step's start.  The node's
 * velocity is the mean over the water of its lumped layer next to the
 * wall, of thickness delta = w h_min / 2: w = 1 where the water covers the
 * layer, and in a film thinner than the layer w is the water's share of
 * the node's mass (wet_share), delta the film's depth and w m its water,
 * on which the wall's shear acts (with m, the whole layer, a film would
 * feel the friction of a layer h_min / 2 deep and run too fast, see
 * docs/theory-fluid.md, "Thin sheets").  The mean of the log profile over
 * (0, delta) equals the log law at y = delta / e, where the law is
 * matched. */
static void wall_friction(struct fluid *f, const double *u, const double *phi)
{
  const int d = f->dim;
#pragma omp parallel for schedule(static)
  for (breach_idx q = 0; q < f->n_active; q++) {
    breach_idx i = f->active[q];
    f->beta[i] = 0;
    if (f->wall_area[i] <= 0) continue;
    double s = 0;
    for (int a = 0; a < d; a++) s += u[(size_t)i * (size_t)d + (size_t)a] * u[(size_t)i * (size_t)d + (size_t)a];
    const double w = f->free_surface && f->thin_film ? wet_share(f, phi, i) : 1.0;
    const double U = sqrt(s), y = WALL_MATCH * f->e.hmin[i] * w;
    if (!(U > 0) || !(w > 0)) continue;
    double ut = sqrt(f->nu * U / y);
    if (y * ut / f->nu > WALL_YPLUS_LAM) {
      for (int it = 0; it < WALL_ITERATIONS; it++)
        ut = WALL_KAPPA * U / log(WALL_E * y * ut / f->nu);
      if (y * ut / f->nu < WALL_YPLUS_LAM) ut = sqrt(f->nu * U / y);
    }
    f->beta[i] = ut * ut * f->wall_area[i] / (U * w * f->e.mass[i]);
  }
}

/* Stabilisation times and the projections a.grad U and grad p at u, p,
 * over the band (the wet nodes, then the dry layers): a wet node's stencil
 * reads its dry neighbours' values, which must come from this step's
 * (extrapolated) state and not from the last step a node was wet in, so
 * that a step depends on the state alone, as a restart needs. */
FLUID_INLINE void step_prepare_node(struct fluid *f, const double *u,
                                    const double *p, const double *por,
                                    double dt, breach_idx i, const int d)
{
  const struct breach_mesh *m = f->mesh;
  const double *ui = u + (size_t)i * (size_t)d;
  double ai[FLUID_MAX_DIM], s = 0;
  for (int a = 0; a < d; a++) {
    ai[a] = ui[a] / por[i];
    s += ai[a] * ai[a];
  }
  double h = f->e.havg[i];
  double base = 2.0 * sqrt(s) / h + 4.0 * f->nu / (h * h) + f->alpha[i];
  double pc[FLUID_MAX_DIM] = {0}, pp[FLUID_MAX_DIM] = {0}, amax = 0;
  for (breach_idx k = m->n2n_ptr[i]; k < m->n2n_ptr[i + 1]; k++) {
    breach_idx j = m->n2n[k];
    amax = fmax(amax, f->alpha[j]);
    const double *g = f->e.gij + (size_t)k * (size_t)d;
    double ag = 0;
    for (int a = 0; a < d; a++) ag += ai[a] * g[a];
    for (int a = 0; a < d; a++) {
      pc[a] += ag * (u[(size_t)j * (size_t)d + (size_t)a] - ui[a]);
      pp[a] += g[a] * (p[j] - p[i]);
    }
  }
  f->tauc[i] = 1.0 / (base + f->stab_conv / dt);
  f->taup[i] = 1.0 / (base + f->stab_pres / dt + amax / f->stab_porous);
  for (int a = 0; a < d; a++) {
    f->pic[(size_t)i * (size_t)d + (size_t)a] = pc[a] / f->e.mass[i];
    f->pip[(size_t)i * (size_t)d + (size_t)a] = pp[a] / f->e.mass[i];
  }
}

static void step_prepare(struct fluid *f, const double *u, const double *p,
                         double dt)
{
  const double *por = breach_field_data(f->f_n, 0);
#pragma omp parallel for schedule(static)
  for (breach_idx q = 0; q < f->n_band; q++) {
    if (f->dim == 2)
      step_prepare_node(f, u, p, por, dt, f->band[q], 2);
    else
      step_prepare_node(f, u, p, por, dt, f->band[q], 3);
  }
}

/* momentum_rhs at node i in dimension d (a constant where it is inlined,
 * so that the loops over the components unroll; the same operations). */
FLUID_INLINE void momentum_rhs_node(const struct fluid *f, const double *u,
                                    const double *p, const double *us,
                                    const double *por, double *rhs,
                                    breach_idx i, const int d)
{
  const struct breach_mesh *m = f->mesh;
  const double *ui = u + (size_t)i * (size_t)d;
  const double mi = f->e.mass[i], ni = por[i];
  double ai[FLUID_MAX_DIM], r[FLUID_MAX_DIM];
  for (int a = 0; a < d; a++) {
    ai[a] = ui[a] / ni;
    r[a] = mi * (ni * f->g[a] + f->alpha[i] * us[(size_t)i * (size_t)d + (size_t)a]);
  }
  double conv[FLUID_MAX_DIM] = {0}, stab[FLUID_MAX_DIM] = {0};
  for (breach_idx k = m->n2n_ptr[i]; k < m->n2n_ptr[i + 1]; k++) {
    breach_idx j = m->n2n[k];
    const double *g = f->e.gij + (size_t)k * (size_t)d;
    double ag, agt, ala;
    fluid_edge_coefficients(f, d, k, ai, &ag, &agt, &ala);
    const double visc = f->nu * f->e.lsc[k], dpj = ni / f->rho * (p[j] - p[i]);
    for (int a = 0; a < d; a++) {
      double du = u[(size_t)j * (size_t)d + (size_t)a] - ui[a];
      conv[a] += (ag + visc) * du + dpj * g[a];
      stab[a] += ala * du - agt * f->pic[(size_t)j * (size_t)d + (size_t)a];
    }
  }
  for (int a = 0; a < d; a++)
    rhs[(size_t)i * (size_t)d + (size_t)a] = r[a] - conv[a] - f->tauc[i] * stab[a];
}

/* Momentum right-hand side without the implicit drag on u, per unit
 * density: gravity, drag towards u_s, pressure of the previous step,
 * convection with a = u/n, viscosity and OSS stabilisation. */
static void momentum_rhs(const struct fluid *f, const double *u,
                         const double *p, const double *us, double *rhs)
{
  const double *por = breach_field_data(f->f_n, 0);
#pragma omp parallel for schedule(static)
  for (breach_idx q = 0; q < f->n_active; q++) {
    if (f->dim == 2)
      momentum_rhs_node(f, u, p, us, por, rhs, f->active[q], 2);
    else
      momentum_rhs_node(f, u, p, us, por, rhs, f->active[q], 3);
  }
}

/* u = (m u0 + c dt r) / (m (1 + c dt (alpha + beta))) on the active
 * nodes: porous drag and wall friction implicit. */
static void rk_update(const struct fluid *f, const double *u0, const double *r,
                      double cdt, double *u)
{
  const int d = f->dim;
#pragma omp parallel for schedule(static)
  for (breach_idx q = 0; q < f->n_active; q++) {
    breach_idx i = f->active[q];
    const double mi = f->e.mass[i];
    const double den = mi * (1.0 + cdt * (f->alpha[i] + f->beta[i]));
    for (int a = 0; a < d; a++) {
      size_t x = (size_t)i * (size_t)d + (size_t)a;
      u[x] = (mi * u0[x] + cdt * r[x]) / den;
    }
  }
}

static void momentum(struct fluid *f, const double *p, const double *us,
                     double dt, double *ustar)
{
  const int d = f->dim;
  const size_t nd = (size_t)f->n * (size_t)d;
  memcpy(f->uk, f->u0, nd * sizeof *f->uk);
  memset(f->acc, 0, nd * sizeof *f->acc);
  for (int s = 0; s < 4; s++) {
    momentum_rhs(f, f->uk, p, us, f->rhs);
#pragma omp parallel for schedule(static)
    for (breach_idx q = 0; q < f->n_active; q++) {
      breach_idx i = f->active[q];
      for (int a = 0; a < d; a++) {
        size_t x = (size_t)i * (size_t)d + (size_t)a;
        f->acc[x] += RK_W[s] * f->rhs[x];
      }
    }
    if (s < 3) {
      rk_update(f, f->u0, f->rhs, RK_C[s] * dt, f->uk);
      fluid_bc_apply(f, f->uk);
    }
  }
  rk_update(f, f->u0, f->acc, dt, ustar);
  fluid_bc_apply(f, ustar);
}

/* Sum of x_i y_i over the rows `rows` (ascending; the same for any thread
 * count). */
static double dot_rows(const double *x, const double *y, const breach_idx *rows,
                       breach_idx nr)
{
  double s = 0;
  for (breach_idx q = 0; q < nr; q++) s += x[rows[q]] * y[rows[q]];
  return s;
}

/* y = A x on the rows `rows` only (each row in CSR order, as
 * breach_csr_matvec). */
static void matvec_rows(const struct breach_csr *A, const double *x, double *y,
                        const breach_idx *rows, breach_idx nr)
{
  const breach_idx *rp = A->row_ptr, *col = A->col;
  const double *val = A->val;
#pragma omp parallel for schedule(static)
  for (breach_idx q = 0; q < nr; q++) {
    const breach_idx i = rows[q];
    double s = 0;
    for (breach_idx k = rp[i]; k < rp[i + 1]; k++) s += val[k] * x[col[k]];
    y[i] = s;
  }
}

/* z = M^-1 r on the given rows: M the last Cholesky factor of A (every
 * row), one multigrid V-cycle (the free rows) or the diagonal of A. */
static int precondition(struct fluid *f, enum fluid_pressure_solver kind,
                        const double *r, double *z, const breach_idx *rows,
                        breach_idx nr)
{
  if (kind == FLUID_PRESSURE_CHOLESKY)
    return breach_solver_solve(f->solver, r, z);
  if (kind == FLUID_PRESSURE_AMG)
    return fluid_amg_apply(f->amg, r, z, f->dfix, rows, nr, f->e.diag);
  const double *diag = f->A->val;
  for (breach_idx k = 0; k < nr; k++) {
    const breach_idx i = rows[k];
    z[i] = r[i] / diag[f->e.diag[i]];
  }
  return BREACH_OK;
}

/* The automatic choice (docs/theory-fluid.md, "Pressure solvers", has
 * the measurements behind the numbers).  The wet set is "moving" when
 * more than refactor_iterations rows differ between the start and the end of
 * the last window of AUTO_WINDOW accepted steps; before a window is
 * complete, a run with a free surface counts as moving and one without as
 * static.  A kept Cholesky factor needs about one more iteration per row
 * that differs from the set it was built on, and is refactorised past
 * refactor_iterations (default 20): a wet set that moves fewer rows than that in
 * a window keeps it for the window or longer.  The dam breaks' fronts
 * move 76 to 110 rows per window in 2D (a/10, a/20) and 36 to 102 in 3D
 * (a/4, a/8) and refactorise every 3 to 4 steps; the seepage face of dam
 * B1 changes 2.4 rows a step, but back and forth: it moves 5 rows per
 * window and keeps a factor for 27 steps.
 * A static wet set keeps the Cholesky factor, which then preconditions
 * in about 9 to 11 iterations, up to AUTO_CHOLESKY_MAX_ROWS free rows: in
 * 3D the factor's solves grow like n^(4/3) against multigrid's n and tie
 * at about 17 500 rows (a porous column, fully wet; multigrid 2.1 times
 * faster at 41 000); in 2D the factor was still twice as fast at 17 800
 * rows, and the limit is its memory (about 100 MB at 10^5 rows).  A
 * moving wet set, refactorising every third step or so, loses everywhere
 * (2 to 9 times slower than the others in the dam breaks): the DIC
 * iterations (which grow like 1/h) up to AUTO_AMG_MIN_ROWS free rows,
 * multigrid above (iterations flat in h).  With Jacobi (whole-array
 * vectors) the 2D dam break tied at about 1 000 wet rows and multigrid
 * was 1.5 times faster at 2 100 and 1.6 at 3 900, the 3D one tied at
 * about 1 900; DIC on the compact block takes 2.2 (2D) to 2.4 (3D) times
 * fewer iterations than Jacobi and is faster than multigrid (its setups
 * counted) by 1.65 times at 2 456 wet rows (2D, a/32) and 1.1 times at
 * 5 440 (a/48), a tie at about 6 000; in 3D only the a/8 dam break (580
 * rows, DIC 1.4 times faster than Jacobi) was measured, and the limit
 * stays Jacobi's.  (With the ledger's whole-face flux DIC moved dam B1's
 * out - in past its target; with the wet part of a face it ends within
 * it: docs/theory-fluid.md, "Pressure solvers".) */
#define AUTO_WINDOW 32           /* [steps] */
static const breach_idx AUTO_CHOLESKY_MAX_ROWS[2] = {100000, 15000}; /* 2D, 3D */
static const breach_idx AUTO_AMG_MIN_ROWS[2] = {5500, 2500};         /* 2D, 3D */
static enum fluid_pressure_solver pressure_kind(const struct fluid *f)
{
  if (f->pressure_choice != FLUID_PRESSURE_AUTO) return f->pressure_choice;
  const int d3 = f->dim == 3;
  bool moving = f->free_surface;
  if (f->wet_moved >= 0) moving = f->wet_moved > f->refactor_iterations;
  if (!moving && f->n_free <= AUTO_CHOLESKY_MAX_ROWS[d3])
    return FLUID_PRESSURE_CHOLESKY;
  return f->n_free < AUTO_AMG_MIN_ROWS[d3] ? FLUID_PRESSURE_DIC
                                            : FLUID_PRESSURE_AMG;
}

int fluid_factor(struct fluid *f)
{
  BREACH_CALL(breach_solver_factor(f->solver, f->A));
  memcpy(f->a_factored, f->A->val,
         (size_t)f->A->row_ptr[f->n] * sizeof *f->a_factored);
  f->factored = true;
  f->factor_epoch++;
  return BREACH_OK;
}

void fluid_solver_record(struct fluid *f)
{
  if (f->window_steps++ == 0) {
    memcpy(f->dfix_window, f->dfix, (size_t)f->n);
    return;
  }
  if (f->window_steps <= AUTO_WINDOW) return;
  long moved = 0;
  for (breach_idx i = 0; i < f->n; i++) moved += f->dfix[i] != f->dfix_window[i];
  f->wet_moved = moved;
  f->wet_moved_total += moved;
  f->windows++;
  f->window_steps = 1;
  memcpy(f->dfix_window, f->dfix, (size_t)f->n);
}

void fluid_solver_accept(struct fluid *f)
{
  if (f->amg) fluid_amg_accept(f->amg);
  memcpy(f->dp_accepted, f->dp_last, (size_t)f->n * sizeof *f->dp_accepted);
  f->factored_accepted = f->factored;
  if (f->factor_epoch == f->factor_epoch_accepted) return;
  memcpy(f->a_accepted, f->a_factored,
         (size_t)f->A->row_ptr[f->n] * sizeof *f->a_accepted);
  f->factor_epoch_accepted = f->factor_epoch;
}

int fluid_solver_rollback(struct fluid *f)
{
  memcpy(f->dp_last, f->dp_accepted, (size_t)f->n * sizeof *f->dp_last);
  if (f->amg) BREACH_CALL(fluid_amg_rollback(f->amg));
  if (f->factor_epoch == f->factor_epoch_accepted) return BREACH_OK;
  /* the attempt refactorised: factorise the accepted matrix again (rare:
   * a rollback after a refactorisation) */
  memcpy(f->a_factored, f->a_accepted,
         (size_t)f->A->row_ptr[f->n] * sizeof *f->a_factored);
  f->factor_epoch_accepted = ++f->factor_epoch;
  if (!f->factored_accepted) {
    f->factored = false;
    return BREACH_OK;
  }
  return fluid_factor_restore(f);
}

int fluid_factor_restore(struct fluid *f)
{
  /* factorise the kept matrix in A's place, then give A its values back */
  double *val = f->A->val;
  f->A->val = f->a_factored;
  int rc = breach_solver_factor(f->solver, f->A);
  f->A->val = val;
  f->factored = rc == BREACH_OK;
  return rc;
}

/* Keep the preconditioner of kind (factorise, or set the hierarchy up)
 * for the current A; its time and count go to the kind's counters. */
static int pressure_setup(struct fluid *f, enum fluid_pressure_solver kind)
{
  const double t0 = breach_wtime();
  int rc = kind == FLUID_PRESSURE_AMG ? fluid_amg_setup(f->amg, f->A, f->dfix)
                                      : fluid_factor(f);
  f->counts[kind].setups++;
  f->counts[kind].time_setup += breach_wtime() - t0;
  return rc;
}

/* The free block of A (the rows and columns of free_rows, A after
 * breach_csr_dirichlet, whose fixed columns in the free rows are zero)
 * into the compact jc_* arrays, with b, the diagonal (and its place in
 * the row) and dp there. */
static void jacobi_gather(struct fluid *f)
{
  const struct breach_csr *A = f->A;
  const breach_idx *rp = A->row_ptr, *col = A->col;
  const double *val = A->val;
  const breach_idx nr = f->n_free;
  for (breach_idx q = 0; q < nr; q++) f->jc_pos[f->free_rows[q]] = q;
  breach_idx nz = 0;
  for (breach_idx q = 0; q < nr; q++) {
    const breach_idx i = f->free_rows[q];
    f->jc_ptr[q] = nz;
    for (breach_idx k = rp[i]; k < rp[i + 1]; k++) {
      if (f->dfix[col[k]]) continue;
      if (col[k] == i) f->jc_dpos[q] = nz;
      f->jc_col[nz] = f->jc_pos[col[k]];
      f->jc_val[nz++] = val[k];
    }
    f->jc_diag[q] = val[f->e.diag[i]];
    f->jc_b[q] = f->b[i];
    f->jc_x[q] = f->dp[i];
  }
  f->jc_ptr[nr] = nz;
}

/* y = A x with the compact block (each row in CSR order): the kernel's
 * product on a view of it. */
static void jacobi_matvec(const struct fluid *f, const double *x, double *y)
{
  const struct breach_csr view = {.n_rows = f->n_free, .n_cols = f->n_free,
                                  .row_ptr = f->jc_ptr, .col = f->jc_col,
                                  .val = f->jc_val};
  breach_csr_matvec(&view, x, y);
}

/* The diagonal of the diagonal incomplete Cholesky factor of the
 * compact block, M = (D + L) D^-1 (D + U) with L and U the block's strict
 * triangles and d_i = a_ii - sum_{j<i} a_ij^2 / d_j (the row order of
 * free_rows), as 1 / d_i into jc_rd.  False when a d_i does not keep the
 * sign of a_ii (M would not be definite; the Laplacian of a mesh with
 * non-obtuse angles, an M-matrix, never does this). */
static bool dic_setup(struct fluid *f)
{
  const breach_idx *rp = f->jc_ptr, *col = f->jc_col, *dpos = f->jc_dpos;
  const double *val = f->jc_val;
  double *rd = f->jc_rd;
  for (breach_idx q = 0; q < f->n_free; q++) {
    double d = f->jc_diag[q];
    for (breach_idx k = rp[q]; k < dpos[q]; k++)
      d -= val[k] * val[k] * rd[col[k]];
    if (!(d * f->jc_diag[q] > 0)) return false;
    rd[q] = 1.0 / d;
  }
  return true;
}

/* The backward sweep of dic_apply, (D + U) z = D y with y in z; r . z. */
static double dic_backward(const struct fluid *f, const double *r, double *z)
{
  const breach_idx *rp = f->jc_ptr, *col = f->jc_col, *dpos = f->jc_dpos;
  const double *val = f->jc_val, *rd = f->jc_rd;
  double rz = 0;
  for (breach_idx q = f->n_free - 1; q >= 0; q--) {
    double s = 0;
    for (breach_idx k = dpos[q] + 1; k < rp[q + 1]; k++) s += val[k] * z[col[k]];
    z[q] -= rd[q] * s;
    rz += r[q] * z[q];
  }
  return rz;
}

/* z = M^-1 r with the factor of dic_setup: (D + L) y = r forward, then
 * (D + U) z = D y backward (one thread: the sweeps are sequential); with
 * r . z, summed backward, as the result. */
static double dic_apply(const struct fluid *f, const double *r, double *z)
{
  const breach_idx *rp = f->jc_ptr, *col = f->jc_col, *dpos = f->jc_dpos;
  const double *val = f->jc_val, *rd = f->jc_rd;
  const breach_idx nr = f->n_free;
  for (breach_idx q = 0; q < nr; q++) {
    double s = r[q];
    for (breach_idx k = rp[q]; k < dpos[q]; k++) s -= val[k] * z[col[k]];
    z[q] = rd[q] * s;
  }
  return dic_backward(f, r, z);
}

/* The CG of pressure_solve for the Jacobi and DIC preconditioners on the
 * compact free block.  Jacobi: the same operations in the same order as
 * on the whole arrays (a fixed column adds an exact zero to a row's
 * sum, which the compact block leaves out), hence the same iterates to
 * the last bit, on contiguous vectors and with the vector updates and dot
 * products of an iteration in one pass (each sum still in row order, one
 * thread).  DIC falls back to the diagonal for the step when its factor
 * does not exist (counted). */
static int compact_solve(struct fluid *f, enum fluid_pressure_solver kind,
                         int *iterations)
{
  const breach_idx nr = f->n_free;
  double *x = f->jc_x, *r = f->cg_r, *z = f->cg_z, *q = f->cg_p, *Aq = f->cg_q;
  const double *b = f->jc_b, *diag = f->jc_diag;
  *iterations = 0;
  jacobi_gather(f);
  double bb = 0;
  for (breach_idx k = 0; k < nr; k++) bb += b[k] * b[k];
  const double tol = f->cg_tol * (bb > 0 ? sqrt(bb) : 1.0);
  bool dic = false;
  if (kind == FLUID_PRESSURE_DIC) {
    dic = dic_setup(f);
    f->counts[kind].setups += dic;
    f->counts[kind].fallbacks += !dic;
  }
  jacobi_matvec(f, x, Aq);
  double rz = 0, rr = 0;
  for (breach_idx k = 0; k < nr; k++) r[k] = b[k] - Aq[k];
  if (dic) {
    rz = dic_apply(f, r, z);
    for (breach_idx k = 0; k < nr; k++) q[k] = z[k];
  } else {
    for (breach_idx k = 0; k < nr; k++) {
      z[k] = r[k] / diag[k];
      q[k] = z[k];
      rz += r[k] * z[k];
    }
  }
  for (breach_idx k = 0; k < nr; k++) rr += r[k] * r[k];
  int it = 0;
  while (sqrt(rr) > tol) {
    if (++it > nr)
      return BREACH_ERROR(f->ctx, BREACH_ERR_SOLVER, "%s: the %s-"
                          "preconditioned pressure iterations did not reach "
                          "the relative residual %g in %ld iterations",
                          f->name, dic ? "DIC" : "Jacobi", f->cg_tol, (long)nr);
    jacobi_matvec(f, q, Aq);
    double qAq = 0;
    for (breach_idx k = 0; k < nr; k++) qAq += q[k] * Aq[k];
    const double alpha = rz / qAq;
    double rz1 = 0;
    rr = 0;
    if (dic) {
      /* the updates with the forward sweep of dic_apply, which reads the
       * rows above only */
      const breach_idx *rp = f->jc_ptr, *col = f->jc_col, *dpos = f->jc_dpos;
      const double *val = f->jc_val, *rd = f->jc_rd;
      for (breach_idx k = 0; k < nr; k++) {
        x[k] += alpha * q[k];
        r[k] -= alpha * Aq[k];
        rr += r[k] * r[k];
        double t = r[k];
        for (breach_idx e = rp[k]; e < dpos[k]; e++) t -= val[e] * z[col[e]];
        z[k] = rd[k] * t;
      }
      rz1 = dic_backward(f, r, z);
    } else {
      for (breach_idx k = 0; k < nr; k++) {
        x[k] += alpha * q[k];
        r[k] -= alpha * Aq[k];
        z[k] = r[k] / diag[k];
        rz1 += r[k] * z[k];
        rr += r[k] * r[k];
      }
    }
    const double beta = rz1 / rz;
    for (breach_idx k = 0; k < nr; k++) q[k] = z[k] + beta * q[k];
    rz = rz1;
  }
  for (breach_idx k = 0; k < nr; k++) f->dp[f->free_rows[k]] = x[k];
  *iterations = it;
  return BREACH_OK;
}

/* A dp = b by conjugate gradients with the preconditioner `kind`,
 * starting from x (holding the Dirichlet values in its fixed rows).
 * Cholesky: the last factorisation of A, an excellent preconditioner
 * because the matrix changes little from step to step; when the
 * iterations exceed `refactor_iterations` (or on the first step) A is
 * factorised afresh and solved directly.  Multigrid: a V-cycle of the
 * kept hierarchy, set up again when it has gone stale (fluid_amg_stale).
 * Jacobi: the diagonal of A.  These two iterate at most n_free times
 * (exact arithmetic converges in n_free) on the free rows only:
 * breach_csr_dirichlet has decoupled them from the fixed rows, whose
 * residual is zero, so the iterates are those of the whole system at the
 * cost of the wet set. */
static int pressure_solve(struct fluid *f, enum fluid_pressure_solver kind,
                          int *iterations)
{
  const breach_idx n = f->n;
  const bool chol = kind == FLUID_PRESSURE_CHOLESKY;
  double *r = f->cg_r, *z = f->cg_z, *q = f->cg_p, *Aq = f->cg_q;
  *iterations = 0;
  if (chol && !f->factored) {
    BREACH_CALL(pressure_setup(f, kind));
    return breach_solver_solve(f->solver, f->b, f->dp);
  }
  if (kind == FLUID_PRESSURE_JACOBI || kind == FLUID_PRESSURE_DIC)
    return compact_solve(f, kind, iterations);
  if (kind == FLUID_PRESSURE_AMG && fluid_amg_stale(f->amg))
    BREACH_CALL(pressure_setup(f, kind));
  /* the Cholesky preconditioner (a factor of an earlier matrix with other
   * fixed rows) couples every row: iterate on all of them */
  const breach_idx *rows = chol ? f->all_rows : f->free_rows;
  const breach_idx nr = chol ? n : f->n_free;
  const double bnorm = sqrt(dot_rows(f->b, f->b, f->free_rows, f->n_free));
  matvec_rows(f->A, f->dp, Aq, rows, nr);
  for (breach_idx k = 0; k < nr; k++) r[rows[k]] = f->b[rows[k]] - Aq[rows[k]];
  const double tol = f->cg_tol * (bnorm > 0 ? bnorm : 1.0);
  BREACH_CALL(precondition(f, kind, r, z, rows, nr));
  for (breach_idx k = 0; k < nr; k++) q[rows[k]] = z[rows[k]];
  double rz = dot_rows(r, z, rows, nr);
  int it = 0;
  while (sqrt(dot_rows(r, r, rows, nr)) > tol) {
    if (chol && ++it > f->refactor_iterations) {
      BREACH_CALL(pressure_setup(f, kind));
      return breach_solver_solve(f->solver, f->b, f->dp);
    }
    if (!chol && ++it > nr)
      return BREACH_ERROR(f->ctx, BREACH_ERR_SOLVER, "%s: the %s-"
                          "preconditioned pressure iterations did not reach "
                          "the relative residual %g in %ld iterations",
                          f->name, kind == FLUID_PRESSURE_AMG ? "multigrid"
                                                              : "Jacobi",
                          f->cg_tol, (long)nr);
    matvec_rows(f->A, q, Aq, rows, nr);
    double alpha = rz / dot_rows(q, Aq, rows, nr);
    for (breach_idx k = 0; k < nr; k++) {
      const breach_idx i = rows[k];
      f->dp[i] += alpha * q[i];
      r[i] -= alpha * Aq[i];
    }
    BREACH_CALL(precondition(f, kind, r, z, rows, nr));
    double rz1 = dot_rows(r, z, rows, nr);
    for (breach_idx k = 0; k < nr; k++) {
      const breach_idx i = rows[k];
      q[i] = z[i] + rz1 / rz * q[i];
    }
    rz = rz1;
  }
  if (kind == FLUID_PRESSURE_AMG) fluid_amg_solved(f->amg, it);
  *iterations = it;
  return BREACH_OK;
}

/* The solve of this step with the kind the parameter or the automatic
 * choice gives, counted per kind. */
static int pressure_run(struct fluid *f)
{
  const enum fluid_pressure_solver kind = pressure_kind(f);
  if (kind == FLUID_PRESSURE_AMG && !f->amg) {
    const double t_start = breach_wtime();
    BREACH_CALL(fluid_amg_create(f->ctx, f->name, f->A, f->dim, &f->amg));
    f->time_amg_start = breach_wtime() - t_start;
  }
  const double t0 = breach_wtime();
  struct fluid_solver_counts *c = &f->counts[kind];
  const double setup0 = c->time_setup;
  int it = 0;
  int rc = pressure_solve(f, kind, &it);
  c->steps++;
  c->rows += (double)f->n_free;
  c->iterations += it;
  if (it > c->max_iterations) c->max_iterations = it;
  c->time_solve += breach_wtime() - t0 - (c->time_setup - setup0);
  return rc;
}

/* Pressure increment: (dt' + tau) n L dp = -rho D u* - tau n S(p),
 * dt' = dt / (1 + dt alpha), with Dirichlet rows where the pressure is
 * given.  S is the stabilising term int grad N_i . r of the momentum
 * residual per porosity r = grad p + f + (rho / n) a.grad u,
 * f = rho alpha (u - u_s) / n - rho g, at u0 (see docs/theory-fluid.md:
 * the orthogonal projection of grad p alone leaves a mass source at every
 * porosity jump, where grad p jumps too). */
FLUID_INLINE void pressure_row(struct fluid *f, const double *ustar,
                                const double *p, const double *us,
                                const double *por, double dt, breach_idx i,
                                const int d)
{
  const struct breach_mesh *m = f->mesh;
  const double *u0 = f->u0;
  double *val = f->A->val;
  if (f->layer[i] != 0) {
    /* dry: the free-surface pressure (a Dirichlet row) */
    f->dfix[i] = 1;
    f->dp[i] = f->ptarget[i] - p[i];
    f->b[i] = 0;
    return;
  }
  const double ni = por[i];
  const double wi = ni * (dt / (1.0 + dt * f->alpha[i]) + f->taup[i]);
  double ai[FLUID_MAX_DIM];
  for (int a = 0; a < d; a++) ai[a] = u0[(size_t)i * (size_t)d + (size_t)a] / ni;
  double diag = 0, div = 0, stab = 0;
  const double *ui = ustar + (size_t)i * (size_t)d;
  for (breach_idx k = m->n2n_ptr[i]; k < m->n2n_ptr[i + 1]; k++) {
    breach_idx j = m->n2n[k];
    const double *g = f->e.gij + (size_t)k * (size_t)d;
    const double *gt = f->e.gji + (size_t)k * (size_t)d;
    const double *L = f->e.lap + (size_t)k * (size_t)(d * d);
    const double rj = f->rho * f->alpha[j] / por[j];
    for (int a = 0; a < d; a++) {
      const size_t ja = (size_t)j * (size_t)d + (size_t)a;
      const size_t ia = (size_t)i * (size_t)d + (size_t)a;
      div += g[a] * (ustar[ja] - ui[a]);
      double fj = rj * (u0[ja] - us[ja]) - f->rho * f->g[a];
      double la = 0;
      for (int c = 0; c < d; c++) la += L[a * d + c] * ai[c];
      stab += gt[a] * fj + f->rho / ni * la * (u0[ja] - u0[ia]);
    }
    stab += f->e.lsc[k] * (p[j] - p[i]);
    if (j == i) continue;
    const double nj = por[j];
    const double wj = nj * (dt / (1.0 + dt * f->alpha[j]) + f->taup[j]);
    val[k] = 0.5 * (wi + wj) * f->e.lsc[k];
    diag -= val[k];
  }
  val[f->e.diag[i]] = diag;
  f->b[i] = -f->rho * div - ni * f->taup[i] * stab;
  f->dfix[i] = f->pfixed[i] || (f->pinned && i == 0);
  f->dp[i] = f->pfixed[i] ? f->pfix[i] - p[i] : 0.0;
}

static int pressure(struct fluid *f, const double *ustar, const double *p,
                    const double *us, double dt)
{
  const double *por = breach_field_data(f->f_n, 0);
  double *val = f->A->val;
#pragma omp parallel for schedule(static)
  for (breach_idx i = 0; i < f->n; i++) {
    if (f->dim == 2)
      pressure_row(f, ustar, p, us, por, dt, i, 2);
    else
      pressure_row(f, ustar, p, us, por, dt, i, 3);
  }
  /* the rows before their Dirichlet conditions give the boundary flux
   * (fluid_boundary_flux reads those of the given-pressure nodes only) */
  const breach_idx *rp = f->A->row_ptr;
  for (breach_idx i = 0; f->has_pfix && i < f->n; i++) {
    if (!f->pfixed[i]) continue;
    memcpy(f->a_full + rp[i], val + rp[i], (size_t)(rp[i + 1] - rp[i]) * sizeof *val);
    f->b_full[i] = f->b[i];
  }
  BREACH_CALL(breach_csr_dirichlet(f->ctx, f->A, f->dfix, f->dp, f->b));
  /* start from the Dirichlet values and, on the free rows, the last step's
   * increment with the Jacobi and multigrid preconditioners (a warm start;
   * the Cholesky preconditioner gains nothing from it) */
  f->n_free = 0;
  for (breach_idx i = 0; i < f->n; i++)
    if (!f->dfix[i]) f->free_rows[f->n_free++] = i;
  const bool warm = pressure_kind(f) != FLUID_PRESSURE_CHOLESKY;
  for (breach_idx i = 0; i < f->n; i++)
    f->dp[i] = f->dfix[i] ? f->b[i] : warm ? f->dp_last[i] : 0.0;
  BREACH_CALL(pressure_run(f));
  memcpy(f->dp_last, f->dp, (size_t)f->n * sizeof *f->dp_last);
  return BREACH_OK;
}

/* u = u* - dt' n / (rho m) G dp, then the boundary conditions. */
static void correct(struct fluid *f, const double *ustar, double dt, double *u)
{
  const int d = f->dim;
  const struct breach_mesh *m = f->mesh;
  const double *por = breach_field_data(f->f_n, 0);
#pragma omp parallel for schedule(static)
  for (breach_idx q = 0; q < f->n_active; q++) {
    breach_idx i = f->active[q];
    double gp[FLUID_MAX_DIM] = {0};
    for (breach_idx k = m->n2n_ptr[i]; k < m->n2n_ptr[i + 1]; k++) {
      const double *g = f->e.gij + (size_t)k * (size_t)d;
      double dpj = f->dp[m->n2n[k]] - f->dp[i];
      for (int a = 0; a < d; a++) gp[a] += g[a] * dpj;
    }
    const double c = dt / (1.0 + dt * f->alpha[i]) * por[i] /
                     (f->rho * f->e.mass[i]);
    for (int a = 0; a < d; a++) {
      size_t x = (size_t)i * (size_t)d + (size_t)a;
      u[x] = ustar[x] - c * gp[a];
    }
  }
  fluid_bc_apply(f, u);
}

/* Free-surface pressure on the dry nodes: 0, except on the first dry
 * layer, where a node takes the value that puts p = 0 on the interface
 * from the extrapolated gradient, s (grad p . nu), with s the distance
 * to the zero plane of phi in the node's cut elements and nu that
 * plane's normal (the nearest one).  phi itself is a distance only right
 * after re-distancing: a reservoir face sets phi = y - z at its nodes,
 * and next to them the dry nodes keep phi of the old surface, many
 * elements away.  With phi in place of s the ghost would grow by about
 * phi / h per step through the wet nodes' gradient (unstable once phi
 * exceeds the element size); with s <= h it stays the linear
 * continuation to p = 0 at the interface. */
static void surface_pressure(struct fluid *f, const double *phi)
{
  const struct breach_mesh *m = f->mesh;
  const int d = f->dim, nv = d + 1;
#pragma omp parallel for schedule(static)
  for (breach_idx i = 0; i < f->n; i++) {
    f->ptarget[i] = 0;
    if (f->layer[i] != 1) continue;
    double best = INFINITY, gn = 0;
    for (breach_idx e = m->n2e_ptr[i]; e < m->n2e_ptr[i + 1]; e++) {
      const breach_idx el = m->n2e[e];
      const breach_idx *v = m->elem + (size_t)el * (size_t)nv;
      bool wet = false;
      for (int k = 0; k < nv; k++) wet = wet || phi[v[k]] < 0;
      if (!wet) continue;
      double grad[(FLUID_MAX_DIM + 1) * FLUID_MAX_DIM], g[FLUID_MAX_DIM] = {0};
      breach_mesh_gradients(m, el, grad);
      for (int k = 0; k < nv; k++)
        for (int a = 0; a < d; a++)
          g[a] += phi[v[k]] * grad[(size_t)k * (size_t)d + (size_t)a];
      double len = 0, gp = 0;
      for (int a = 0; a < d; a++) {
        len += g[a] * g[a];
        gp += f->pip[(size_t)i * (size_t)d + (size_t)a] * g[a];
      }
      len = sqrt(len);
      if (!(len > 0) || phi[i] / len >= best) continue;
      best = phi[i] / len;
      gn = gp / len;
    }
    if (isfinite(best)) f->ptarget[i] = gn * best;
  }
}

int fluid_step(struct fluid *f, double t, double dt)
{
  (void)t;
  const size_t nd = (size_t)f->n * (size_t)f->dim;
  double *u = breach_field_data(f->f_u, 0);
  double *p = breach_field_data(f->f_p, 0);
  double *phi = breach_field_data(f->f_phi, 0);
  const double *phi_old = breach_field_data(f->f_phi, 1);
  const double *us = breach_field_data(f->f_us, 0);
  memcpy(f->u0, breach_field_data(f->f_u, 1), nd * sizeof *f->u0);
  memcpy(f->p0, breach_field_data(f->f_p, 1), (size_t)f->n * sizeof *f->p0);

  /* 1. extrapolate from the wet set of phi^n */
  int rc = porous_update(f, f->u0, us);
  BREACH_CALL(rc);
  if (f->free_surface) {
    breach_timer_start(f->t_extra);
    fluid_layers(f, phi_old);
    /* the inlets' velocities of phi^n, as the last step left them (and
     * as a restart or a retry finds them) */
    fluid_bc_discharge(f, phi_old);
    step_prepare(f, f->u0, f->p0, dt);
    fluid_extrapolate(f, phi_old, f->u0, f->p0, f->pip);
    fluid_bc_apply_dry(f, f->u0);
    breach_timer_stop(f->t_extra);

    /* 2. convect phi; 3. re-distance every few steps */
    breach_timer_start(f->t_ls);
    fluid_levelset_convect(f, f->u0, phi_old, phi, dt);
    breach_timer_stop(f->t_ls);
    if (f->redistance_every > 0 &&
        (f->steps + 1) % f->redistance_every == 0) {
      breach_timer_start(f->t_redist);
      fluid_redistance(f, phi);
      breach_timer_stop(f->t_redist);
    }
    fluid_bc_level_set(f, f->u0, phi);
    /* this step's boundary flux is known after its pressure step only:
     * the last step's stands in for it */
    if (f->conserve_volume && f->n_active > 0) {
      breach_timer_start(f->t_vol);
      if (f->local_volume) fluid_volume_local(f, f->u0, phi_old, phi, dt);
      fluid_volume_correct(f, f->u0, phi, f->stored0 + f->inflow - f->outflow +
                                       (f->rate_in - f->rate_out) * dt);
      breach_timer_stop(f->t_vol);
    }
    fluid_layers(f, phi);
    /* the inlets' velocities of phi^{n+1}, on their dry nodes too (the
     * momentum sets the wet ones), so that the step's flux through them
     * is the discharge */
    fluid_bc_discharge(f, phi);
    fluid_bc_inlets(f, f->u0);
  }

  /* 4. momentum on the new wet set, dry band nodes keep the extrapolation */
  breach_timer_start(f->t_mom);
  step_prepare(f, f->u0, f->p0, dt);
  wall_friction(f, f->u0, phi);
  memcpy(u, f->u0, nd * sizeof *u);
  momentum(f, f->p0, us, dt, u);
  breach_timer_stop(f->t_mom);

  /* 5. free-surface pressure; 6. pressure increment */
  breach_timer_start(f->t_pres);
  surface_pressure(f, phi);
  f->pinned = !f->has_pfix && f->n_active == f->n;
  rc = pressure(f, u, f->p0, us, dt);
  breach_timer_stop(f->t_pres);
  BREACH_CALL(rc);

  /* 7. correction */
  memcpy(f->uk, u, nd * sizeof *f->uk);
  correct(f, f->uk, dt, u);
  fluid_boundary_flux(f, f->uk);
  for (breach_idx i = 0; i < f->n; i++) p[i] = f->p0[i] + f->dp[i];
  return BREACH_OK;
}

int fluid_solver_save(const struct fluid *f, breach_checkpoint *cp)
{
  const long history[4] = {f->window_steps, f->wet_moved,
                           f->wet_moved_total, f->windows};
  BREACH_CALL(breach_checkpoint_put(cp, "wet_history", history,
                                    sizeof history));
  BREACH_CALL(breach_checkpoint_put(cp, "wet_window", f->dfix_window,
                                    (size_t)f->n));
  const int kept = f->amg && fluid_amg_ready(f->amg);
  BREACH_CALL(breach_checkpoint_put(cp, "amg_kept", &kept, sizeof kept));
  return kept ? fluid_amg_save(f->amg, cp) : BREACH_OK;
}

int fluid_solver_load(struct fluid *f, breach_checkpoint *cp)
{
  long history[4];
  size_t bytes = sizeof history;
  BREACH_CALL(breach_checkpoint_get(cp, "wet_history", history, &bytes));
  f->window_steps = history[0];
  f->wet_moved = history[1];
  f->wet_moved_total = history[2];
  f->windows = history[3];
  bytes = (size_t)f->n;
  BREACH_CALL(breach_checkpoint_get(cp, "wet_window", f->dfix_window, &bytes));
  int kept = 0;
  bytes = sizeof kept;
  BREACH_CALL(breach_checkpoint_get(cp, "amg_kept", &kept, &bytes));
  if (!kept) {
    if (f->amg) fluid_amg_forget(f->amg);
    return BREACH_OK;
  }
  if (!f->amg)
    BREACH_CALL(fluid_amg_create(f->ctx, f->name, f->A, f->dim, &f->amg));
  return fluid_amg_load(f->amg, cp);
}

static const char *const KIND_NAMES[FLUID_PRESSURE_KINDS] = {
    "cholesky", "jacobi", "amg", "dic"};

void fluid_solver_report(const struct fluid *f)
{
  const char *choice = f->pressure_choice == FLUID_PRESSURE_AUTO
                           ? "auto" : KIND_NAMES[f->pressure_choice];
  for (int k = 0; k < FLUID_PRESSURE_KINDS; k++) {
    const struct fluid_solver_counts *c = &f->counts[k];
    if (c->steps == 0) continue;
    char setup[160];
    if (k == FLUID_PRESSURE_CHOLESKY) {
      snprintf(setup, sizeof setup, "%ld factorisations %.3f s", c->setups,
               c->time_setup);
    } else if (k == FLUID_PRESSURE_AMG) {
      struct fluid_amg_stats st;
      fluid_amg_get_stats(f->amg, &st);
      snprintf(setup, sizeof setup, "MPI and hypre start %.3f s, %ld "
               "multigrid setups %.3f s (%d levels), %ld V-cycles %.3f s",
               f->time_amg_start, c->setups, c->time_setup, st.levels,
               st.cycles, st.time_cycles);
    } else if (k == FLUID_PRESSURE_DIC) {
      snprintf(setup, sizeof setup, "%ld factors (in the solves), %ld steps "
               "on the diagonal", c->setups, c->fallbacks);
    } else {
      snprintf(setup, sizeof setup, "no setup");
    }
    breach_log(f->ctx, BREACH_LOG_INFO, f->name, "pressure (%s): %s in %ld "
               "steps, CG iterations %ld (mean %.2f, max %ld); %s, solves "
               "%.3f s; %.0f wet rows on average", choice, KIND_NAMES[k],
               c->steps, c->iterations,
               (double)c->iterations / (double)c->steps, c->max_iterations,
               setup, c->time_solve, c->rows / (double)c->steps);
  }
  if (f->windows > 0)
    breach_log(f->ctx, BREACH_LOG_INFO, f->name, "pressure: the wet set "
               "moved %.1f rows per %d steps (mean of %ld windows)",
               (double)f->wet_moved_total / (double)f->windows, AUTO_WINDOW,
               f->windows);
}
