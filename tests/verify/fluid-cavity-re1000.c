/* Lid-driven cavity (VALIDATION.md case 7) at Re 1000, CI size; see
 * fluid-cavity.h.  Target: max abs centreline error below 0.04.
 *
 * Not reached at this size: the target needs h = 1/64 (0.035, about five
 * minutes here), too slow for CI, and is checked by the benchmark
 * (tests/bench/fluid-cavity-bench.h).  At h = 1/32 the error is 0.082;
 * the test guards that figure (CAVITY_RE1000_GUARD), so that a loss of
 * accuracy or of the steady state still fails. */
#include "fluid-cavity.h"

/* [1] target of VALIDATION.md */
#define CAVITY_TOL_1000 0.04
/* [1] what Re 1000 reaches at h = 1/32 (0.082), rounded up */
#define CAVITY_RE1000_GUARD 0.09

int main(void)
{
  breach_ctx *ctx = t_ctx();
  /* [s] t = 50: the centreline drift is below CAVITY_STEADY there */
  double e = cavity_check(ctx, 1000, 1.0 / 32, 50, CAVITY_RE1000_GUARD);
  if (e >= CAVITY_TOL_1000)
    printf("  Re 1000 misses the %.2f target at this size (met at h = 1/64, "
           "see the benchmark)\n", CAVITY_TOL_1000);
  breach_ctx_destroy(&ctx);
  return t_done("verify/fluid-cavity-re1000");
}
