/* Failure advance B (the series' last column): during the collapse of a
 * vertical rockfill face (VALIDATION.md case 2, coarse mesh) the module's B
 * must equal the value computed here from the particle data alone: the
 * horizontal distance from the toe to the highest rockfill particle
 * displaced by more than the default threshold, the D50 of the thesis'
 * rockfill. */
#include "pfem2-test.h"

#include <math.h>

#define FAIL_END 0.6        /* [s] the face is collapsing: B is well above 0 */
#define FAIL_D50 0.03504    /* [m] thesis table 4.2, the module's default */
#define FAIL_TOE_X 0.8      /* [m] foot of the initial face */
#define FAIL_BOX_W 2.0      /* [m] B cannot exceed the box */
/* [m] B is computed from the same doubles in the same way; only the order of
 * the sums in the distance can differ */
#define FAIL_MATCH 1e-12

/* Last value of column `col` of the module's series. */
static double series_last(const char *name, int col)
{
  char path[4400], line[1024];
  snprintf(path, sizeof path, "%s/out-%s/series-pfem2.csv", t_tmpdir(), name);
  FILE *fp = fopen(path, "r");
  double last = NAN;
  if (!fp) return last;
  while (fgets(line, sizeof line, fp)) {
    char *p = line;
    for (int k = 0; k < col && p; k++) {
      p = strchr(p, ',');
      if (p) p++;
    }
    char *end = NULL;
    double v = p ? strtod(p, &end) : NAN;
    if (p && end != p) last = v;
  }
  fclose(fp);
  return last;
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  char scene[2048];
  char toe[64];
  snprintf(toe, sizeof toe, "      toe: [%g, 0]\n", FAIL_TOE_X);
  pfem2_collapse_scene(scene, sizeof scene, FAIL_END, toe);
  double wall = 0;
  breach_run *run = pfem2_run(ctx, "failure", scene, &wall);
  if (run) {
    const breach_idx n = breach_fields_particle_count(run->fields);
    const double *x = pfem2_field(run, "particle_position");
    const double *u = pfem2_field(run, "particle_displacement");
    const double *ph = pfem2_field(run, "particle_phase");
    T_CHECK(x && u && ph);
    double top = -INFINITY;
    long moved = 0;
    for (breach_idx i = 0; x && u && ph && i < n; i++) {
      if (ph[i] >= 0 || hypot(u[2 * i], u[2 * i + 1]) <= FAIL_D50) continue;
      moved++;
      top = fmax(top, x[2 * i + 1]);
    }
    /* B of every moved particle at the top height (ties: any of them) */
    double b_ref = NAN, b_mod = series_last("failure", 8), best = INFINITY;
    for (breach_idx i = 0; x && u && ph && i < n; i++) {
      if (ph[i] >= 0 || hypot(u[2 * i], u[2 * i + 1]) <= FAIL_D50 ||
          x[2 * i + 1] != top) continue;
      double b = fabs(x[2 * i] - FAIL_TOE_X);
      if (fabs(b - b_mod) < best) {
        best = fabs(b - b_mod);
        b_ref = b;
      }
    }
    printf("  t = %g s (%.2f s wall): %ld of %ld particles are rockfill "
           "displaced more than D50 = %g m, highest at %.4f m; B %.6f m "
           "(module) vs %.6f m (particles), difference %.3g m\n", FAIL_END,
           wall, moved, (long)n, FAIL_D50, top, b_mod, b_ref, best);
    T_CHECK(moved > 0);
    T_CHECK(b_mod > 0 && b_mod < FAIL_BOX_W);
    T_CHECK(best <= FAIL_MATCH);
    breach_run_destroy(&run);
  }
  breach_ctx_destroy(&ctx);
  return t_done("pfem2-failure");
}
