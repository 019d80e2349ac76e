/* A pfem2 run restarted from a checkpoint continues bit for bit: the
 * collapse of the vertical face (VALIDATION.md case 2 on the coarse mesh)
 * to RESTART_END with a checkpoint at RESTART_AT, restarted from it, must
 * end with the same nodal velocity, pressure and phase, the same particles
 * and the same step count as the uninterrupted run, with the air band (the
 * default: the analysed region is in the checkpoint) and with every
 * element solved.  The module's state beyond the fields, the elements'
 * apparent viscosity (the next step's first iterate) and the region, is
 * part of the checkpoint; a checkpoint without it (written before it was
 * kept, or damaged) is refused with one line naming the entry. */
#include "pfem2-test.h"

#include <hdf5.h>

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

/* Open the checkpoint of run `name` as a restart (NULL after a failure,
 * whose status is in *rc). */
static breach_run *restart(breach_ctx *ctx, const char *name, int *rc)
{
  char file[4200], out[4200], ckpt[4300];
  snprintf(file, sizeof file, "%s/%s.yaml", t_tmpdir(), name);
  snprintf(out, sizeof out, "%s/out-%s", t_tmpdir(), name);
  snprintf(ckpt, sizeof ckpt, "%s/checkpoint.h5", out);
  struct breach_run_options o = {.version = BREACH_RUN_OPTIONS_VERSION,
                                 .output_dir = out, .restart = ckpt,
                                 .progress = BREACH_PROGRESS_NONE,
                                 .overwrite = true};
  breach_run *run = NULL;
  *rc = breach_run_open(ctx, file, &o, &run);
  if (*rc) breach_run_destroy(&run);
  return run;
}

static void check(breach_ctx *ctx, const char *name, const char *extra)
{
  char scene[2560], params[256];
  snprintf(params, sizeof params, "%scheckpoint: {every: %g}\n", extra,
           RESTART_AT);
  pfem2_collapse_scene(scene, sizeof scene, RESTART_END, params);
  breach_run *full = pfem2_run(ctx, name, scene, NULL);
  if (!full) return;
  int rc;
  breach_run *again = restart(ctx, name, &rc);
  T_OK(ctx, rc);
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

/* The checkpoint of a run with its module's viscosity entry removed. */
static void missing_state(breach_ctx *ctx)
{
  char scene[2560], params[256], ckpt[4300];
  snprintf(params, sizeof params, "checkpoint: {every: %g}\n", RESTART_AT);
  pfem2_collapse_scene(scene, sizeof scene, RESTART_END, params);
  breach_run *full = pfem2_run(ctx, "restart-old", scene, NULL);
  if (!full) return;
  breach_run_destroy(&full);
  snprintf(ckpt, sizeof ckpt, "%s/out-restart-old/checkpoint.h5", t_tmpdir());
  hid_t f = H5Fopen(ckpt, H5F_ACC_RDWR, H5P_DEFAULT);
  T_CHECK(f >= 0);
  if (f < 0) return;
  const char *entry = "blobs/module/pfem2/viscosity";
  T_CHECK_MSG(H5Lexists(f, entry, H5P_DEFAULT) > 0, "no %s in %s", entry, ckpt);
  T_CHECK(H5Ldelete(f, entry, H5P_DEFAULT) >= 0);
  H5Fclose(f);
  int rc;
  breach_run *run = restart(ctx, "restart-old", &rc);
  if (run && !rc) rc = breach_run_execute(run);
  T_ERR(ctx, rc, BREACH_ERR_INPUT, "has no entry 'module/pfem2/viscosity'");
  breach_run_destroy(&run);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  check(ctx, "restart-band", "");
  check(ctx, "restart-all", "      air_layers: -1\n");
  missing_state(ctx);
  breach_ctx_destroy(&ctx);
  return t_done("pfem2-restart");
}
