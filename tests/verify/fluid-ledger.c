/* Volume ledger through a porous block (brief of the ledger: stored change
 * = in - out, and out = in at steady state).  Water enters a Darcy block of
 * length L through a discharge inlet on the lower part of its upstream face
 * and leaves through a reservoir face (pressure with a level h2)
 * downstream; the water rises upstream until Dupuit's gradient carries the
 * discharge, h1^2 = h2^2 + 2 q L / K.
 *
 * Checked: the ledger's inflow is the imposed discharge (the discharge
 * condition and the consistent boundary flux agree), the stored change
 * over the run equals in - out within 0.5 % of it, and over the final
 * window out = in within 1 %.  Without the volume correction the level
 * set alone does not conserve water; that figure is printed, not
 * checked. */
#include "fluid-ledger.h"

#define LED_RHO 1000.0    /* [kg/m^3] water */
#define LED_MU 1e-3       /* [Pa s] water */
#define LED_G 9.81        /* [m/s^2] */
#define LED_K 0.1         /* [m/s] hydraulic conductivity */
#define LED_L 1.0         /* [m] block length */
#define LED_INLET 0.3     /* [m] height of the inlet on the upstream face */
#define LED_Q 0.01        /* [m^2/s] discharge */
#define LED_H0 0.35       /* [m] initial water level: the inlet submerged */
#define LED_H2 0.2        /* [m] downstream reservoir */
#define LED_TOP 0.8       /* [m] block height */
#define LED_SIZE 0.025    /* [m] mesh size */
#define LED_N 0.4         /* [1] porosity */
#define LED_END 30.0      /* [s] filling and five seepage time scales */
#define LED_WINDOW 5.0    /* [s] final window */
#define LED_STORED 0.005  /* [1] stored change = in - out within 0.5 % */
#define LED_STEADY 0.01   /* [1] out = in within 1 % */
#define LED_INFLOW 0.005  /* [1] ledger inflow vs the imposed discharge */

static breach_run *run_block(breach_ctx *ctx, const char *name, bool conserve)
{
  const double kappa = LED_K * LED_MU / (LED_RHO * LED_G);
  char text[4096];
  snprintf(text, sizeof text,
    "breach: 1\n"
    "mesh:\n"
    "  geometry:\n"
    "    dim: 2\n"
    "    size: %g\n"
    "    polygons:\n"
    "      - {region: rock, points: [[0, 0], [%g, 0], [%g, %g], [0, %g], "
    "[0, %g]]}\n"
    "    boundaries:\n"
    "      - {name: inlet, from: [0, 0], to: [0, %g]}\n"
    "      - {name: back, from: [0, %g], to: [0, %g]}\n"
    "      - {name: downstream, from: [%g, 0], to: [%g, %g]}\n"
    "      - {name: floor, from: [0, 0], to: [%g, 0]}\n"
    "time: {end: %g, dt_max: 0.02}\n"
    "modules:\n"
    "  - name: water\n"
    "    plugin: fluid-levelset\n"
    "    params:\n"
    "      density: %g\n"
    "      viscosity: %g\n"
    "      gravity: %g\n"
    "      conserve_volume: %s\n"
    "      resistance: {law: darcy, permeability: %.17g m^2}\n"
    "      materials:\n"
    "        - {region: rock, porosity: %g, diameter: 0.01 m}\n"
    "      initial:\n"
    "        boxes: [{min: [-1, -1], max: [%g, %g]}]\n"
    "      boundaries:\n"
    "        - {name: floor, type: slip}\n"
    "        - {name: back, type: slip}\n"
    "        - {name: inlet, type: discharge, value: %g m^2/s}\n"
    "        - {name: downstream, type: pressure, level: %g m}\n"
    "output:\n"
    "  fields: [water_level_set]\n"
    "  every: %g\n",
    LED_SIZE, LED_L, LED_L, LED_TOP, LED_TOP, LED_INLET, LED_INLET, LED_INLET,
    LED_TOP, LED_L, LED_L, LED_TOP, LED_L, LED_END, LED_RHO, LED_MU, LED_G,
    conserve ? "true" : "false", kappa, LED_N, LED_L + 1, LED_H0, LED_Q,
    LED_H2, LED_END);
  return fluid_run(ctx, name, text);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  breach_run *run = run_block(ctx, "ledger", true);
  if (run) {
    double in, out, ds, tot[3];
    T_CHECK(fluid_ledger(run->output_dir, "water", LED_WINDOW, &in, &out, &ds,
                         tot));
    double bal = tot[2] - (tot[0] - tot[1]);
    printf("  run: in %.6f, out %.6f, stored change %.6f m^2; stored - (in - "
           "out) %+.2e m^2 (%+.3f %% of in - out, target %.1f %%)\n", tot[0],
           tot[1], tot[2], bal, 100 * bal / (tot[0] - tot[1]),
           100 * LED_STORED);
    T_CHECK(fabs(bal) < LED_STORED * fabs(tot[0] - tot[1]));
    printf("  last %g s: in %.6f (discharge %.4f, %+.3f %%), out %.6f m^2/s "
           "(out - in %+.3f %%, target %.0f %%), stored %+.2e m^2/s\n",
           LED_WINDOW, in, LED_Q, 100 * (in - LED_Q) / LED_Q, out,
           100 * (out - in) / in, 100 * LED_STEADY, ds);
    T_CHECK(fabs(in - LED_Q) < LED_INFLOW * LED_Q);
    T_CHECK(fabs(out - in) < LED_STEADY * in);
    breach_run_destroy(&run);
  }
  run = run_block(ctx, "ledger-uncorrected", false);
  if (run) {
    double in, out, ds, tot[3];
    T_CHECK(fluid_ledger(run->output_dir, "water", LED_WINDOW, &in, &out, &ds,
                         tot));
    double bal = tot[2] - (tot[0] - tot[1]);
    printf("  without the volume correction: stored change %.6f m^2, in - "
           "out %.6f m^2 (level set drift %+.1f %%); last %g s out - in "
           "%+.2f %%\n", tot[2], tot[0] - tot[1],
           100 * bal / (tot[0] - tot[1]), LED_WINDOW, 100 * (out - in) / in);
    breach_run_destroy(&run);
  }
  breach_ctx_destroy(&ctx);
  return t_done("verify/fluid-ledger");
}
