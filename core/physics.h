/* The scene's `physics:` section: what every plugin of a run must agree
 * on.  Private to the kernel. */
#ifndef BREACH_CORE_PHYSICS_H
#define BREACH_CORE_PHYSICS_H

#include <breach/plugin.h>

struct breach_physics_section {
  struct breach_physics values;
  breach_params *params;   /* the section as read, for locations */
};

/* Read the section (node may be NULL: every default) for a mesh of `dim`. */
int breach_physics_read(breach_ctx *ctx, const breach_snode *node, int dim,
                        struct breach_physics_section *out);
void breach_physics_free(struct breach_physics_section *sec);
/* The section's schema, for the scene reference. */
const struct breach_param *breach_physics_schema(void);
/* Defaults for a dimension, when no run is set up (laws created alone). */
void breach_physics_defaults(int dim, struct breach_physics *out);

#endif
