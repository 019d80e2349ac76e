/* Plugin registry: finding, loading and checking plugins; instances.
 * Private to the kernel. */
#ifndef BREACH_CORE_REGISTRY_H
#define BREACH_CORE_REGISTRY_H

#include <breach/plugin.h>

struct breach_registry;

/* The file a plugin lives in: "<kind>-<name>" plus the platform suffix. */
#define BREACH_PLUGIN_FILE_FMT "%s-%s"

/* Find "<kind>-<name>.so" on the context's plugin path, load it once (later
 * calls return the same descriptor) and check its ABI and method table.
 * Errors: "no resistance plugin 'ergn' in <paths> (did you mean 'ergun'?)",
 * "plugin '<file>' was built for breach ABI 2.0; this is 1.0 ...". */
int breach_registry_load(breach_ctx *ctx, enum breach_kind kind,
                         const char *name, const struct breach_plugin **plugin);

/* Path of the file a loaded plugin came from, or NULL. */
const char *breach_registry_path(breach_ctx *ctx,
                                 const struct breach_plugin *plugin);

/* breach_registry_scan (every plugin file on the search path) is in
 * <breach/breach.h>. */

/* Kind from its name ("resistance"), or 0. */
enum breach_kind breach_kind_from_name(const char *name);

/* Create an instance of a plugin of `kind` described by a scene node:
 * either a scalar naming the plugin, or a map with the name under `law`
 * (or `plugin`, `name`: see breach_snode_plugin_name) and the plugin's
 * parameters beside it.  Parameters are validated against the plugin's schema; for
 * resistance and constitutive plugins, `init` is called. */
int breach_instance_create(breach_ctx *ctx, enum breach_kind kind,
                           const breach_snode *node,
                           struct breach_instance **inst);
/* Create an instance from a loaded plugin and a parameter map (may be NULL);
 * `owner` names it in messages. Calls `init` for resistance and
 * constitutive laws. */
int breach_instance_create_from(breach_ctx *ctx,
                                const struct breach_plugin *plugin,
                                const breach_snode *params, const char *owner,
                                struct breach_instance **inst);
/* breach_instance_create_from with `at`, the scene node that named the
 * plugin, as the location of messages when `params` is NULL (see
 * breach_params_create_at). */
int breach_instance_create_at(breach_ctx *ctx,
                              const struct breach_plugin *plugin,
                              const breach_snode *params,
                              const breach_snode *at, const char *owner,
                              struct breach_instance **inst);
/* Call a module's or transfer's init with its environment (laws: done by
 * breach_instance_create_from).  From then on breach_instance_destroy calls
 * the plugin's destroy, also when init failed.  A failure without a
 * message gets one naming the plugin. */
int breach_instance_init(struct breach_instance *inst,
                         const struct breach_env *env);
/* Calls the plugin's destroy when its init was called. */
void breach_instance_destroy(struct breach_instance **inst);

/* Free the registry held by a context (called by breach_ctx_destroy). */
void breach_registry_free(struct breach_registry *reg);

#endif
