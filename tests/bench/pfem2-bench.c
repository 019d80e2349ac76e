/* pfem2: the settlement of a vertical rockfill face (VALIDATION.md case 2)
 * for phi = 30, 35, 40, 45 and 47 deg on three meshes (0.10, 0.05,
 * 0.02 m) in 2D, and on the coarse mesh in 3D (a slab): elements,
 * particles, wall time, nonlinear iterations per step, slope angle error,
 * the time per nonlinear iteration per 1 000 elements and the rockfill
 * volume change.  Then the same collapse made slow (mu_s = BENCH_MU_SLOW:
 * Reynolds number below 1 once the face has fallen), and the stability of
 * slopes built at rest at phi -+ 2 deg and at the criterion's static limit
 * phi_MC = asin(tan phi) -+ 2 deg (docs/theory-pfem2.md, "Static
 * slopes").  `breach bench pfem2 case DIM H PHI [T_END [MU_S [PARAMS]]]`
 * runs one settlement row (T_END [s], default BENCH_END; MU_S [Pa s],
 * default SLOPE_MU_S; PARAMS more module parameters on one line of YAML,
 * such as "air_layers: 3"). */
#include "../verify/pfem2-slope.h"

#define BENCH_END 2.0       /* [s] the collapse is over after about 1 s */
#define BENCH_H_3D 0.1      /* [m] 3D: the coarse mesh only (CI-like time) */
#define BENCH_MU_SLOW 1e3   /* [Pa s] the slow collapse: the face's fall
                               peaks at 0.55 m/s, Re = 0.8 on the block */
#define BENCH_END_SLOW 6.0  /* [s] the slow collapse creeps at 1e-2 m/s */
#define BENCH_DELTA 2.0     /* [deg] the case's tolerance */

static void slow_row(breach_ctx *ctx, double h, double phi)
{
  struct slope_result r;
  const struct slope_case sc = {2, h, phi, BENCH_END_SLOW, 0.0, BENCH_MU_SLOW, NULL};
  if (slope_run_case(ctx, &sc, &r)) return;
  printf("%6.2f %6g %9ld %10.2f %8.2f %8.1f %+8.1f %10.2g %+9.1f\n", h, phi,
         r.elements, r.wall, r.iterations, r.angle_deg, r.angle_deg - phi,
         r.speed_end, 100 * r.volume_change);
  fflush(stdout);
}

static void bracket_row(breach_ctx *ctx, double h, double phi, double beta,
                        const char *what)
{
  struct slope_result r;
  const struct slope_case sc = {2, h, phi, BENCH_END, beta, SLOPE_MU_S, NULL};
  if (slope_run_case(ctx, &sc, &r)) return;
  printf("%6.2f %6g %-15s %6.1f %9ld %10.2f %8.2f %8.2f %10.2g %s\n", h, phi,
         what, beta, r.elements, r.wall, r.angle0_deg, r.angle_deg,
         r.speed_end, slope_holds(&r) ? "holds" : slope_fails(&r) ? "fails"
                                                            : "undecided");
  fflush(stdout);
}

static void row_case(breach_ctx *ctx, const struct slope_case *sc)
{
  struct slope_result r;
  if (slope_run_case(ctx, sc, &r)) return;
  double per = 1e3 * r.wall / (r.steps * r.iterations) / (r.elements / 1e3);
  printf("%4d %6.2f %6g %9ld %10ld %7ld %10.2f %8.2f %8.1f %+8.1f %12.3f "
         "%+9.1f\n", sc->dim, sc->h, sc->phi, r.elements, r.particles, r.steps,
         r.wall, r.iterations, r.angle_deg, r.angle_deg - sc->phi, per,
         100 * r.volume_change);
  fflush(stdout);
}

static void row(breach_ctx *ctx, int dim, double h, double phi)
{
  const struct slope_case sc = {dim, h, phi, BENCH_END, 0.0, SLOPE_MU_S, NULL};
  row_case(ctx, &sc);
}

static void row_header(void)
{
  printf("%4s %6s %6s %9s %10s %7s %10s %8s %8s %8s %12s %9s\n", "dim",
         "h [m]", "phi", "elements", "particles", "steps", "wall [s]",
         "it/step", "angle", "error", "ms/it/1k el", "volume %");
}

int main(int argc, char **argv)
{
  breach_ctx *ctx = t_ctx();
  /* one case: bench pfem2 case DIM H PHI [T_END [MU_S [PARAMS]]] */
  if (argc >= 5 && argc <= 8 && !strcmp(argv[1], "case")) {
    const struct slope_case sc = {atoi(argv[2]), atof(argv[3]), atof(argv[4]),
                                  argc > 5 ? atof(argv[5]) : BENCH_END, 0.0,
                                  argc > 6 ? atof(argv[6]) : SLOPE_MU_S,
                                  argc > 7 ? argv[7] : NULL};
    row_header();
    row_case(ctx, &sc);
    breach_ctx_destroy(&ctx);
    return t_done("bench-pfem2");
  }
  const double sizes[] = {0.10, 0.05, 0.02};
  const double phis[] = {30.0, 35.0, 40.0, 45.0, 47.0};
  printf("settlement, %g s simulated, slope fitted between %g and %g of the "
         "height\n", BENCH_END, SLOPE_FIT_LO, SLOPE_FIT_HI);
  row_header();
  for (int k = 0; k < 3; k++)
    for (int j = 0; j < 5; j++) row(ctx, 2, sizes[k], phis[j]);
  for (int j = 0; j < 5; j++) row(ctx, 3, BENCH_H_3D, phis[j]);
  printf("\nslow settlement, mu_s = %g Pa s, %g s simulated\n", BENCH_MU_SLOW,
         BENCH_END_SLOW);
  printf("%6s %6s %9s %10s %8s %8s %8s %10s %9s\n", "h [m]", "phi",
         "elements", "wall [s]", "it/step", "angle", "error", "speed end",
         "volume %");
  for (int k = 0; k < 3; k++)
    for (int j = 0; j < 5; j++) slow_row(ctx, sizes[k], phis[j]);
  printf("\nslopes built at rest, %g s simulated\n", BENCH_END);
  printf("%6s %6s %-15s %6s %9s %10s %8s %8s %10s %s\n", "h [m]", "phi",
         "slope", "built", "elements", "wall [s]", "first", "end",
         "speed end", "");
  for (int k = 0; k < 3; k++)
    for (int j = 0; j < 5; j++) {
      double phi = phis[j], limit = slope_static_limit(phi);
      bracket_row(ctx, sizes[k], phi, phi - BENCH_DELTA, "phi - delta");
      bracket_row(ctx, sizes[k], phi, phi + BENCH_DELTA, "phi + delta");
      if (limit < 90 - BENCH_DELTA) {
        bracket_row(ctx, sizes[k], phi, limit - BENCH_DELTA, "phi_MC - delta");
        bracket_row(ctx, sizes[k], phi, limit + BENCH_DELTA, "phi_MC + delta");
      }
    }
  breach_ctx_destroy(&ctx);
  return t_done("bench-pfem2");
}
