/* bench-fluid: the dam break of VALIDATION.md case 9 at three resolutions
 * and with both pressure preconditioners: elements, wall time, front
 * Z(T = 3) against the finest mesh and its observed order, front speed
 * against the measurement, time per edge per RK stage and the share of the
 * pressure solve; then the floor conditions at the CI resolution.  Run
 * with `build/breach bench fluid`.  Each case has its own function so that
 * main runs them one after the other. */
#include "../verify/fluid-dambreak.h"
#include "fluid-dupuit-bench.h"
#include "fluid-cavity-bench.h"
#include "fluid-film-bench.h"

#define BENCH_LEVELS 3
#define PHASE_LEVELS 4
/* [1] the reference front Z(T = 3) of these tables (the wall-law floor):
 * interFoam's at 64 cells per a on its tutorial problem (no-slip walls,
 * surface tension 0.07 N/m; VALIDATION.md case 9).  breach's wall-law
 * front has not converged by a/128 (4.0144); on a slip floor without
 * surface tension both codes converge to 4.112 (tests/bench/
 * race-interfoam.sh, docs/theory-fluid.md "The race on one problem") */
#define DB_Z_CONVERGED 3.925

/* The module's phase timers, in the order of the phase table. */
static const char *const PHASES[] = {"fluid/momentum", "fluid/pressure",
                                     "fluid/levelset", "fluid/redistance",
                                     "fluid/extrapolate", "fluid/volume"};
#define N_PHASES (sizeof PHASES / sizeof *PHASES)

/* The pressure solvers a run used, from the module's end-of-run lines
 * "pressure (choice): kind in N steps ...": "kind N" pairs. */
struct solver_log { char text[128]; };

static void solver_sink(void *user, enum breach_log_level level,
                        const char *topic, const char *msg)
{
  struct solver_log *sl = user;
  (void)level;
  (void)topic;
  char kind[16];
  long steps;
  if (sscanf(msg, "pressure (%*[a-z]): %15s in %ld steps", kind, &steps) != 2)
    return;
  size_t n = strlen(sl->text);
  snprintf(sl->text + n, sizeof sl->text - n, "%s%s %ld", n ? ", " : "", kind,
           steps);
}

/* One dam break in a fresh context (timers start at zero); the phase
 * times [s] into phase (N_PHASES values) unless it is NULL, and the
 * solvers used into sl unless it is NULL. */
static void bench_run_phases(const struct db_case *c, struct db_result *r,
                             double *phase, struct solver_log *sl)
{
  breach_ctx *ctx = t_ctx();
  if (sl) {
    sl->text[0] = 0;
    breach_ctx_set_log_level(ctx, BREACH_LOG_INFO);
    breach_ctx_set_log_sink(ctx, solver_sink, sl);
  }
  dambreak_run(ctx, c, r);
  for (size_t k = 0; phase && k < N_PHASES; k++)
    phase[k] = breach_timer_total(breach_timer_get(ctx, PHASES[k]));
  breach_ctx_destroy(&ctx);
}

static void bench_run(const struct db_case *c, struct db_result *r)
{
  bench_run_phases(c, r, NULL, NULL);
}

/* Where the time of the default dam break goes: the phase timers at three
 * resolutions beside the front figures (to show that a speed-up leaves
 * the answer in place). */
static void bench_phases(void)
{
  const double res[PHASE_LEVELS] = {12, 18, 24, 32};
  struct db_result r[PHASE_LEVELS];
  double ph[PHASE_LEVELS][N_PHASES];
  struct solver_log sl[PHASE_LEVELS];
  for (int k = 0; k < PHASE_LEVELS; k++) {
    const struct db_case c = {res[k], "wall_law", ""};
    bench_run_phases(&c, &r[k], ph[k], &sl[k]);
  }
  printf("\nphase times of the dam break (default parameters, to t = 0.19 s)\n"
         "%8s %6s %8s %8s %8s %8s %8s %8s %8s %8s %9s %8s %8s  %s\n", "h",
         "steps", "wall [s]", "momentum", "pressure", "levelset", "redist",
         "extrap", "volume", "rest", "Z(T=3)", "vs conv", "dZ/dT",
         "pressure solver (steps)");
  for (int k = 0; k < PHASE_LEVELS; k++) {
    double rest = r[k].wall;
    for (size_t q = 0; q < N_PHASES; q++) rest -= ph[k][q];
    printf("  a/%-4g %6ld %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f "
           "%9.4f %+7.2f%% %8.4f  %s\n", res[k], r[k].steps, r[k].wall,
           ph[k][0], ph[k][1], ph[k][2], ph[k][3], ph[k][4], ph[k][5], rest,
           r[k].z3, 100 * (r[k].z3 - DB_Z_CONVERGED) / DB_Z_CONVERGED,
           r[k].speed, sl[k].text);
    T_CHECK(r[k].ok);
  }
  printf("(rest: mesh, output, probes and the scheduler; vs conv: Z(T=3) "
         "against %.3f, interFoam's front on its tutorial problem)\n",
         DB_Z_CONVERGED);
}

/* The dam-break tables. */
static void bench_dambreak(void)
{
  const double res[BENCH_LEVELS] = {8, 12, 18};
  static const char *const solvers[] = {"auto", "cholesky", "jacobi", "amg"};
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

/* `bench fluid [phases|tables|dupuit|cavity|films]`: one part, or all of
 * them. */
int main(int argc, char **argv)
{
  const char *part = argc > 1 ? argv[1] : "all";
  const bool all = strcmp(part, "all") == 0;
  if (!all && strcmp(part, "phases") != 0 && strcmp(part, "tables") != 0 &&
      strcmp(part, "dupuit") != 0 &&
      strcmp(part, "cavity") != 0 && strcmp(part, "films") != 0) {
    fprintf(stderr, "bench-fluid: unknown part '%s' (phases, tables, dupuit, "
            "cavity, films)\n",
            part);
    return 2;
  }
  if (all || strcmp(part, "phases") == 0) bench_phases();
  if (all || strcmp(part, "tables") == 0) bench_dambreak();
  if (all || strcmp(part, "dupuit") == 0) bench_dupuit();
  if (all || strcmp(part, "cavity") == 0) bench_cavity();
  if (all || strcmp(part, "films") == 0) bench_films();
  return t_done("bench/fluid");
}
