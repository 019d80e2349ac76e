/* bench-fluid, lid-driven cavity (VALIDATION.md case 7): Re 100, 400 and
 * 1000 at h = 1/32, 1/48, 1/64 against Ghia et al. (1982): elements,
 * steps, wall time, max centreline error and its observed order.  The
 * verification test runs the CI sizes of this table. */
#include "../verify/fluid-cavity.h"

#define CAVITY_BENCH_LEVELS 3

static inline void bench_cavity(void)
{
  static const int re[] = {100, 400, 1000};
  /* [s] end times: the steady state takes longer at higher Re (the
   * verification test checks the remaining drift at these times) */
  static const double end[] = {12, 30, 50};
  const double res[CAVITY_BENCH_LEVELS] = {32, 48, 64};
  printf("\nlid-driven cavity (Ghia, Ghia & Shin 1982; targets 0.02 at Re "
         "100 and 400, 0.04 at Re 1000)\n");
  printf("%6s %6s %9s %9s %9s %9s %9s %9s %9s %9s\n", "Re", "h", "nodes",
         "elements", "steps", "wall [s]", "max|du|", "max|dv|", "max", "order");
  for (size_t k = 0; k < sizeof re / sizeof *re; k++) {
    double prev = NAN;
    for (int l = 0; l < CAVITY_BENCH_LEVELS; l++) {
      breach_ctx *ctx = t_ctx();
      struct cavity_result r;
      cavity_run(ctx, re[k], 1.0 / res[l], end[k], &r);
      breach_ctx_destroy(&ctx);
      const double e = fmax(r.eu, r.ev);
      const double order = l > 0 ? log(prev / e) / log(res[l] / res[l - 1]) : NAN;
      printf("%6d %6s %9ld %9ld %9ld %9.1f %9.4f %9.4f %9.4f %9.2f\n", re[k],
             l == 0 ? "1/32" : l == 1 ? "1/48" : "1/64", r.nodes, r.elems,
             r.steps, r.wall, r.eu, r.ev, e, order);
      T_CHECK(r.ok);
      prev = e;
    }
  }
  printf("(order: log(e_coarse / e_fine) / log(h_coarse / h_fine) against "
         "Ghia's values)\n");
}
