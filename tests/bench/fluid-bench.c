/* bench-fluid: the dam break of VALIDATION.md case 9 at three resolutions:
 * elements, wall time, front Z(T = 3) against the finest mesh and its
 * observed order, front speed, time per edge per RK stage and the share of
 * the pressure solve.  Run with `build/breach bench fluid`. */
#include "../verify/fluid-dambreak.h"
#include "fluid-cavity-bench.h"

#define BENCH_LEVELS 3

int main(void)
{
  const double res[BENCH_LEVELS] = {8, 12, 18};
  struct db_result r[BENCH_LEVELS];
  for (int k = 0; k < BENCH_LEVELS; k++) {
    breach_ctx *ctx = t_ctx();
    dambreak_run(ctx, res[k], &r[k]);
    breach_ctx_destroy(&ctx);
  }
  const double zf = r[BENCH_LEVELS - 1].z3;
  printf("\ndam break (Martin & Moyce, a = 0.05715 m, to t = 0.19 s)\n");
  printf("%8s %9s %9s %9s %9s %7s %9s %9s %12s %8s\n", "h", "elements",
         "steps", "wall [s]", "Z(T=3)", "|dZ|/Z", "order", "dZ/dT",
         "ns/edge/stage", "pressure");
  for (int k = 0; k < BENCH_LEVELS; k++) {
    double err = fabs(r[k].z3 - zf) / zf, order = NAN;
    if (k > 0 && k < BENCH_LEVELS - 1) {
      double e0 = fabs(r[k - 1].z3 - zf), e1 = fabs(r[k].z3 - zf);
      order = log(e0 / e1) / log(res[k] / res[k - 1]);
    }
    double per = 1e9 * r[k].t_mom / (4.0 * (double)r[k].steps * (double)r[k].edges);
    printf("  a/%-4g %9ld %9ld %9.2f %9.4f %6.2f%% %9.2f %9.4f %12.1f %7.1f%%\n",
           res[k], r[k].elems, r[k].steps, r[k].wall, r[k].z3, 100 * err,
           order, r[k].speed, per, 100 * r[k].t_pres / r[k].wall);
  }
  printf("(|dZ|/Z against the finest mesh; the measured front speed is 1.319)\n");
  bench_cavity();
  return t_done("bench/fluid");
}
