/* bench-fluid: the dam break of VALIDATION.md case 9 at three resolutions
 * and with both pressure preconditioners: elements, wall time, front
 * Z(T = 3) against the finest mesh and its observed order, front speed
 * against the measurement, time per edge per RK stage and the share of the
 * pressure solve; then the floor conditions at the CI resolution.  Run
 * with `build/breach bench fluid`.  Each case has its own function so that
 * main runs them one after the other. */
#include "../verify/fluid-dambreak.h"
#include "fluid-dupuit-bench.h"

#define BENCH_LEVELS 3

/* One dam break in a fresh context (timers start at zero). */
static void bench_run(const struct db_case *c, struct db_result *r)
{
  breach_ctx *ctx = t_ctx();
  dambreak_run(ctx, c, r);
  breach_ctx_destroy(&ctx);
}

/* The dam-break tables. */
static void bench_dambreak(void)
{
  const double res[BENCH_LEVELS] = {8, 12, 18};
  static const char *const solvers[] = {"cholesky", "jacobi"};
  printf("\ndam break (Martin & Moyce, a = 0.05715 m, to t = 0.19 s, "
         "wall-law floor)\n");
  for (size_t s = 0; s < sizeof solvers / sizeof *solvers; s++) {
    char params[128];
    snprintf(params, sizeof params, "      pressure_solver: %s\n", solvers[s]);
    struct db_result r[BENCH_LEVELS];
    for (int k = 0; k < BENCH_LEVELS; k++) {
      const struct db_case c = {res[k], "wall_law", params};
      bench_run(&c, &r[k]);
    }
    const double zf = r[BENCH_LEVELS - 1].z3;
    printf("pressure_solver: %s\n", solvers[s]);
    printf("%8s %9s %6s %9s %9s %8s %6s %8s %8s %8s %9s %9s\n", "h",
           "elements", "steps", "wall [s]", "Z(T=3)", "vs fine", "order",
           "dZ/dT", "vs meas", "RMS", "ns/edge/st", "pressure");
    for (int k = 0; k < BENCH_LEVELS; k++) {
      double err = fabs(r[k].z3 - zf) / zf, order = NAN;
      if (k > 0 && k < BENCH_LEVELS - 1) {
        double e0 = fabs(r[k - 1].z3 - zf), e1 = fabs(r[k].z3 - zf);
        order = log(e0 / e1) / log(res[k] / res[k - 1]);
      }
      double per = 1e9 * r[k].t_mom /
                   (4.0 * (double)r[k].steps * (double)r[k].edges);
      printf("  a/%-4g %9ld %6ld %9.2f %9.4f %7.2f%% %6.2f %8.4f %+7.2f%% "
             "%7.2f%% %9.1f %8.1f%%\n", res[k], r[k].elems, r[k].steps,
             r[k].wall, r[k].z3, 100 * err, order, r[k].speed,
             100 * (r[k].speed - DB_SPEED) / DB_SPEED, 100 * r[k].rms, per,
             100 * r[k].t_pres / r[k].wall);
      T_CHECK(r[k].ok);
    }
  }
  printf("(vs fine: Z(T=3) against the finest mesh; vs meas: dZ/dT against "
         "the measured %.3f; RMS: shifted RMS error of Z)\n", DB_SPEED);
  static const char *const floors[] = {"slip", "noslip", "wall_law"};
  printf("\nfloor condition at h = a/12\n%10s %9s %9s %9s\n", "floor",
         "dZ/dT", "vs meas", "Z(T=3)");
  for (size_t k = 0; k < sizeof floors / sizeof *floors; k++) {
    const struct db_case c = {12, floors[k], ""};
    struct db_result r;
    bench_run(&c, &r);
    printf("%10s %9.4f %+8.2f%% %9.4f\n", floors[k], r.speed,
           100 * (r.speed - DB_SPEED) / DB_SPEED, r.z3);
    T_CHECK(r.ok);
  }
}

int main(void)
{
  bench_dambreak();
  bench_dupuit();
  return t_done("bench/fluid");
}
