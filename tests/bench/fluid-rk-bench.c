/* bench-fluid-rk: is SUNDIALS ARKODE's explicit stepper (ERKStep, fixed
 * step, the classic RK4 table) as fast as the hand-written stage loop of
 * fluid-levelset on the clear-water momentum right-hand side?  The
 * operator is the module's (edge form of convection, viscosity and the
 * OSS term, n = 1, no drag, no pressure) on the mesh of the dam break at
 * h = a/12, every node wet; both integrators call the same right-hand
 * side, so the difference is the integrator's own work.  Prints the time
 * per step of both and the largest difference of the velocities after the
 * same steps.  Run with `build/breach bench fluid-rk`. */
#include "../verify/fluid-dambreak.h"

#include <arkode/arkode_butcher.h>
#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#define RK_DIM 2
#define RK_STEPS 400            /* steps per timed run */
#define RK_REPEATS 5            /* timed runs; the fastest is reported */
#define RK_DT 1e-4              /* [s] step: CFL ~ 0.1 at 0.5 m/s, a/12 */
#define RK_NU 1e-6              /* [m^2/s] water */
#define RK_SPEED 0.5            /* [m/s] scale of the start velocity */
/* [m/s] hand loop against ARKODE after RK_STEPS steps: the two round
 * the stage update differently ((m u + c dt r) / m against u + c dt r / m),
 * and the edge sums amplify it; 1e-9 of the ~1 m/s reached */
#define RK_AGREE 1e-9

/* Edge operators of the module in 2D (see docs/theory-fluid.md). */
struct rk_op {
  breach_idx n, nnz;
  const breach_idx *ptr, *col;
  double *g, *gt, *lap, *lsc, *mass, *pic;
};

/* Position of j in the sorted row i. */
static breach_idx row_find(const struct rk_op *o, breach_idx i, breach_idx j)
{
  for (breach_idx k = o->ptr[i]; k < o->ptr[i + 1]; k++)
    if (o->col[k] == j) return k;
  return -1;
}

static int op_build(const struct breach_mesh *m, struct rk_op *o)
{
  o->n = m->n_nodes;
  o->ptr = m->n2n_ptr;
  o->col = m->n2n;
  o->nnz = m->n2n_ptr[m->n_nodes];
  const size_t nnz = (size_t)o->nnz, n = (size_t)o->n;
  o->g = calloc(nnz * RK_DIM, sizeof *o->g);
  o->gt = calloc(nnz * RK_DIM, sizeof *o->gt);
  o->lap = calloc(nnz * RK_DIM * RK_DIM, sizeof *o->lap);
  o->lsc = calloc(nnz, sizeof *o->lsc);
  o->mass = calloc(n, sizeof *o->mass);
  o->pic = calloc(n * RK_DIM, sizeof *o->pic);
  if (!o->g || !o->gt || !o->lap || !o->lsc || !o->mass || !o->pic) return 1;
  for (breach_idx e = 0; e < m->n_elems; e++) {
    const breach_idx *v = m->elem + (size_t)e * 3;
    const double *x0 = m->x + (size_t)v[0] * 2, *x1 = m->x + (size_t)v[1] * 2,
                 *x2 = m->x + (size_t)v[2] * 2;
    const double det = (x1[0] - x0[0]) * (x2[1] - x0[1]) -
                       (x2[0] - x0[0]) * (x1[1] - x0[1]);
    const double area = 0.5 * fabs(det);
    /* gradients of the barycentric functions */
    double gr[3][2] = {{x1[1] - x2[1], x2[0] - x1[0]},
                       {x2[1] - x0[1], x0[0] - x2[0]},
                       {x0[1] - x1[1], x1[0] - x0[0]}};
    for (int a = 0; a < 3; a++)
      for (int c = 0; c < 2; c++) gr[a][c] /= det;
    for (int a = 0; a < 3; a++) {
      o->mass[v[a]] += area / 3;
      for (int b = 0; b < 3; b++) {
        breach_idx k = row_find(o, v[a], v[b]);
        if (k < 0) return 1;
        for (int c = 0; c < 2; c++) {
          o->g[(size_t)k * 2 + (size_t)c] += area / 3 * gr[b][c];
          o->gt[(size_t)k * 2 + (size_t)c] += area / 3 * gr[a][c];
          for (int q = 0; q < 2; q++)
            o->lap[(size_t)k * 4 + (size_t)(c * 2 + q)] += area * gr[a][c] * gr[b][q];
        }
        o->lsc[k] += area * (gr[a][0] * gr[b][0] + gr[a][1] * gr[b][1]);
      }
    }
  }
  return 0;
}

