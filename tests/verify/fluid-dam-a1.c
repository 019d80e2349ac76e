/* Dam A1 (VALIDATION.md case 3, thesis 4.3.3.2): seepage through the
 * homogeneous rockfill dam of examples/dam-a1 (Ergun, Q = 25.46 l/s) must
 * reach a steady state, discharge out equal to discharge in within 1 %.
 *
 * The example scene is run as it is, with two lines overridden to fit CI:
 * the mesh size (0.1 m instead of 0.05 m) and the end time; and with its
 * downstream slope a seepage face and no flume (fluid-dam-a1.h), the
 * set-up the example had before, which must give the same upstream head
 * within A1_MESHED.  The seepage-face run starts from still water at 0.6
 * m over the reservoir and the dam, which drains through its seepage
 * face while the inlet fills the reservoir,
 * with a time constant of some 20 s (reservoir area over the slope of the
 * dam's discharge with head), so the last A1_WINDOW seconds are steady.
 * The window is long against the reservoir's slosh period (2 L / sqrt(g
 * H) = 1.6 s for L = 1.9 m, H = 0.6 m).  Steady means: the ledger's out
 * equals its in within 1 % over the window, and the stored volume drifts by
 * less than 1 % of Q, both from the ledger and from the reservoir's level
 * (upstream bottom head at the window's two ends times the reservoir's
 * surface width).
 *
 * The thesis' measured heads are shown only in a figure, so the upstream
 * head is compared with Dupuit-Forchheimer's: with Ergun's drop per length
 * i(u) = rho g (a u + b u^2), u = q / h, the depth h of the 1D seepage
 * flow obeys -dh/dx = a q / h + b q^2 / h^2, hence a dam of seepage
 * length L carries q at the upstream depth H with
 *   L = int_0^H h^2 / (a q h + b q^2) dh
 * (free outfall at the toe, h = 0).  The upstream face is 1.5 H long under
 * water; Casagrande's entry point lies 0.3 of that inside the water's edge,
 * so L = x_toe - 0.7 * 1.5 H.  Dupuit neglects the vertical flow and the
 * seepage face: a reference within a few per cent, not an exact one.
 *
 * The example's gauge `phreatic` gives the phreatic line; its vertical in
 * the reservoir must stand at the reservoir's bottom head. */
#include "fluid-dam-a1.h"
#include "fluid-ergun-dupuit.h"
#include "fluid-ledger.h"

#include <stdio.h>

#define A1_Q 0.02546      /* [m^2/s] discharge (25.46 l/s over 1 m of flume) */
#define A1_SIZE "size: 0.1" /* CI mesh (the example's 0.05 m takes minutes) */
#define A1_END 120.0      /* [s] end time: some five relaxation times */
#define A1_WINDOW 40.0    /* [s] final window, 25 slosh periods */
#define A1_STEADY 0.01    /* [1] out = in, and the drift, within 1 % of Q */
#define A1_INFLOW 0.005   /* [1] ledger inflow vs Q */
#define A1_RHO 1000.0     /* [kg/m^3] the scene's water */
#define A1_G 9.81         /* [m/s^2] */
#define A1_TOE 3.3        /* [m] downstream toe (scene geometry) */
#define A1_SLOPE 1.5      /* [1] upstream slope, horizontal per vertical */
#define A1_RES_X -1.0     /* [m] upstream end of the reservoir (the inlet) */
#define A1_RES_PROBE -0.5 /* [m] reservoir station, half-way to the dam */
#define A1_FLOOR 1e-6     /* [m] height of the floor samples: inside the mesh */
#define A1_CASA 0.3       /* [1] Casagrande's entry shift, fraction of the
                             wetted slope's horizontal length */
#define A1_DUPUIT 0.05    /* [1] upstream head vs Dupuit-Forchheimer */
#define A1_BISECT 60      /* bisection steps of H (2^-60 of the bracket) */
#define A1_BYTES 16384    /* the scene's text */
#define A1_GAUGES 6       /* verticals of the example's gauge `phreatic` */
/* [m] the still reservoir's surface (its gauge) against its bottom head,
 * hydrostatic (the inflow's velocity head, some 1e-4 m, is negligible):
 * a fifth of the CI element size, as the level set's zero and the
 * pressure's lie apart by the free-surface condition's extrapolation over
 * the first dry layer (measured 0.009 m at size 0.1 m) */
