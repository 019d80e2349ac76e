/* The rectangular porous dam of VALIDATION.md case 11 at three mesh sizes
 * for bench-fluid: elements, wall time, discharge per metre from the
 * sections and from the ledger against Dupuit's q, the observed order of
 * the section error and the steady-state balance. */
#ifndef BREACH_FLUID_DUPUIT_BENCH_H
#define BREACH_FLUID_DUPUIT_BENCH_H

#include "../verify/fluid-dupuit.h"

#define DUPUIT_BENCH_LEVELS 3

static void bench_dupuit(void)
{
  /* [m] mesh sizes: the verification test's, one coarser and one finer */
  const double sizes[DUPUIT_BENCH_LEVELS] = {0.05, 0.025, 0.0125};
  const double exact = dupuit_exact();
  double err[DUPUIT_BENCH_LEVELS];
  printf("\nrectangular porous dam (Dupuit, Darcy K = %g m/s, L = %g m, "
         "h1 = %g m, h2 = %g m, to t = %g s)\n",
         DUP_K, DUP_L, DUP_H1, DUP_H2, DUP_END);
  printf("%8s %8s %7s %9s %10s %8s %7s %10s %10s\n", "h [m]", "elements",
         "steps", "wall [s]", "q sections", "error", "order", "q ledger",
         "out - in");
  for (int k = 0; k < DUPUIT_BENCH_LEVELS; k++) {
    breach_ctx *ctx = t_ctx();
    char text[4096], name[64];
    dupuit_scene(sizes[k], DUP_END, text, sizeof text);
    snprintf(name, sizeof name, "dupuit-%g", sizes[k]);
    double wall = 0;
    breach_run *run = t_run_scene(ctx, name, text, &wall);
    err[k] = NAN;
    if (run) {
      double spread = 0, q = dupuit_sections(run, &spread);
      double in = NAN, out = NAN, ds = NAN;
      T_CHECK(fluid_ledger(run->output_dir, "water", DUP_WINDOW, &in, &out,
                           &ds, NULL));
      err[k] = (q - exact) / exact;
      double order = k > 0 ? log(fabs(err[k - 1] / err[k])) /
                                 log(sizes[k - 1] / sizes[k])
                           : NAN;
      printf("%8g %8ld %7ld %9.2f %10.5f %+7.2f%% %7.2f %10.5f %+9.3f%%\n",
             sizes[k], (long)run->mesh->n_elems, run->clock.steps, wall, q,
             100 * err[k], order, in, 100 * (out - in) / in);
      breach_run_destroy(&run);
    }
    breach_ctx_destroy(&ctx);
  }
}

#endif
