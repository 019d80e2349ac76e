/* Direct solvers: 2D Poisson on a structured grid against a known solution
 * with CHOLMOD, KLU, UMFPACK and LDL; one symbolic analysis over many numeric
 * factorisations; singular and indefinite matrices give clear errors. */
#include "ctx.h"
#include "test.h"

#include <stdlib.h>
#include <string.h>

enum { NX = 23, NY = 17, N = NX * NY };

/* [1] relative solution error accepted from a direct solve of a matrix with
 * condition number ~1e3: many orders above round-off, far below any bug */
#define SOLVE_REL_TOL 1e-10

/* 5-point grid graph with self loops, sorted. */
static void grid_graph(breach_idx *ptr, breach_idx *adj)
{
  breach_idx k = 0;
  ptr[0] = 0;
  for (int j = 0; j < NY; j++)
    for (int i = 0; i < NX; i++) {
      int node = j * NX + i;
      if (j > 0) adj[k++] = node - NX;
      if (i > 0) adj[k++] = node - 1;
      adj[k++] = node;
      if (i < NX - 1) adj[k++] = node + 1;
      if (j < NY - 1) adj[k++] = node + NX;
      ptr[node + 1] = k;
    }
}

/* -Laplace with Dirichlet outside the grid, plus `shift` on the diagonal;
 * `asym` adds a skew part (an upwinded convection) for the LU solvers. */
static void fill_poisson(struct breach_csr *A, double shift, double asym)
{
  for (breach_idx r = 0; r < A->n_rows; r++)
    for (breach_idx k = A->row_ptr[r]; k < A->row_ptr[r + 1]; k++) {
      breach_idx c = A->col[k];
      A->val[k] = c == r ? 4.0 + shift : c == r - 1 ? -1.0 - asym : -1.0;
    }
}

static double solve_error(breach_ctx *ctx, breach_solver *s,
                          const struct breach_csr *A, bool alias)
{
  static double xe[N], b[N], x[N];
  for (int k = 0; k < N; k++) {
    int i = k % NX, j = k / NX;
    xe[k] = sin(0.3 * i) * cos(0.2 * j) + 0.01 * i * j;
  }
  breach_csr_matvec(A, xe, b);
  if (alias) {
    T_OK(ctx, breach_solver_solve(s, b, b));
    memcpy(x, b, sizeof x);
  } else {
    T_OK(ctx, breach_solver_solve(s, b, x));
  }
  double err = 0, ref = 0;
  for (int k = 0; k < N; k++) {
    err = fmax(err, fabs(x[k] - xe[k]));
    ref = fmax(ref, fabs(xe[k]));
  }
  return err / ref;
}

static void test_kind(breach_ctx *ctx, enum breach_solver_kind kind,
                      const char *name, double asym)
{
  static breach_idx ptr[N + 1], adj[5 * N];
  grid_graph(ptr, adj);
  struct breach_csr *A = NULL;
  T_OK(ctx, breach_csr_create_from_graph(ctx, N, ptr, adj, 1, &A));
  fill_poisson(A, 0.0, asym);
  breach_solver *s = NULL;
  T_OK(ctx, breach_solver_create(ctx, kind, A, &s));
  T_ERR(ctx, breach_solver_solve(s, A->val, A->val), BREACH_ERR_ARG,
        "solve without a successful factorisation");

  double worst = 0;
  for (int it = 0; it < 4; it++) {
    fill_poisson(A, 0.5 * it, asym * (1 + it));
    T_OK(ctx, breach_solver_factor(s, A));
    worst = fmax(worst, solve_error(ctx, s, A, it % 2 == 1));
  }
  T_CHECK_MSG(worst < SOLVE_REL_TOL, "%s: relative error %g", name, worst);
  struct breach_solver_stats st;
  breach_solver_get_stats(s, &st);
  T_CHECK(st.symbolic == 1 && st.numeric == 4 && st.solves == 4);
  T_CHECK(st.time_symbolic >= 0 && st.time_numeric >= 0 &&
          st.time_solve >= 0);
  printf("%s: %d unknowns, max relative error %.2e, symbolic %.2e s, "
         "numeric %.2e s (4), solve %.2e s (4)\n",
         name, N, worst, st.time_symbolic, st.time_numeric, st.time_solve);

  /* a different pattern is refused */
  struct breach_csr smaller = *A;
  smaller.n_rows = smaller.n_cols = N - 1;
  T_ERR(ctx, breach_solver_factor(s, &smaller), BREACH_ERR_ARG,
        "pattern changed");

  /* singular (a zero row and column) or, for CHOLMOD, indefinite */
  const breach_idx bad = 17;
  if (kind == BREACH_SOLVER_CHOLMOD) {
    A->val[breach_csr_find(A, bad, bad)] = -4.0;
    T_ERR(ctx, breach_solver_factor(s, A), BREACH_ERR_SOLVER,
          "CHOLMOD: matrix not positive definite at column 17");
  } else {
    for (breach_idx r = 0; r < A->n_rows; r++)
      for (breach_idx k = A->row_ptr[r]; k < A->row_ptr[r + 1]; k++)
        if (r == bad || A->col[k] == bad) A->val[k] = 0.0;
    T_ERR(ctx, breach_solver_factor(s, A), BREACH_ERR_SOLVER,
          kind == BREACH_SOLVER_KLU   ? "KLU: singular matrix at column 17"
          : kind == BREACH_SOLVER_LDL ? "LDL: zero pivot at column 17"
                                      : "UMFPACK: singular matrix (status 1)");
  }
  T_ERR(ctx, breach_solver_solve(s, A->val, A->val), BREACH_ERR_ARG,
        "without a successful factorisation");
  /* and recovers with good values */
  fill_poisson(A, 0.0, asym);
  T_OK(ctx, breach_solver_factor(s, A));
  T_CHECK(solve_error(ctx, s, A, false) < SOLVE_REL_TOL);
  breach_solver_get_stats(s, &st);
  T_CHECK(st.symbolic == 1);
  breach_solver_destroy(&s);
  T_CHECK(s == NULL);
  breach_csr_destroy(&A);
}

