/* pfem2: the settlement of a vertical rockfill face (VALIDATION.md case 2)
 * for phi = 30, 35, 40, 45 and 47 deg on three meshes (0.10, 0.05,
 * 0.02 m) in 2D, and on the coarse mesh in 3D (a slab): elements,
 * particles, wall time, nonlinear iterations per step, slope angle error,
 * the time per nonlinear iteration per 1 000 elements and the rockfill
 * volume change. */
#include "../verify/pfem2-slope.h"

#define BENCH_END 2.0       /* [s] the collapse is over after about 1 s */
#define BENCH_H_3D 0.1      /* [m] 3D: the coarse mesh only (CI-like time) */

static void row(breach_ctx *ctx, int dim, double h, double phi)
{
  struct slope_result r;
  if (slope_run(ctx, dim, h, phi, BENCH_END, &r)) return;
  double per = 1e3 * r.wall / (r.steps * r.iterations) / (r.elements / 1e3);
  printf("%4d %6.2f %6g %9ld %10ld %7ld %10.2f %8.2f %8.1f %+8.1f %12.3f "
         "%+9.1f\n", dim, h, phi, r.elements, r.particles, r.steps, r.wall,
         r.iterations, r.angle_deg, r.angle_deg - phi, per,
         100 * r.volume_change);
  fflush(stdout);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  const double sizes[] = {0.10, 0.05, 0.02};
  const double phis[] = {30.0, 35.0, 40.0, 45.0, 47.0};
  printf("settlement, %g s simulated, slope fitted between %g and %g of the "
         "height\n", BENCH_END, SLOPE_FIT_LO, SLOPE_FIT_HI);
  printf("%4s %6s %6s %9s %10s %7s %10s %8s %8s %8s %12s %9s\n", "dim",
         "h [m]", "phi", "elements", "particles", "steps", "wall [s]",
         "it/step", "angle", "error", "ms/it/1k el", "volume %");
  for (int k = 0; k < 3; k++)
    for (int j = 0; j < 5; j++) row(ctx, 2, sizes[k], phis[j]);
  for (int j = 0; j < 5; j++) row(ctx, 3, BENCH_H_3D, phis[j]);
  breach_ctx_destroy(&ctx);
  return t_done("bench-pfem2");
}
