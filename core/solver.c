/* Direct sparse solvers over SuiteSparse: CHOLMOD, KLU, UMFPACK; LDL is
 * CHOLMOD's simplicial LDL^T, which exists without pivoting for any
 * symmetric quasi-definite matrix in any symmetric order (Vanderbei 1995),
 * so the fill-reducing order of the analysis stays valid for every value.
 *
 * The symbolic analysis is done once on the pattern; factor only refreshes
 * the numeric factorisation.  No matrix is copied: a CSR matrix is the CSC
 * matrix of its transpose, so
 * - CHOLMOD reads our arrays as the CSC of A^T = A (symmetric) and uses the
 *   upper triangle of that view (stype 1), ignoring the rest;
 * - KLU and UMFPACK factorise A^T and solve with the transposed system,
 *   (A^T)^T x = A x = b.
 * Library errors are turned into one-line messages at this boundary, with
 * the library's status code kept. */
#include "ctx.h"

#include <stdlib.h>
#include <string.h>

#include <cholmod.h>
#include <klu.h>
#include <umfpack.h>

/* [1] KLU refactorisation keeps the pivot order of the last full
 * factorisation; when the crude reciprocal condition number (min/max pivot)
 * falls by more than this factor the old order no longer suits the values,
 * and the next factorisation pivots afresh. */
#define KLU_REPIVOT_RCOND_DROP 1e-3

struct breach_solver {
  breach_ctx *ctx;
  enum breach_solver_kind kind;
  breach_idx n;
  breach_idx nnz;
  bool factored;
  struct breach_solver_stats stats;

  /* CHOLMOD */
  cholmod_common cm;
  bool cm_started;
  cholmod_sparse cm_A;     /* header over the caller's arrays */
  cholmod_dense cm_B;      /* header over the right-hand side */
  cholmod_factor *cm_L;
  cholmod_dense *cm_X, *cm_Y, *cm_E; /* kept between solves */

  /* KLU */
  klu_common klu;
  klu_symbolic *klu_sym;
  klu_numeric *klu_num;
  double klu_rcond_full;   /* rcond after the last pivoting factorisation */

  /* UMFPACK */
  double umf_control[UMFPACK_CONTROL];
  double umf_info[UMFPACK_INFO];
  void *umf_sym;
  void *umf_num;
  int *umf_wi;
  double *umf_w;
  double *umf_b;           /* copy of b: UMFPACK's x and b must not alias */
};

static const char *kind_name(enum breach_solver_kind kind)
{
  switch (kind) {
  case BREACH_SOLVER_CHOLMOD: return "CHOLMOD";
  case BREACH_SOLVER_KLU: return "KLU";
  case BREACH_SOLVER_UMFPACK: return "UMFPACK";
  case BREACH_SOLVER_LDL: return "LDL";
  }
  return "unknown";
}

/* Point the CHOLMOD header at A's arrays (A may be a different struct with
 * the same pattern from one factorisation to the next). */
static void cholmod_view(breach_solver *s, const struct breach_csr *A)
{
  cholmod_sparse *M = &s->cm_A;
  memset(M, 0, sizeof *M);
  M->nrow = M->ncol = (size_t)A->n_rows;
  M->nzmax = (size_t)A->row_ptr[A->n_rows];
  M->p = A->row_ptr;
  M->i = A->col;
  M->x = A->val;
  M->stype = 1;
  M->itype = CHOLMOD_INT;
  M->xtype = CHOLMOD_REAL;
  M->dtype = CHOLMOD_DOUBLE;
  M->sorted = 1;
  M->packed = 1;
}

static int cholmod_fail(breach_solver *s, const char *what)
{
  return BREACH_ERROR(s->ctx, BREACH_ERR_SOLVER, "CHOLMOD: %s failed "
                      "(status %d)", what, s->cm.status);
}

