/* breach — simulation kernel for the overtopping and failure of rockfill dams.
 *
 * User API: for programs that drive the kernel (the `breach` command, tests,
 * custom coupled runs).  Plugin authors include <breach/plugin.h>, which
 * includes this file.
 *
 * Conventions
 * - Every function that can fail returns an int status from the list below:
 *   0 is success, positive codes are recoverable (a time step may be retried
 *   smaller), negative codes are fatal.  The context keeps the last error's
 *   message, which always names where the problem is (scene file:line:column,
 *   mesh entity, plugin name).
 * - Objects are created with breach_<object>_create/open/load and freed with
 *   breach_<object>_destroy(&p), which sets the pointer to NULL.
 * - Units are SI throughout; angles cross the API in radians and are written
 *   in scenes in degrees under keys ending in `_deg`.
 */
#ifndef BREACH_BREACH_H
#define BREACH_BREACH_H

#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(BREACH_BUILDING_LIBRARY)
#define BREACH_EXPORT __attribute__((visibility("default")))
#else
#define BREACH_EXPORT
#endif

#define BREACH_PRINTF(fmt, args) __attribute__((format(printf, fmt, args)))

/* The plugin ABI.  A major change breaks existing plugins and makes the
 * kernel refuse them; a minor change only appends. */
#define BREACH_ABI_MAJOR 2u
#define BREACH_ABI_MINOR 0u
#define BREACH_ABI ((BREACH_ABI_MAJOR << 16) | BREACH_ABI_MINOR)

/* Status codes: X(name, value, description). */
#define BREACH_STATUS_LIST(X)                                                 \
  X(BREACH_OK, 0, "success")                                                  \
  X(BREACH_RETRY, 1, "step rejected; retry with a smaller time step")         \
  X(BREACH_ERR_NOMEM, -1, "out of memory")                                    \
  X(BREACH_ERR_ARG, -2, "invalid argument")                                   \
  X(BREACH_ERR_INPUT, -3, "invalid input")                                    \
  X(BREACH_ERR_IO, -4, "input/output error")                                  \
  X(BREACH_ERR_PLUGIN, -5, "plugin error")                                    \
  X(BREACH_ERR_ABI, -6, "incompatible plugin")                                \
  X(BREACH_ERR_SOLVER, -7, "solver failure")                                  \
  X(BREACH_ERR_NONFINITE, -8, "non-finite value")                             \
  X(BREACH_ERR_INTERRUPTED, -9, "interrupted")                                \
  X(BREACH_ERR_EXTERNAL, -10, "external library error")                       \
  X(BREACH_ERR_INTERNAL, -11, "internal error")

enum breach_status {
#define BREACH_X_ENUM(name, value, text) name = value,
  BREACH_STATUS_LIST(BREACH_X_ENUM)
#undef BREACH_X_ENUM
};

/* Short description of a status code ("out of memory"). */
BREACH_EXPORT const char *breach_status_text(int status);
/* The symbolic name of a status code ("BREACH_ERR_NOMEM"). */
BREACH_EXPORT const char *breach_status_name(int status);

/* Library version, e.g. "0.1.0". */
BREACH_EXPORT const char *breach_version(void);

/* ------------------------------------------------------------------------ */
/* Context: logger, error state, plugin registry, scratch memory.            */

typedef struct breach_ctx breach_ctx;

enum breach_log_level {
  BREACH_LOG_ERROR = 0,
  BREACH_LOG_WARN = 1,
  BREACH_LOG_INFO = 2,
  BREACH_LOG_DEBUG = 3,
  BREACH_LOG_TRACE = 4,
};

/* A log sink: receives every message that passes the level filter. */
typedef void (*breach_log_fn)(void *user, enum breach_log_level level,
                              const char *topic, const char *message);

BREACH_EXPORT int breach_ctx_create(breach_ctx **ctx);
BREACH_EXPORT void breach_ctx_destroy(breach_ctx **ctx);

/* Default level for every topic (default INFO). */
BREACH_EXPORT void breach_ctx_set_log_level(breach_ctx *ctx,
                                            enum breach_log_level level);
/* Parse "level" or "topic=level[,topic=level...]" (e.g. "info,fluid=debug").
 * Returns BREACH_ERR_ARG with a message for an unknown level name. */
BREACH_EXPORT int breach_ctx_set_log_spec(breach_ctx *ctx, const char *spec);
/* Replace the sink (default: "[level] topic: message" lines on stderr).
 * fn NULL restores the default. */
BREACH_EXPORT void breach_ctx_set_log_sink(breach_ctx *ctx, breach_log_fn fn,
                                           void *user);
BREACH_EXPORT bool breach_log_enabled(const breach_ctx *ctx,
                                      enum breach_log_level level,
                                      const char *topic);
