/* Dam A1 (VALIDATION.md case 3, thesis 4.3.3.2): seepage through the
 * homogeneous rockfill dam of examples/dam-a1 (Ergun, Q = 25.46 l/s) must
 * reach a steady state, discharge out equal to discharge in within 1 %.
 *
 * The example scene is run as it is, with three lines overridden to fit
 * CI: the mesh size (0.1 m instead of 0.05 m), the end time, and the
 * initial water, a staircase near the steady state of the full run
 * (docs/theory-fluid.md: reservoir 0.58 m, about 0.49 m under the crest,
 * tailwater 0.04 m) instead of the 0.55 m level that the inlet fills over
 * some 300 s.  Out = in is judged on the ledger over the final window;
 * the bottom pressure head at a few stations is printed beside the full
 * run's; the stored volume must be steady too (its rate within 1 % of
 * Q). */
#include "fluid-ledger.h"

#include <stdio.h>

#define A1_Q 0.02546      /* [m^3/s] discharge (per 1 m of flume width) */
#define A1_END 200.0      /* [s] end time: the staircase drains to the steady state */
#define A1_WINDOW 20.0    /* [s] final window */
#define A1_STEADY 0.01    /* [1] out = in within 1 % */
#define A1_INFLOW 0.005   /* [1] ledger inflow vs Q */
#define A1_RHO_G 9810.0   /* [Pa/m] rho g of the scene's water */
#define A1_BYTES 16384    /* the scene's text */

/* Replace the first `from` in text by `to`; 0 if absent. */
static int replace(char *text, size_t size, const char *from, const char *to)
{
  char *at = strstr(text, from);
  if (!at) return 0;
  size_t lf = strlen(from), lt = strlen(to), rest = strlen(at + lf);
  if (strlen(text) - lf + lt + 1 > size) return 0;
  memmove(at + lt, at + lf, rest + 1);
  memcpy(at, to, lt);
  return 1;
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  static char text[A1_BYTES];
  FILE *fp = fopen(t_source("examples/dam-a1/scene.yaml"), "r");
  T_CHECK(fp != NULL);
  size_t len = fp ? fread(text, 1, sizeof text - 1, fp) : 0;
  if (fp) fclose(fp);
  text[len] = 0;
  char end[64];
  snprintf(end, sizeof end, "end: %g s", A1_END);
  T_CHECK(replace(text, sizeof text, "size: 0.05", "size: 0.1"));
  T_CHECK(replace(text, sizeof text, "end: 300 s", end));
  T_CHECK(replace(text, sizeof text, "initial: {level: 0.55 m}",
                  "initial: {boxes: [{min: [-2, -1], max: [0.9, 0.58]}, "
                  "{min: [0.9, -1], max: [2.2, 0.5]}, {min: [2.2, -1], "
                  "max: [3.0, 0.3]}, {min: [3.0, -1], max: [6, 0.05]}]}"));
  breach_run *run = t_failures ? NULL : fluid_run(ctx, "dam-a1", text);
  if (run) {
    double in, out, ds, tot[3];
    T_CHECK(fluid_ledger(run->output_dir, "water", A1_WINDOW, &in, &out, &ds,
                         tot));
    printf("  last %g s: in %.5f m^3/s (Q %.5f, %+.2f %%), out %.5f m^3/s "
           "(out - in %+.2f %%, target %.0f %%), stored %+.2e m^3/s\n",
           A1_WINDOW, in, A1_Q, 100 * (in - A1_Q) / A1_Q, out,
           100 * (out - in) / in, 100 * A1_STEADY, ds);
    T_CHECK(fabs(in - A1_Q) < A1_INFLOW * A1_Q);
    T_CHECK(fabs(out - in) < A1_STEADY * in);
    T_CHECK(fabs(ds) < A1_STEADY * in);
    /* bottom head at stations and the full run's values (h = 0.05 m) */
    const double xs[5] = {-0.5, 1.0, 1.8, 2.6, 3.0};
    const double full[5] = {0.578, 0.544, 0.463, 0.336, 0.19};
    for (int k = 0; k < 5; k++) {
      double x[2] = {xs[k], 1e-6};
      double h = fluid_sample(run, "water_pressure", 0, x) / A1_RHO_G;
      printf("  bottom head at x = %+.1f m: %.3f m (h = 0.05 m run: %.3f "
             "m)\n", xs[k], h, full[k]);
      T_CHECK(isfinite(h) && h >= 0);
    }
    breach_run_destroy(&run);
  }
  breach_ctx_destroy(&ctx);
  return t_done("verify/fluid-dam-a1");
}
