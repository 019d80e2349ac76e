/* Helpers of the pfem2 verification tests and benchmark: run a scene
 * written into the test's temporary directory, read fields after the run. */
#ifndef BREACH_PFEM2_TEST_H
#define BREACH_PFEM2_TEST_H

#include "fields.h"
#include "run.h"
#include "test.h"

#include <stdlib.h>
#include <string.h>

/* Open and execute the scene `text` (written as name.yaml); NULL after a
 * failure, which is recorded.  *wall receives the run's wall time [s]. */
static breach_run *pfem2_run(breach_ctx *ctx, const char *name,
                             const char *text, double *wall)
{
  const char *dir = t_tmpdir();
  char file[256], out[4200];
  snprintf(file, sizeof file, "%s.yaml", name);
  const char *scene = t_write_file(dir, file, text);
  snprintf(out, sizeof out, "%s/out-%s", dir, name);
  struct breach_run_options o = {.version = BREACH_RUN_OPTIONS_VERSION,
                                 .output_dir = out,
                                 .progress = BREACH_PROGRESS_NONE};
  breach_run *run = NULL;
  if (breach_run_open(ctx, scene, &o, &run)) {
    t_fail(__FILE__, __LINE__, "open %s: %s", name, breach_error_message(ctx));
    return NULL;
  }
  double t0 = breach_wtime();
  int rc = breach_run_execute(run);
  *wall = breach_wtime() - t0;
  if (rc) {
    t_fail(__FILE__, __LINE__, "run %s: %s", name, breach_error_message(ctx));
    breach_run_destroy(&run);
    return NULL;
  }
  return run;
}

static const double *pfem2_field(breach_run *run, const char *name)
{
  breach_field *f = breach_fields_find(run->fields, name);
  return f ? breach_field_data(f, 0) : NULL;
}

#endif
