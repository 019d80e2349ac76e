/* The settlement of a vertical rockfill face (VALIDATION.md case 2, thesis
 * section 4.2): a 0.8 m wide, 0.6 m high block of rockfill against the left
 * wall of a 2 m x 0.8 m box of air collapses under gravity; the slope it
 * settles to, measured from the rockfill particles, should stand at the
 * friction angle.  In 3D the same section is a slab SLOPE_SLAB thick
 * between slip walls.  Shared by the verification test and the benchmark. */
#ifndef BREACH_PFEM2_SLOPE_H
#define BREACH_PFEM2_SLOPE_H

#include "pfem2-test.h"

#include <math.h>

#define SLOPE_WIDTH 0.8     /* [m] block */
#define SLOPE_HEIGHT 0.6    /* [m] block */
#define SLOPE_BOX_W 2.0     /* [m] */
#define SLOPE_BOX_H 0.8     /* [m] */
#define SLOPE_SLAB 0.2      /* [m] 3D: thickness, two coarse elements */
/* [1] the part of the surface between these fractions of the final height
 * is the slope: the crest and the toe are rounded over about an element */
#define SLOPE_FIT_LO 0.25
#define SLOPE_FIT_HI 0.75
/* [1] nonlinear tolerance of the collapse: looser than the module's 1e-3,
 * at which the iteration needs 20 to 35 iterations per step
 * (docs/theory-pfem2.md) */
#define SLOPE_TOLERANCE 1e-2

struct slope_result {
  double angle_deg;       /* measured slope angle */
  double wall;            /* [s] */
  long elements, particles, steps;
  double iterations;      /* nonlinear iterations per step */
  double volume_change;   /* [1] relative change of the rockfill volume */
  double dt_min;          /* [s] smallest accepted step */
};

/* Surface height of the rockfill per column of width dx from the
 * particles, in cells of dx x dx/2: the top of the highest cell at least
 * half of whose particles are rockfill, less the air share of that cell,
 * plus the rockfill share of the cell above (so that stray rockfill
 * particles in the air do not count, and neither does air the collapsing
 * face trapped on the floor, which the stacking from the floor used to
 * take for the surface).  A least-squares line through the columns between SLOPE_FIT_LO
 * and SLOPE_FIT_HI of the highest column gives the angle [deg]. */
static double slope_angle(breach_run *run, int dim, double dx)
{
  const double dz = 0.5 * dx;
  const int ncol = (int)ceil(SLOPE_BOX_W / dx), nrow = (int)ceil(SLOPE_BOX_H / dz);
  int *rock = calloc((size_t)(ncol * nrow), sizeof *rock);
  int *all = calloc((size_t)(ncol * nrow), sizeof *all);
  double *top = calloc((size_t)ncol, sizeof *top);
  breach_idx n = breach_fields_particle_count(run->fields);
  const double *x = pfem2_field(run, "particle_position");
  const double *ph = pfem2_field(run, "particle_phase");
  for (breach_idx i = 0; i < n; i++) {
    const double *xi = x + (size_t)dim * (size_t)i;
    int c = (int)(xi[0] / dx), r = (int)(xi[dim - 1] / dz);
    if (c < 0 || c >= ncol || r < 0 || r >= nrow) continue;
    all[r * ncol + c]++;
    rock[r * ncol + c] += ph[i] < 0;
  }
  double hmax = 0;
  for (int c = 0; c < ncol; c++) {
    int r_top = -1;
    double f_top = 0;
    for (int r = 0; r < nrow; r++) {
      int a = all[r * ncol + c];
      double f = a ? (double)rock[r * ncol + c] / a : 0.0;
      if (f >= 0.5) {
        r_top = r;
        f_top = f;
      } else if (r == r_top + 1) {
        f_top += f;
      }
    }
    top[c] = r_top < 0 ? 0.0 : (r_top + f_top) * dz;
    hmax = fmax(hmax, top[c]);
  }
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int k = 0;
  for (int c = 0; c < ncol; c++) {
    if (top[c] < SLOPE_FIT_LO * hmax || top[c] > SLOPE_FIT_HI * hmax) continue;
    double xc = (c + 0.5) * dx;
    sx += xc;
    sy += top[c];
    sxx += xc * xc;
    sxy += xc * top[c];
    k++;
  }
  free(rock);
  free(all);
  free(top);
  if (k < 2) return NAN;
  double slope = (k * sxy - sx * sy) / (k * sxx - sx * sx);
  return atan(fabs(slope)) * 180.0 / M_PI;
}

/* Run the collapse in dim = 2 or 3 on a mesh of size h for friction angle
 * phi [deg] over t_end [s]. */
