/* A run: scene, mesh, fields, module and transfer instances, scheduler
 * state.  Private to the kernel (core/run.c sets up, core/scheduler.c
 * advances). */
#ifndef BREACH_CORE_RUN_H
#define BREACH_CORE_RUN_H

#include <signal.h>

#include <breach/plugin.h>

#include "physics.h"
#include "scene.h"

struct run_module {
  char *name;
  struct breach_instance *inst;
  const struct breach_module_methods *m;
  struct breach_env env;
  int subcycle;          /* advance every k scheduler steps; 0: automatic */
  breach_timer *timer;
  /* scheduler state, saved in checkpoints */
  int k;                 /* steps in the current cycle */
  long since;            /* scheduler steps since the last advance */
  double t_last;         /* [s] time the module was last advanced to */
  bool advanced;         /* advanced in the step being attempted */
};

struct run_transfer {
  char *name;
  struct breach_instance *inst;
  const struct breach_transfer_methods *m;
  struct breach_env env;
  int after;             /* index of the module it follows */
  breach_timer *timer;
  bool applied;          /* applied in the step being attempted */
};

/* Scheduler state kept in checkpoints: everything the next step's choices
 * depend on, so that a restart continues bit for bit. */
struct run_clock {
  double t;              /* [s] */
  double dt_prev;        /* [s] last accepted step, 0 before the first */
  long steps;            /* accepted steps */
  long rejected;         /* rejected attempts in total */
  long out_every_k;      /* output.every intervals written */
  long out_times_k;      /* entries of output.times written */
  long ckpt_k;           /* checkpoint.every intervals written */
};

struct breach_run {
  breach_ctx *ctx;
  breach_scene *scene;
  char *scene_path;
  uint64_t scene_hash;
  struct breach_mesh *mesh;
  struct breach_physics_section physics;
  breach_fields *fields;
  breach_output *out;
  char *output_dir;
  enum breach_progress progress;

  struct run_module *modules;
  size_t n_modules;
  struct run_transfer *transfers;
  size_t n_transfers;

  /* time section */
  double t_start, t_end;     /* [s] */
  double dt_max, dt_min;     /* [s] */
  double dt_initial;         /* [s] */
  double growth;             /* [1] largest ratio of a step to the last */
  double reduction;          /* [1] step factor after a rejection */
  long max_retries;
  int max_subcycle;
  breach_params *time_params;

  /* output and checkpoint times */
  double out_every;          /* [s] 0: none */
  double *out_times;         /* sorted */
  size_t n_out_times;
  double ckpt_every;         /* [s] simulated; 0: none */
  double ckpt_wall;          /* [s] wall clock; 0: none */
  char *ckpt_path;
  breach_params *ckpt_params;

  struct run_clock clock;
  double wall_start, wall_last_ckpt, wall_last_progress;
  long steps_at_start;
  volatile sig_atomic_t interrupted;
  bool progress_line_open;

  /* the program's hooks (breach_run_options version 2) */
  void *hook_user;
  int (*on_finish)(void *user, breach_run *run, const char *dir, double wall_s);
};

/* Write a checkpoint of the whole run to `path`. */
int breach_run_checkpoint(breach_run *run, const char *path);

/* Simulated time at which a checkpoint was written. */
int breach_run_checkpoint_time(breach_ctx *ctx, const char *path, double *t);
/* Restore the run from a checkpoint (fields, clock, modules). */
int breach_run_restore(breach_run *run, const char *path);

#endif