/* KLU refactorisation keeps the old pivot order; values that make that
 * order unstable must trigger a fresh pivoting factorisation. */
static void test_klu_repivot(breach_ctx *ctx)
{
  static const breach_idx ptr[] = {0, 2, 4}, adj[] = {0, 1, 0, 1};
  struct breach_csr *A = NULL;
  T_OK(ctx, breach_csr_create_from_graph(ctx, 2, ptr, adj, 1, &A));
  double good[4] = {1.0, 0.1, 0.1, 1.0}, bad[4] = {1e-14, 1.0, 1.0, 1.0};
  memcpy(A->val, good, sizeof good);
  breach_solver *s = NULL;
  T_OK(ctx, breach_solver_create(ctx, BREACH_SOLVER_KLU, A, &s));
  T_OK(ctx, breach_solver_factor(s, A));
  memcpy(A->val, bad, sizeof bad);
  T_OK(ctx, breach_solver_factor(s, A));
  /* with the old pivot 1e-14 the first unknown loses ~14 digits */
  const double xe[2] = {0.3, 0.7};
  double b[2], x[2];
  breach_csr_matvec(A, xe, b);
  T_OK(ctx, breach_solver_solve(s, b, x));
  T_CLOSE(x[0], xe[0], 1e-12);
  T_CLOSE(x[1], xe[1], 1e-12);
  breach_solver_destroy(&s);
  breach_csr_destroy(&A);
}

/* LDL: a symmetric quasi-definite matrix [H B; B^T -C] (H, C positive
 * definite) factorises without pivoting; a zero row and column is a zero
 * pivot, named by column. */
static void test_ldl(breach_ctx *ctx)
{
  static const breach_idx ptr[] = {0, 4, 8, 12, 16};
  static const breach_idx adj[] = {0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3};
  const double M[16] = {4, 1, 1, 2, 1, 3, 0, 1, 1, 0, -2, -0.5, 2, 1, -0.5, -1};
  struct breach_csr *A = NULL;
  T_OK(ctx, breach_csr_create_from_graph(ctx, 4, ptr, adj, 1, &A));
  memcpy(A->val, M, sizeof M);
  breach_solver *s = NULL;
  T_OK(ctx, breach_solver_create(ctx, BREACH_SOLVER_LDL, A, &s));
  T_OK(ctx, breach_solver_factor(s, A));
  const double xe[4] = {0.3, -0.7, 1.1, 0.25};
  double b[4], x[4];
  breach_csr_matvec(A, xe, b);
  T_OK(ctx, breach_solver_solve(s, b, x));
  double err = 0;
  for (int k = 0; k < 4; k++) err = fmax(err, fabs(x[k] - xe[k]));
  printf("  LDL, quasi-definite 4 x 4: largest error %.2e\n", err);
  T_CHECK(err < 1e-14);
  for (int k = 0; k < 4; k++) A->val[4 * 2 + k] = A->val[4 * k + 2] = 0.0;
  T_ERR(ctx, breach_solver_factor(s, A), BREACH_ERR_SOLVER, "LDL: zero pivot at column 2");
  breach_solver_destroy(&s);
  breach_csr_destroy(&A);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  test_kind(ctx, BREACH_SOLVER_CHOLMOD, "CHOLMOD", 0.0);
  test_kind(ctx, BREACH_SOLVER_KLU, "KLU", 0.3);
  test_kind(ctx, BREACH_SOLVER_UMFPACK, "UMFPACK", 0.3);
  test_klu_repivot(ctx);
  test_ldl(ctx);
  test_kind(ctx, BREACH_SOLVER_LDL, "LDL", 0.0);

  breach_solver *s = NULL;
  T_ERR(ctx, breach_solver_create(ctx, (enum breach_solver_kind)9, NULL, &s),
        BREACH_ERR_ARG, "unknown kind 9");
  breach_ctx_destroy(&ctx);
  return t_done("solver");
}