#define A1_LEVEL 0.02
/* [1] the upstream head with the flume meshed against the seepage face's:
 * the two describe the same outfall (measured -0.58 %; the uniform shift
 * alone puts the reservoir 11 % low, docs/theory-fluid.md) */
#define A1_MESHED 0.02
/* [s] the meshed run's end: its start fills the dam's downstream part
 * and the flume from the reservoir, which takes longer to settle (drift
 * -0.8 % of Q over 80-120 s) */
#define A1_MESHED_END 200.0
/* [s] the meshed run's final window: the film on the flume surges, the
 * outflow rising 5 % above Q for some 20 s at a time (at 150-180 s, mesh
 * 0.1 m) while the store falls and refills by 0.7 %, so that its 40 s
 * windows scatter by +-2 % of Q with the last bit of the inflow; over
 * 80 s they average out */
#define A1_MESHED_WINDOW 80.0

/* [m] upstream depth of Dupuit-Forchheimer's dam carrying q. */
static double dupuit_depth(double q)
{
  double lo = 0, hi = A1_TOE / ((1 - A1_CASA) * A1_SLOPE);
  for (int it = 0; it < A1_BISECT; it++) {
    double H = 0.5 * (lo + hi);
    if (ergun_dupuit_length(H, q) < A1_TOE - (1 - A1_CASA) * A1_SLOPE * H) lo = H;
    else hi = H;
  }
  return 0.5 * (lo + hi);
}

/* Pressure [Pa] of the floor probe's point nearest x at the samples
 * nearest t0 and t1; 1 if both were found. */
static int floor_pressure(const char *dir, double x, double t0, double t1,
                          double *p0, double *p1)
{
  char file[4300], line[512];
  snprintf(file, sizeof file, "%s/probe-floor.csv", dir);
  FILE *fp = fopen(file, "r");
  if (!fp) return 0;
  double best0 = INFINITY, best1 = INFINITY, dx = INFINITY;
  /* the point nearest x first, then its samples nearest t0 and t1 */
  double t, px, py, p;
  int k;
  while (fgets(line, sizeof line, fp))
    if (sscanf(line, "%lf,%d,%lf,%lf,%lf", &t, &k, &px, &py, &p) == 5 &&
        fabs(px - x) < dx)
      dx = fabs(px - x);
  rewind(fp);
  while (fgets(line, sizeof line, fp)) {
    if (sscanf(line, "%lf,%d,%lf,%lf,%lf", &t, &k, &px, &py, &p) != 5 ||
        fabs(px - x) > dx)
      continue;
    if (fabs(t - t0) < best0) {
      best0 = fabs(t - t0);
      *p0 = p;
    }
    if (fabs(t - t1) < best1) {
      best1 = fabs(t - t1);
      *p1 = p;
    }
  }
  fclose(fp);
  return isfinite(best0) && isfinite(best1);
}

/* The surfaces [m] of the gauge probe `phreatic` (t,point,x,depth,
 * surface) at its last sample, point k in z[k]; the count read. */
static int phreatic_line(const char *dir, double *z, int max)
{
  char file[4300], line[512];
  snprintf(file, sizeof file, "%s/probe-phreatic.csv", dir);
  FILE *fp = fopen(file, "r");
  if (!fp) return 0;
  double t, x, depth, surface, t_last = -INFINITY;
  int k, n = 0;
  while (fgets(line, sizeof line, fp)) {
    if (sscanf(line, "%lf,%d,%lf,%lf,%lf", &t, &k, &x, &depth, &surface) != 5 ||
        k < 0 || k >= max)
      continue;
    if (t != t_last) n = 0;
    t_last = t;
    z[k] = surface;
    n = k + 1 > n ? k + 1 : n;
  }
  fclose(fp);
  return n;
}

/* The checks of one run of the example: steady ledger, the reservoir's
 * drift and its head against Dupuit-Forchheimer, its surface against its
 * head, the bottom heads; the upstream head into *head. */
