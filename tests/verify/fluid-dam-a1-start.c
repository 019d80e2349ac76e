/* Start of dam A1 (examples/dam-a1 with its slope a seepage face,
 * fluid-dam-a1.h) from its flooded state on the fine mesh, h = 0.025 m:
 * still water at 0.6 m over the reservoir and the dam, which drains
 * through its seepage face.  Before the dry band's closed
 * wall nodes took the slip condition, the seepage-face nodes low on the
 * slope reached fluxes of m^2/s within 0.03 s and the step fell to dt_min.
 * The whole run to a steady state (250 s, 17 min) is in
 * docs/theory-fluid.md; here its first half second: no step rejected, and
 * over the wet nodes the head p/(rho g) + y lies within one element of the
 * boundaries' heads (0 at the free surface and the seepage face, 0.6 m in
 * the reservoir: Darcy flow's maximum principle), and the Darcy speed
 * stays below the Ergun speed of a head drop of 0.6 m over one element. */
#include "fluid-dam-a1.h"

#include <math.h>

#define ST_SIZE "size: 0.025" /* the mesh where it failed */
#define ST_H 0.025        /* [m] its element size */
#define ST_END 0.5        /* [s] some 15 times the 0.03 s it used to last */
#define ST_RES 0.6        /* [m] reservoir level, the highest head */
#define ST_RHO 1000.0     /* [kg/m^3] the scene's water */
#define ST_G 9.81         /* [m/s^2] */
#define ST_BYTES 16384    /* the scene's text */
/* [m/s] Ergun's Darcy speed at the gradient ST_RES / ST_H = 24 (n = 0.4052,
 * D = 35.04 mm, thesis table 4.5): a u + b u^2 = 24 with a = 0.0663 s/m,
 * b = 45.5 s^2/m^2, the largest any wet node can carry */
#define ST_UMAX 0.726

int main(void)
{
  breach_ctx *ctx = t_ctx();
  static char text[ST_BYTES];
  if (fluid_example_scene("dam-a1", "end: 200 s", ST_END, text, sizeof text)) {
    T_CHECK(fluid_text_replace(text, sizeof text, "size: 0.05", ST_SIZE));
    T_CHECK(a1_seepage_face(text, sizeof text));
  }
  breach_run *run = t_failures ? NULL : fluid_run(ctx, "dam-a1-start", text);
  if (run) {
    double hlo, hhi, umax;
    T_CHECK(fluid_wet_extremes(run, ST_RHO, ST_G, &hlo, &hhi, &umax));
    printf("  dam A1 flooded start, h = %g m, t = %g s: %ld steps, %ld "
           "rejected; wet head %.4f to %.4f m (bounds 0 and %.2f m, within "
           "%g m); max Darcy speed %.3f m/s (bound %.3f m/s)\n", ST_H,
           run->clock.t, run->clock.steps, run->clock.rejected, hlo, hhi,
           ST_RES, ST_H, umax, ST_UMAX);
    T_CHECK(run->clock.rejected == 0);
    T_CHECK(hlo > -ST_H);
    T_CHECK(hhi < ST_RES + ST_H);
    T_CHECK(umax < ST_UMAX);
    breach_run_destroy(&run);
  }
  breach_ctx_destroy(&ctx);
  return t_done("verify/fluid-dam-a1-start");
}
