/* fluid-levelset: every bad input gives one line naming where it is. */
#include "run.h"
#include "test.h"

#include <string.h>

/* Open and run a tank scene whose module parameters end with `params`. */
static int run_scene(breach_ctx *ctx, const char *name, const char *params)
{
  char text[4096];
  snprintf(text, sizeof text,
    "breach: 1\n"
    "mesh:\n"
    "  geometry:\n"
    "    dim: 2\n"
    "    size: 0.25\n"
    "    polygons:\n"
    "      - {region: water, points: [[0, 0], [1, 0], [1, 1], [0, 1]]}\n"
    "    boundaries:\n"
    "      - {name: walls, from: [0, 0], to: [1, 0]}\n"
    "time: {end: 0.05, dt_max: 0.01}\n"
    "modules:\n"
    "  - plugin: fluid-levelset\n"
    "    params:\n"
    "%s", params);
  char file[64], out[4200];
  snprintf(file, sizeof file, "%s.yaml", name);
  const char *scene = t_write_file(t_tmpdir(), file, text);
  snprintf(out, sizeof out, "%s/out-%s", t_tmpdir(), name);
  struct breach_run_options o = {.version = BREACH_RUN_OPTIONS_VERSION,
                                 .output_dir = out,
                                 .progress = BREACH_PROGRESS_NONE};
  breach_run *run = NULL;
  int rc = breach_run_open(ctx, scene, &o, &run);
  if (!rc) rc = breach_run_execute(run);
  breach_run_destroy(&run);
  return rc;
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  T_OK(ctx, run_scene(ctx, "good",
       "      initial: {level: 0.5}\n"
       "      boundaries: [{name: walls, type: slip}]\n"));
  T_ERR(ctx, run_scene(ctx, "group",
        "      boundaries: [{name: wals, type: slip}]\n"),
        BREACH_ERR_INPUT, "group.yaml:14:27: fluid-levelset: the mesh has no "
        "boundary group 'wals' (did you mean 'walls'?)");
  T_ERR(ctx, run_scene(ctx, "type",
        "      boundaries: [{name: walls, type: slp}]\n"),
        BREACH_ERR_INPUT, "boundary type 'slp' is not one of");
  T_ERR(ctx, run_scene(ctx, "region",
        "      materials: [{region: watr, porosity: 0.4, diameter: 0.03}]\n"),
        BREACH_ERR_INPUT, "the mesh has no region 'watr' (did you mean "
        "'water'?)");
  T_ERR(ctx, run_scene(ctx, "porosity",
        "      materials: [{region: water, porosity: 1.5, diameter: 0.03}]\n"),
        BREACH_ERR_INPUT, "porosity.yaml:14:45: fluid-levelset: porosity must "
        "lie in (0, 1], got 1.5");
  T_ERR(ctx, run_scene(ctx, "diameter",
        "      materials: [{region: water, porosity: 0.4, diameter: -0.03}]\n"),
        BREACH_ERR_INPUT, "needs a positive diameter, got -0.03 m");
  T_ERR(ctx, run_scene(ctx, "walllevel",
        "      boundaries: [{name: walls, type: slip, level: 0.5 m}]\n"),
        BREACH_ERR_INPUT, "walllevel.yaml:14:53: fluid-levelset: a level "
        "applies to pressure, velocity and discharge boundaries only");
  T_ERR(ctx, run_scene(ctx, "level",
        "      initial: {level: -1 m}\n"),
        BREACH_ERR_INPUT, "initial water level -1 m is not above the lowest "
        "point of the mesh");
  T_ERR(ctx, run_scene(ctx, "box",
        "      initial: {boxes: [{min: [2, 2], max: [3, 3]}]}\n"),
        BREACH_ERR_INPUT, "initial water box 0 (centre 2.5, 2.5) holds no "
        "node of the mesh");
  T_ERR(ctx, run_scene(ctx, "velocity",
        "      boundaries: [{name: walls, type: velocity, value: [1]}]\n"),
        BREACH_ERR_INPUT, "a velocity needs 2 components, got 1");
  int rc = run_scene(ctx, "nan",
        "      resistance: {law: test-faulty, fault: nan}\n"
        "      materials: [{region: water, porosity: 0.4, diameter: 0.03}]\n");
  T_CHECK(rc < 0);
  const char *msg = breach_error_message(ctx);
  T_CHECK_MSG(strstr(msg, "fluid-levelset") && strstr(msg, "NaN") &&
              strstr(msg, "the point is node"),
              "NaN from the law not reported: %s", msg);
  printf("  expected error: %s\n", msg);
  breach_ctx_destroy(&ctx);
  return t_done("unit/fluid-errors");
}
