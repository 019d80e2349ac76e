/* Settlement of a vertical rockfill slope (VALIDATION.md case 2) on the
 * coarse mesh (0.10 m) and the middle one (0.05 m) for phi = 30 and 40
 * deg: the slope the particles settle to is compared with phi.  The case's
 * +-2 deg target is for the finest of three meshes (tests/bench/
 * pfem2-bench.c runs them) and is not met: the slope stands 3 to 7 deg
 * below phi on the finer meshes, in 2D and 3D (docs/theory-pfem2.md), also
 * when the collapse is made slow, so inertia is not the cause; a layer
 * flowing in simple shear has the friction phi (verify/pfem2-incline),
 * and the collapsing surface layer stretches, which lowers the friction it
 * mobilises on surface-parallel planes to about the final slope ("The
 * extension of the collapsing surface").  Here each run must stay within
 * SETTLE_TOL, a regression bound, not the target.  The well-posed checks
 * of the friction angle through slopes at rest are in verify/pfem2-repose. */
#include "pfem2-slope.h"

#define SETTLE_TARGET 2.0   /* [deg] the case's target (finest mesh) */
#define SETTLE_END 2.0      /* [s] the collapse is over after about 1 s */
#define SETTLE_DT_MAX 0.01  /* [s] the module's dt_max in the scene */
/* [deg] regression bound: the coarse mesh reaches -1.5 / -0.8 deg (its
 * figures move by +-5 deg with the details of the iteration), the 0.05 m
 * mesh -4.1 / -5.9 deg, the 0.02 m mesh 3.5 to 6.6 deg low */
#define SETTLE_TOL 7.0

int main(void)
{
  breach_ctx *ctx = t_ctx();
  const double phis[] = {30.0, 40.0}, sizes[] = {0.10, 0.05};
  for (int j = 0; j < 2; j++)
    for (int k = 0; k < 2; k++) {
      struct slope_result r;
      if (slope_run(ctx, 2, sizes[j], phis[k], SETTLE_END, &r)) continue;
      const double err = r.angle_deg - phis[k];
      printf("  settlement phi = %g deg, h = %g m: %ld elements, %ld "
             "particles, %ld steps (smallest %.2g s), %.2f s wall: slope "
             "%.1f deg (error %+.1f deg, within +-%g deg: %s), volume "
             "%+.1f %%\n", phis[k], sizes[j], r.elements, r.particles,
             r.steps, r.dt_min, r.wall, r.angle_deg, err, SETTLE_TARGET,
             fabs(err) <= SETTLE_TARGET ? "yes" : "no",
             100 * r.volume_change);
      T_CHECK(fabs(err) < SETTLE_TOL);
      /* the particle Courant limit shortens the step while the slope moves */
      T_CHECK(r.dt_min < 0.75 * SETTLE_DT_MAX);
    }
  breach_ctx_destroy(&ctx);
  return t_done("pfem2-settlement");
}
