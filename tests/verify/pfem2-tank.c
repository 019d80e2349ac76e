/* Still rockfill tank (VALIDATION.md case 1, thesis section 4.1): 1 m of
 * rockfill (rho = 1490, phi = 30 deg, visco-rigid) under 0.5 m of air in a
 * closed 1 m wide tank with slip walls and p = 0 on the top.  Targets: the
 * bottom pressure rho g h = 14 617 Pa (plus the air column's 4.9 Pa) within
 * 0.5 %, no drift, rockfill at rest.  CI simulates 2 s (3D: 0.5 s) instead
 * of 10 s; the 10 s runs are in docs/theory-pfem2.md. */
#include "pfem2-test.h"

#include <math.h>

#define TANK_SIZE 0.1       /* [m] element size: the thesis' 338 elements */
#define TANK_END 2.0        /* [s] simulated (CI time; the case asks 10 s) */
#define TANK_ROCK 1490.0    /* [kg/m^3] */
#define TANK_AIR 1.0        /* [kg/m^3] */
#define TANK_G 9.81         /* [m/s^2] */
#define TANK_H 1.0          /* [m] rockfill depth */
#define TANK_TOP 1.5        /* [m] tank height */
#define PRESSURE_TOL 0.005  /* [1] case 1 */
#define DRIFT_TOL 0.001     /* [1] relative change of the bottom pressure
                               over the second half of the run */
/* [m/s] case 1: velocity at the rockfill nodes (the solved field; the
 * particles' FLIP velocities carry more noise, reported in the series) */
#define ROCK_SPEED_TOL 1e-6

static const char scene_fmt[] =
  "breach: 1\n"
  "mesh:\n"
  "  geometry:\n"
  "    dim: 2\n"
  "    size: %g\n"
  "    polygons:\n"
  "      - {region: rock, points: [[0, 0], [1, 0], [1, %g], [0, %g]]}\n"
  "      - {region: air, points: [[0, %g], [1, %g], [1, %g], [0, %g]]}\n"
  "    boundaries:\n"
  "      - {name: walls, from: [0, 0], to: [1, 0]}\n"
  "      - {name: walls, from: [1, 0], to: [1, %g]}\n"
  "      - {name: walls, from: [0, 0], to: [0, %g]}\n"
  "      - {name: top, from: [0, %g], to: [1, %g]}\n"
  "time: {end: %g, dt_max: 0.01}\n"
  "modules:\n"
  "  - name: pfem2\n"
  "    plugin: pfem2\n"
  "    params:\n"
  "      rockfill: {regions: [rock]}\n"
  "      constitutive: {law: visco-rigid, viscosity: 0.01, friction_deg: 30}\n"
  "      boundaries:\n"
  "        - {name: walls, type: slip}\n"
  "        - {name: top, type: pressure, value: 0}\n"
  "%s"
  "output: {every: %g, fields: [rock_pressure, rock_velocity, rock_phase]}\n";

/* Mean bottom pressure [Pa] and the largest deviation from it. */
static double bottom_pressure(breach_run *run, double *spread)
{
  const struct breach_mesh *m = run->mesh;
  const double *p = pfem2_field(run, "rock_pressure");
  double sum = 0, lo = INFINITY, hi = -INFINITY;
  int n = 0;
  for (breach_idx i = 0; i < m->n_nodes; i++) {
    if (fabs(m->x[2 * i + 1]) > 1e-9) continue;
    sum += p[i];
    lo = fmin(lo, p[i]);
    hi = fmax(hi, p[i]);
    n++;
  }
  *spread = hi - lo;
  return n ? sum / n : NAN;
}