BREACH_EXPORT void breach_log(breach_ctx *ctx, enum breach_log_level level,
                              const char *topic, const char *fmt, ...)
    BREACH_PRINTF(4, 5);
BREACH_EXPORT void breach_vlog(breach_ctx *ctx, enum breach_log_level level,
                               const char *topic, const char *fmt, va_list ap);

/* Record an error: returns `code` so that it can be returned directly.
 * The message should say where (file:line:col, entity, plugin) and what. */
BREACH_EXPORT int breach_error_set(breach_ctx *ctx, int code, const char *file,
                                   int line, const char *func, const char *fmt,
                                   ...) BREACH_PRINTF(6, 7);
/* The last error's message ("" when none) and code (0 when none). */
BREACH_EXPORT const char *breach_error_message(const breach_ctx *ctx);
BREACH_EXPORT int breach_error_code(const breach_ctx *ctx);
/* Where in the source the last error was raised ("core/mesh.c:120 (fn)"). */
BREACH_EXPORT const char *breach_error_origin(const breach_ctx *ctx);
BREACH_EXPORT void breach_error_clear(breach_ctx *ctx);

#define BREACH_ERROR(ctx, code, ...)                                          \
  breach_error_set((ctx), (code), __FILE__, __LINE__, __func__, __VA_ARGS__)
/* Return an error from the current function unless cond holds. */
#define BREACH_CHECK(cond, ctx, code, ...)                                    \
  do {                                                                        \
    if (!(cond)) return BREACH_ERROR((ctx), (code), __VA_ARGS__);             \
  } while (0)
/* Propagate any non-zero status (recoverable or fatal). */
#define BREACH_CALL(expr)                                                     \
  do {                                                                        \
    int breach_call_rc_ = (expr);                                             \
    if (breach_call_rc_ != 0) return breach_call_rc_;                         \
  } while (0)

/* Plugin search path.  Directories are searched in the order added; the
 * environment variable BREACH_PLUGIN_PATH (colon separated) is added by
 * breach_ctx_add_default_plugin_paths together with the build tree (when
 * running uninstalled) and the install directory. */
BREACH_EXPORT int breach_ctx_add_plugin_path(breach_ctx *ctx, const char *dir);
BREACH_EXPORT int breach_ctx_add_default_plugin_paths(breach_ctx *ctx);

/* Number of OpenMP threads kernel loops may use (0 = the OpenMP default). */
BREACH_EXPORT void breach_ctx_set_threads(breach_ctx *ctx, int threads);

/* ------------------------------------------------------------------------ */
/* Runs: a scene, its mesh, fields, modules and scheduler.                   */

typedef struct breach_run breach_run;

enum breach_progress {
  BREACH_PROGRESS_AUTO = 0, /* a live line on a terminal, log lines otherwise */
  BREACH_PROGRESS_LINE = 1,
  BREACH_PROGRESS_LOG = 2,
  BREACH_PROGRESS_NONE = 3,
};

struct breach_run_options {
  uint32_t version;          /* BREACH_RUN_OPTIONS_VERSION */
  const char *output_dir;    /* overrides the scene's output.dir; NULL: keep */
  const char *restart;       /* checkpoint file to continue from, or NULL */
  enum breach_progress progress;
  bool check_only;           /* validate scene, mesh and plugins, then stop */
  bool overwrite;            /* allow writing into an existing output dir */
  /* Since version 2: hooks through which the program driving the run adds
   * its own files to the output directory `dir`; NULL: none.  A non-zero
   * status from a hook is the call's status (record the error in the
   * context). */
  void *hook_user;           /* passed to the hooks */
  /* Called by breach_run_open once the scene, the modules and (for a
   * restart) the checkpoint are checked and the output directory holds its
   * files, before the first step; in check mode `dir` is a scratch
   * directory removed afterwards, so that the hook can check what it would
   * write. */
  int (*on_open)(void *user, breach_run *run, const char *dir);
  /* Called by breach_run_execute after the last step's output, not for an
   * interrupted or failed run; wall_s [s] is the time loop's wall time. */
  int (*on_finish)(void *user, breach_run *run, const char *dir,
                   double wall_s);
};
#define BREACH_RUN_OPTIONS_VERSION 2u

/* Read and validate the scene, load its plugins and mesh, create the
 * modules.  On failure *run is NULL and the context holds the error. */
BREACH_EXPORT int breach_run_open(breach_ctx *ctx, const char *scene_path,
                                  const struct breach_run_options *options,
                                  breach_run **run);
/* Advance to the end time.  Returns BREACH_ERR_INTERRUPTED (after writing a
 * checkpoint) when breach_run_interrupt was called. */