static void op_free(struct rk_op *o)
{
  free(o->g);
  free(o->gt);
  free(o->lap);
  free(o->lsc);
  free(o->mass);
  free(o->pic);
}

/* The projection a . grad U / m of the OSS term.  The module freezes it
 * over a step; here it is frozen over the whole run in both integrators,
 * because ARKODE takes the first stage of a step from the end of the
 * last one (before a per-step update could act), and the cost of one
 * projection per step is the same for both. */
static void op_project(struct rk_op *o, const double *u)
{
  for (breach_idx i = 0; i < o->n; i++) {
    const double *ui = u + (size_t)i * 2;
    double pc[2] = {0, 0};
    for (breach_idx k = o->ptr[i]; k < o->ptr[i + 1]; k++) {
      const double *g = o->g + (size_t)k * 2, *uj = u + (size_t)o->col[k] * 2;
      const double ag = ui[0] * g[0] + ui[1] * g[1];
      for (int a = 0; a < 2; a++) pc[a] += ag * (uj[a] - ui[a]);
    }
    for (int a = 0; a < 2; a++) o->pic[(size_t)i * 2 + (size_t)a] = pc[a] / o->mass[i];
  }
}

/* Momentum right-hand side m du/dt (the module's momentum_rhs for n = 1,
 * no drag, no pressure, tau from the step's start). */
static void op_rhs(const struct rk_op *o, const double *u, double *r)
{
  const double grav[2] = {0, -DB_G};
  for (breach_idx i = 0; i < o->n; i++) {
    const double *ui = u + (size_t)i * 2;
    const double tau = 1.0 / (0.1 / RK_DT);
    double conv[2] = {0, 0}, stab[2] = {0, 0};
    for (breach_idx k = o->ptr[i]; k < o->ptr[i + 1]; k++) {
      const breach_idx j = o->col[k];
      const double *g = o->g + (size_t)k * 2, *gt = o->gt + (size_t)k * 2;
      const double *L = o->lap + (size_t)k * 4;
      const double ag = ui[0] * g[0] + ui[1] * g[1];
      const double agt = ui[0] * gt[0] + ui[1] * gt[1];
      const double ala = ui[0] * (L[0] * ui[0] + L[1] * ui[1]) +
                         ui[1] * (L[2] * ui[0] + L[3] * ui[1]);
      const double visc = RK_NU * o->lsc[k];
      for (int a = 0; a < 2; a++) {
        const double du = u[(size_t)j * 2 + (size_t)a] - ui[a];
        conv[a] += (ag + visc) * du;
        stab[a] += ala * du - agt * o->pic[(size_t)j * 2 + (size_t)a];
      }
    }
    for (int a = 0; a < 2; a++)
      r[(size_t)i * 2 + (size_t)a] = o->mass[i] * grav[a] - conv[a] - tau * stab[a];
  }
}

/* One step of the module's hand loop: stages U = U0 + c dt r / m, the
 * weighted sum accumulated on the way. */
static void hand_step(struct rk_op *o, double *u, double *uk, double *acc,
                      double *r)
{
  static const double c[3] = {0.5, 0.5, 1.0};
  static const double w[4] = {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6};
  const size_t nd = (size_t)o->n * 2;
  memcpy(uk, u, nd * sizeof *uk);
  memset(acc, 0, nd * sizeof *acc);
  for (int s = 0; s < 4; s++) {
    op_rhs(o, uk, r);
    for (size_t x = 0; x < nd; x++) acc[x] += w[s] * r[x];
    if (s < 3)
      for (size_t x = 0; x < nd; x++)
        uk[x] = (o->mass[x / 2] * u[x] + c[s] * RK_DT * r[x]) / o->mass[x / 2];
  }
  for (size_t x = 0; x < nd; x++)
    u[x] = (o->mass[x / 2] * u[x] + RK_DT * acc[x]) / o->mass[x / 2];
}

/* ARKODE's right-hand side du/dt = r / m. */
static int ark_rhs(realtype t, N_Vector y, N_Vector ydot, void *data)
{
  (void)t;
  const struct rk_op *o = data;
  double *r = N_VGetArrayPointer(ydot);
  op_rhs(o, N_VGetArrayPointer(y), r);
  for (size_t x = 0; x < (size_t)o->n * 2; x++) r[x] /= o->mass[x / 2];
  return 0;
}

/* The start velocity: a smooth field of speed RK_SPEED. */
static void start_velocity(const struct breach_mesh *m, double *u)
{
  for (breach_idx i = 0; i < m->n_nodes; i++) {
    const double *x = m->x + (size_t)i * 2;
    u[(size_t)i * 2] = RK_SPEED * sin(x[0] / DB_A) * cos(x[1] / DB_A);
    u[(size_t)i * 2 + 1] = -RK_SPEED * cos(x[0] / DB_A) * sin(x[1] / DB_A);
  }
}

