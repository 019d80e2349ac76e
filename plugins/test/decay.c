/* placeholder */
#include <breach/plugin.h>
typedef int breach_placeholder_;
