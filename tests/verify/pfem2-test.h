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
  return t_run_scene(ctx, name, text, wall);
}

static const double *pfem2_field(breach_run *run, const char *name)
{
  breach_field *f = breach_fields_find(run->fields, name);
  return f ? breach_field_data(f, 0) : NULL;
}

#endif