static void bench_rk(const struct breach_mesh *m)
{
  struct rk_op o = {0};
  T_CHECK(op_build(m, &o) == 0);
  const size_t nd = (size_t)o.n * 2;
  double *u = calloc(nd, sizeof *u), *uk = calloc(nd, sizeof *uk),
         *acc = calloc(nd, sizeof *acc), *r = calloc(nd, sizeof *r);
  T_CHECK(u && uk && acc && r);
  SUNContext sun = NULL;
  T_CHECK(SUNContext_Create(NULL, &sun) == 0);
  N_Vector y = N_VNew_Serial((sunindextype)nd, sun);
  /* the classic RK4 table (ARKODE has no built-in one) */
  const realtype A[16] = {0, 0, 0, 0, 0.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 1, 0};
  const realtype b[4] = {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6};
  const realtype c[4] = {0, 0.5, 0.5, 1};
  ARKodeButcherTable tab = ARKodeButcherTable_Create(4, 4, 0, (realtype *)c,
                                                     (realtype *)A,
                                                     (realtype *)b, NULL);
  T_CHECK(y && tab);
  double best_hand = INFINITY, best_ark = INFINITY, diff = 0;
  for (int rep = 0; rep < RK_REPEATS; rep++) {
    start_velocity(m, u);
    op_project(&o, u);
    double t0 = breach_wtime();
    for (int s = 0; s < RK_STEPS; s++) hand_step(&o, u, uk, acc, r);
    best_hand = fmin(best_hand, (breach_wtime() - t0) / RK_STEPS);

    start_velocity(m, N_VGetArrayPointer(y));
    op_project(&o, N_VGetArrayPointer(y));
    t0 = breach_wtime();
    void *ark = ERKStepCreate(ark_rhs, 0.0, y, sun);
    T_CHECK(ark != NULL);
    T_CHECK(ERKStepSetUserData(ark, &o) == 0);
    T_CHECK(ERKStepSetTable(ark, tab) == 0);
    T_CHECK(ERKStepSetFixedStep(ark, RK_DT) == 0);
    T_CHECK(ERKStepSetMaxNumSteps(ark, 2 * RK_STEPS) == 0);
    realtype t = 0;
    for (int s = 0; s < RK_STEPS; s++)
      T_CHECK(ERKStepEvolve(ark, (s + 1) * RK_DT, y, &t, ARK_ONE_STEP) >= 0);
    best_ark = fmin(best_ark, (breach_wtime() - t0) / RK_STEPS);
    ERKStepFree(&ark);
    const double *ya = N_VGetArrayPointer(y);
    diff = 0;
    for (size_t x = 0; x < nd; x++) diff = fmax(diff, fabs(ya[x] - u[x]));
  }
  printf("\nclear-water momentum, %ld nodes (dam-break mesh a/12), %d steps "
         "of %g s, fastest of %d runs, one thread\n", (long)o.n, RK_STEPS,
         RK_DT, RK_REPEATS);
  printf("%24s %14s %10s\n", "integrator", "time/step [us]", "vs hand");
  printf("%24s %14.1f %9.2fx\n", "hand loop (module)", 1e6 * best_hand, 1.0);
  printf("%24s %14.1f %9.2fx\n", "ARKODE ERKStep, RK4", 1e6 * best_ark,
         best_ark / best_hand);
  printf("largest velocity difference after %d steps: %.3g m/s (round-off, "
         "below %g)\n", RK_STEPS, diff, RK_AGREE);
  T_CHECK(diff < RK_AGREE);
  ARKodeButcherTable_Free(tab);
  N_VDestroy(y);
  SUNContext_Free(&sun);
  free(u);
  free(uk);
  free(acc);
  free(r);
  op_free(&o);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  /* the dam-break mesh at a/12, from a run of one short step */
  const struct db_case c = {12, "wall_law", ""};
  char text[8192], name[96];
  dambreak_scene(&c, text, sizeof text, name, sizeof name);
  char *end = strstr(text, "end: 0.19");
  T_CHECK(end != NULL);
  if (end) memcpy(end, "end: 1e-5", 9);
  breach_run *run = fluid_run(ctx, "rk-mesh", text);
  T_CHECK(run != NULL);
  if (run) {
    bench_rk(run->mesh);
    breach_run_destroy(&run);
  }
  breach_ctx_destroy(&ctx);
  return t_done("bench/fluid-rk");
}
