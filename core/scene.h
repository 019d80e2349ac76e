/* Scene files (YAML with locations), parameter schemas and units.
 * Private to the kernel. */
#ifndef BREACH_CORE_SCENE_H
#define BREACH_CORE_SCENE_H

#include <breach/plugin.h>

typedef struct breach_scene breach_scene;

/* Parse a YAML scene file.  Errors name file:line:column. */
int breach_scene_load(breach_ctx *ctx, const char *path, breach_scene **scene);
/* Parse YAML text; `name` is used in locations (tests, fuzzing). */
int breach_scene_parse(breach_ctx *ctx, const char *name, const char *text,
                       size_t len, breach_scene **scene);
const breach_snode *breach_scene_root(const breach_scene *scene);
/* Directory of the scene file (for relative paths), "." for parsed text. */
const char *breach_scene_dir(const breach_scene *scene);
void breach_scene_destroy(breach_scene **scene);

/* Every key of `map` must be one of `keys` (NULL-terminated); otherwise
 * "file:line:col: unknown key 'dt_mx' in time (did you mean 'dt_max'?)".
 * `section` names the map in the message. */
int breach_snode_check_keys(breach_ctx *ctx, const breach_snode *map,
                            const char *const *keys, const char *section);
/* Report the first map entry of the whole tree that no one asked for with
 * breach_snode_get (a key the kernel and the plugins do not know). */
int breach_scene_check_unused(breach_ctx *ctx, const breach_scene *scene);


/* Factor f such that a value in unit `from` times f is in unit `to`
 * ("mm" -> "m": 1e-3).  Units are products of SI symbols with prefixes and
 * integer powers ("kg/m^3", "Pa s", "m/s^2", "l/s", "deg", "1").
 * BREACH_ERR_INPUT when the dimensions differ. */
int breach_unit_factor(breach_ctx *ctx, const char *from, const char *to,
                       double *factor);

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
/* The schema entry of parameter `name`, or NULL when the schema has none. */
const struct breach_param *breach_params_entry(const breach_params *p,
                                               const char *name);
/* Destroys the instances of PLUGIN parameters too, through `unmake`. */
void breach_params_destroy(breach_params **params,
                           void (*unmake)(struct breach_instance **inst));

/* Markdown table describing a schema (for docs/scene-reference.md and
 * `breach plugins --describe`). */
void breach_schema_write_markdown(FILE *f, const struct breach_param *schema);

#endif