static int create_cholmod(breach_solver *s, const struct breach_csr *A)
{
  if (!cholmod_start(&s->cm))
    return BREACH_ERROR(s->ctx, BREACH_ERR_EXTERNAL, "CHOLMOD: cannot start");
  s->cm_started = true;
  /* errors come back through status codes and our messages, not stdout */
  s->cm.print = 0;
  s->cm.error_handler = NULL;
  /* LL' also in the simplicial case: LDL' would factor an indefinite matrix
   * without complaint, and SPD is the contract of this solver */
  s->cm.final_ll = 1;
  if (s->kind == BREACH_SOLVER_LDL) {
    /* the quasi-definite kind: LDL^T, simplicial (the supernodal method is
     * LL^T only) */
    s->cm.final_ll = 0;
    s->cm.supernodal = CHOLMOD_SIMPLICIAL;
  }
  cholmod_view(s, A);
  s->cm_L = cholmod_analyze(&s->cm_A, &s->cm);
  if (!s->cm_L) return cholmod_fail(s, "symbolic analysis");
  return BREACH_OK;
}

static int create_klu(breach_solver *s, const struct breach_csr *A)
{
  if (!klu_defaults(&s->klu))
    return BREACH_ERROR(s->ctx, BREACH_ERR_EXTERNAL, "KLU: cannot set "
                        "defaults");
  s->klu_sym = klu_analyze(A->n_rows, A->row_ptr, A->col, &s->klu);
  if (!s->klu_sym)
    return BREACH_ERROR(s->ctx, BREACH_ERR_SOLVER, "KLU: symbolic analysis "
                        "failed (status %d)", s->klu.status);
  return BREACH_OK;
}

static int create_umfpack(breach_solver *s, const struct breach_csr *A)
{
  umfpack_di_defaults(s->umf_control);
  /* Iterative refinement would read A again at solve time; the contract is
   * that a solve needs only the factorisation. */
  s->umf_control[UMFPACK_IRSTEP] = 0;
  s->umf_wi = breach_calloc(s->ctx, (size_t)s->n + 1, sizeof *s->umf_wi);
  s->umf_w = breach_calloc(s->ctx, (size_t)s->n + 1, sizeof *s->umf_w);
  s->umf_b = breach_calloc(s->ctx, (size_t)s->n + 1, sizeof *s->umf_b);
  if (!s->umf_wi || !s->umf_w || !s->umf_b) return BREACH_ERR_NOMEM;
  int st = umfpack_di_symbolic(A->n_rows, A->n_rows, A->row_ptr, A->col,
                               A->val, &s->umf_sym, s->umf_control,
                               s->umf_info);
  if (st != UMFPACK_OK)
    return BREACH_ERROR(s->ctx, BREACH_ERR_SOLVER, "UMFPACK: symbolic "
                        "analysis failed (status %d)", st);
  return BREACH_OK;
}

int breach_solver_create(breach_ctx *ctx, enum breach_solver_kind kind,
                         const struct breach_csr *A, breach_solver **solver)
{
  *solver = NULL;
  BREACH_CHECK(kind == BREACH_SOLVER_CHOLMOD || kind == BREACH_SOLVER_KLU ||
                   kind == BREACH_SOLVER_UMFPACK || kind == BREACH_SOLVER_LDL,
               ctx, BREACH_ERR_ARG, "solver: unknown kind %d", (int)kind);
  BREACH_CHECK(A && A->n_rows == A->n_cols && A->n_rows > 0, ctx,
               BREACH_ERR_ARG, "%s: matrix must be square and non-empty "
               "(%d x %d)", kind_name(kind), A ? (int)A->n_rows : 0,
               A ? (int)A->n_cols : 0);
  breach_solver *s = breach_calloc(ctx, 1, sizeof *s);
  if (!s) return BREACH_ERR_NOMEM;
  s->ctx = ctx;
  s->kind = kind;
  s->n = A->n_rows;
  s->nnz = A->row_ptr[A->n_rows];
  double t0 = breach_wtime();
  int rc = kind == BREACH_SOLVER_CHOLMOD || kind == BREACH_SOLVER_LDL
               ? create_cholmod(s, A)
           : kind == BREACH_SOLVER_KLU   ? create_klu(s, A)
                                         : create_umfpack(s, A);
  if (rc != BREACH_OK) {
    breach_solver_destroy(&s);
    return rc;
  }
  s->stats.symbolic = 1;
  s->stats.time_symbolic = breach_wtime() - t0;
  *solver = s;
  return BREACH_OK;
}

