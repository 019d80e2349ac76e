/* The hooks of breach_run_options (version 2): on_open sees the scene and
 * the output directory, also in check mode; on_finish runs once after a
 * completed run with the time loop's wall time; a failing hook fails the
 * call with its error; options of version 1 never reach the hooks. */
#include "test.h"

#include <string.h>

static const char scene_text[] =
  "breach: 1\n"
  "mesh:\n"
  "  geometry:\n"
  "    dim: 2\n"
  "    size: 0.5\n"
  "    polygons:\n"
  "      - region: box\n"
  "        points: [[0, 0], [1, 0], [1, 1], [0, 1]]\n"
  "time: {end: 0.5, dt_max: 0.1}\n"
  "modules:\n"
  "  - name: decay\n"
  "    plugin: test-decay\n"
  "    params: {rate: 1.0}\n"
  "output: {every: 0.25, fields: [decay_u]}\n";

struct calls {
  breach_ctx *ctx;
  int opened, finished;
  char open_dir[4096], finish_dir[4096];
  double wall_s;
  bool has_time;       /* the scene seen by on_open has its time section */
  bool fail_open;
};

static int on_open(void *user, breach_run *run, const char *dir)
{
  struct calls *c = user;
  c->opened++;
  snprintf(c->open_dir, sizeof c->open_dir, "%s", dir);
  const breach_snode *root = breach_scene_root(breach_run_scene(run));
  c->has_time = breach_snode_get(root, "time") != NULL;
  if (c->fail_open)
    return BREACH_ERROR(c->ctx, BREACH_ERR_IO, "hook: cannot write in %s", dir);
  return BREACH_OK;
}

static int on_finish(void *user, breach_run *run, const char *dir, double wall_s)
{
  struct calls *c = user;
  c->finished++;
  c->wall_s = wall_s;
  T_CHECK(breach_run_steps(run) > 0);
  snprintf(c->finish_dir, sizeof c->finish_dir, "%s", dir);
  return BREACH_OK;
}

static struct breach_run_options options(struct calls *c, const char *out)
{
  return (struct breach_run_options){
    .version = BREACH_RUN_OPTIONS_VERSION, .output_dir = out,
    .progress = BREACH_PROGRESS_NONE, .overwrite = true,
    .hook_user = c, .on_open = on_open, .on_finish = on_finish};
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  const char *scene = t_write_file(t_tmpdir(), "hooks.yaml", scene_text);
  char out[4096];
  snprintf(out, sizeof out, "%s/out", t_tmpdir());

  /* a run: on_open with the output directory, on_finish once at the end */
  struct calls c = {.ctx = ctx};
  struct breach_run_options o = options(&c, out);
  breach_run *run = NULL;
  T_OK(ctx, breach_run_open(ctx, scene, &o, &run));
  T_CHECK(c.opened == 1 && c.finished == 0 && c.has_time);
  T_CHECK(strcmp(c.open_dir, out) == 0);
  if (run) T_OK(ctx, breach_run_execute(run));
  T_CHECK(c.finished == 1 && strcmp(c.finish_dir, out) == 0);
  T_CHECK(c.wall_s >= 0);
  breach_run_destroy(&run);

  /* check mode: on_open in a scratch directory, never on_finish */
  c = (struct calls){.ctx = ctx};
  o = options(&c, out);
  o.check_only = true;
  T_OK(ctx, breach_run_open(ctx, scene, &o, &run));
  T_CHECK(run == NULL && c.opened == 1 && c.finished == 0);
  T_CHECK(strcmp(c.open_dir, out) != 0);

  /* a failing hook fails the open with its message */
  c = (struct calls){.ctx = ctx, .fail_open = true};
  o = options(&c, out);
  T_ERR(ctx, breach_run_open(ctx, scene, &o, &run), BREACH_ERR_IO,
        "hook: cannot write in");
  T_CHECK(run == NULL);

  /* version 1 options: the hooks are not read */
  c = (struct calls){.ctx = ctx};
  o = options(&c, out);
  o.version = 1;
  T_OK(ctx, breach_run_open(ctx, scene, &o, &run));
  if (run) T_OK(ctx, breach_run_execute(run));
  T_CHECK(c.opened == 0 && c.finished == 0);
  breach_run_destroy(&run);

  breach_ctx_destroy(&ctx);
  return t_done("run-hooks");
}
