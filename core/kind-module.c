/* The `module` kind: a physics solver the scheduler advances (the
 * scheduler itself is core/scheduler.c). */
#include "kind.h"

static const struct breach_kind_member module_required[] = {
  BREACH_KIND_MEMBER(struct breach_module_methods, advance),
};

const struct breach_kind_info breach_kind_module = {
  .kind = BREACH_KIND_MODULE,
  .name = "module",
  .version = BREACH_MODULE_VERSION,
  .min_version = 2,
  .min_size = offsetof(struct breach_module_methods, advance) +
              sizeof(void (*)(void)),
  .required = module_required,
  .n_required = sizeof module_required / sizeof module_required[0],
  .init_required = true,
};
