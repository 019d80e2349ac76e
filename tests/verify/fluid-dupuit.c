/* Rectangular porous dam (VALIDATION.md case 11): steady seepage through a
 * porous block of length L between clear-water reservoirs at depths h1
 * upstream and h2 downstream, with the linear `darcy` law.
 *
 * The module writes the drag so that in steady porous flow grad p - rho g =
 * -i, with i = mu/kappa u (u the Darcy velocity, kappa the intrinsic
 * permeability given to `darcy`).  Hence u = -(kappa/mu) grad(p - rho g.x)
 * = -(kappa rho g/mu) grad(head): Darcy's law with hydraulic conductivity
 * K = kappa rho g / mu [m/s].  Dupuit's discharge per metre, exact for this
 * geometry even with a seepage face (Charnyi's proof), is
 *   q = K (h1^2 - h2^2) / (2 L),
 * and the free surface lies above the parabola h(x)^2 = h1^2 - (h1^2 - h2^2)
 * x/L (x from the upstream face).  The reservoirs are held by pressure
 * conditions on short floor segments, p = rho g h (hydrostatic at the floor,
 * so the reservoir's surface settles at h).  q is the integral of the
 * horizontal Darcy velocity over the wet part of vertical sections in the
 * block, averaged over three sections (they agree within 0.2 %).  The
 * volume ledger is not used: its boundary flux of nodal velocities at the
 * floor segments read 25 % above the sections in a trial (h = 0.04 m, mu =
 * 0.1 Pa s) although the stored volume stayed constant.
 *
 * The liquid is 1000 times as viscous as water (mu = 1 Pa s, kappa = K mu /
 * (rho g) = 1e-5 m^2): with water's viscosity the clear reservoirs slosh
 * and the flow at the floor pressure segments grows until the step falls
 * below dt_min (at h = 0.04 m with mu = 1e-3 Pa s, and at h = 0.025 m with
 * mu = 0.1 Pa s).  Darcy's law in the block is unaffected: the Brinkman
 * layer sqrt(kappa) = 3 mm is small against L. */
#include "fluid-test.h"

#define DUP_RHO 1000.0    /* [kg/m^3] water */
#define DUP_MU 1.0        /* [Pa s] viscous liquid: damps the reservoirs */
#define DUP_G 9.81        /* [m/s^2] */
#define DUP_K 0.1         /* [m/s] hydraulic conductivity: steady within
                             30 s, drag some 500 times the inertia */
#define DUP_L 1.0         /* [m] block length */
#define DUP_X0 0.5        /* [m] upstream face of the block */
#define DUP_H1 0.6        /* [m] upstream depth */
#define DUP_H2 0.2        /* [m] downstream depth */
#define DUP_TOP 0.8       /* [m] flume height */
#define DUP_SIZE 0.025    /* [m] mesh size */
#define DUP_N 0.4         /* [1] porosity of the block */
#define DUP_END 30.0      /* [s] end time: several seepage time scales
                             n L^2 / (K h1) */
#define DUP_TOL 0.03      /* [1] discharge error target */
#define DUP_SAMPLES 400   /* sample points over a section's height */

/* q [m^2/s] through the vertical section at x: midpoint rule on the wet
 * part (phi < 0) with the sampled horizontal velocity. */
static double section_discharge(breach_run *run, double x)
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
static double surface(breach_run *run, double x)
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

