/* CSR: pattern from a node graph, find, add, scatter maps, products,
 * symmetric Dirichlet rows. */
#include "ctx.h"
#include "test.h"

#include <stdlib.h>
#include <string.h>

/* A path graph 0 - 1 - 2 - 3 with self loops, CSR. */
static const breach_idx path_ptr[] = {0, 2, 5, 8, 10};
static const breach_idx path_adj[] = {0, 1, 0, 1, 2, 1, 2, 3, 2, 3};

static void test_pattern(breach_ctx *ctx)
{
  struct breach_csr *A = NULL;
  T_OK(ctx, breach_csr_create_from_graph(ctx, 4, path_ptr, path_adj, 2, &A));
  T_CHECK(A->n_rows == 8 && A->n_cols == 8);
  T_CHECK(A->row_ptr[8] == 10 * 4);
  /* node-major dofs: node 1, component 1 is row 3, coupled to nodes 0..2 */
  T_CHECK(A->row_ptr[4] - A->row_ptr[3] == 6);
  for (breach_idx r = 0; r < A->n_rows; r++)
    for (breach_idx k = A->row_ptr[r] + 1; k < A->row_ptr[r + 1]; k++)
      T_CHECK(A->col[k] > A->col[k - 1]);
  T_CHECK(breach_csr_find(A, 3, 0) >= 0 && breach_csr_find(A, 3, 5) >= 0);
  T_CHECK(breach_csr_find(A, 3, 6) == -1);
  T_CHECK(breach_csr_find(A, 0, 4) == -1);
  T_CHECK(breach_csr_find(A, 8, 0) == -1);
  T_CHECK(A->col[breach_csr_find(A, 5, 7)] == 7);

  T_OK(ctx, breach_csr_add(ctx, A, 3, 5, 2.5));
  T_OK(ctx, breach_csr_add(ctx, A, 3, 5, 0.5));
  T_CLOSE(A->val[breach_csr_find(A, 3, 5)], 3.0, 0);
  T_ERR(ctx, breach_csr_add(ctx, A, 0, 7, 1.0), BREACH_ERR_ARG,
        "entry (0, 7) is outside the sparsity pattern");
  breach_csr_zero(A);
  T_CLOSE(A->val[breach_csr_find(A, 3, 5)], 0.0, 0);
  breach_csr_destroy(&A);
  T_CHECK(A == NULL);
  breach_csr_destroy(&A);

  static const breach_idx bad_adj[] = {1, 0, 0, 1, 2, 1, 2, 3, 2, 3};
  T_ERR(ctx, breach_csr_create_from_graph(ctx, 4, path_ptr, bad_adj, 1, &A),
        BREACH_ERR_INPUT, "neighbours of node 0 are not sorted");
  static const breach_idx out_adj[] = {0, 1, 0, 1, 2, 1, 2, 9, 2, 3};
  T_ERR(ctx, breach_csr_create_from_graph(ctx, 4, path_ptr, out_adj, 1, &A),
        BREACH_ERR_INPUT, "node 2 has neighbour 9 outside");
  T_CHECK(A == NULL);
}

/* Two triangles (0 1 2) and (1 3 2) on the square; block 2.  The scatter
 * map must reproduce assembly through breach_csr_add. */
