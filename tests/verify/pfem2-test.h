/* Helpers of the pfem2 verification tests and benchmark: run a scene
 * written into the test's temporary directory, read fields after the run. */
#ifndef BREACH_PFEM2_TEST_H
#define BREACH_PFEM2_TEST_H

#include "fields.h"
#include "run.h"
#include "test.h"

#include <math.h>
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

/* The end state of a 2D run (pfem2_snapshot_read), such as a short
 * collapse (pfem2_collapse_scene) run with one module parameter added
 * (pfem2_snapshot_take). */
struct pfem2_snapshot {
  size_t n_nodes, n_particles;
  double *u, *p, *phase; /* rock_velocity, rock_pressure, rock_phase */
  double *x;             /* particle_position */
  long steps;
  double wall; /* [s] */
};

/* A malloc'd copy of n values of src (NULL when out of memory); the
 * caller frees it. */
static inline double *pfem2_copy(const double *src, size_t n)
{
  double *d = malloc(n * sizeof *d);
  if (d && src) memcpy(d, src, n * sizeof *d);
  return d;
}

/* Largest |a - b| relative to the largest |a|. */
static inline double pfem2_rel_diff(const double *a, const double *b, size_t n)
{
  double diff = 0, big = 0;
  for (size_t i = 0; i < n; i++) {
    diff = fmax(diff, fabs(a[i] - b[i]));
    big = fmax(big, fabs(a[i]));
  }
  return big > 0 ? diff / big : diff;
}

/* Nodes in the rockfill (phase < 0) among n. */
static inline long pfem2_rock_nodes(const double *phase, size_t n)
{
  long k = 0;
  for (size_t i = 0; i < n; i++) k += phase[i] < 0;
  return k;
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

/* Copy the end state of the 2D run into *s (pfem2_snapshot_free). */
static inline void pfem2_snapshot_read(breach_run *run, struct pfem2_snapshot *s)
{
  s->n_nodes = (size_t)run->mesh->n_nodes;
  s->n_particles = (size_t)breach_fields_particle_count(run->fields);
  s->u = pfem2_copy(pfem2_field(run, "rock_velocity"), 2 * s->n_nodes);
  s->p = pfem2_copy(pfem2_field(run, "rock_pressure"), s->n_nodes);
  s->phase = pfem2_copy(pfem2_field(run, "rock_phase"), s->n_nodes);
  s->x = pfem2_copy(pfem2_field(run, "particle_position"), 2 * s->n_particles);
  s->steps = run->clock.steps;
}

/* Run the collapse to `end` [s] with `key: value` as the run
 * "<prefix>-<value>" and keep its end state in *s (pfem2_snapshot_free);
 * nonzero when the run failed. */
static inline int pfem2_snapshot_take(breach_ctx *ctx, const char *prefix,
                                      const char *key, const char *value,
                                      double end, struct pfem2_snapshot *s)
{
  char name[64], scene[2048], extra[96];
  snprintf(name, sizeof name, "%s-%s", prefix, value);
  snprintf(extra, sizeof extra, "      %s: %s\n", key, value);
  pfem2_collapse_scene(scene, sizeof scene, end, extra);
  breach_run *run = pfem2_run(ctx, name, scene, &s->wall);
  if (!run) return 1;
  pfem2_snapshot_read(run, s);
  breach_run_destroy(&run);
  return 0;
}

static inline void pfem2_snapshot_free(struct pfem2_snapshot *s)
{
  free(s->u);
  free(s->p);
  free(s->phase);
  free(s->x);
  s->u = s->p = s->phase = s->x = NULL;
}

#endif
