/* Dam B1 (thesis 4.3.4.2): seepage through the rockfill dam of
 * examples/dam-b1, whose upstream face is an impervious screen (a slip wall
 * of the mesh) and whose water enters at crest level (Ergun, Q = 25.46
 * l/s).  The whole discharge must enter through the inlet (within 2 %),
 * the inlet's nodes kept wet by its `level`, and the flow must reach a steady state:
 * out = in within 1 %, the stored volume drifting by less than 1 % of Q.
 *
 * The example scene is run as it is, with the end time changed: it
 * starts with a pool over the inlet and the dam wet to 0.2 m and is steady
 * after 40-80 s at its mesh size (0.05 m): later where part of the sheet
 * runs over the crest and leaves through the overflow face.  Without the
 * inlet's level the top inlet node went dry under the falling sheet and
 * 20 % less water entered than the discharge.  The thesis' measured heads are shown only
 * in a figure: the bottom heads (means over the last window, from the floor
 * probe) are printed, and must not rise from the
 * screen to the toe (the water ponds, level, behind the screen).
 *
 * The seepage balance sets the pond: of the inflow, the part that does
 * not run over the crest and out through the overflow face seeps through
 * the dam (measured on a section at x = 2.2 m), entering it through the
 * crest.  Dupuit-Forchheimer with Ergun's law (fluid-ergun-dupuit.h) for
 * that discharge gives the phreatic surface at the crest's downstream
 * edge (all of it having entered) and at its upstream edge (as if all of
 * it entered there); the still pond behind the screen stands between the
 * two, within 5 % as for dam A1 (Dupuit neglects the seepage face).  If
 * all of Q seeped through, the same balance would put it at about 0.51 m
 * at the downstream edge. */
#include "fluid-ergun-dupuit.h"
#include "fluid-ledger.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define B1_Q 0.02546      /* [m^2/s] discharge (25.46 l/s over 1 m of flume) */
#define B1_END 110.0      /* [s] end time: steady after 40-80 s */
#define B1_WINDOW 30.0    /* [s] final window */
#define B1_STEADY 0.01    /* [1] out = in, and the drift, within 1 % of Q */
#define B1_INFLOW 0.02    /* [1] ledger inflow vs Q (measured +0.02 %: the
                             inlet's velocity follows its wet faces each
                             step); the defects this guards, a dry inlet
                             node and water entering through the wall
                             nodes beside the inlet, cost 20 % and 10 % */
