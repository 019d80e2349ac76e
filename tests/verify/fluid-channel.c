/* Channel flows of the water module: plane Poiseuille flow driven by a
 * pressure difference (VALIDATION.md case 8, within 0.5 % of the parabola)
 * and a packed column (case 10: the pressure drop per length through a
 * porous block matches Ergun's formula within 0.5 %). */
#include "fluid-test.h"

/* Poiseuille: [m] channel length and height, [Pa s] viscosity with
 * density 1, [m/s] centre velocity of the analytic parabola. */
#define POIS_L 2.0
#define POIS_H 1.0
#define POIS_MU 0.1
#define POIS_UMAX 0.1
#define POIS_TOL 0.005

static void poiseuille(breach_ctx *ctx)
{
  /* u(y) = G / (2 mu) y (H - y), u_max = G H^2 / (8 mu) */
  const double G = 8.0 * POIS_MU * POIS_UMAX / (POIS_H * POIS_H);
  char text[4096];
  snprintf(text, sizeof text,
    "breach: 1\n"
    "mesh:\n"
    "  geometry:\n"
    "    dim: 2\n"
    "    size: 0.0625\n"
    "    polygons:\n"
    "      - {region: water, points: [[0, 0], [%g, 0], [%g, %g], [0, %g]]}\n"
    "    boundaries:\n"
    "      - {name: inlet, from: [0, 0], to: [0, %g]}\n"
    "      - {name: outlet, from: [%g, 0], to: [%g, %g]}\n"
    "      - {name: walls, from: [0, 0], to: [%g, 0]}\n"
    "      - {name: walls, from: [0, %g], to: [%g, %g]}\n"
    "time: {end: 8, dt_max: 0.05}\n"
    "modules:\n"
    "  - plugin: fluid-levelset\n"
    "    params:\n"
    "      density: 1\n"
    "      viscosity: %g\n"
    "      gravity: 0\n"
    "      boundaries:\n"
    "        - {name: inlet, type: pressure, value: %.17g}\n"
    "        - {name: outlet, type: pressure, value: 0}\n"
    "        - {name: walls, type: noslip}\n"
    "physics: {water_density: 1, water_viscosity: %g, gravity: [0, 0]}\n",
    POIS_L, POIS_L, POIS_H, POIS_H, POIS_H, POIS_L, POIS_L, POIS_H, POIS_L,
    POIS_H, POIS_L, POIS_H, POIS_MU, G * POIS_L, POIS_MU);
  breach_run *run = fluid_run(ctx, "poiseuille", text);
  if (!run) return;
  double err = 0;
  for (int k = 1; k < 20; k++) {
    double y = POIS_H * k / 20.0, x[2] = {0.5 * POIS_L, y};
    double exact = G / (2 * POIS_MU) * y * (POIS_H - y);
    double u = fluid_sample(run, "water_velocity", 0, x);
    double v = fluid_sample(run, "water_velocity", 1, x);
    err = fmax(err, fmax(fabs(u - exact), fabs(v)) / POIS_UMAX);
  }
  printf("  Poiseuille: max error at mid-length %.3f %% of u_max (target "
         "%.1f %%)\n", 100 * err, 100 * POIS_TOL);
  T_CHECK(err < POIS_TOL);
  breach_run_destroy(&run);
}

/* Packed column: [m/s] Darcy velocity, porosity, [m] grain diameter,
 * water at [kg/m^3], [Pa s]. */
#define COL_U 0.05
#define COL_N 0.4
#define COL_D 0.035
#define COL_RHO 1000.0
#define COL_MU 1.0e-3
#define COL_TOL 0.005

static void packed_column(breach_ctx *ctx)
{
  char text[4096];
  snprintf(text, sizeof text,
    "breach: 1\n"
    "mesh:\n"
    "  geometry:\n"
    "    dim: 2\n"
    "    size: 0.05\n"
    "    polygons:\n"
    "      - {region: up, points: [[0, 0], [1, 0], [1, 0.5], [0, 0.5]]}\n"
    "      - {region: rock, points: [[1, 0], [2, 0], [2, 0.5], [1, 0.5]]}\n"
    "      - {region: down, points: [[2, 0], [3, 0], [3, 0.5], [2, 0.5]]}\n"
    "    boundaries:\n"
    "      - {name: inlet, from: [0, 0], to: [0, 0.5]}\n"
    "      - {name: outlet, from: [3, 0], to: [3, 0.5]}\n"
    "      - {name: walls, from: [0, 0], to: [3, 0]}\n"
    "      - {name: walls, from: [0, 0.5], to: [3, 0.5]}\n"
    "time: {end: 2, dt_max: 0.005}\n"
    "modules:\n"
    "  - plugin: fluid-levelset\n"
    "    params:\n"
    "      density: %g\n"
    "      viscosity: %g\n"
    "      gravity: 0\n"
    "      resistance: ergun\n"
    "      materials:\n"
    "        - {region: rock, porosity: %g, diameter: %g m}\n"
    "      boundaries:\n"
    "        - {name: inlet, type: velocity, value: [%g, 0]}\n"
    "        - {name: outlet, type: pressure, value: 0 Pa}\n"
    "        - {name: walls, type: slip}\n"
    "physics: {water_density: %g, water_viscosity: %g, gravity: [0, 0]}\n",
    COL_RHO, COL_MU, COL_N, COL_D, COL_U, COL_RHO, COL_MU);
  breach_run *run = fluid_run(ctx, "column", text);
  if (!run) return;
  const double n3 = COL_N * COL_N * COL_N, m = 1 - COL_N;
  const double ergun = 150 * COL_MU * m * m * COL_U / (n3 * COL_D * COL_D) +
                       1.75 * COL_RHO * m * COL_U * COL_U / (n3 * COL_D);
  /* least-squares slope of p(x) over the middle of the block at three
   * heights (away from the porosity jumps at x = 1 and 2) */
  double sx = 0, sp = 0, sxx = 0, sxp = 0;
  int np = 0;
  for (int k = 0; k <= 12; k++)
    for (int l = 1; l <= 3; l++) {
      double x[2] = {1.2 + 0.05 * k, 0.125 * l};
      double pv = fluid_sample(run, "water_pressure", 0, x);
      sx += x[0];
      sp += pv;
      sxx += x[0] * x[0];
      sxp += x[0] * pv;
      np++;
    }
  double drop = -(np * sxp - sx * sp) / (np * sxx - sx * sx);
  double err = fabs(drop - ergun) / ergun;
  printf("  packed column: dP/L = %.2f Pa/m, Ergun %.2f Pa/m, error %.3f %% "
         "(target %.1f %%)\n", drop, ergun, 100 * err, 100 * COL_TOL);
  T_CHECK(err < COL_TOL);
  breach_run_destroy(&run);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  poiseuille(ctx);
  packed_column(ctx);
  breach_ctx_destroy(&ctx);
  return t_done("verify/fluid-channel");
}
