/* Dam B1 (thesis 4.3.4.2): seepage through the rockfill dam of
 * examples/dam-b1, whose upstream face is an impervious screen (a slip wall
 * of the mesh) and whose water enters at crest level (Ergun, Q = 25.46
 * l/s).  The whole discharge must enter through the inlet (within 2 %),
 * the inlet's nodes kept wet by its `level`, and the flow must reach a steady state:
 * out = in within 1 %, the stored volume drifting by less than 1 % of Q.
 *
 * The example scene is run as it is, with the end time shortened: it
 * starts with a pool over the inlet and the dam wet to 0.2 m and is steady
 * after 40-80 s at its mesh size (0.05 m): later where part of the sheet
 * runs over the crest and leaves through the overflow face.  Without the
 * inlet's level the top inlet node went dry under the falling sheet and
 * 20 % less water entered than the discharge.  The thesis' measured heads are shown only
 * in a figure: the bottom heads are printed, and must not rise from the
 * screen to the toe (the water ponds, level, behind the screen). */
#include "fluid-ledger.h"

#include <stdio.h>

#define B1_Q 0.02546      /* [m^2/s] discharge (25.46 l/s over 1 m of flume) */
#define B1_END 110.0      /* [s] end time: steady after 40-80 s */
#define B1_WINDOW 30.0    /* [s] final window */
#define B1_STEADY 0.01    /* [1] out = in, and the drift, within 1 % of Q */
#define B1_INFLOW 0.02    /* [1] ledger inflow vs Q: the slip walls next to
                             the inlet let 0.4-0.9 % more in where their
                             nodes are dry (docs/theory-fluid.md); the
                             defect this guards, a dry inlet node, costs 20 % */
#define B1_RHO_G 9810.0   /* [Pa/m] rho g of the scene's water */
#define B1_FLOOR 1e-6     /* [m] height of the floor samples: inside the mesh */
#define B1_STATIONS 6     /* floor stations below */
#define B1_POND 0.002     /* [m] the pond behind the screen is level: its head
                             may rise this much between stations */
#define B1_BYTES 16384    /* the scene's text */

int main(void)
{
  breach_ctx *ctx = t_ctx();
  static char text[B1_BYTES];
  fluid_example_scene("dam-b1", "end: 100 s", B1_END, text, sizeof text);
  breach_run *run = t_failures ? NULL : fluid_run(ctx, "dam-b1", text);
  if (run) {
    double in, out, ds;
    T_CHECK(fluid_ledger(run->output_dir, "water", B1_WINDOW, &in, &out, &ds,
                         NULL));
    printf("  last %g s: in %.5f m^2/s (Q %.5f, %+.2f %%, target %.0f %%), "
           "out %.5f m^2/s (out - in %+.2f %% of Q, target %.0f %%), stored "
           "%+.2f %% of Q\n", B1_WINDOW, in, B1_Q, 100 * (in - B1_Q) / B1_Q,
           100 * B1_INFLOW, out, 100 * (out - in) / B1_Q, 100 * B1_STEADY,
           100 * ds / B1_Q);
    T_CHECK(fabs(in - B1_Q) < B1_INFLOW * B1_Q);
    T_CHECK(fabs(out - in) < B1_STEADY * B1_Q);
    T_CHECK(fabs(ds) < B1_STEADY * B1_Q);
    const double xs[B1_STATIONS] = {0.5, 1.0, 1.8, 2.2, 2.6, 3.0};
    double last = INFINITY;
    for (int k = 0; k < B1_STATIONS; k++) {
      double x[2] = {xs[k], B1_FLOOR};
      double h = fluid_sample(run, "water_pressure", 0, x) / B1_RHO_G;
      printf("  bottom head at x = %.1f m: %.3f m\n", xs[k], h);
      T_CHECK(isfinite(h) && h > 0 && h <= last + B1_POND);
      last = h;
    }
    breach_run_destroy(&run);
  }
  breach_ctx_destroy(&ctx);
  return t_done("verify/fluid-dam-b1");
}