#define B1_RHO_G 9810.0   /* [Pa/m] rho g of the scene's water */
#define B1_MATCH 1e-3     /* [m] a probe point within this of a station is it
                             (the probe's points are 0.05 m apart) */
#define B1_STATIONS 6     /* floor stations below */
#define B1_POND 0.002     /* [m] the pond behind the screen is level: its head
                             may rise this much between stations */
#define B1_BYTES 16384    /* the scene's text */
#define B1_TOE 3.3        /* [m] downstream toe (scene geometry) */
#define B1_CREST 1.8      /* [m] downstream edge of the crest (scene geometry) */
#define B1_CREST_UP 1.5   /* [m] upstream edge of the crest (scene geometry) */
#define B1_SECTION 2.2    /* [m] the seepage section, downstream of the crest */
#define B1_SECTION_TOP 0.733 /* [m] the dam's surface there */
#define B1_SECTION_N 400  /* points of the section probe */
#define B1_DUPUIT 0.05    /* [1] head at the crest's edge vs Dupuit-Forchheimer
                             with the measured seepage (as dam A1's 5 %) */
#define B1_MAX_DEPTH 2.0  /* [m] bracket of the Dupuit depth */

/* Mean bottom pressure head [m] at the stations xs over t >= from, from
 * the floor probe (t, point, x, y, water_pressure rows; the stations are
 * probe points, 0.05 m apart).  1 if every station had samples. */
static int floor_heads(const char *dir, double from, const double *xs,
                       double *hs)
{
  char path[4300], line[256];
  snprintf(path, sizeof path, "%s/probe-floor.csv", dir);
  FILE *fp = fopen(path, "r");
  if (!fp) return 0;
  int count[B1_STATIONS] = {0};
  for (int k = 0; k < B1_STATIONS; k++) hs[k] = 0;
  while (fgets(line, sizeof line, fp)) {
    double t, pt, x, y, p;
    if (sscanf(line, "%lf,%lf,%lf,%lf,%lf", &t, &pt, &x, &y, &p) != 5 ||
        t < from)
      continue;
    for (int k = 0; k < B1_STATIONS; k++)
      if (fabs(x - xs[k]) < B1_MATCH) {
        hs[k] += p / B1_RHO_G;
        count[k]++;
      }
  }
  fclose(fp);
  int ok = 1;
  for (int k = 0; k < B1_STATIONS; k++) {
    ok = ok && count[k] > 0;
    hs[k] = count[k] > 0 ? hs[k] / count[k] : NAN;
  }
  return ok;
}

/* [m^2/s] mean seepage discharge through the section probe over
 * t >= from: the water's horizontal Darcy velocity integrated over the
 * section's wet part (rows t, point, x, y, u_x, u_y, phi), trapezoids. */
static double seepage(const char *dir, double from)
{
  char path[4300], line[512];
  snprintf(path, sizeof path, "%s/probe-section.csv", dir);
  FILE *fp = fopen(path, "r");
  if (!fp) return NAN;
  double tcur = NAN, yprev = 0, fprev = 0, q = 0, sum = 0;
  int samples = 0;
  while (fgets(line, sizeof line, fp)) {
    double t, pt, x, y, ux, uy, phi;
    if (sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &t, &pt, &x, &y, &ux,
               &uy, &phi) != 7 || t < from)
      continue;
    const double fl = phi < 0 ? ux : 0;
    if (t != tcur) {
      if (!isnan(tcur)) {
        sum += q;
        samples++;
      }
      tcur = t;
      q = 0;
    } else {
      q += 0.5 * (fprev + fl) * (y - yprev);
    }
    yprev = y;
    fprev = fl;
  }
  fclose(fp);
  if (!isnan(tcur)) {
    sum += q;
    samples++;
  }
  return samples > 0 ? sum / samples : NAN;
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  static char text[B1_BYTES];
  fluid_example_scene("dam-b1", "end: 100 s", B1_END, text, sizeof text);
  /* the seepage section (the example's probes end the scene) */
  char section[256];
  snprintf(section, sizeof section,
           "    - name: section\n"
           "      line: {from: [%g, 0], to: [%g, %g], n: %d}\n"
           "      fields: [water_velocity, water_level_set]\n"
           "      every: 1 s\n", B1_SECTION, B1_SECTION, B1_SECTION_TOP,
           B1_SECTION_N);
  T_CHECK(strlen(text) + strlen(section) < sizeof text);
  if (strlen(text) + strlen(section) < sizeof text) strcat(text, section);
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
    double hs[B1_STATIONS];
    T_CHECK(floor_heads(run->output_dir, B1_END - B1_WINDOW, xs, hs));
    double last = INFINITY;
    for (int k = 0; k < B1_STATIONS; k++) {
      printf("  bottom head at x = %.1f m, mean of the last %g s: %.3f m\n",
             xs[k], B1_WINDOW, hs[k]);
      T_CHECK(isfinite(hs[k]) && hs[k] > 0 && hs[k] <= last + B1_POND);
      last = hs[k];
    }
    /* the seepage balance: the water that does not run over the crest
     * seeps through the dam, entering it over the crest (x = 1.5 to 1.8
     * m) and flowing to the toe; Dupuit-Forchheimer for that discharge
     * puts the phreatic surface at hd at the crest's downstream edge, and
     * at most hu at its upstream edge (all of it entering there).  The
     * pond under the screen is still water, level with the phreatic
     * surface where the crest takes the water in: between hd and hu.  The
     * bottom head under the crest lies below the surface, as the water
     * there infiltrates downwards (printed, not checked) */
    const double qs = seepage(run->output_dir, B1_END - B1_WINDOW);
    const double hd = ergun_dupuit_depth(qs, B1_TOE - B1_CREST, B1_MAX_DEPTH);
    const double hu = ergun_dupuit_depth(qs, B1_TOE - B1_CREST_UP, B1_MAX_DEPTH);
    const double hq = ergun_dupuit_depth(B1_Q, B1_TOE - B1_CREST, B1_MAX_DEPTH);
    const double pond = hs[0];
    printf("  seepage at x = %g m: %.5f m^2/s (%.1f %% of Q; the rest leaves "
           "over the crest); Dupuit-Forchheimer with Ergun: %.3f m at the "
           "crest's downstream edge, %.3f m at its upstream edge (all of Q: "
           "%.3f m); pond %.3f m (%+.1f %% of the first, %+.1f %% of the "
           "second; target within, +-%.0f %%); bottom head at the downstream "
           "edge %.3f m\n", B1_SECTION, qs, 100 * qs / B1_Q, hd, hu, hq, pond,
           100 * (pond - hd) / hd, 100 * (pond - hu) / hu, 100 * B1_DUPUIT,
           hs[2]);
    T_CHECK(isfinite(qs) && qs > 0 && qs <= B1_Q);
    T_CHECK(pond > (1 - B1_DUPUIT) * hd && pond < (1 + B1_DUPUIT) * hu);
    breach_run_destroy(&run);
  }
  breach_ctx_destroy(&ctx);
  return t_done("verify/fluid-dam-b1");
}
