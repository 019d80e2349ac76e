/* Cost of a resistance-law call: Ergun over many nodes in one batch, one
 * call per node through the method table, and both through
 * breach_resistance_eval (drop, slope and secant with the checks).
 * Usage: bench-resistance [nodes] (default 1e6).  Prints nodes per second;
 * checks that every way gives the same values. */
#include "ctx.h"
#include "registry.h"
#include "test.h"

#include <stdlib.h>
#include <string.h>

/* Repetitions of each measurement; the best is reported (least disturbed
 * by other load on the machine). */
#define REPEATS 3

struct setup {
  const struct breach_instance *law;
  const struct breach_resistance_methods *m;
  struct breach_resistance_batch in;
  double *drop, *slope, *secant;
};

static int run_batched(struct setup *s)
{
  return s->m->drop(s->law->state, &s->in, s->drop, s->law->ctx);
}

static int run_per_node(struct setup *s)
{
  struct breach_resistance_batch one = s->in;
  one.n = 1;
  for (size_t i = 0; i < s->in.n; i++) {
    one.porosity = s->in.porosity + i;
    one.diameter = s->in.diameter + i;
    one.speed = s->in.speed + i;
    BREACH_CALL(s->m->drop(s->law->state, &one, s->drop + i, s->law->ctx));
  }
  return BREACH_OK;
}

static int run_eval_batched(struct setup *s)
{
  struct breach_resistance_result out = {s->drop, s->slope, s->secant};
  return breach_resistance_eval(s->law, &s->in, &out);
}

static int run_eval_per_node(struct setup *s)
{
  struct breach_resistance_batch one = s->in;
  one.n = 1;
  for (size_t i = 0; i < s->in.n; i++) {
    one.porosity = s->in.porosity + i;
    one.diameter = s->in.diameter + i;
    one.speed = s->in.speed + i;
    struct breach_resistance_result out = {s->drop + i, s->slope + i,
                                           s->secant + i};
    BREACH_CALL(breach_resistance_eval(s->law, &one, &out));
  }
  return BREACH_OK;
}

static double best_rate(breach_ctx *ctx, struct setup *s,
                        int (*fn)(struct setup *))
{
  double best = INFINITY;
  for (int r = 0; r < REPEATS; r++) {
    double t0 = breach_wtime();
    T_OK(ctx, fn(s));
    best = fmin(best, breach_wtime() - t0);
  }
  return (double)s->in.n / best;
}

int main(int argc, char **argv)
{
  size_t n = argc > 1 ? (size_t)strtod(argv[1], NULL) : 1000000;
  breach_ctx *ctx = t_ctx();
  const struct breach_plugin *plugin = NULL;
  struct breach_instance *law = NULL;
  T_OK(ctx, breach_registry_load(ctx, BREACH_KIND_RESISTANCE, "ergun",
                                 &plugin));
  if (plugin)
    T_OK(ctx, breach_instance_create_from(ctx, plugin, NULL, "ergun", &law));
  if (!law) return t_done("resistance-bench");

  double *buf = calloc(8 * n, sizeof *buf);
  T_CHECK(buf != NULL);
  if (!buf) return t_done("resistance-bench");
  double *por = buf, *dia = buf + n, *speed = buf + 2 * n;
  double *ref = buf + 6 * n;
  for (size_t i = 0; i < n; i++) {
    por[i] = i % 10 == 0 ? 1.0 : 0.3 + 0.4 * (double)(i % 997) / 997;
    dia[i] = 0.01 + 0.05 * (double)(i % 101) / 101;
    speed[i] = 2.0 * (double)(i % 1009) / 1009;
  }
  struct setup s = {.law = law, .m = plugin->methods,
                    .in = {n, por, dia, speed, 1000.0, 1.0e-3},
                    .drop = buf + 3 * n, .slope = buf + 4 * n,
                    .secant = buf + 5 * n};

  double r_batch = best_rate(ctx, &s, run_batched);
  memcpy(ref, s.drop, n * sizeof *ref);
  double r_node = best_rate(ctx, &s, run_per_node);
  T_CHECK(memcmp(ref, s.drop, n * sizeof *ref) == 0);
  double r_eval = best_rate(ctx, &s, run_eval_batched);
  T_CHECK(memcmp(ref, s.drop, n * sizeof *ref) == 0);
  double r_eval_node = best_rate(ctx, &s, run_eval_per_node);
  T_CHECK(memcmp(ref, s.drop, n * sizeof *ref) == 0);

  printf("ergun, %zu nodes (best of %d)         nodes/s\n", n, REPEATS);
  printf("  drop, one batched call           %10.3g\n", r_batch);
  printf("  drop, one call per node          %10.3g\n", r_node);
  printf("  eval (drop, slope, secant), batch %9.3g\n", r_eval);
  printf("  eval, one call per node          %10.3g\n", r_eval_node);

  free(buf);
  breach_instance_destroy(&law);
  breach_ctx_destroy(&ctx);
  return t_done("resistance-bench");
}