static int slope_run(breach_ctx *ctx, int dim, double h, double phi,
                     double t_end, struct slope_result *r)
{
  char text[4096], name[64], geometry[1536], gravity[64];
  const double W = SLOPE_BOX_W, H = SLOPE_BOX_H, D = SLOPE_SLAB;
  if (dim == 2) {
    snprintf(geometry, sizeof geometry,
      "    polygons:\n"
      "      - {region: box, points: [[0, 0], [%g, 0], [%g, %g], [0, %g]]}\n"
      "    boundaries:\n"
      "      - {name: floor, from: [0, 0], to: [%g, 0]}\n"
      "      - {name: sides, from: [0, 0], to: [0, %g]}\n"
      "      - {name: sides, from: [%g, 0], to: [%g, %g]}\n"
      "      - {name: top, from: [0, %g], to: [%g, %g]}\n",
      W, W, H, H, W, H, W, W, H, H, W, H);
    snprintf(gravity, sizeof gravity, "[0, -9.81]");
  } else {
    snprintf(geometry, sizeof geometry,
      "    boxes:\n"
      "      - {region: box, min: [0, 0, 0], max: [%g, %g, %g]}\n"
      "    boundaries:\n"
      "      - {name: floor, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}\n"
      "      - {name: sides, plane: {point: [0, 0, 0], normal: [1, 0, 0]}}\n"
      "      - {name: sides, plane: {point: [%g, 0, 0], normal: [1, 0, 0]}}\n"
      "      - {name: sides, plane: {point: [0, 0, 0], normal: [0, 1, 0]}}\n"
      "      - {name: sides, plane: {point: [0, %g, 0], normal: [0, 1, 0]}}\n"
      "      - {name: top, plane: {point: [0, 0, %g], normal: [0, 0, 1]}}\n",
      W, D, H, W, D, H);
    snprintf(gravity, sizeof gravity, "[0, 0, -9.81]");
  }
  char rmin[64], rmax[64];
  snprintf(rmin, sizeof rmin, dim == 2 ? "[0, 0]" : "[0, 0, 0]");
  if (dim == 2) snprintf(rmax, sizeof rmax, "[%g, %g]", SLOPE_WIDTH, SLOPE_HEIGHT);
  else snprintf(rmax, sizeof rmax, "[%g, %g, %g]", SLOPE_WIDTH, D, SLOPE_HEIGHT);
  snprintf(text, sizeof text,
    "breach: 1\n"
    "mesh:\n"
    "  geometry:\n"
    "    dim: %d\n"
    "    size: %g\n"
    "%s"
    "time: {end: %g, dt_max: 0.01}\n"
    "modules:\n"
    "  - name: pfem2\n"
    "    plugin: pfem2\n"
    "    params:\n"
    "      gravity: %s\n"
    "      rockfill: {boxes: [{min: %s, max: %s}]}\n"
    "      constitutive: {law: visco-rigid, viscosity: 0.01, friction_deg: %g}\n"
    "      boundaries:\n"
    "        - {name: floor, type: noslip}\n"
    "        - {name: sides, type: slip}\n"
    "        - {name: top, type: pressure}\n"
    "      toe: %s\n"
    "      tolerance: %g\n",
    dim, h, geometry, t_end, gravity, rmin, rmax, phi,
    dim == 2 ? "[0.8, 0]" : "[0.8, 0.1, 0]", SLOPE_TOLERANCE);
  snprintf(name, sizeof name, "slope-%dd-h%g-phi%g", dim, h, phi);
  breach_run *run = pfem2_run(ctx, name, text, &r->wall);
  if (!run) return BREACH_ERR_SOLVER;
  r->angle_deg = slope_angle(run, dim, h);
  r->elements = run->mesh->n_elems;
  r->particles = breach_fields_particle_count(run->fields);
  r->steps = run->clock.steps;
  r->iterations = NAN;
  r->volume_change = NAN;
  r->dt_min = NAN;
  breach_run_destroy(&run);
  /* iterations per step and the volume change from the module's series */
  char path[4400], line[512];
  snprintf(path, sizeof path, "%s/out-%s/series-pfem2.csv", t_tmpdir(), name);
  FILE *fp = fopen(path, "r");
  if (!fp) return BREACH_OK;
  double its = 0, v0 = NAN, v1 = NAN;
  r->dt_min = INFINITY;
  long rows = 0;
  while (fgets(line, sizeof line, fp)) {
    double v[9];
    if (sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1],
               &v[2], &v[3], &v[4], &v[5], &v[6], &v[7], &v[8]) != 9) continue;
    its += v[2];
    r->dt_min = fmin(r->dt_min, v[1]);
    if (!rows) v0 = v[5];
    v1 = v[5];
    rows++;
  }
  fclose(fp);
  if (rows) {
    r->iterations = its / rows;
    r->volume_change = v1 / v0 - 1.0;
  }
  return BREACH_OK;
}

#endif