BREACH_EXPORT int breach_run_execute(breach_run *run);
/* Ask a running breach_run_execute to stop at the end of the current step.
 * Async-signal-safe. */
BREACH_EXPORT void breach_run_interrupt(breach_run *run);
BREACH_EXPORT void breach_run_destroy(breach_run **run);

/* Simulated time and accepted step count. */
BREACH_EXPORT double breach_run_time(const breach_run *run);
BREACH_EXPORT long breach_run_steps(const breach_run *run);

/* ======================================================================== */
/* For tools: what the `breach` command, its plots and reports use of the    */
/* kernel.  A program needs no private header to list plugins, document      */
/* schemas, read meshes and scenes, or add its own files to a run's output.  */

/* Types of <breach/plugin.h> named here (a repeated typedef is valid C11). */
typedef struct breach_snode breach_snode;
typedef struct breach_timer breach_timer;
typedef int32_t breach_idx;
struct breach_mesh;
struct breach_param;
struct breach_plugin;

/* breach_suggest, for "did you mean" hints, is in <breach/plugin.h>. */
/* Factor f such that a value in unit `from` times f is in unit `to`
 * ("ms" -> "s": 1e-3).  Units are products of SI symbols with prefixes and
 * integer powers ("kg/m^3", "Pa s", "l/s", "deg", "1").  BREACH_ERR_INPUT
 * with a message when a unit is unknown or the dimensions differ. */
BREACH_EXPORT int breach_unit_factor(breach_ctx *ctx, const char *from,
                                     const char *to, double *factor);

/* Timers of the context, in the order they were first asked for with
 * breach_timer_get: the i-th (borrowed, NULL when i >= count), its name,
 * its accumulated wall time [s] and how many start/stop pairs it saw. */
BREACH_EXPORT size_t breach_ctx_timer_count(const breach_ctx *ctx);
BREACH_EXPORT breach_timer *breach_ctx_timer_at(breach_ctx *ctx, size_t i);
BREACH_EXPORT const char *breach_timer_name(const breach_timer *t);
BREACH_EXPORT double breach_timer_total(const breach_timer *t); /* [s] */
BREACH_EXPORT long breach_timer_calls(const breach_timer *t);

/* Scene files.  A scene is YAML with locations; its nodes are read with the
 * breach_snode_* functions of <breach/plugin.h>. */
typedef struct breach_scene breach_scene;
/* Parse a YAML file.  Errors name file:line:column; on failure *scene is
 * NULL. */
BREACH_EXPORT int breach_scene_load(breach_ctx *ctx, const char *path,
                                    breach_scene **scene);
/* The top-level node (borrowed from the scene). */
BREACH_EXPORT const breach_snode *breach_scene_root(const breach_scene *scene);
/* Directory of the scene file, for its relative paths (borrowed). */
BREACH_EXPORT const char *breach_scene_dir(const breach_scene *scene);
BREACH_EXPORT void breach_scene_destroy(breach_scene **scene);

/* Meshes (struct breach_mesh in <breach/plugin.h>). */
/* Read a mesh file by extension (Gmsh .msh 4.1, Kratos .mdpa) and build its
 * derived topology.  Errors name the file and the entity. */
BREACH_EXPORT int breach_mesh_load(breach_ctx *ctx, const char *path,
                                   struct breach_mesh **mesh);
/* A new mesh with zeroed coordinates, connectivity and region arrays of
 * the given sizes, for the caller to fill (dim 2 or 3); then call
 * breach_mesh_finish. */
BREACH_EXPORT int breach_mesh_create(breach_ctx *ctx, int dim,
                                     breach_idx n_nodes, breach_idx n_elems,
                                     struct breach_mesh **mesh);
/* Check the elements (an inverted or degenerate one is BREACH_ERR_INPUT
 * naming it), then build the derived topology and point location. */
BREACH_EXPORT int breach_mesh_finish(breach_ctx *ctx, struct breach_mesh *mesh);
/* Log a one-paragraph summary at INFO: counts, groups, quality. */
BREACH_EXPORT void breach_mesh_report(breach_ctx *ctx,
                                      const struct breach_mesh *mesh);
BREACH_EXPORT void breach_mesh_destroy(struct breach_mesh **mesh);

/* Plugins on the search path, as found by breach_registry_scan: the
 * descriptor when the file loaded and passed the ABI checks, otherwise
 * NULL and the reason.  Everything is borrowed for the callback's
 * duration. */
struct breach_plugin_entry {
  const char *path;
  const struct breach_plugin *plugin;
  const char *error;
};
typedef void (*breach_scan_fn)(void *user, const struct breach_plugin_entry *e);
/* Call fn for every plugin file on the search path, in path order, then
 * name order; a file shadowed by one of the same name earlier on the path
 * is skipped. */
