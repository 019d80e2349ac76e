/* Lid-driven cavity (VALIDATION.md case 7): the steady centreline
 * velocities of a unit cavity at Re = 100 against Ghia, Ghia & Shin (1982),
 * tests/data/ghia-1982-*.csv.  Target: max abs error below 0.02. */
#include "fluid-test.h"

/* [m] element size: 1/40 of the cavity resolves the Re = 100 vortex to
 * well within the target on an unstructured mesh */
#define CAVITY_SIZE 0.03125
/* [s] simulated time: ~15 viscous-convective times reach the steady state */
#define CAVITY_END 8.0
#define CAVITY_TOL 0.02

/* Max abs error of the velocity component c along the centreline against
 * column col of the Ghia file (first column: the coordinate along it). */
static double centreline_error(breach_run *run, const char *file, int c,
                               int col)
{
  FILE *fp = fopen(t_data(file), "r");
  if (!fp) {
    t_fail(__FILE__, __LINE__, "cannot open %s", file);
    return INFINITY;
  }
  char line[256];
  double err = 0;
  int rows = 0;
  while (fgets(line, sizeof line, fp)) {
    if (line[0] == '#' || line[0] == 'x' || line[0] == 'y') continue;
    double v[4];
    if (sscanf(line, "%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3]) != 4) continue;
    double x[2] = {0.5, 0.5};
    x[c == 0 ? 1 : 0] = v[0];
    double u = fluid_sample(run, "water_velocity", c, x);
    err = fmax(err, fabs(u - v[col]));
    rows++;
  }
  fclose(fp);
  T_CHECK(rows > 10);
  return err;
}

static void cavity(breach_ctx *ctx, int re)
{
  char text[4096];
  snprintf(text, sizeof text,
    "breach: 1\n"
    "mesh:\n"
    "  geometry:\n"
    "    dim: 2\n"
    "    size: %g\n"
    "    polygons:\n"
    "      - {region: water, points: [[0, 0], [1, 0], [1, 1], [0, 1]]}\n"
    "    boundaries:\n"
    "      - {name: lid, from: [0, 1], to: [1, 1]}\n"
    "      - {name: walls, from: [0, 0], to: [1, 0]}\n"
    "      - {name: walls, from: [0, 0], to: [0, 1]}\n"
    "      - {name: walls, from: [1, 0], to: [1, 1]}\n"
    "time: {end: %g, dt_max: 0.05}\n"
    "modules:\n"
    "  - plugin: fluid-levelset\n"
    "    params:\n"
    "      density: 1\n"
    "      viscosity: %g\n"
    "      gravity: 0\n"
    "      boundaries:\n"
    "        - {name: lid, type: velocity, value: [1, 0]}\n"
    "        - {name: walls, type: noslip}\n",
    CAVITY_SIZE, CAVITY_END, 1.0 / re);
  char name[32];
  snprintf(name, sizeof name, "cavity-re%d", re);
  breach_run *run = fluid_run(ctx, name, text);
  if (!run) return;
  int col = re == 100 ? 1 : re == 400 ? 2 : 3;
  double eu = centreline_error(run, "ghia-1982-u-centreline.csv", 0, col);
  double ev = centreline_error(run, "ghia-1982-v-centreline.csv", 1, col);
  printf("  Re %d, h = %g: max |u - Ghia| = %.4f, max |v - Ghia| = %.4f "
         "(target %.2f)\n", re, CAVITY_SIZE, eu, ev, CAVITY_TOL);
  T_CHECK(eu < CAVITY_TOL);
  T_CHECK(ev < CAVITY_TOL);
  breach_run_destroy(&run);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  cavity(ctx, 100);
  breach_ctx_destroy(&ctx);
  return t_done("verify/fluid-cavity");
}
