/* The pfem2 step gives the same fields whatever the thread count: a short
 * settlement of a vertical rockfill face (the collapse of VALIDATION.md case
 * 2, on the coarse mesh) run with 1 and with 2 OpenMP threads must end with
 * bit-identical nodal velocity, pressure and phase and particle positions.
 * The element systems are computed in parallel and scattered in element
 * order, the particles are convected independently, and no reduction
 * depends on the thread order. */
#include "pfem2-test.h"

#include <math.h>
#include <omp.h>

#define THREADS_END 0.3     /* [s] the face is collapsing: the rockfill moves,
                               the viscosity iterates and particles reseed */

/* The collapse to THREADS_END on `threads` threads, its end state in *s. */
static int run_with(breach_ctx *ctx, int threads, struct pfem2_snapshot *s)
{
  char name[32], scene[2048];
  snprintf(name, sizeof name, "threads-%d", threads);
  pfem2_collapse_scene(scene, sizeof scene, THREADS_END, "");
  omp_set_num_threads(threads);
  breach_run *run = pfem2_run(ctx, name, scene, &s->wall);
  if (!run) return 1;
  pfem2_snapshot_read(run, s);
  breach_run_destroy(&run);
  return 0;
}

/* Largest |a - b| and whether the arrays are bit-identical. */
static bool same(const char *what, const double *a, const double *b, size_t n)
{
  double diff = 0;
  for (size_t i = 0; i < n; i++) diff = fmax(diff, fabs(a[i] - b[i]));
  bool eq = memcmp(a, b, n * sizeof *a) == 0;
  printf("  %-18s %zu values, largest difference 1 vs 2 threads %.3g (%s)\n",
         what, n, diff, eq ? "bit-identical" : "DIFFERENT");
  return eq;
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  struct pfem2_snapshot one = {0}, two = {0};
  if (!run_with(ctx, 1, &one) && !run_with(ctx, 2, &two)) {
    printf("  settlement to t = %g s: %ld steps; wall %.2f s (1 thread), "
           "%.2f s (2 threads)\n", THREADS_END, one.steps, one.wall, two.wall);
    T_CHECK(one.steps == two.steps);
    T_CHECK(one.n_particles == two.n_particles && one.n_nodes == two.n_nodes);
    if (one.n_particles == two.n_particles && one.n_nodes == two.n_nodes) {
      T_CHECK(same("rock_velocity", one.u, two.u, 2 * one.n_nodes));
      T_CHECK(same("rock_pressure", one.p, two.p, one.n_nodes));
      T_CHECK(same("rock_phase", one.phase, two.phase, one.n_nodes));
      T_CHECK(same("particle_position", one.x, two.x, 2 * one.n_particles));
    }
  }
  pfem2_snapshot_free(&one);
  pfem2_snapshot_free(&two);
  breach_ctx_destroy(&ctx);
  return t_done("pfem2-threads");
}
