/* Water at rest with a free surface: the hydrostatic tank (VALIDATION.md
 * case 5: pressure within 0.5 % of rho g h, spurious velocity below 1e-4
 * m/s after 5 s) and the half-porous tank (case 6: a porous block n = 0.5,
 * D = 0.35 m in half of a tank 5 m deep; pressure at 3 m depth within
 * 0.5 % of 29 430 Pa). */
#include "fluid-test.h"

#define RHO_G (1000.0 * 9.81) /* [Pa/m] water */
#define TANK_TOL 0.005
#define TANK_SPURIOUS 1e-4    /* [m/s] */

/* Largest speed over the nodes of field water_velocity with phi < 0. */
static double wet_speed(breach_run *run)
{
  const double *u = breach_field_data(breach_fields_find(run->fields, "water_velocity"), 0);
  const double *phi = breach_field_data(breach_fields_find(run->fields, "water_level_set"), 0);
  double s = 0;
  for (breach_idx i = 0; i < run->mesh->n_nodes; i++)
    if (phi[i] < 0) s = fmax(s, hypot(u[2 * i], u[2 * i + 1]));
  return s;
}

static void tank(breach_ctx *ctx)
{
  const double depth = 0.5;
  breach_run *run = fluid_run(ctx, "tank",
    "breach: 1\n"
    "mesh:\n"
    "  geometry:\n"
    "    dim: 2\n"
    "    size: 0.05\n"
    "    polygons:\n"
    "      - {region: tank, points: [[0, 0], [1, 0], [1, 0.8], [0, 0.8]]}\n"
    "    boundaries:\n"
    "      - {name: walls, from: [0, 0], to: [1, 0]}\n"
    "      - {name: walls, from: [0, 0], to: [0, 0.8]}\n"
    "      - {name: walls, from: [1, 0], to: [1, 0.8]}\n"
    "time: {end: 5, dt_max: 0.01}\n"
    "modules:\n"
    "  - plugin: fluid-levelset\n"
    "    params:\n"
    "      initial: {level: 0.5 m}\n"
    "      boundaries:\n"
    "        - {name: walls, type: slip}\n");
  if (!run) return;
  double err = 0;
  for (int k = 0; k <= 8; k++)
    for (int l = 1; l <= 9; l++) {
      double x[2] = {0.05 + 0.1125 * k, 0.05 * l};
      double p = fluid_sample(run, "water_pressure", 0, x);
      err = fmax(err, fabs(p - RHO_G * (depth - x[1])));
    }
  double speed = wet_speed(run);
  printf("  hydrostatic tank: max |p - rho g h| = %.2f Pa = %.3f %% of rho g "
         "h; max wet speed %.2e m/s after 5 s\n", err,
         100 * err / (RHO_G * depth), speed);
  T_CHECK(err < TANK_TOL * RHO_G * depth);
  T_CHECK(speed < TANK_SPURIOUS);
  breach_run_destroy(&run);
}

static void half_porous(breach_ctx *ctx)
{
  breach_run *run = fluid_run(ctx, "half-porous",
    "breach: 1\n"
    "mesh:\n"
    "  geometry:\n"
    "    dim: 2\n"
    "    size: 0.25\n"
    "    polygons:\n"
    "      - {region: clear, points: [[0, 0], [1, 0], [1, 6], [0, 6]]}\n"
    "      - {region: rock, points: [[1, 0], [2, 0], [2, 6], [1, 6]]}\n"
    "    boundaries:\n"
    "      - {name: walls, from: [0, 0], to: [2, 0]}\n"
    "      - {name: walls, from: [0, 0], to: [0, 6]}\n"
    "      - {name: walls, from: [2, 0], to: [2, 6]}\n"
    "time: {end: 5, dt_max: 0.02}\n"
    "modules:\n"
    "  - plugin: fluid-levelset\n"
    "    params:\n"
    "      initial: {level: 5 m}\n"
    "      materials:\n"
    "        - {region: rock, porosity: 0.5, diameter: 0.35 m}\n"
    "      boundaries:\n"
    "        - {name: walls, type: slip}\n");
  if (!run) return;
  double a[2] = {0.5, 2.0}, b[2] = {1.5, 2.0};
  double pa = fluid_sample(run, "water_pressure", 0, a);
  double pb = fluid_sample(run, "water_pressure", 0, b);
  double exact = RHO_G * 3.0;
  double err = fmax(fabs(pa - exact), fabs(pb - exact)) / exact;
  printf("  half-porous tank: p at 3 m depth %.1f Pa (clear), %.1f Pa "
         "(porous), exact %.0f Pa, error %.3f %%; max wet speed %.2e m/s\n",
         pa, pb, exact, 100 * err, wet_speed(run));
  T_CHECK(err < TANK_TOL);
  breach_run_destroy(&run);
}

