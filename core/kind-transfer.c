/* The `transfer` kind: moves data between modules after one advanced. */
#include "kind.h"

static const struct breach_kind_member transfer_required[] = {
  BREACH_KIND_MEMBER(struct breach_transfer_methods, apply),
};

const struct breach_kind_info breach_kind_transfer = {
  .kind = BREACH_KIND_TRANSFER,
  .name = "transfer",
  .version = BREACH_TRANSFER_VERSION,
  .min_version = 2,
  .min_size = offsetof(struct breach_transfer_methods, apply) +
              sizeof(void (*)(void)),
  .required = transfer_required,
  .n_required = sizeof transfer_required / sizeof transfer_required[0],
  .init_required = true,
};
