/* Rectangular porous dam (VALIDATION.md case 11) at the CI size; the
 * case, its scene and its measures are in fluid-dupuit.h. */
#include "fluid-dupuit.h"

int main(void)
{
  breach_ctx *ctx = t_ctx();
  char text[4096];
  dupuit_scene(DUP_SIZE, DUP_END, text, sizeof text);
  breach_run *run = fluid_run(ctx, "dupuit", text);
  if (run) {
    const double dh = DUP_H1 * DUP_H1 - DUP_H2 * DUP_H2;
    const double exact = dupuit_exact();
    double spread = 0, q = dupuit_sections(run, &spread);
    double err = (q - exact) / exact;
    printf("  Dupuit: mesh size %g m, sections q = %.5f m^2/s (spread %.2f "
           "%%), Dupuit %.5f m^2/s, error %+.2f %% (target %.0f %%)\n",
           DUP_SIZE, q, 100 * spread, exact, 100 * err, 100 * DUP_TOL);
    T_CHECK(fabs(err) < DUP_TOL);
    T_CHECK(spread < DUP_TOL);
    double in = NAN, out = NAN, ds = NAN;
    T_CHECK(fluid_ledger(run->output_dir, "water", DUP_WINDOW, &in, &out, &ds, NULL));
    printf("  ledger over the last %g s: in %.5f, out %.5f m^2/s (out - in "
           "%+.3f %%, stored %+.2e m^2/s); in vs Dupuit %+.2f %%\n",
           DUP_WINDOW, in, out, 100 * (out - in) / in, ds,
           100 * (in - exact) / exact);
    T_CHECK(fabs(out - in) < DUP_BALANCE * in);
    T_CHECK(fabs(in - exact) < DUP_TOL * exact);
    /* the upstream face's surface is the reservoir's; downstream the
     * seepage face reaches above h2 */
    double hu = surface(run, 0.5 * DUP_SIZE), hs = surface(run, DUP_L - 0.5 * DUP_SIZE);
    printf("  surface at the faces: %.4f m (h1 %.2f m), %.4f m (h2 %.2f m, "
           "seepage face above)\n", hu, DUP_H1, hs, DUP_H2);
    T_CHECK(fabs(hu - DUP_H1) < DUP_SIZE);
    T_CHECK(hs > DUP_H2);
    for (int k = 1; k <= 4; k++) {
      double xr = DUP_L * k / 5.0, h = surface(run, xr);
      double hd = sqrt(DUP_H1 * DUP_H1 - dh * xr / DUP_L);
      printf("  surface at x/L = %.1f: %.4f m, Dupuit parabola %.4f m "
             "(%+.4f m)\n", xr / DUP_L, h, hd, h - hd);
      T_CHECK(h > hd - 0.5 * DUP_SIZE);
    }
    breach_run_destroy(&run);
  }
  breach_ctx_destroy(&ctx);
  return t_done("verify/fluid-dupuit");
}
