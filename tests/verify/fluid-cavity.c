/* Lid-driven cavity (VALIDATION.md case 7) at the CI sizes; see
 * fluid-cavity.h for the case and tests/bench/fluid-cavity-bench.h for the
 * convergence in h.  Targets: max abs centreline error below 0.02 (Re 100,
 * 400) and 0.04 (Re 1000).
 *
 * Re 100 and 400 reach their target here.  Re 1000 needs h = 1/64
 * (0.035, five minutes here), too slow for CI: at h = 1/32 it gives 0.082,
 * and the test guards that figure (CAVITY_RE1000_GUARD) so that a loss of
 * accuracy still fails, while the target is checked by the benchmark. */
#include "fluid-cavity.h"

/* [1] targets of VALIDATION.md */
#define CAVITY_TOL_LOW 0.02
#define CAVITY_TOL_1000 0.04
/* [1] what Re 1000 reaches at the CI size h = 1/32 (0.082), rounded up */
#define CAVITY_RE1000_GUARD 0.09
/* [1/s] largest change of the centreline velocities per unit time at the
 * end: the flow decays to its steady state over a few time units, so the
 * change still to come stays well below the targets */
#define CAVITY_STEADY 1e-3

/* One case: Re, element size [m], end time [s] (the time to steady state
 * grows with Re), the bound asserted. */
struct cavity_case { int re; double h, end, tol; };

int main(void)
{
  static const struct cavity_case cases[] = {
      {100, 1.0 / 32, 12, CAVITY_TOL_LOW},
      {400, 1.0 / 48, 30, CAVITY_TOL_LOW},
      {1000, 1.0 / 32, 50, CAVITY_RE1000_GUARD},
  };
  breach_ctx *ctx = t_ctx();
  for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
    const struct cavity_case *c = &cases[k];
    struct cavity_result r;
    cavity_run(ctx, c->re, c->h, c->end, &r);
    printf("  Re %d, h = 1/%.0f, t = %g: %ld nodes, %ld steps, %.1f s wall: "
           "max |u - Ghia| = %.4f, max |v - Ghia| = %.4f (bound %.2f), "
           "drift %.1e 1/s\n", c->re, 1 / c->h, c->end, r.nodes, r.steps,
           r.wall, r.eu, r.ev, c->tol, r.drift);
    T_CHECK(r.ok);
    T_CHECK(r.eu < c->tol && r.ev < c->tol);
    T_CHECK(r.drift < CAVITY_STEADY);
    if (c->re == 1000 && fmax(r.eu, r.ev) >= CAVITY_TOL_1000)
      printf("  Re 1000 misses the %.2f target at this size (met at h = "
             "1/64, see the benchmark)\n", CAVITY_TOL_1000);
  }
  breach_ctx_destroy(&ctx);
  return t_done("verify/fluid-cavity");
}
