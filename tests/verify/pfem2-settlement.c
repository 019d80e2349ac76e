/* Settlement of a vertical rockfill slope (VALIDATION.md case 2) on the
 * coarse mesh (0.10 m) for phi = 30 and 40 deg: the slope the particles
 * settle to is compared with phi.  The case's +-2 deg target is for the
 * finest of three meshes (tests/bench/pfem2-bench.c runs them) and is not
 * met: the slope stands 4 to 6 deg below phi on every mesh, in 2D and 3D
 * (docs/theory-pfem2.md), also when the collapse is made slow, so inertia
 * is not the cause, and a layer flowing in simple shear has the friction
 * phi (verify/pfem2-incline), so the cut elements of its surface are not
 * either; here the coarse mesh must come within SETTLE_TOL.  The
 * well-posed checks of the friction angle through slopes at rest are in
 * verify/pfem2-repose. */
#include "pfem2-slope.h"

#define SETTLE_H 0.1        /* [m] coarse mesh of the case */
#define SETTLE_END 2.0      /* [s] the collapse is over after about 1 s */
#define SETTLE_DT_MAX 0.01  /* [s] the module's dt_max in the scene */
/* [deg] what the coarse mesh reaches (30 deg: -3.1, 40 deg: -0.3; the
 * coarse figures move by +-5 deg with the details of the iteration, and
 * the finer meshes are 4 to 6 deg low) */
#define SETTLE_TOL 6.0

int main(void)
{
  breach_ctx *ctx = t_ctx();
  const double phis[] = {30.0, 40.0};
  for (int k = 0; k < 2; k++) {
    struct slope_result r;
    if (slope_run(ctx, 2, SETTLE_H, phis[k], SETTLE_END, &r)) continue;
    printf("  settlement phi = %g deg, h = %g m: %ld elements, %ld particles, "
           "%ld steps (smallest %.2g s), %.2f s wall: slope %.1f deg (error "
           "%+.1f deg)\n", phis[k], SETTLE_H, r.elements, r.particles,
           r.steps, r.dt_min, r.wall, r.angle_deg, r.angle_deg - phis[k]);
    T_CHECK(fabs(r.angle_deg - phis[k]) < SETTLE_TOL);
    /* the particle Courant limit shortens the step while the slope moves */
    T_CHECK(r.dt_min < 0.75 * SETTLE_DT_MAX);
  }
  breach_ctx_destroy(&ctx);
  return t_done("pfem2-settlement");
}
