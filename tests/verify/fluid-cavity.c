/* Lid-driven cavity (VALIDATION.md case 7), Re 100 and 400 at the CI
 * sizes; see fluid-cavity.h for the case, fluid-cavity-re1000.c for
 * Re 1000 and tests/bench/fluid-cavity-bench.h for the convergence in h.
 * Target: max abs centreline error below 0.02; both reach it here. */
#include "fluid-cavity.h"

/* [1] target of VALIDATION.md for Re 100 and 400 */
#define CAVITY_TOL 0.02

int main(void)
{
  breach_ctx *ctx = t_ctx();
  /* end times [s]: the steady state takes longer at higher Re */
  cavity_check(ctx, 100, 1.0 / 32, 12, CAVITY_TOL);
  cavity_check(ctx, 400, 1.0 / 48, 30, CAVITY_TOL);
  breach_ctx_destroy(&ctx);
  return t_done("verify/fluid-cavity");
}