static int factor_cholmod(breach_solver *s, const struct breach_csr *A)
{
  cholmod_view(s, A);
  int ok = cholmod_factorize(&s->cm_A, s->cm_L, &s->cm);
  if (s->cm.status == CHOLMOD_NOT_POSDEF) {
    /* minor counts in the fill-reducing order; name the caller's column */
    const int *perm = s->cm_L->Perm;
    size_t k = s->cm_L->minor;
    int column = perm && k < s->cm_L->n ? perm[k] : (int)k;
    if (s->kind == BREACH_SOLVER_LDL)
      return BREACH_ERROR(s->ctx, BREACH_ERR_SOLVER, "LDL: zero pivot at "
                          "column %d (status %d): the matrix is singular or "
                          "not quasi-definite", column, s->cm.status);
    return BREACH_ERROR(s->ctx, BREACH_ERR_SOLVER, "CHOLMOD: matrix not "
                        "positive definite at column %d (status %d)", column,
                        s->cm.status);
  }
  if (!ok || s->cm.status < CHOLMOD_OK)
    return cholmod_fail(s, "numeric factorisation");
  return BREACH_OK;
}

static int klu_singular(breach_solver *s)
{
  return BREACH_ERROR(s->ctx, BREACH_ERR_SOLVER, "KLU: singular matrix at "
                      "column %d (status %d)", s->klu.singular_col,
                      s->klu.status);
}

static int klu_full_factor(breach_solver *s, const struct breach_csr *A)
{
  if (s->klu_num) klu_free_numeric(&s->klu_num, &s->klu);
  s->klu_num = klu_factor(A->row_ptr, A->col, A->val, s->klu_sym, &s->klu);
  if (!s->klu_num || s->klu.status == KLU_SINGULAR) {
    if (s->klu_num) klu_free_numeric(&s->klu_num, &s->klu);
    if (s->klu.status == KLU_SINGULAR) return klu_singular(s);
    return BREACH_ERROR(s->ctx, BREACH_ERR_SOLVER, "KLU: numeric "
                        "factorisation failed (status %d)", s->klu.status);
  }
  klu_rcond(s->klu_sym, s->klu_num, &s->klu);
  s->klu_rcond_full = s->klu.rcond;
  return BREACH_OK;
}

static int factor_klu(breach_solver *s, const struct breach_csr *A)
{
  if (!s->klu_num) return klu_full_factor(s, A);
  int ok = klu_refactor(A->row_ptr, A->col, A->val, s->klu_sym, s->klu_num,
                        &s->klu);
  if (!ok || s->klu.status == KLU_SINGULAR) {
    /* a zero pivot in the old order: pivoting afresh may still succeed */
    return klu_full_factor(s, A);
  }
  klu_rcond(s->klu_sym, s->klu_num, &s->klu);
  if (s->klu.rcond < KLU_REPIVOT_RCOND_DROP * s->klu_rcond_full)
    return klu_full_factor(s, A);
  return BREACH_OK;
}

static int factor_umfpack(breach_solver *s, const struct breach_csr *A)
{
  if (s->umf_num) umfpack_di_free_numeric(&s->umf_num);
  int st = umfpack_di_numeric(A->row_ptr, A->col, A->val, s->umf_sym,
                              &s->umf_num, s->umf_control, s->umf_info);
  if (st == UMFPACK_WARNING_singular_matrix)
    return BREACH_ERROR(s->ctx, BREACH_ERR_SOLVER, "UMFPACK: singular "
                        "matrix (status %d)", st);
  if (st != UMFPACK_OK)
    return BREACH_ERROR(s->ctx, BREACH_ERR_SOLVER, "UMFPACK: numeric "
                        "factorisation failed (status %d)", st);
  return BREACH_OK;
}

