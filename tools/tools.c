/* Allocation helpers of the tools: like the standard functions, but a
 * failure is recorded in the context, so that callers return
 * BREACH_ERR_NOMEM with a message. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "plot.h"

void *tool_calloc(breach_ctx *ctx, size_t n, size_t size)
{
  void *p = calloc(n ? n : 1, size ? size : 1);
  if (!p)
    BREACH_ERROR(ctx, BREACH_ERR_NOMEM, "out of memory allocating %zu x %zu "
                 "bytes", n, size);
  return p;
}

void *tool_realloc(breach_ctx *ctx, void *p, size_t n, size_t size)
{
  if (size && n > SIZE_MAX / size) {
    BREACH_ERROR(ctx, BREACH_ERR_NOMEM, "allocation of %zu x %zu bytes "
                 "overflows", n, size);
    return NULL;
  }
  size_t bytes = n * size;
  void *q = realloc(p, bytes ? bytes : 1);
  if (!q)
    BREACH_ERROR(ctx, BREACH_ERR_NOMEM, "out of memory allocating %zu x %zu "
                 "bytes", n, size);
  return q;
}

char *tool_strdup(breach_ctx *ctx, const char *s)
{
  char *d = strdup(s ? s : "");
  if (!d) BREACH_ERROR(ctx, BREACH_ERR_NOMEM, "out of memory");
  return d;
}
