/* placeholder: filled in as the kernel is written */
#include <breach/plugin.h>
typedef int breach_placeholder_params_;
