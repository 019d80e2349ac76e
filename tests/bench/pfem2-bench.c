/* pfem2: the settlement of a vertical rockfill face (VALIDATION.md case 2)
 * for phi = 30 deg on three meshes (0.10, 0.05, 0.02 m): elements,
 * particles, wall time, nonlinear iterations per step, slope angle error,
 * and the time per nonlinear iteration per 1 000 elements. */
#include "../verify/pfem2-slope.h"

#define BENCH_PHI 30.0      /* [deg] the thesis' mesh-sensitivity case */
#define BENCH_END 2.0       /* [s] the collapse is over after about 1 s */

int main(void)
{
  breach_ctx *ctx = t_ctx();
  const double sizes[] = {0.10, 0.05, 0.02};
  printf("settlement, phi = %g deg, %g s simulated\n", BENCH_PHI, BENCH_END);
  printf("%8s %9s %10s %7s %10s %10s %10s %12s %14s\n", "h [m]", "elements",
         "particles", "steps", "wall [s]", "it/step", "angle", "error [deg]",
         "ms/it/1k el");
  for (int k = 0; k < 3; k++) {
    struct slope_result r;
    if (slope_run(ctx, sizes[k], BENCH_PHI, BENCH_END, &r)) continue;
    double per = 1e3 * r.wall / (r.steps * r.iterations) / (r.elements / 1e3);
    printf("%8.2f %9ld %10ld %7ld %10.2f %10.2f %10.1f %+12.1f %14.3f  "
           "(volume %+.1f %%)\n", sizes[k], r.elements, r.particles, r.steps,
           r.wall, r.iterations, r.angle_deg, r.angle_deg - BENCH_PHI, per,
           100 * r.volume_change);
    fflush(stdout);
  }
  breach_ctx_destroy(&ctx);
  return t_done("bench-pfem2");
}
