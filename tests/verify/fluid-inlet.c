/* A discharge inlet the surface cuts (bc.c: fluid_bc_discharge).  A closed
 * tank (slip floor and walls, the air over the water under a pressure
 * face) fills through a discharge inlet that covers its whole left wall;
 * the inlet's `level` keeps the water's surface there at INL_LEVEL, so its
 * upper faces are dry and the face across the surface is part wet.  Nothing
 * else lets water in or out, so the ledger must count the discharge as its
 * inflow at every step and no outflow: the inlet's velocity is the
 * discharge over the measure of the wet part of its faces, taken at each
 * step's level set.  With the measure of the whole faces the inflow was
 * the discharge times the inlet's wet share, here about half of it.  In 2D
 * and in 3D (a slab of the tank, the inlet a face of the box). */
#include "fluid-test.h"

#include <stdio.h>

#define INL_H 0.05        /* [m] element size */
#define INL_LENGTH 1.0    /* [m] tank length (2D), 0.5 m in 3D */
#define INL_WIDTH 0.2     /* [m] slab width (3D) */
#define INL_TOP 0.4       /* [m] tank height: the inlet's height */
#define INL_LEVEL 0.2     /* [m] the water's initial level and the inlet's */
#define INL_Q2 0.002      /* [m^2/s] discharge per width (2D): 2 mm/s rise */
#define INL_Q3 0.0004     /* [m^3/s] discharge (3D): 4 mm/s rise */
#define INL_END 1.0       /* [s] the level rises by a few mm, under h */
#define INL_TOL 1e-9      /* [1] inflow per step vs the discharge: round-off
                             of the measure's sums */
#define INL_OUT 1e-12     /* [m^d/s] outflow: none can leave */
#define INL_ROWS 100000   /* ledger rows read */

/* The largest relative deviation of the ledger's inflow per step from q
 * and the largest outflow per step, from the run's volume series; 0 if it
 * could not be read. */
static int inflow_per_step(const char *dir, double q, double *dev,
                           double *outmax, long *steps)
{
  char file[4300], line[512];
  snprintf(file, sizeof file, "%s/series-water-volume.csv", dir);
  FILE *fp = fopen(file, "r");
  if (!fp) return 0;
  double t0 = NAN, in0 = NAN, out0 = NAN, t, in, out, stored;
  *dev = 0;
  *outmax = 0;
  *steps = 0;
  while (fgets(line, sizeof line, fp) && *steps < INL_ROWS) {
    if (sscanf(line, "%lf,%lf,%lf,%lf", &t, &in, &out, &stored) != 4) continue;
    if (isfinite(t0) && t > t0) {
      *dev = fmax(*dev, fabs((in - in0) / (t - t0) - q) / q);
      *outmax = fmax(*outmax, fabs(out - out0) / (t - t0));
      (*steps)++;
    }
    t0 = t;
    in0 = in;
    out0 = out;
  }
  fclose(fp);
  return *steps > 0;
}

/* Run the tank whose mesh `text` (size bytes) holds, with the water and
 * its inlet of discharge q appended, and check its ledger. */
static void check(breach_ctx *ctx, const char *name, char *text, size_t size,
                  double q)
{
  const size_t len = strlen(text);
  snprintf(text + len, size - len,
    "time: {end: %g, dt_max: 0.01}\n"
    "modules:\n"
    "  - name: water\n"
    "    plugin: fluid-levelset\n"
    "    params:\n"
    "      initial: {level: %g}\n"
    "      boundaries:\n"
    "        - {name: walls, type: slip}\n"
    "        - {name: inlet, type: discharge, value: %g, level: %g}\n"
    "        - {name: top, type: pressure, value: 0}\n",
    INL_END, INL_LEVEL, q, INL_LEVEL);
  breach_run *run = fluid_run(ctx, name, text);
  if (!run) return;
  double dev, outmax;
  long steps;
  T_CHECK(inflow_per_step(run->output_dir, q, &dev, &outmax, &steps));
  printf("  %s: %ld steps, inflow per step against the discharge: largest "
         "deviation %.2e (bound %.0e); largest outflow %.2e m^d/s\n", name,
         steps, dev, INL_TOL, outmax);
  T_CHECK(dev < INL_TOL);
  T_CHECK(outmax < INL_OUT);
  breach_run_destroy(&run);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  char text[4096];
  snprintf(text, sizeof text,
    "breach: 1\n"
    "mesh:\n"
    "  geometry:\n"
    "    dim: 2\n"
    "    size: %g\n"
    "    polygons:\n"
    "      - {region: tank, points: [[0, 0], [%g, 0], [%g, %g], [0, %g]]}\n"
    "    boundaries:\n"
    "      - {name: inlet, from: [0, 0], to: [0, %g]}\n"
    "      - {name: walls, from: [0, 0], to: [%g, 0]}\n"
    "      - {name: walls, from: [%g, 0], to: [%g, %g]}\n"
    "      - {name: top, from: [%g, %g], to: [0, %g]}\n",
    INL_H, INL_LENGTH, INL_LENGTH, INL_TOP, INL_TOP, INL_TOP, INL_LENGTH,
    INL_LENGTH, INL_LENGTH, INL_TOP, INL_LENGTH, INL_TOP, INL_TOP);
  check(ctx, "inlet-2d", text, sizeof text, INL_Q2);
  snprintf(text, sizeof text,
    "breach: 1\n"
    "mesh:\n"
    "  geometry:\n"
    "    dim: 3\n"
    "    size: %g\n"
    "    boxes:\n"
    "      - {region: tank, min: [0, 0, 0], max: [%g, %g, %g]}\n"
    "    boundaries:\n"
    "      - {name: inlet, plane: {point: [0, 0, 0], normal: [1, 0, 0]}}\n"
    "      - {name: walls, plane: {point: [%g, 0, 0], normal: [1, 0, 0]}}\n"
    "      - {name: walls, plane: {point: [0, 0, 0], normal: [0, 1, 0]}}\n"
    "      - {name: walls, plane: {point: [0, %g, 0], normal: [0, 1, 0]}}\n"
    "      - {name: walls, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}\n"
    "      - {name: top, plane: {point: [0, 0, %g], normal: [0, 0, 1]}}\n",
    INL_H, INL_LENGTH / 2, INL_WIDTH, INL_TOP, INL_LENGTH / 2, INL_WIDTH,
    INL_TOP);
  check(ctx, "inlet-3d", text, sizeof text, INL_Q3);
  breach_ctx_destroy(&ctx);
  return t_done("verify/fluid-inlet");
}
