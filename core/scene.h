/* Scene files (YAML with locations), parameter schemas and units.
 * Private to the kernel. */
#ifndef BREACH_CORE_SCENE_H
#define BREACH_CORE_SCENE_H

#include <breach/plugin.h>

/* breach_scene_load, _root, _dir and _destroy are in <breach/breach.h>. */

/* Parse YAML text; `name` is used in locations (tests, fuzzing). */
int breach_scene_parse(breach_ctx *ctx, const char *name, const char *text,
                       size_t len, breach_scene **scene);
/* Parse YAML text that is no file (a schema's default): every node's
 * location is `label` itself, without a line and a column. */
int breach_scene_parse_labelled(breach_ctx *ctx, const char *label,
                                const char *text, size_t len,
                                breach_scene **scene);

/* Every key of `map` must be one of `keys` (NULL-terminated); otherwise
 * "file:line:col: unknown key 'dt_mx' in time (did you mean 'dt_max'?)".
 * `section` names the map in the message. */
int breach_snode_check_keys(breach_ctx *ctx, const breach_snode *map,
                            const char *const *keys, const char *section);
/* Report the first map entry of the whole tree that no one asked for with
 * breach_snode_get (a key the kernel and the plugins do not know). */
int breach_scene_check_unused(breach_ctx *ctx, const breach_scene *scene);

/* breach_suggest and breach_unit_factor are in <breach/breach.h>. */

/* The plugin a PLUGIN-parameter value names: a scalar ("ergun") or a map
 * whose key `law` (else `plugin`, else `name`) gives it
 * ({law: ergun, diameter: 0.03}).
 * That key is marked as the map's selector: breach_params_create and
 * breach_snode_check_keys skip it, so the rest of the map can be validated
 * against the named plugin's schema. */
int breach_snode_plugin_name(breach_ctx *ctx, const breach_snode *node,
                             const char **name);
/* The key of the i-th entry of a map as a node (for its location). */
const breach_snode *breach_snode_key_node(const breach_snode *map, size_t i);
/* Whether a map value is the one breach_snode_plugin_name took the name
 * from. */
bool breach_snode_is_selector(const breach_snode *value);

/* Creates the plugin instance of a PLUGIN parameter from its scene node
 * (see breach_snode_plugin_name).  Called with node == NULL to release
 * *inst again when a later parameter of the same schema fails, since
 * breach_params_create then returns no object to destroy. */
typedef int (*breach_instance_maker)(void *user, enum breach_kind kind,
                                     const breach_snode *node,
                                     struct breach_instance **inst);

/* Validate `map` (may be NULL: all defaults) against `schema`, fill
 * defaults, convert units and angles.  `owner` names the plugin instance in
 * messages.  Unknown keys are errors with a suggestion, except the key that
 * names the plugin (see breach_snode_plugin_name; also a `law`, `plugin` or
 * `name` key whose value is `owner`).  PLUGIN parameters are created
 * through `maker`; a PLUGIN whose default is "" is optional (an empty
 * value: no instance).  A DOUBLE default may be "inf" or "-inf" (no
 * limit); scene values must be finite. */
int breach_params_create(breach_ctx *ctx, const struct breach_param *schema,
                         const breach_snode *map, const char *owner,
                         breach_instance_maker maker, void *maker_user,
                         breach_params **params);
/* breach_params_create for a plugin given without a parameter map (a bare
 * name, `resistance: forchheimer`, or an entry without `params`): `at`, the
 * scene node that named it, is the location of a missing required
 * parameter and of messages about defaults.  `at` NULL: `map`. */
int breach_params_create_at(breach_ctx *ctx, const struct breach_param *schema,
                            const breach_snode *map, const breach_snode *at,
                            const char *owner, breach_instance_maker maker,
                            void *maker_user, breach_params **params);
/* Check a plugin's schema as the registry loads it: names given once, known
 * types, units and plugin kinds, non-empty ranges and choices, and every
 * default valid (parsed and converted as a scene value would be, nested
 * plugins excepted).  `owner` names the plugin and its file; the message
 * names the parameter.  BREACH_ERR_ABI. */
int breach_schema_check(breach_ctx *ctx, const struct breach_param *schema,
                        const char *owner);
/* The schema entry of parameter `name`, or NULL when the schema has none. */
const struct breach_param *breach_params_entry(const breach_params *p,
                                               const char *name);
/* Destroys the instances of PLUGIN parameters too, through `unmake`. */
void breach_params_destroy(breach_params **params,
                           void (*unmake)(struct breach_instance **inst));

/* breach_schema_write_markdown (docs/scene-reference.md, `breach plugins
 * --describe`) is in <breach/breach.h>. */

#endif