int breach_solver_factor(breach_solver *s, const struct breach_csr *A)
{
  BREACH_CHECK(A->n_rows == s->n && A->row_ptr[A->n_rows] == s->nnz, s->ctx,
               BREACH_ERR_ARG, "%s: matrix pattern changed since the "
               "analysis (%d rows, %d entries; analysed %d, %d)",
               kind_name(s->kind), (int)A->n_rows, (int)A->row_ptr[A->n_rows],
               (int)s->n, (int)s->nnz);
  double t0 = breach_wtime();
  s->factored = false;
  int rc = s->kind == BREACH_SOLVER_CHOLMOD || s->kind == BREACH_SOLVER_LDL
               ? factor_cholmod(s, A)
           : s->kind == BREACH_SOLVER_KLU   ? factor_klu(s, A)
                                            : factor_umfpack(s, A);
  s->stats.numeric++;
  s->stats.time_numeric += breach_wtime() - t0;
  s->factored = rc == BREACH_OK;
  return rc;
}

static int solve_cholmod(breach_solver *s, const double *b, double *x)
{
  cholmod_dense *B = &s->cm_B;
  memset(B, 0, sizeof *B);
  B->nrow = B->d = B->nzmax = (size_t)s->n;
  B->ncol = 1;
  B->x = (double *)b; /* read only by cholmod_solve2 */
  B->xtype = CHOLMOD_REAL;
  B->dtype = CHOLMOD_DOUBLE;
  if (!cholmod_solve2(CHOLMOD_A, s->cm_L, B, NULL, &s->cm_X, NULL, &s->cm_Y,
                      &s->cm_E, &s->cm))
    return cholmod_fail(s, "solve");
  memcpy(x, s->cm_X->x, (size_t)s->n * sizeof *x);
  return BREACH_OK;
}

static int solve_klu(breach_solver *s, const double *b, double *x)
{
  if (x != b) memcpy(x, b, (size_t)s->n * sizeof *x);
  if (!klu_tsolve(s->klu_sym, s->klu_num, s->n, 1, x, &s->klu))
    return BREACH_ERROR(s->ctx, BREACH_ERR_SOLVER, "KLU: solve failed "
                        "(status %d)", s->klu.status);
  return BREACH_OK;
}

static int solve_umfpack(breach_solver *s, const double *b, double *x)
{
  memcpy(s->umf_b, b, (size_t)s->n * sizeof *x);
  int st = umfpack_di_wsolve(UMFPACK_At, NULL, NULL, NULL, x, s->umf_b,
                             s->umf_num, s->umf_control, s->umf_info,
                             s->umf_wi, s->umf_w);
  if (st != UMFPACK_OK)
    return BREACH_ERROR(s->ctx, BREACH_ERR_SOLVER, "UMFPACK: solve failed "
                        "(status %d)", st);
  return BREACH_OK;
}

int breach_solver_solve(breach_solver *s, const double *b, double *x)
{
  BREACH_CHECK(s->factored, s->ctx, BREACH_ERR_ARG, "%s: solve without a "
               "successful factorisation", kind_name(s->kind));
  double t0 = breach_wtime();
  int rc = s->kind == BREACH_SOLVER_CHOLMOD || s->kind == BREACH_SOLVER_LDL
               ? solve_cholmod(s, b, x)
           : s->kind == BREACH_SOLVER_KLU   ? solve_klu(s, b, x)
                                            : solve_umfpack(s, b, x);
  s->stats.solves++;
  s->stats.time_solve += breach_wtime() - t0;
  return rc;
}

void breach_solver_destroy(breach_solver **solver)
{
  if (!solver || !*solver) return;
  breach_solver *s = *solver;
  if (s->cm_started) {
    cholmod_free_factor(&s->cm_L, &s->cm);
    cholmod_free_dense(&s->cm_X, &s->cm);
    cholmod_free_dense(&s->cm_Y, &s->cm);
    cholmod_free_dense(&s->cm_E, &s->cm);
    cholmod_finish(&s->cm);
  }
  if (s->klu_num) klu_free_numeric(&s->klu_num, &s->klu);
  if (s->klu_sym) klu_free_symbolic(&s->klu_sym, &s->klu);
  if (s->umf_num) umfpack_di_free_numeric(&s->umf_num);
  if (s->umf_sym) umfpack_di_free_symbolic(&s->umf_sym);
  free(s->umf_wi);
  free(s->umf_w);
  free(s->umf_b);
  free(s);
  *solver = NULL;
}

void breach_solver_get_stats(const breach_solver *s,
                             struct breach_solver_stats *stats)
{
  *stats = s->stats;
}
