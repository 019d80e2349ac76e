/* A pfem2 run restarted from a checkpoint continues bit for bit: the
 * collapse of the vertical face (VALIDATION.md case 2 on the coarse mesh)
 * to RESTART_END with a checkpoint at RESTART_AT, restarted from it, must
 * end with the same nodal velocity, pressure and phase, the same particles
 * and the same step count as the uninterrupted run, with the air band (the
 * default: the analysed region is in the checkpoint) and with every
 * element solved.  The module's state beyond the fields, the elements'
 * apparent viscosity (the next step's first iterate) and the region, is
 * part of the checkpoint. */
#include "pfem2-test.h"

#define RESTART_END 0.6     /* [s] the face is collapsing throughout */
#define RESTART_AT 0.4      /* [s] the one checkpoint of the run */

static bool same(breach_run *a, breach_run *b, const char *field)
{
  breach_field *fa = breach_fields_find(a->fields, field);
  breach_field *fb = breach_fields_find(b->fields, field);
  if (!fa || !fb) return false;
  size_t na = (size_t)breach_field_count(fa) * (size_t)breach_field_ncomp(fa);
  size_t nb = (size_t)breach_field_count(fb) * (size_t)breach_field_ncomp(fb);
  return na == nb && memcmp(breach_field_data(fa, 0), breach_field_data(fb, 0),
                            na * sizeof(double)) == 0;
}

static void check(breach_ctx *ctx, const char *name, const char *extra)
{
  char scene[2560], params[256];
  snprintf(params, sizeof params, "%scheckpoint: {every: %g}\n", extra,
           RESTART_AT);
  pfem2_collapse_scene(scene, sizeof scene, RESTART_END, params);
  breach_run *full = pfem2_run(ctx, name, scene, NULL);
  if (!full) return;
  char file[4200], out[4200], ckpt[4300];
  snprintf(file, sizeof file, "%s/%s.yaml", t_tmpdir(), name);
  snprintf(out, sizeof out, "%s/out-%s", t_tmpdir(), name);
  snprintf(ckpt, sizeof ckpt, "%s/checkpoint.h5", out);
  struct breach_run_options o = {.version = BREACH_RUN_OPTIONS_VERSION,
                                 .output_dir = out, .restart = ckpt,
                                 .progress = BREACH_PROGRESS_NONE,
                                 .overwrite = true};
  breach_run *again = NULL;
  T_OK(ctx, breach_run_open(ctx, file, &o, &again));
  if (again) {
    T_CLOSE(again->clock.t, RESTART_AT, 1e-9);
    T_OK(ctx, breach_run_execute(again));
    const char *fields[] = {"rock_velocity", "rock_pressure", "rock_phase",
                            "particle_position", "particle_velocity"};
    bool all = again->clock.steps == full->clock.steps;
    for (int k = 0; k < 5; k++) {
      bool ok = same(full, again, fields[k]);
      T_CHECK_MSG(ok, "%s: %s after the restart differs from the "
                  "uninterrupted run", name, fields[k]);
      all = all && ok;
    }
    T_CHECK(again->clock.steps == full->clock.steps);
    printf("  %s: restarted at t = %g s, %ld steps to %g s as the "
           "uninterrupted run: %s\n", name, RESTART_AT, again->clock.steps,
           RESTART_END, all ? "bit for bit" : "DIFFERENT");
  }
  breach_run_destroy(&again);
  breach_run_destroy(&full);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  check(ctx, "restart-band", "");
  check(ctx, "restart-all", "      air_layers: -1\n");
  breach_ctx_destroy(&ctx);
  return t_done("pfem2-restart");
}