BREACH_EXPORT int breach_registry_scan(breach_ctx *ctx, breach_scan_fn fn,
                                       void *user);

/* Parameter schemas as a Markdown table (name, type, unit, default, doc). */
BREACH_EXPORT void breach_schema_write_markdown(FILE *f,
                                                const struct breach_param *schema);
/* The kernel's own scene sections `time`, `checkpoint`, `physics` and
 * `coupling` (static). */
BREACH_EXPORT const struct breach_param *breach_run_time_schema(void);
BREACH_EXPORT const struct breach_param *breach_run_checkpoint_schema(void);
BREACH_EXPORT const struct breach_param *breach_run_physics_schema(void);
BREACH_EXPORT const struct breach_param *breach_run_coupling_schema(void);

/* A Markdown table of the fields the run's module or transfer `instance`
 * declares: the name it uses (and the scene's, when bound), reads or
 * writes (optional, state, recomputed), location, components, unit and
 * doc.  For `breach plugins -d`; valid from the on_open hook on. */
BREACH_EXPORT int breach_run_describe_fields(const breach_run *run,
                                             const char *instance, FILE *out);

/* The scene of a run (borrowed from the run; valid in the hooks of
 * breach_run_options). */
BREACH_EXPORT const breach_scene *breach_run_scene(const breach_run *run);

/* ------------------------------------------------------------------------ */
/* Stepping and inspecting a run: what `breach conformance` (tools/cli.c)   */
/* and tests use to check a plugin's rollback, restart, error trapping and   */
/* thread independence from outside the kernel.                             */

typedef struct breach_checkpoint breach_checkpoint;

/* One scheduler step with its retries, then the output and checkpoint that
 * fall due, exactly as one turn of breach_run_execute's loop (the output at
 * the start time, which execute writes first, is not written).  Does
 * nothing at the end time.  BREACH_RETRY: a step rejected by
 * breach_run_reject_next or breach_run_inject_nan was rolled back and not
 * retried; the context's message says why. */
BREACH_EXPORT int breach_run_step(breach_run *run);
/* Test hook: the next attempt of breach_run_step advances every module due
 * and applies their transfers, then is rejected as if a module had rejected
 * it: the run rolls back to the step's start and breach_run_step returns
 * BREACH_RETRY.  One-shot. */
BREACH_EXPORT void breach_run_reject_next(breach_run *run);
/* Test hook: in the next attempt, right after module or transfer `who` (an
 * instance name of the scene) advanced or applied, one value of the first
 * field it writes becomes NaN, before the kernel's finite check.  *field
 * (borrowed from the run) and *entity receive where.  When the kernel traps
 * it, the attempt is rolled back and breach_run_step returns BREACH_RETRY
 * with the trap's message.  BREACH_ERR_INPUT when `who` is not in the run
 * or writes no field with values.  One-shot. */
BREACH_EXPORT int breach_run_inject_nan(breach_run *run, const char *who,
                                        const char **field, breach_idx *entity);
/* Write a checkpoint of the whole run to `path` (HDF5), as
 * checkpoint.every does; breach_run_options.restart continues from it. */
BREACH_EXPORT int breach_run_checkpoint(breach_run *run, const char *path);
/* An in-memory snapshot of everything a checkpoint holds (the scheduler's
 * clock, every field with all its history slots, every module's and
 * transfer's save()).  Free it with breach_run_snapshot_destroy. */
BREACH_EXPORT int breach_run_snapshot(breach_run *run, breach_checkpoint **snap);
BREACH_EXPORT void breach_run_snapshot_destroy(breach_checkpoint **snap);
/* The entries of a snapshot in the order saved: start with *cursor = 0;
 * returns false after the last.  Keys: "scheduler/...", "fields/NAME/SLOT"
 * (the doubles of history slot SLOT), "module/NAME/KEY" and
 * "transfer/NAME/KEY" (what the plugin's save() put).  Borrowed from the
 * snapshot. */
BREACH_EXPORT bool breach_snapshot_next(const breach_checkpoint *snap,
                                        size_t *cursor, const char **key,
                                        const void **data, size_t *bytes);
/* Whether a step's rollback restores field `name` of the run (STATE
 * fields, fields with history, fields a plugin writes unless its writer
 * recomputes them and nobody else reads them). */
BREACH_EXPORT bool breach_run_field_restored(const breach_run *run,
                                             const char *name);
/* The scene name of the first module or transfer instance of plugin
 * `plugin` of kind `kind`, or NULL when the run has none (borrowed). */
BREACH_EXPORT const char *breach_run_instance_of(const breach_run *run,
                                                 int kind, const char *plugin);

/* End of the additions for tools. */
/* ======================================================================== */

#ifdef __cplusplus
}
#endif
#endif /* BREACH_BREACH_H */
