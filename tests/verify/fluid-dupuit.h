/* Rectangular porous dam (VALIDATION.md case 11), shared by the
 * verification test and the benchmark: steady seepage of water
 * (rho 1000 kg/m^3, mu 1e-3 Pa s) through a porous block of length L
 * between reservoirs at depths h1 upstream and h2 downstream, with the
 * linear `darcy` law.
 *
 * The module writes the drag so that in steady porous flow grad p - rho g =
 * -i, with i = mu/kappa u (u the Darcy velocity, kappa the intrinsic
 * permeability given to `darcy`).  Hence u = -(kappa rho g/mu) grad(head):
 * Darcy's law with hydraulic conductivity K = kappa rho g / mu [m/s].
 * Dupuit's discharge per metre, exact for this geometry even with a seepage
 * face (Charnyi's proof), is
 *   q = K (h1^2 - h2^2) / (2 L),
 * and the free surface lies above the parabola h(x)^2 = h1^2 - (h1^2 - h2^2)
 * x/L (x from the upstream face).
 *
 * Only the block is meshed: the reservoirs are its vertical faces, pressure
 * boundaries with a `level` (p = rho g (h - y) below h, 0 above: the
 * upstream face, the downstream face below h2 and the seepage face above
 * it), which also carry the reservoir's surface into the level set where
 * water enters.  Clear-water reservoirs in the mesh slosh with water's
 * viscosity and never settle within a CI-sized run; the faces need none.
 *
 * q is measured twice: by the volume ledger (its consistent boundary flux,
 * over the last DUP_WINDOW seconds) and by the horizontal Darcy velocity
 * integrated over the wet part of three vertical sections. */
#ifndef BREACH_FLUID_DUPUIT_H
#define BREACH_FLUID_DUPUIT_H
#include "fluid-ledger.h"

#define DUP_RHO 1000.0    /* [kg/m^3] water */
#define DUP_MU 1e-3       /* [Pa s] water */
#define DUP_G 9.81        /* [m/s^2] */
#define DUP_K 0.1         /* [m/s] hydraulic conductivity (coarse gravel):
                             steady within 10 s */
#define DUP_L 1.0         /* [m] block length */
#define DUP_H1 0.6        /* [m] upstream depth */
#define DUP_H2 0.2        /* [m] downstream depth */
#define DUP_TOP 0.8       /* [m] block height */
#define DUP_SIZE 0.025    /* [m] mesh size of the verification test */
#define DUP_N 0.4         /* [1] porosity of the block */
#define DUP_END 20.0      /* [s] end time: three seepage time scales
                             n L^2 / (K h1) = 6.7 s */
#define DUP_WINDOW 5.0    /* [s] final window of the ledger's rates */
#define DUP_TOL 0.03      /* [1] discharge error target */
#define DUP_BALANCE 0.01  /* [1] steady state: out = in within 1 % */
#define DUP_SAMPLES 400   /* sample points over a section's height */

/* q [m^2/s] through the vertical section at x: midpoint rule on the wet
 * part (phi < 0) with the sampled horizontal velocity. */
static inline double section_discharge(breach_run *run, double x)
{
  double q = 0, dy = DUP_TOP / DUP_SAMPLES;
  for (int k = 0; k < DUP_SAMPLES; k++) {
    double p[2] = {x, (k + 0.5) * dy};
    if (fluid_sample(run, "water_level_set", 0, p) < 0)
      q += fluid_sample(run, "water_velocity", 0, p) * dy;
  }
  return q;
}

/* Free-surface height [m] at x: the first sign change of phi going up. */
static inline double surface(breach_run *run, double x)
{
  double dy = DUP_TOP / DUP_SAMPLES, prev = -1, yprev = 0;
  for (int k = 0; k <= DUP_SAMPLES; k++) {
    double p[2] = {x, fmin(k * dy, DUP_TOP - 1e-9)};
    double phi = fluid_sample(run, "water_level_set", 0, p);
    if (phi >= 0) return yprev + (p[1] - yprev) * (-prev) / (phi - prev);
    prev = phi;
    yprev = p[1];
  }
  return DUP_TOP;
}


/* The case's scene for mesh size `size` [m] up to time `end` [s] into
 * text (len bytes). */
static inline void dupuit_scene(double size, double end, char *text,
                                size_t len)
{
  const double kappa = DUP_K * DUP_MU / (DUP_RHO * DUP_G);
  snprintf(text, len,
    "breach: 1\n"
    "mesh:\n"
    "  geometry:\n"
    "    dim: 2\n"
    "    size: %g\n"
    "    polygons:\n"
    "      - {region: rock, points: [[0, 0], [%g, 0], [%g, %g], [0, %g]]}\n"
    "    boundaries:\n"
    "      - {name: upstream, from: [0, 0], to: [0, %g]}\n"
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
    "      resistance: {law: darcy, permeability: %.17g m^2}\n"
    "      materials:\n"
    "        - {region: rock, porosity: %g, diameter: 0.01 m}\n"
    "      initial:\n"
    "        boxes: [{min: [-1, -1], max: [%g, %g]}]\n"
    "      boundaries:\n"
    "        - {name: floor, type: slip}\n"
    "        - {name: upstream, type: pressure, level: %g m}\n"
    "        - {name: downstream, type: pressure, level: %g m}\n"
    "output:\n"
    "  fields: [water_level_set]\n"
    "  every: %g\n",
    size, DUP_L, DUP_L, DUP_TOP, DUP_TOP, DUP_TOP, DUP_L, DUP_L, DUP_TOP,
    DUP_L, end, DUP_RHO, DUP_MU, DUP_G, kappa, DUP_N, DUP_L + 1,
    0.5 * (DUP_H1 + DUP_H2), DUP_H1, DUP_H2, end);
}

/* Discharge per metre by Dupuit's formula [m^2/s]. */
static inline double dupuit_exact(void)
{
  return DUP_K * (DUP_H1 * DUP_H1 - DUP_H2 * DUP_H2) / (2 * DUP_L);
}

/* Mean discharge [m^2/s] over three vertical sections at L/4, L/2, 3L/4,
 * and the largest deviation of one section from the mean relative to
 * Dupuit's q (spread). */
static inline double dupuit_sections(breach_run *run, double *spread)
{
  double q = 0, qs[3];
  for (int k = 0; k < 3; k++) {
    qs[k] = section_discharge(run, DUP_L * (k + 1) / 4.0);
    q += qs[k] / 3;
  }
  *spread = 0;
  for (int k = 0; k < 3; k++)
    *spread = fmax(*spread, fabs(qs[k] - q) / dupuit_exact());
  return q;
}

#endif