int main(void)
{
  breach_ctx *ctx = t_ctx();
  const double kappa = DUP_K * DUP_MU / (DUP_RHO * DUP_G);
  const double x1 = DUP_X0 + DUP_L, xe = x1 + DUP_X0;
  /* the pressure segments: the outer 60 % of each reservoir's floor */
  const double xa = 0.6 * DUP_X0, xb = x1 + 0.4 * DUP_X0;
  char text[4096];
  snprintf(text, sizeof text,
    "breach: 1\n"
    "mesh:\n"
    "  geometry:\n"
    "    dim: 2\n"
    "    size: %g\n"
    "    polygons:\n"
    "      - {region: in, points: [[0, 0], [%g, 0], [%g, %g], [0, %g]]}\n"
    "      - {region: up, points: [[%g, 0], [%g, 0], [%g, %g], [%g, %g]]}\n"
    "      - {region: rock, points: [[%g, 0], [%g, 0], [%g, %g], [%g, %g]]}\n"
    "      - {region: down, points: [[%g, 0], [%g, 0], [%g, %g], [%g, %g]]}\n"
    "      - {region: out, points: [[%g, 0], [%g, 0], [%g, %g], [%g, %g]]}\n"
    "    boundaries:\n"
    "      - {name: inlet, from: [0, 0], to: [%g, 0]}\n"
    "      - {name: outlet, from: [%g, 0], to: [%g, 0]}\n"
    "      - {name: walls, from: [0, 0], to: [0, %g]}\n"
    "      - {name: walls, from: [%g, 0], to: [%g, %g]}\n"
    "      - {name: walls, from: [%g, 0], to: [%g, 0]}\n"
    "time: {end: %g, dt_max: 0.02}\n"
    "modules:\n"
    "  - plugin: fluid-levelset\n"
    "    params:\n"
    "      density: %g\n"
    "      viscosity: %g\n"
    "      gravity: %g\n"
    "      resistance: {law: darcy, permeability: %.17g m^2}\n"
    "      materials:\n"
    "        - {region: rock, porosity: %g, diameter: 0.01 m}\n"
    "      initial:\n"
    "        level: %g m\n"
    "        boxes:\n"
    "          - {min: [-1, -1], max: [%g, %g]}\n"
    "          - {min: [-1, -1], max: [%g, %g]}\n"
    "      boundaries:\n"
    "        - {name: walls, type: slip}\n"
    "        - {name: inlet, type: pressure, value: %.17g Pa}\n"
    "        - {name: outlet, type: pressure, value: %.17g Pa}\n",
    DUP_SIZE, xa, xa, DUP_TOP, DUP_TOP,
    xa, DUP_X0, DUP_X0, DUP_TOP, xa, DUP_TOP,
    DUP_X0, x1, x1, DUP_TOP, DUP_X0, DUP_TOP,
    x1, xb, xb, DUP_TOP, x1, DUP_TOP,
    xb, xe, xe, DUP_TOP, xb, DUP_TOP,
    xa, xb, xe, DUP_TOP, xe, xe, DUP_TOP, xa, xb,
    DUP_END, DUP_RHO, DUP_MU, DUP_G, kappa, DUP_N, DUP_H2,
    DUP_X0, DUP_H1, x1, 0.5 * (DUP_H1 + DUP_H2),
    DUP_RHO * DUP_G * DUP_H1, DUP_RHO * DUP_G * DUP_H2);
  breach_run *run = fluid_run(ctx, "dupuit", text);
  if (run) {
    const double dh = DUP_H1 * DUP_H1 - DUP_H2 * DUP_H2;
    const double exact = DUP_K * dh / (2 * DUP_L);
    double q = 0, spread = 0, qs[3];
    for (int k = 0; k < 3; k++) {
      qs[k] = section_discharge(run, DUP_X0 + DUP_L * (k + 1) / 4.0);
      q += qs[k] / 3;
    }
    for (int k = 0; k < 3; k++) spread = fmax(spread, fabs(qs[k] - q) / exact);
    double err = fabs(q - exact) / exact;
    printf("  Dupuit: mesh size %g m, q = %.5f m^2/s (sections %.5f %.5f "
           "%.5f), Dupuit %.5f m^2/s, error %.2f %% (target %.0f %%)\n",
           DUP_SIZE, q, qs[0], qs[1], qs[2], exact, 100 * err, 100 * DUP_TOL);
    T_CHECK(err < DUP_TOL);
    T_CHECK(spread < DUP_TOL);
    printf("  reservoir levels %.4f m (h1 %.2f m), %.4f m (h2 %.2f m)\n",
           surface(run, 0.5 * DUP_X0), DUP_H1, surface(run, xe - 0.5 * DUP_X0),
           DUP_H2);
    for (int k = 1; k <= 4; k++) {
      double xr = DUP_L * k / 5.0, hs = surface(run, DUP_X0 + xr);
      double hd = sqrt(DUP_H1 * DUP_H1 - dh * xr / DUP_L);
      printf("  surface at x/L = %.1f: %.4f m, Dupuit parabola %.4f m\n",
             xr / DUP_L, hs, hd);
      T_CHECK(hs > hd - 0.5 * DUP_SIZE);
    }
    breach_run_destroy(&run);
  }
  breach_ctx_destroy(&ctx);
  return t_done("verify/fluid-dupuit");
}