static void test_scatter(breach_ctx *ctx)
{
  static const breach_idx ptr[] = {0, 3, 7, 11, 14};
  static const breach_idx adj[] = {0, 1, 2, 0, 1, 2, 3, 0, 1, 2, 3, 1, 2, 3};
  static const breach_idx conn[] = {0, 1, 2, 1, 3, 2};
  enum { NV = 3, BLOCK = 2, M = NV * BLOCK };
  struct breach_csr *A = NULL, *B = NULL;
  T_OK(ctx, breach_csr_create_from_graph(ctx, 4, ptr, adj, BLOCK, &A));
  T_OK(ctx, breach_csr_create_from_graph(ctx, 4, ptr, adj, BLOCK, &B));
  struct breach_csr_map *map = NULL;
  T_OK(ctx, breach_csr_map_create(ctx, A, BLOCK, 2, NV, conn, &map));
  T_CHECK(map->m == M && map->n_elems == 2);
  double Ke[M * M];
  for (breach_idx e = 0; e < 2; e++) {
    for (int k = 0; k < M * M; k++) Ke[k] = 1.0 + k + 100.0 * e;
    breach_csr_scatter(A, map, e, Ke);
    for (int a = 0; a < M; a++)
      for (int b = 0; b < M; b++)
        T_OK(ctx, breach_csr_add(ctx, B,
                                 conn[e * NV + a / BLOCK] * BLOCK + a % BLOCK,
                                 conn[e * NV + b / BLOCK] * BLOCK + b % BLOCK,
                                 Ke[a * M + b]));
  }
  double diff = 0;
  for (breach_idx k = 0; k < A->row_ptr[A->n_rows]; k++)
    diff = fmax(diff, fabs(A->val[k] - B->val[k]));
  T_CLOSE(diff, 0, 0);
  /* the shared edge 1-2 got both elements */
  T_CHECK(A->val[breach_csr_find(A, 2, 4)] > 100.0);
  /* nodes 0 and 3 are not neighbours in the pattern */
  static const breach_idx far[] = {0, 3, 2};
  breach_csr_map_destroy(&map);
  T_ERR(ctx, breach_csr_map_create(ctx, A, BLOCK, 1, NV, far, &map),
        BREACH_ERR_INPUT, "element 0 couples nodes 0 and 3");
  T_CHECK(map == NULL);

  double x[8], y[8];
  for (int i = 0; i < 8; i++) x[i] = 0.5 * i - 1.0;
  breach_csr_matvec(A, x, y);
  for (breach_idx r = 0; r < 8; r++) {
    double s = 0;
    for (breach_idx c = 0; c < 8; c++) {
      breach_idx k = breach_csr_find(A, r, c);
      if (k >= 0) s += A->val[k] * x[c];
    }
    T_CLOSE(y[r], s, 1e-12 * fabs(s));
  }
  breach_csr_destroy(&A);
  breach_csr_destroy(&B);
}

/* Dirichlet rows keep a symmetric matrix symmetric and move the known
 * values into the right-hand side. */
static void test_dirichlet(breach_ctx *ctx)
{
  struct breach_csr *A = NULL;
  T_OK(ctx, breach_csr_create_from_graph(ctx, 4, path_ptr, path_adj, 1, &A));
  for (breach_idx r = 0; r < 4; r++)
    for (breach_idx k = A->row_ptr[r]; k < A->row_ptr[r + 1]; k++)
      A->val[k] = A->col[k] == r ? 2.0 : -1.0;
  unsigned char fixed[4] = {1, 0, 0, 0};
  double g[4] = {3.0, 0, 0, 0};
  double b[4] = {1.0, 1.0, 1.0, 1.0};
  T_OK(ctx, breach_csr_dirichlet(ctx, A, fixed, g, b));
  T_CLOSE(b[0], 3.0, 0);
  T_CLOSE(b[1], 1.0 + 3.0, 0);
  T_CLOSE(b[2], 1.0, 0);
  T_CLOSE(A->val[breach_csr_find(A, 0, 0)], 1.0, 0);
  T_CLOSE(A->val[breach_csr_find(A, 0, 1)], 0.0, 0);
  T_CLOSE(A->val[breach_csr_find(A, 1, 0)], 0.0, 0);
  T_CLOSE(A->val[breach_csr_find(A, 1, 1)], 2.0, 0);
  breach_csr_destroy(&A);

  static const breach_idx no_diag_adj[] = {1, 0, 2, 1, 3, 2};
  static const breach_idx no_diag_ptr[] = {0, 1, 3, 5, 6};
  T_OK(ctx, breach_csr_create_from_graph(ctx, 4, no_diag_ptr, no_diag_adj, 1,
                                         &A));
  fixed[0] = 0;
  fixed[2] = 1;
  T_ERR(ctx, breach_csr_dirichlet(ctx, A, fixed, g, b), BREACH_ERR_INPUT,
        "fixed row 2 has no diagonal");
  breach_csr_destroy(&A);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  test_pattern(ctx);
  test_scatter(ctx);
  test_dirichlet(ctx);
  breach_ctx_destroy(&ctx);
  return t_done("csr");
}