/* The same tank in 3D: the one implementation with dim = 3. */
static void tank3d(breach_ctx *ctx)
{
  const double depth = 0.4;
  breach_run *run = fluid_run(ctx, "tank3d",
    "breach: 1\n"
    "mesh:\n"
    "  geometry:\n"
    "    dim: 3\n"
    "    size: 0.07\n"
    "    boxes:\n"
    "      - {region: tank, min: [0, 0, 0], max: [0.6, 0.4, 0.6]}\n"
    "    boundaries:\n"
    "      - {name: bottom, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}\n"
    "      - {name: x0, plane: {point: [0, 0, 0], normal: [1, 0, 0]}}\n"
    "      - {name: x1, plane: {point: [0.6, 0, 0], normal: [1, 0, 0]}}\n"
    "      - {name: y0, plane: {point: [0, 0, 0], normal: [0, 1, 0]}}\n"
    "      - {name: y1, plane: {point: [0, 0.4, 0], normal: [0, 1, 0]}}\n"
    "time: {end: 2, dt_max: 0.01}\n"
    "modules:\n"
    "  - plugin: fluid-levelset\n"
    "    params:\n"
    "      initial: {level: 0.4 m}\n"
    "      boundaries:\n"
    "        - {name: bottom, type: slip}\n"
    "        - {name: x0, type: slip}\n"
    "        - {name: x1, type: slip}\n"
    "        - {name: y0, type: slip}\n"
    "        - {name: y1, type: slip}\n");
  if (!run) return;
  double err = 0;
  for (int k = 0; k <= 4; k++)
    for (int l = 1; l <= 7; l++) {
      double x[3] = {0.05 + 0.125 * k, 0.2, 0.05 * l};
      double p = fluid_sample(run, "water_pressure", 0, x);
      err = fmax(err, fabs(p - RHO_G * (depth - x[2])));
    }
  const double *u = breach_field_data(breach_fields_find(run->fields, "water_velocity"), 0);
  const double *phi = breach_field_data(breach_fields_find(run->fields, "water_level_set"), 0);
  double speed = 0;
  for (breach_idx i = 0; i < run->mesh->n_nodes; i++)
    if (phi[i] < 0)
      speed = fmax(speed, sqrt(u[3 * i] * u[3 * i] + u[3 * i + 1] * u[3 * i + 1] +
                               u[3 * i + 2] * u[3 * i + 2]));
  printf("  3D tank: max |p - rho g h| = %.2f Pa = %.3f %% of rho g h; max "
         "wet speed %.2e m/s after 2 s\n", err, 100 * err / (RHO_G * depth),
         speed);
  T_CHECK(err < TANK_TOL * RHO_G * depth);
  T_CHECK(speed < TANK_SPURIOUS);
  breach_run_destroy(&run);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  tank(ctx);
  tank3d(ctx);
  half_porous(ctx);
  breach_ctx_destroy(&ctx);
  return t_done("verify/fluid-tank");
}
