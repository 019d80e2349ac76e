/* Helpers of the pfem2 verification tests and benchmark: run a scene
 * written into the test's temporary directory, read fields after the run. */
#ifndef BREACH_PFEM2_TEST_H
#define BREACH_PFEM2_TEST_H

#include "fields.h"
#include "run.h"
#include "test.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Open and execute the scene `text` (written as name.yaml); NULL after a
 * failure, which is recorded.  *wall receives the run's wall time [s]. */
static inline breach_run *pfem2_run(breach_ctx *ctx, const char *name,
                             const char *text, double *wall)
{
  return t_run_scene(ctx, name, text, wall);
}

static inline const double *pfem2_field(breach_run *run, const char *name)
{
  breach_field *f = breach_fields_find(run->fields, name);
  return f ? breach_field_data(f, 0) : NULL;
}

/* The short collapse of a vertical rockfill face (VALIDATION.md case 2 on
 * the coarse 0.1 m mesh: a 0.8 x 0.6 m block in a 2 x 0.8 m box of air,
 * phi = 30 deg) to time `end` [s], with `extra` appended to the module's
 * parameters (indented six spaces, or ""), into text (len bytes). */
static inline void pfem2_collapse_scene(char *text, size_t len, double end,
                                        const char *extra)
{
  snprintf(text, len,
    "breach: 1\n"
    "mesh:\n"
    "  geometry:\n"
    "    dim: 2\n"
    "    size: 0.1\n"
    "    polygons:\n"
    "      - {region: box, points: [[0, 0], [2, 0], [2, 0.8], [0, 0.8]]}\n"
    "    boundaries:\n"
    "      - {name: floor, from: [0, 0], to: [2, 0]}\n"
    "      - {name: sides, from: [0, 0], to: [0, 0.8]}\n"
    "      - {name: sides, from: [2, 0], to: [2, 0.8]}\n"
    "      - {name: top, from: [0, 0.8], to: [2, 0.8]}\n"
    "time: {end: %g, dt_max: 0.01}\n"
    "modules:\n"
    "  - name: pfem2\n"
    "    plugin: pfem2\n"
    "    params:\n"
    "      rockfill: {boxes: [{min: [0, 0], max: [0.8, 0.6]}]}\n"
    "      constitutive: {law: visco-rigid, viscosity: 0.01, friction_deg: 30}\n"
    "      boundaries:\n"
    "        - {name: floor, type: noslip}\n"
    "        - {name: sides, type: slip}\n"
    "        - {name: top, type: pressure}\n"
    "      tolerance: 1e-2\n"
    "%s", end, extra);
}

#endif
