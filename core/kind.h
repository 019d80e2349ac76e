/* Plugin kinds: what the registry checks in a kind's method table.
 * Private to the kernel.
 *
 * A kind is described by one `struct breach_kind_info`, defined in the file
 * that holds the kind's kernel services (core/resistance.c,
 * core/constitutive.c, core/kind-module.c, core/kind-transfer.c), and
 * listed once in core/registry.c.  The registry does everything else from
 * it: the version and size checks of the table's head, the required
 * members, the state, init and destroy. */
#ifndef BREACH_CORE_KIND_H
#define BREACH_CORE_KIND_H

#include <breach/plugin.h>

/* A required member of a kind's table: its offset and name. */
struct breach_kind_member {
  size_t offset;
  const char *name;
};
#define BREACH_KIND_MEMBER(type, member) {offsetof(type, member), #member}

struct breach_kind_info {
  enum breach_kind kind;
  const char *name;            /* "resistance" */
  uint32_t version;            /* newest table version this kernel knows */
  uint32_t min_version;        /* oldest table version it still reads */
  size_t min_size;             /* smallest table holding every required member */
  const struct breach_kind_member *required;  /* n_required entries */
  size_t n_required;
  bool init_required;          /* head.init must be set */
  bool is_law;                 /* init runs when the instance is created */
};

extern const struct breach_kind_info breach_kind_resistance;
extern const struct breach_kind_info breach_kind_constitutive;
extern const struct breach_kind_info breach_kind_module;
extern const struct breach_kind_info breach_kind_transfer;

/* The kind's description, or NULL for an unknown kind. */
const struct breach_kind_info *breach_kind_info(enum breach_kind kind);

/* The head of a plugin's method table. */
static inline const struct breach_methods *
breach_plugin_head(const struct breach_plugin *p)
{
  return p->methods;
}

#endif
