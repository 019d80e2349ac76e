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

double fluid_dt_limit(const struct fluid *f, const double *u, double cfl)
{
  const int d = f->dim;
  const double *por = breach_field_data(f->f_n, 0);
  double dt = INFINITY;
  for (breach_idx q = 0; q < f->n_band; q++) {
    breach_idx i = f->band[q];
    double s = 0;
    for (int a = 0; a < d; a++) s += u[(size_t)i * (size_t)d + (size_t)a] * u[(size_t)i * (size_t)d + (size_t)a];
    double h = f->e.hmin[i];
    double rate = 2.0 * sqrt(s) / (por[i] * h) + 4.0 * f->nu / (h * h);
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
      char pt[FLUID_POINT_BYTES];
      return BREACH_ERROR(f->ctx, rc, "%s: %s; the point is node %ld at %s",
                          f->name, why, (long)i,
                          fluid_point_text(pt, f->mesh->x + (size_t)i * (size_t)d, d));
    }
    return BREACH_ERROR(f->ctx, rc, "%s: %s", f->name, why);
  }
  for (breach_idx q = 0; q < f->n_porous; q++)
    f->alpha[f->porous[q]] = f->por_n[q] * f->por_sec[q] / f->rho;
  return BREACH_OK;
}

/* Stabilisation times and the projections a.grad U and grad p at u, p. */
static void step_prepare(struct fluid *f, const double *u, const double *p,
                         double dt)
{
  const int d = f->dim;
  const struct breach_mesh *m = f->mesh;
  const double *por = breach_field_data(f->f_n, 0);
#pragma omp parallel for schedule(static)
  for (breach_idx q = 0; q < f->n_active; q++) {
    breach_idx i = f->active[q];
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
}

/* Momentum right-hand side without the implicit drag on u, per unit
 * density: gravity, drag towards u_s, pressure of the previous step,
 * convection with a = u/n, viscosity and OSS stabilisation. */
static void momentum_rhs(const struct fluid *f, const double *u,
                         const double *p, const double *us, double *rhs)
{
  const int d = f->dim;
  const struct breach_mesh *m = f->mesh;
  const double *por = breach_field_data(f->f_n, 0);
#pragma omp parallel for schedule(static)
  for (breach_idx q = 0; q < f->n_active; q++) {
    breach_idx i = f->active[q];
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
      const double *gt = f->e.gji + (size_t)k * (size_t)d;
      const double *L = f->e.lap + (size_t)k * (size_t)(d * d);
      double ag = 0, agt = 0, ala = 0;
      for (int a = 0; a < d; a++) {
        ag += ai[a] * g[a];
        agt += ai[a] * gt[a];
        for (int c = 0; c < d; c++) ala += ai[a] * L[a * d + c] * ai[c];
      }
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
}

/* u = (m u0 + c dt r) / (m (1 + c dt alpha)) on the active nodes. */
static void rk_update(const struct fluid *f, const double *u0, const double *r,
                      double cdt, double *u)
{
  const int d = f->dim;
#pragma omp parallel for schedule(static)
  for (breach_idx q = 0; q < f->n_active; q++) {
    breach_idx i = f->active[q];
    const double mi = f->e.mass[i], den = mi * (1.0 + cdt * f->alpha[i]);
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

/* Sum of x_i y_i in index order (the same for any thread count). */
static double dot(const double *x, const double *y, breach_idx n)
{
  double s = 0;
  for (breach_idx i = 0; i < n; i++) s += x[i] * y[i];
  return s;
}

/* A dp = b by conjugate gradients preconditioned with the last Cholesky
 * factorisation: the matrix changes little from step to step, so a stale
 * factor is an excellent preconditioner and a solve costs far less than a
 * factorisation.  When the iterations exceed `refactor_iterations` (or on
 * the first step) the matrix is factorised afresh and solved directly. */
static int pressure_solve(struct fluid *f)
{
  const breach_idx n = f->n;
  double *r = f->cg_r, *z = f->cg_z, *q = f->cg_p, *Aq = f->cg_q;
  if (!f->factored) {
    BREACH_CALL(breach_solver_factor(f->solver, f->A));
    f->factored = true;
    return breach_solver_solve(f->solver, f->b, f->dp);
  }
  /* start from the Dirichlet values already in b (fixed rows) and 0 */
  for (breach_idx i = 0; i < n; i++) f->dp[i] = f->dfix[i] ? f->b[i] : 0;
  breach_csr_matvec(f->A, f->dp, Aq);
  for (breach_idx i = 0; i < n; i++) r[i] = f->b[i] - Aq[i];
  const double bnorm = sqrt(dot(f->b, f->b, n));
  const double tol = f->cg_tol * (bnorm > 0 ? bnorm : 1.0);
  BREACH_CALL(breach_solver_solve(f->solver, r, z));
  memcpy(q, z, (size_t)n * sizeof *q);
  double rz = dot(r, z, n);
  int it = 0;
  while (sqrt(dot(r, r, n)) > tol) {
    if (++it > f->refactor_iterations) {
      f->refactors++;
      BREACH_CALL(breach_solver_factor(f->solver, f->A));
      return breach_solver_solve(f->solver, f->b, f->dp);
    }
    breach_csr_matvec(f->A, q, Aq);
    double alpha = rz / dot(q, Aq, n);
    for (breach_idx i = 0; i < n; i++) {
      f->dp[i] += alpha * q[i];
      r[i] -= alpha * Aq[i];
    }
    BREACH_CALL(breach_solver_solve(f->solver, r, z));
    double rz1 = dot(r, z, n);
    for (breach_idx i = 0; i < n; i++) q[i] = z[i] + rz1 / rz * q[i];
    rz = rz1;
  }
  f->cg_iterations += it;
  return BREACH_OK;
}

/* Pressure increment: (dt' + tau) n L dp = -rho D u* - tau n S(p),
 * dt' = dt / (1 + dt alpha), with Dirichlet rows where the pressure is
 * given.  S is the stabilising term int grad N_i . r of the momentum
 * residual per porosity r = grad p + f + (rho / n) a.grad u,
 * f = rho alpha (u - u_s) / n - rho g, at u0 (see docs/theory-fluid.md:
 * the orthogonal projection of grad p alone leaves a mass source at every
 * porosity jump, where grad p jumps too). */
static int pressure(struct fluid *f, const double *ustar, const double *p,
                    const double *us, double dt)
{
  const int d = f->dim;
  const struct breach_mesh *m = f->mesh;
  const double *por = breach_field_data(f->f_n, 0);
  const double *u0 = f->u0;
  double *val = f->A->val;
#pragma omp parallel for schedule(static)
  for (breach_idx i = 0; i < f->n; i++) {
    if (f->layer[i] != 0) {
      /* dry: the free-surface pressure (a Dirichlet row) */
      f->dfix[i] = 1;
      f->dp[i] = f->ptarget[i] - p[i];
      f->b[i] = 0;
      continue;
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
  BREACH_CALL(breach_csr_dirichlet(f->ctx, f->A, f->dfix, f->dp, f->b));
  return pressure_solve(f);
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

/* Free-surface pressure on the dry nodes: on the first dry layer the
 * value that puts p = 0 on the interface, (grad p . grad phi / |grad phi|)
 * phi, from the extrapolated gradient; 0 further out. */
static void surface_pressure(struct fluid *f, const double *phi)
{
  const struct breach_mesh *m = f->mesh;
  const int d = f->dim;
#pragma omp parallel for schedule(static)
  for (breach_idx i = 0; i < f->n; i++) {
    f->ptarget[i] = 0;
    if (f->layer[i] != 1) continue;
    double gphi[FLUID_MAX_DIM] = {0}, len = 0, gn = 0;
    for (breach_idx k = m->n2n_ptr[i]; k < m->n2n_ptr[i + 1]; k++) {
      const double *g = f->e.gij + (size_t)k * (size_t)d;
      for (int a = 0; a < d; a++) gphi[a] += g[a] * (phi[m->n2n[k]] - phi[i]);
    }
    for (int a = 0; a < d; a++) len += gphi[a] * gphi[a];
    len = sqrt(len);
    if (len <= 0) continue;
    for (int a = 0; a < d; a++)
      gn += f->pip[(size_t)i * (size_t)d + (size_t)a] * gphi[a] / len;
    f->ptarget[i] = gn * phi[i];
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
    step_prepare(f, f->u0, f->p0, dt);
    fluid_extrapolate(f, f->u0, f->p0, f->pip);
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
    if (f->conserve_volume && f->n_active > 0) {
      double in, out;
      fluid_boundary_flux(f, f->u0, &in, &out);
      fluid_volume_correct(f, phi, f->stored0 + f->inflow - f->outflow +
                                       (in - out) * dt);
    }
    fluid_layers(f, phi);
  }

  /* 4. momentum on the new wet set, dry band nodes keep the extrapolation */
  breach_timer_start(f->t_mom);
  step_prepare(f, f->u0, f->p0, dt);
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
  for (breach_idx i = 0; i < f->n; i++) p[i] = f->p0[i] + f->dp[i];
  return BREACH_OK;
}