static void tank(breach_ctx *ctx)
{
  char text[4096];
  const double H = TANK_H, T = TANK_TOP;
  snprintf(text, sizeof text, scene_fmt, TANK_SIZE, H, H, H, H, T, T, T, T, T,
           T, TANK_END / 2, "      air_layers: -1\n", TANK_END / 2);
  double wall1 = 0, wall2 = 0;
  breach_run *run = pfem2_run(ctx, "tank-half", text, &wall1);
  if (!run) return;
  double spread1, p1 = bottom_pressure(run, &spread1);
  breach_run_destroy(&run);
  snprintf(text, sizeof text, scene_fmt, TANK_SIZE, H, H, H, H, T, T, T, T, T,
           T, TANK_END, "      air_layers: -1\n", TANK_END / 2);
  run = pfem2_run(ctx, "tank", text, &wall2);
  if (!run) return;
  double spread2, p2 = bottom_pressure(run, &spread2);
  const double exact = TANK_ROCK * TANK_G * H + TANK_AIR * TANK_G * (T - H);
  const struct breach_mesh *m = run->mesh;
  const double *u = pfem2_field(run, "rock_velocity");
  const double *ph = pfem2_field(run, "rock_phase");
  double rock_speed = 0, air_speed = 0;
  for (breach_idx i = 0; i < m->n_nodes; i++) {
    double s = hypot(u[2 * i], u[2 * i + 1]);
    if (ph[i] < 0) rock_speed = fmax(rock_speed, s);
    else air_speed = fmax(air_speed, s);
  }
  double err = fabs(p2 - exact) / exact, drift = fabs(p2 - p1) / exact;
  printf("  still tank, %ld elements, %g s simulated in %.2f s wall: bottom "
         "pressure %.1f Pa (exact %.1f, error %.3f %%, spread %.1f Pa), drift "
         "over the second half %.4f %%, largest speed at rockfill nodes %.2e "
         "m/s, at air nodes %.2e m/s\n", (long)m->n_elems, TANK_END, wall2,
         p2, exact, 100 * err, spread2, 100 * drift, rock_speed, air_speed);
  T_CHECK(err < PRESSURE_TOL);
  T_CHECK(spread2 < PRESSURE_TOL * exact);
  T_CHECK(drift < DRIFT_TOL);
  T_CHECK(rock_speed < ROCK_SPEED_TOL);
  breach_run_destroy(&run);

  /* the same with two layers of air elements solved around the rockfill */
  snprintf(text, sizeof text, scene_fmt, TANK_SIZE, H, H, H, H, T, T, T, T, T,
           T, TANK_END, "      air_layers: 2\n", TANK_END / 2);
  double wall3 = 0;
  run = pfem2_run(ctx, "tank-band", text, &wall3);
  if (!run) return;
  double spread3, p3 = bottom_pressure(run, &spread3);
  char series[4400];
  snprintf(series, sizeof series, "%s/out-tank-band/series-pfem2.csv", t_tmpdir());
  FILE *fp = fopen(series, "r");
  double share = NAN, v[9];
  char line[512];
  while (fp && fgets(line, sizeof line, fp))
    if (sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2],
               &v[3], &v[4], &v[5], &v[6], &v[7], &v[8]) == 9)
      share = v[7];
  if (fp) fclose(fp);
  m = run->mesh;
  u = pfem2_field(run, "rock_velocity");
  ph = pfem2_field(run, "rock_phase");
  rock_speed = 0;
  for (breach_idx i = 0; i < m->n_nodes; i++)
    if (ph[i] < 0) rock_speed = fmax(rock_speed, hypot(u[2 * i], u[2 * i + 1]));
  err = fabs(p3 - exact) / exact;
  printf("  still tank with 2 air layers: %.0f %% of the elements solved, "
         "%.2f s wall: bottom pressure %.1f Pa (error %.3f %%), largest speed "
         "at rockfill nodes %.2e m/s\n", 100 * share, wall3, p3, 100 * err,
         rock_speed);
  /* the band's edge carries the hydrostatic air beyond it: the same
   * targets as the whole tank */
  T_CHECK(share < 1.0);
  T_CHECK(err < PRESSURE_TOL);
  T_CHECK(rock_speed < ROCK_SPEED_TOL);
  breach_run_destroy(&run);
}

/* The same tank in 3D (1 x 1 m floor, 0.25 m tetrahedra), over
 * TANK3D_END: the implicit step and the cut-element geometry in 3D.  Two
 * meshes: the rockfill region's top on the nodes at 1 m, and the mesh's
 * regions split at TANK3D_SPLIT with the rockfill a box up to 1 m, so that
 * the interface crosses elements (cut into a tetrahedron and a prism, or
 * two prisms). */