static void check_run(breach_run *run, double end, double window,
                      double *head)
{
  const double rg = A1_RHO * A1_G;
  double in, out, ds, tot[3];
  T_CHECK(fluid_ledger(run->output_dir, "water", window, &in, &out, &ds, tot));
  printf("  last %g s: in %.5f m^2/s (Q %.5f, %+.2f %%), out %.5f m^2/s "
         "(out - in %+.2f %%, target %.0f %%), stored %+.2f %% of Q\n",
         window, in, A1_Q, 100 * (in - A1_Q) / A1_Q, out,
         100 * (out - in) / in, 100 * A1_STEADY, 100 * ds / A1_Q);
  T_CHECK(fabs(in - A1_Q) < A1_INFLOW * A1_Q);
  T_CHECK(fabs(out - in) < A1_STEADY * A1_Q);
  T_CHECK(fabs(ds) < A1_STEADY * A1_Q);
  /* the reservoir's level over the window */
  const double xr = A1_RES_PROBE;
  double p0 = NAN, p1 = NAN;
  T_CHECK(floor_pressure(run->output_dir, xr, end - window, end, &p0, &p1));
  const double H = p1 / rg;
  const double width = -A1_RES_X + A1_SLOPE * H; /* reservoir surface */
  const double drift = (p1 - p0) / rg * width / window;
  printf("  reservoir head at x = %.1f m: %.4f m at t = %g s, %.4f m at "
         "%g s: drift %+.2f %% of Q (target %.0f %%)\n", xr, p0 / rg,
         end - window, H, end, 100 * drift / A1_Q,
         100 * A1_STEADY);
  T_CHECK(fabs(drift) < A1_STEADY * A1_Q);
  const double Hd = dupuit_depth(A1_Q);
  printf("  upstream head %.3f m, Dupuit-Forchheimer with Ergun %.3f m "
         "(%+.1f %%, target %.0f %%)\n", H, Hd, 100 * (H - Hd) / Hd,
         100 * A1_DUPUIT);
  T_CHECK(fabs(H - Hd) < A1_DUPUIT * Hd);
  *head = H;
  /* the reservoir's surface from the gauge, against its head */
  double z[A1_GAUGES];
  const int ng = phreatic_line(run->output_dir, z, A1_GAUGES);
  T_CHECK_MSG(ng >= A1_GAUGES, "probe-phreatic.csv: %d gauges", ng);
  if (ng >= A1_GAUGES) {
    printf("  phreatic line (gauges at x = -0.5, 0.5, 1.0, 1.65, 2.3, 2.8 "
           "m): %.3f, %.3f, %.3f, %.3f, %.3f, %.3f m\n", z[0], z[1], z[2],
           z[3], z[4], z[5]);
    printf("  reservoir surface %.4f m, its bottom head %.4f m (%+.4f m, "
           "target %.2f m)\n", z[0], H, z[0] - H, A1_LEVEL);
    T_CHECK(fabs(z[0] - H) < A1_LEVEL);
  }
  /* the bottom head profile under the dam */
  const double xs[6] = {-0.5, 0.5, 1.0, 1.8, 2.6, 3.0};
  for (int k = 0; k < 6; k++) {
    double x[2] = {xs[k], A1_FLOOR};
    double h = fluid_sample(run, "water_pressure", 0, x) / rg;
    printf("  bottom head at x = %+.1f m: %.3f m\n", xs[k], h);
    T_CHECK(isfinite(h) && h >= 0 && h <= H);
  }
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  static char text[A1_BYTES], face[A1_BYTES];
  if (fluid_example_scene("dam-a1", "end: 200 s", A1_MESHED_END, text,
                          sizeof text))
    T_CHECK(fluid_text_replace(text, sizeof text, "size: 0.05", A1_SIZE));
  memcpy(face, text, sizeof face);
  T_CHECK(a1_seepage_face(face, sizeof face));
  char end_from[32], end_to[32];
  snprintf(end_from, sizeof end_from, "end: %g s", A1_MESHED_END);
  snprintf(end_to, sizeof end_to, "end: %g s", A1_END);
  T_CHECK(fluid_text_replace(face, sizeof face, end_from, end_to));
  double h_face = NAN, h_meshed = NAN;
  breach_run *run = t_failures ? NULL : fluid_run(ctx, "dam-a1-face", face);
  if (run) {
    check_run(run, A1_END, A1_WINDOW, &h_face);
    breach_run_destroy(&run);
  }
  run = t_failures ? NULL : fluid_run(ctx, "dam-a1", text);
  if (run) {
    check_run(run, A1_MESHED_END, A1_MESHED_WINDOW, &h_meshed);
    printf("  the example (flume meshed): upstream head %.4f m against %.4f "
           "m with the seepage face (%+.2f %%, target %.0f %%)\n", h_meshed,
           h_face, 100 * (h_meshed - h_face) / h_face, 100 * A1_MESHED);
    T_CHECK(fabs(h_meshed - h_face) < A1_MESHED * h_face);
    breach_run_destroy(&run);
  }
  breach_ctx_destroy(&ctx);
  return t_done("verify/fluid-dam-a1");
}