#define TANK3D_END 0.5      /* [s] CI time */
#define TANK3D_SPLIT 1.1    /* [m] no node layer at the rockfill surface */
static const char scene3d_fmt[] =
  "breach: 1\n"
  "mesh:\n"
  "  geometry:\n"
  "    dim: 3\n"
  "    size: 0.25\n"
  "    boxes:\n"
  "      - {region: rock, min: [0, 0, 0], max: [1, 1, %g]}\n"
  "      - {region: air, min: [0, 0, %g], max: [1, 1, %g]}\n"
  "    boundaries:\n"
  "      - {name: walls, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}\n"
  "      - {name: walls, plane: {point: [0, 0, 0], normal: [1, 0, 0]}}\n"
  "      - {name: walls, plane: {point: [1, 0, 0], normal: [1, 0, 0]}}\n"
  "      - {name: walls, plane: {point: [0, 0, 0], normal: [0, 1, 0]}}\n"
  "      - {name: walls, plane: {point: [0, 1, 0], normal: [0, 1, 0]}}\n"
  "      - {name: top, plane: {point: [0, 0, %g], normal: [0, 0, 1]}}\n"
  "time: {end: %g, dt_max: 0.01}\n"
  "modules:\n"
  "  - name: pfem2\n"
  "    plugin: pfem2\n"
  "    params:\n"
  "      gravity: [0, 0, %g]\n"
  "      rockfill: %s\n"
  "      constitutive: {law: visco-rigid, viscosity: 0.01, friction_deg: 30}\n"
  "      boundaries:\n"
  "        - {name: walls, type: slip}\n"
  "        - {name: top, type: pressure}\n";

struct tank3d {
  long elems;
  double wall, p, rock_speed;
  int surface_nodes; /* nodes at the rockfill surface z = TANK_H */
};

static bool run_3d(breach_ctx *ctx, const char *name, double split,
                   const char *rockfill, double end, struct tank3d *r)
{
  char text[4096];
  snprintf(text, sizeof text, scene3d_fmt, split, split, TANK_TOP, TANK_TOP,
           end, -TANK_G, rockfill);
  breach_run *run = pfem2_run(ctx, name, text, &r->wall);
  if (!run) return false;
  const struct breach_mesh *m = run->mesh;
  const double *p = pfem2_field(run, "rock_pressure");
  const double *u = pfem2_field(run, "rock_velocity");
  const double *ph = pfem2_field(run, "rock_phase");
  double sum = 0;
  int n = 0;
  r->rock_speed = 0;
  r->surface_nodes = 0;
  for (breach_idx i = 0; i < m->n_nodes; i++) {
    const double *v = u + 3 * i, z = m->x[3 * i + 2];
    if (ph[i] < 0) r->rock_speed = fmax(r->rock_speed, sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
    r->surface_nodes += fabs(z - TANK_H) < 1e-9;
    if (fabs(z) > 1e-9) continue;
    sum += p[i];
    n++;
  }
  r->elems = (long)m->n_elems;
  r->p = n ? sum / n : NAN;
  breach_run_destroy(&run);
  return true;
}

static void tank_3d(breach_ctx *ctx)
{
  const double exact = TANK_ROCK * TANK_G * TANK_H + TANK_AIR * TANK_G * (TANK_TOP - TANK_H);
  struct tank3d half, full, cut;
  if (!run_3d(ctx, "tank-3d-half", TANK_H, "{regions: [rock]}", TANK3D_END / 2, &half) ||
      !run_3d(ctx, "tank-3d", TANK_H, "{regions: [rock]}", TANK3D_END, &full) ||
      !run_3d(ctx, "tank-3d-cut", TANK3D_SPLIT, "{boxes: [{min: [0, 0, 0], max: [1, 1, 1]}]}",
              TANK3D_END, &cut))
    return;
  double err = fabs(full.p - exact) / exact, drift = fabs(full.p - half.p) / exact;
  double err_cut = fabs(cut.p - exact) / exact;
  printf("  still tank 3D, %ld tetrahedra, surface on %d nodes, %g s simulated "
         "in %.2f s wall: bottom pressure %.3f Pa (exact %.3f, error %.1e %%), "
         "drift over the second half %.1e %%, largest speed at rockfill nodes "
         "%.2e m/s\n", full.elems, full.surface_nodes, TANK3D_END, full.wall,
         full.p, exact, 100 * err, 100 * drift, full.rock_speed);
  printf("  still tank 3D, surface inside elements: %ld tetrahedra, %d nodes on "
         "the surface, %.2f s wall: bottom pressure %.3f Pa (error %.1e %%), "
         "largest speed at rockfill nodes %.2e m/s\n", cut.elems,
         cut.surface_nodes, cut.wall, cut.p, 100 * err_cut, cut.rock_speed);
  T_CHECK(err < PRESSURE_TOL);
  T_CHECK(drift < DRIFT_TOL);
  T_CHECK(full.rock_speed < ROCK_SPEED_TOL);
  T_CHECK(full.surface_nodes > 0);
  T_CHECK(cut.surface_nodes == 0); /* the interface does cut elements */
  T_CHECK(err_cut < PRESSURE_TOL);
  T_CHECK(cut.rock_speed < ROCK_SPEED_TOL);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  tank(ctx);
  tank_3d(ctx);
  breach_ctx_destroy(&ctx);
  return t_done("pfem2-tank");
}
